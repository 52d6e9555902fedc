/* gw_fox_frames.c — link frames as foxglove.FrameTransforms
 * (gw_fox_frames.h). The schema follows the one Foxglove publishes for the
 * message (a "transforms" array of FrameTransform: timestamp {sec, nsec},
 * parent_frame_id, child_frame_id, translation {x, y, z}, rotation
 * {x, y, z, w}); the numbers come from the model's own forward kinematics
 * through fs_model.link_frames. */
#include "gw_fox_frames.h"
#include "gw_internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static json_t *number_props(const char *const *names, const char *what)
{
    json_t *o = json_object();
    for (; *names; names++) {
        char d[64];
        snprintf(d, sizeof d, "%s %s", *names, what);
        json_object_set_new(o, *names, json_pack("{s:s, s:s}", "type", "number", "description", d));
    }
    return o;
}

char *gw_fox_tf_schema(void)
{
    static const char *const xyz[] = {"x", "y", "z", NULL}, *const xyzw[] = {"x", "y", "z", "w",
                                                                             NULL};
    json_t *time = json_pack("{s:s, s:s, s:s, s:{s:{s:s, s:i}, s:{s:s, s:i, s:i}}}", "type",
                             "object", "title", "time", "description", "Timestamp of transform",
                             "properties", "sec", "type", "integer", "minimum", 0, "nsec", "type",
                             "integer", "minimum", 0, "maximum", 999999999);
    json_t *item = json_pack(
        "{s:s, s:s, s:s, s:{s:o, s:{s:s, s:s}, s:{s:s, s:s}, s:{s:s, s:s, s:s, s:o}, "
        "s:{s:s, s:s, s:s, s:o}}}",
        "title", "foxglove.FrameTransform", "description",
        "A transform between two reference frames in 3D space", "type", "object", "properties",
        "timestamp", time, "parent_frame_id", "type", "string", "description",
        "Name of the parent frame", "child_frame_id", "type", "string", "description",
        "Name of the child frame", "translation", "title", "foxglove.Vector3", "description",
        "Translation component of the transform", "type", "object", "properties",
        number_props(xyz, "coordinate length"), "rotation", "title", "foxglove.Quaternion",
        "description", "Rotation component of the transform", "type", "object", "properties",
        number_props(xyzw, "value"));
    json_t *schema = json_pack(
        "{s:s, s:s, s:s, s:{s:{s:s, s:o, s:s}}}", "title", GW_FOX_TF_SCHEMA_NAME, "description",
        "An array of FrameTransform messages", "type", "object", "properties", "transforms", "type",
        "array", "items", item, "description", "Array of transforms");
    char *text = schema ? json_dumps(schema, JSON_COMPACT) : NULL;
    json_decref(schema);
    return text;
}

int gw_fox_tf_available(fs_gateway *gw, uint64_t iid, const fs_model *m)
{
    const gw_backend_ops *ops = gw->be.ops;
    return m->link_frames && ops->instance_params &&
           ops->instance_params(gw->be.impl, iid, NULL, 0) == 0;
}

int gw_fox_tf_load_params(fs_gateway *gw, gw_inst *in)
{
    if (in->fox_params)
        return 0;
    const gw_backend_ops *ops = gw->be.ops;
    unsigned char *p = malloc(in->model->params_size);
    if (!p || !in->model->link_frames || !ops->instance_params ||
        ops->instance_params(gw->be.impl, in->iid, p, in->model->params_size) != 0) {
        free(p);
        return -1;
    }
    in->fox_params = p;
    return 0;
}

void gw_fox_quaternion(const double r[9], double q[4])
{
    /* Shepperd's choice: from the largest of w², x², y², z² (never a
     * division by a small number). */
    double t = r[0] + r[4] + r[8];
    double x, y, z, w;
    if (t >= r[0] && t >= r[4] && t >= r[8]) {
        double s = 2.0 * sqrt(1.0 + t);
        w = 0.25 * s;
        x = (r[7] - r[5]) / s, y = (r[2] - r[6]) / s, z = (r[3] - r[1]) / s;
    } else if (r[0] >= r[4] && r[0] >= r[8]) {
        double s = 2.0 * sqrt(1.0 + r[0] - r[4] - r[8]);
        x = 0.25 * s;
        w = (r[7] - r[5]) / s, y = (r[1] + r[3]) / s, z = (r[2] + r[6]) / s;
    } else if (r[4] >= r[8]) {
        double s = 2.0 * sqrt(1.0 + r[4] - r[0] - r[8]);
        y = 0.25 * s;
        w = (r[2] - r[6]) / s, x = (r[1] + r[3]) / s, z = (r[5] + r[7]) / s;
    } else {
        double s = 2.0 * sqrt(1.0 + r[8] - r[0] - r[4]);
        z = 0.25 * s;
        w = (r[3] - r[1]) / s, x = (r[2] + r[6]) / s, y = (r[5] + r[7]) / s;
    }
    double n = sqrt(x * x + y * y + z * z + w * w), sg = w < 0 ? -1.0 : 1.0;
    q[0] = sg * x / n, q[1] = sg * y / n, q[2] = sg * z / n, q[3] = sg * w / n;
}

gw_msg *gw_fox_tf_payload(const gw_inst *in, uint64_t t_ns)
{
    if (!in->fox_params || !in->model->link_frames)
        return NULL;
    fs_link_frame f[FS_MAX_LINK_FRAMES];
    unsigned n = in->model->link_frames(in->fox_params, in->obs, f);
    if (n > FS_MAX_LINK_FRAMES)
        n = FS_MAX_LINK_FRAMES;
    json_t *list = json_array();
    json_int_t sec = (json_int_t)(t_ns / 1000000000u), nsec = (json_int_t)(t_ns % 1000000000u);
    for (unsigned i = 0; i < n; i++) {
        char parent[96], child[96];
        if (f[i].parent >= 0 && (unsigned)f[i].parent < i)
            snprintf(parent, sizeof parent, "fieldsim/%s/%s", in->id, f[f[i].parent].name);
        else
            snprintf(parent, sizeof parent, "fieldsim/%s/world", in->id);
        snprintf(child, sizeof child, "fieldsim/%s/%s", in->id, f[i].name);
        double q[4];
        gw_fox_quaternion(f[i].r, q);
        json_array_append_new(
            list,
            json_pack("{s:{s:I, s:I}, s:s, s:s, s:{s:f, s:f, s:f}, s:{s:f, s:f, s:f, s:f}}",
                      "timestamp", "sec", sec, "nsec", nsec, "parent_frame_id", parent,
                      "child_frame_id", child, "translation", "x", f[i].p[0], "y", f[i].p[1], "z",
                      f[i].p[2], "rotation", "x", q[0], "y", q[1], "z", q[2], "w", q[3]));
    }
    json_t *o = json_pack("{s:o}", "transforms", list);
    char *text = o ? json_dumps(o, JSON_COMPACT | JSON_REAL_PRECISION(17)) : NULL;
    json_decref(o);
    if (!text)
        return NULL;
    size_t len = strlen(text);
    gw_msg *m = malloc(sizeof *m + GW_MSG_PRE + len);
    if (m) {
        m->refs = 1;
        m->binary = 0;
        m->len = len;
        memcpy(gw_msg_payload(m), text, len);
    }
    free(text);
    return m;
}
