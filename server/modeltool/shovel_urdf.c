/* shovel_urdf.c — `fieldsim-model shovel export-urdf`: the shovel's rigid
 * chain (house, boom, saddle, handle + dipper; thesis Ch. 4, docs/models.md S4) as a URDF through
 * the generic writer (urdf.h), optionally checked in MuJoCo against the
 * model's mass matrix and bias forces. What a URDF cannot express: the DC
 * drives, the hoist rope and crowd pinion (the joints are the thesis's
 * θ1, θ3, d4), the bucket–pile forces, the thesis-literal moving CM. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "mujoco_bench.h"
#include "shovel/shovel_body.h"
#include "shovel_verbs.h"
#include "urdf.h"

static const char COMMENT[] =
    "P&H 2300XPA electric mining shovel, rigid chain of fieldsim's shovel model "
    "(Wu 1995, Ch. 4; docs/models.md S4): joints swing (theta1), hoist (theta3, saddle about the "
    "shipper shaft), crowd (d4); the boom and the saddle-to-handle offset are fixed joints. "
    "Not expressed: DC drives, hoist rope and crowd pinion, bucket-pile forces, payload.";

char *sh_urdf_string(const fs_shovel_params *p, int limits)
{
    static const char *const links[5] = {"house", "boom", "saddle", "handle_axis", "dipper"};
    static const char *const joints[5] = {"swing", "boom_foot", "hoist", "saddle_handle", "crowd"};
    double lo[3] = {-1e3, p->th3_min, p->d4_min}, hi[3] = {1e3, p->th3_max, p->d4_max};
    fs_urdf_opts o = {.robot = "ph2300xpa_shovel",
                      .base_link = "base",
                      .link_names = links,
                      .joint_names = joints,
                      .lower = limits ? lo : NULL,
                      .upper = limits ? hi : NULL,
                      .min_inertia = 1e-6,
                      .comment = COMMENT};
    return fs_urdf_string(&p->chain, &o);
}

static void help(void)
{
    printf("usage: fieldsim-model shovel export-urdf [options]\n"
           "  --limits      write the θ3 and d4 limits (swing stays continuous-like, ±1000 rad)\n"
           "  --check       load the URDF in MuJoCo and compare M(q) and the bias forces\n"
           "                C(q,q̇)q̇ + G(q) with the model's at a moving state (stderr)\n"
           "  -o FILE       output file (default stdout)\n%s",
           sh_common_help);
}

static int check(sh_cli *c, const char *urdf)
{
    char err[1200];
    fs_mj *mj = fs_mj_load_urdf(urdf, err, sizeof err);
    if (!mj)
        return sh_fail(c, "MuJoCo: %s", err);
    if (fs_mj_nv(mj) != 3) {
        fs_mj_free(mj);
        return sh_fail(c, "MuJoCo sees %d joints, expected 3", fs_mj_nv(mj));
    }
    const double g[3] = {0, 0, -c->p.g};
    fs_mj_set_gravity(mj, g);
    double q[3] = {0.3, -25 * M_PI / 180, 6.0}, qd[3] = {0.2, 0.1, 0.5};
    double Mm[9], hm[3], Mj[9], hj[3];
    fs_sh_dynamics(&c->p, q, qd, NULL, 0.0, hm, Mm);
    fs_mj_dynamics(mj, q, qd, Mj, hj);
    fs_mj_free(mj);
    double sm = 0, dm = 0, sh = 0, dh = 0;
    for (int i = 0; i < 3; i++) {
        sh = fmax(sh, fabs(hm[i])), dh = fmax(dh, fabs(hm[i] - hj[i]));
        for (int k = 0; k < 3; k++)
            sm = fmax(sm, fabs(Mm[3 * i + k])), dm = fmax(dm, fabs(Mm[3 * i + k] - Mj[3 * i + k]));
    }
    fprintf(stderr,
            "export-urdf --check: MuJoCo %s at q = (0.3, -25 deg, 6 m), qd = (0.2, 0.1, 0.5): "
            "max |dM|/max|M| = %.3g, max |dbias|/max|bias| = %.3g\n",
            fs_mj_version(), dm / sm, dh / sh);
    return (dm / sm < 1e-6 && dh / sh < 1e-6) ? 0 : 1;
}

enum { OPT_LIMITS = FS_CLI_VERB_ID, OPT_CHECK };

static const struct option options[] = {
    {"limits", no_argument, NULL, OPT_LIMITS},
    {"check", no_argument, NULL, OPT_CHECK},
    {NULL, 0, NULL, 0},
};

int sh_verb_export_urdf(sh_cli *c, int argc, char **argv)
{
    const char *out_path = NULL;
    int limits = 0, do_check = 0;
    fs_cli_parser g;
    if (sh_begin(c, &g, argc, argv, "o:", options))
        return 2;
    for (int id; (id = fs_cli_next(&g)) != FS_CLI_END;) {
        int r = sh_common_option(c, id, g.arg);
        if (r < 0)
            return 2;
        if (r)
            continue;
        switch (id) {
        case FS_CLI_HELP:
            help();
            return 0;
        case OPT_LIMITS:
            limits = 1;
            break;
        case OPT_CHECK:
            do_check = 1;
            break;
        case 'o':
            out_path = g.arg;
            break;
        default: /* FS_CLI_USAGE, printed */
            return 2;
        }
    }
    if (sh_finalize(c))
        return 2;
    if (c->p.handle_cm == FS_SH_CM_MOVING)
        fprintf(stderr, "export-urdf: the thesis-literal moving CM (c4 = d4/2) cannot be "
                        "expressed; the URDF carries the CM at the current chain value\n");
    char *urdf = sh_urdf_string(&c->p, limits);
    if (!urdf)
        return sh_fail(c, "URDF export failed");
    FILE *f = sh_open_out(c, out_path);
    if (!f) {
        free(urdf);
        return 1;
    }
    fputs(urdf, f);
    sh_close_out(f);
    int status = do_check ? check(c, urdf) : 0;
    free(urdf);
    return status;
}
