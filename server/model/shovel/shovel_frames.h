/* shovel_frames.h — the shovel's link frames for 3D views (model.h
 * link_frames): the rigid chain of thesis Table 2.1 (docs/models.md S2, S4)
 * at the observed joints, each link in its parent. Pure; no allocation.
 * Units SI. */
#ifndef FS_SHOVEL_FRAMES_H
#define FS_SHOVEL_FRAMES_H

#include "model.h"
#include "shovel_types.h"

/* Fill out (room for FS_MAX_LINK_FRAMES): "base" (frame {0}, the machine's
 * world), then "house" {1}, "boom" {2}, "saddle" {3}, "handle_axis" {4} and
 * "dipper" {5}, each in the previous one, at q = o->q (θ1, θ3, d4). The
 * names are those of `fieldsim-model shovel export-urdf`. Returns 6. */
unsigned fs_sh_link_frames(const fs_shovel_params *p, const fs_shovel_obs *o, fs_link_frame *out);

#endif
