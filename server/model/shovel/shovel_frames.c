/* shovel_frames.c — the shovel's link frames (shovel_frames.h): each link's
 * modified-DH transform of the shovel chain (fs_sh_build_chain), the same
 * chain the dynamics and the URDF export are made of. */
#include "shovel_frames.h"

#include "core/chain.h"

static const char *const link_names[5] = {"house", "boom", "saddle", "handle_axis", "dipper"};

unsigned fs_sh_link_frames(const fs_shovel_params *p, const fs_shovel_obs *o, fs_link_frame *out)
{
    const fs_chain *c = &p->chain;
    out[0] = (fs_link_frame){.name = "base", .parent = -1, .r = {1, 0, 0, 0, 1, 0, 0, 0, 1}};
    unsigned n = 1;
    int dof = 0;
    for (int i = 0; i < c->n_links && i < 5; i++) {
        const fs_link *l = &c->link[i];
        double qi = l->type == FS_JOINT_FIXED ? 0.0 : o->q[dof++];
        out[n].name = link_names[i];
        out[n].parent = (int)n - 1;
        fs_chain_link_transform(l, qi, out[n].r, out[n].p);
        n++;
    }
    return n;
}
