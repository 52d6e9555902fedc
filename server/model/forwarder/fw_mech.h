/* fw_mech.h — the forwarder's mechanism: the rigid-body description of one variant with one
 * payload (fw_dynamics.h builds and uses it; fw_params.h keeps the one of the default load).
 *
 * Ownership: a plain value, built by the caller (on the stack is fine) or by
 * fs_fw_params_finalize into the params. Threading: read-only once built. Units: SI.
 */
#ifndef FS_FW_MECH_H
#define FS_FW_MECH_H

#include "core/chain.h"

#define FS_FW_NMAX 8

/* The shapes the fast path has compiled code for (fw_eval.c): a 5- or 3-link arm on a sprung
 * base or a fixed one (every variant is one of them). */
enum { FS_FW_LAYOUT_ARM5_BASE = 0, FS_FW_LAYOUT_ARM5, FS_FW_LAYOUT_ARM3_BASE, FS_FW_LAYOUT_ARM3 };

typedef struct fs_fw_mech {
    fs_chain chain; /* arm; on a compliant base link 0 sits at p01 */
    int n_arm, nb, n;
    int exact; /* exact base kinematics (thesis Sec. 3.3, Eq. 3.53–3.72, App. B, docs/models.md F3,
                  recommended option) */
    double m0; /* base body (compliant only) */
    double i0[9];
    double rw0[9]; /* fixed base: orientation in the world (tilt) */
    double g;
    double bj[5];        /* joint viscous friction, arm joints */
    double end_offset;   /* end point along x of the last link: l5 (frame 6) or l3 (tip) */
    double ca[5], sa[5]; /* cos, sin of each link's twist α_{i-1} (fast path) */
    int twist[5];        /* each twist as 0 (α = 0), 1 (+π/2), 2 (−π/2) */
    double p_link[5][3]; /* fixed origin of each link in its parent frame */
    int p_on_x[5];       /* 1: p_link[i] = (a, 0, 0) (links 1–4; fast-path cross products) */
    /* Each link's spatial inertia about its own origin, in its own frame (the
     * fast path's CRBA): first moment m c and the inertia about the origin
     * (xx, yy, zz, xy, yz, xz). Derived by fs_fw_mech_build from chain.link;
     * whoever changes a link's mass properties afterwards must rebuild. */
    double lh[5][3], lio[5][6];
    int layout;      /* FS_FW_LAYOUT_*, from n_arm and nb (set by the builders) */
    int table_links; /* 1: twist and p_on_x are Table 3.1's (0, +π/2, 0, 0, −π/2; links 2.. on
                        their parent's x axis), which fw_eval.c has compiled in */
} fs_fw_mech;

#endif
