/* fw_frames.c — the forwarder's link frames (fw_frames.h): the body poses
 * of fs_fw_body_poses (world frame, thesis Sec. 2.2.3–2.2.7 and 3.3) turned
 * into parent-relative poses, so a viewer's transform tree reproduces them. */
#include "fw_frames.h"

#include "core/linalg.h"

static const char *const arm_names[5] = {"swing", "boom", "stick", "pin", "head"};

/* child in parent: R = Rpᵀ Rc, p = Rpᵀ (pc − pp). */
static void relative(const double rp[9], const double pp[3], const double rc[9], const double pc[3],
                     fs_link_frame *f)
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            f->r[3 * i + j] = rp[i] * rc[j] + rp[3 + i] * rc[3 + j] + rp[6 + i] * rc[6 + j];
    double d[3];
    fs_v3_sub(d, pc, pp);
    for (int i = 0; i < 3; i++)
        f->p[i] = rp[i] * d[0] + rp[3 + i] * d[1] + rp[6 + i] * d[2];
}

unsigned fs_fw_link_frames(const fs_fw_params *p, const fs_fw_obs *o, fs_link_frame *out)
{
    /* The load changes no pose: the mechanism is built without one. */
    fs_fw_mech m;
    fs_fw_mech_build(p, 0.0, &m);
    double q[FS_FW_NMAX];
    for (int i = 0; i < p->nb; i++)
        q[i] = o->base[i];
    for (int i = 0; i < p->n_arm; i++)
        q[p->nb + i] = o->q[i];
    double r[FS_CHAIN_MAX_LINKS + 2][9], pos[FS_CHAIN_MAX_LINKS + 2][3];
    fs_fw_body_poses(&m, q, r, pos);
    const double eye[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, zero[3] = {0, 0, 0};
    unsigned n = 0;
    out[n].name = "base";
    out[n].parent = -1;
    relative(eye, zero, r[0], pos[0], &out[n++]);
    for (int i = 0; i <= p->n_arm; i++) {
        out[n].name = i < p->n_arm ? arm_names[i] : p->n_arm == 5 ? "grapple" : "tip";
        out[n].parent = (int)n - 1;
        relative(r[i], pos[i], r[i + 1], pos[i + 1], &out[n]);
        n++;
    }
    return n;
}
