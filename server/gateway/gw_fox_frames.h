/* gw_fox_frames.h — an instance's link frames (model.h link_frames) as the
 * Foxglove schema foxglove.FrameTransforms, JSON-encoded, for the
 * `/fieldsim/<id>/tf` channel of the Foxglove WebSocket protocol
 * (docs/protocol.md). Frame ids are "fieldsim/<id>/<link>", rooted at
 * "fieldsim/<id>/world", so several machines share one 3D scene without
 * their frames colliding; the link names are those of the URDF export.
 * Service thread only (like the rest of the gateway). */
#ifndef FS_GW_FOX_FRAMES_H
#define FS_GW_FOX_FRAMES_H

#include <stdint.h>

#include "gw_msg.h"
#include "model.h"

struct fs_gateway;
struct gw_inst;

#define GW_FOX_TF_SCHEMA_NAME "foxglove.FrameTransforms"

/* The JSON Schema of foxglove.FrameTransforms (malloc'ed text, or NULL). */
char *gw_fox_tf_schema(void);
/* Whether instance iid of model m can show its frames: the model has
 * link_frames and the backend can give the gateway its params. */
int gw_fox_tf_available(struct fs_gateway *gw, uint64_t iid, const fs_model *m);
/* Copy the instance's params into in->fox_params (once). 0 or -1. */
int gw_fox_tf_load_params(struct fs_gateway *gw, struct gw_inst *in);
/* The FrameTransforms JSON of in's latest observation, stamped t_ns (UTC
 * ns): a text gw_msg (refs 1), or NULL (out of memory, no params). */
gw_msg *gw_fox_tf_payload(const struct gw_inst *in, uint64_t t_ns);
/* Unit quaternion (x, y, z, w), w >= 0, of a rotation matrix (row-major). */
void gw_fox_quaternion(const double r[9], double q[4]);

#endif
