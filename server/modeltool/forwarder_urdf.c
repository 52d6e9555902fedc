/* forwarder_urdf.c — `fieldsim-model forwarder export-urdf`: the crane as a
 * URDF (forwarder_export.h says what it contains and what a URDF cannot
 * express), optionally checked by loading it in MuJoCo and comparing the mass
 * matrix and gravity torques with the model's at a configuration. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "forwarder/fw_kinematics.h"
#include "forwarder_export.h"
#include "forwarder_verbs.h"
#include "mujoco_bench.h"

static const double DEG = M_PI / 180.0;

static void help(void)
{
    printf("usage: fieldsim-model forwarder export-urdf [options]\n"
           "  --arm 3|5          3 links (stick with the lumped tip load) or 5 (pin, head);\n"
           "                     default from --variant (3/6-dof: 3, 5/8-dof: 5)\n"
           "  --load-kg M        tip load (3 links) or tree at frame 6 (5 links)\n"
           "  --roll-deg R --pitch-deg P   fixed-base tilt (a fixed joint world -> base)\n"
           "  --no-limits        continuous joints instead of the cylinder/swing limits\n"
           "  --no-mujoco-hint   omit <mujoco><compiler boundinertia/></mujoco> (MuJoCo\n"
           "                     then refuses the pin's and head's zero Ixx)\n"
           "  --moving-base      6/8-dof: the arm on its base body with joints z, pitch,\n"
           "                     roll (the exact base of docs/models.md F3; no tire springs)\n"
           "  --check            load the URDF in MuJoCo and compare M(q) and G(q) with\n"
           "                     the model at mid-range joint angles (report on stderr)\n"
           "  -o FILE            output file (default stdout)\n"
           "URDF has no springs: without --moving-base the 6/8-dof variants export their\n"
           "arm on a fixed base; with it, the base joints carry no tire stiffness.\n%s",
           fw_common_help);
}

/* Compare MuJoCo's M and gravity with the model's; returns the largest
 * deviation relative to the largest entry. */
static int check(fw_cli *c, const char *urdf, int n_arm, int moving, double load, double *dev_m,
                 double *dev_g)
{
    char err[1200];
    fs_mj *mj = fs_mj_load_urdf(urdf, err, sizeof err);
    if (!mj) {
        fw_fail(c, "%s", err);
        return -1;
    }
    fs_fw_params p = c->p;
    fs_fw_mech m;
    int nb = moving ? 3 : 0, n = nb + n_arm;
    if (moving) {
        p.variant = n_arm == 3 ? FS_FW_6DOF : FS_FW_8DOF;
        p.base_mode = FS_FW_BASE_EXACT;
        p.n_arm = n_arm, p.compliant = 1, p.nb = 3, p.n = n;
        fs_fw_mech_build(&p, load, &m);
    } else {
        fs_fw_export_mech(&p, n_arm, load, &m);
    }
    double lo[3], hi[3], q[8] = {-0.1, 0.02, -0.03, 0, 0, 0, -0.3, 0.2};
    fs_fw_joint_limits(&p, lo, hi);
    double *qa = q + nb;
    qa[3] = -0.3, qa[4] = 0.2;
    for (int i = 0; i < 3; i++)
        qa[i] = 0.37 * lo[i] + 0.63 * hi[i]; /* inside the limits, not symmetric */
    /* model order (z, qx, qy, arm) ↔ MuJoCo's (z, qy, qx, arm) */
    int perm[8];
    for (int i = 0; i < n; i++)
        perm[i] = i;
    if (moving)
        perm[1] = 2, perm[2] = 1;
    double qj[8], Mm[64], Mj[64], Gm[8], Gj[8];
    for (int i = 0; i < n; i++)
        qj[perm[i]] = q[i];
    fs_fw_mass_matrix(&m, q, 0, Mm);
    fs_fw_gravity(&m, q, Gm);
    fs_mj_dynamics(mj, qj, NULL, Mj, Gj);
    fs_mj_free(mj);
    double sm = 0, sg = 0, dm = 0, dg = 0;
    for (int i = 0; i < n; i++) {
        sg = fmax(sg, fabs(Gm[i])), dg = fmax(dg, fabs(Gm[i] - Gj[perm[i]]));
        for (int k = 0; k < n; k++)
            sm = fmax(sm, fabs(Mm[i * n + k])),
            dm = fmax(dm, fabs(Mm[i * n + k] - Mj[perm[i] * n + perm[k]]));
    }
    *dev_m = dm / sm;
    *dev_g = dg / sg;
    fprintf(stderr,
            "export-urdf --check: MuJoCo %s, %d joints, arm at (%.4f, %.4f, %.4f%s) rad: "
            "max |dM|/max|M| = %.3g, max |dG|/max|G| = %.3g\n",
            fs_mj_version(), n, qa[0], qa[1], qa[2], n_arm == 5 ? ", -0.3, 0.2" : "", *dev_m,
            *dev_g);
    return 0;
}

enum {
    OPT_NO_LIMITS = FS_CLI_VERB_ID,
    OPT_NO_MUJOCO_HINT,
    OPT_MOVING_BASE,
    OPT_CHECK,
    OPT_ARM,
    OPT_LOAD_KG,
    OPT_ROLL_DEG,
    OPT_PITCH_DEG,
};

static const struct option options[] = {
    {"no-limits", no_argument, NULL, OPT_NO_LIMITS},
    {"no-mujoco-hint", no_argument, NULL, OPT_NO_MUJOCO_HINT},
    {"moving-base", no_argument, NULL, OPT_MOVING_BASE},
    {"check", no_argument, NULL, OPT_CHECK},
    {"arm", required_argument, NULL, OPT_ARM},
    {"load-kg", required_argument, NULL, OPT_LOAD_KG},
    {"roll-deg", required_argument, NULL, OPT_ROLL_DEG},
    {"pitch-deg", required_argument, NULL, OPT_PITCH_DEG},
    {NULL, 0, NULL, 0},
};

int fw_verb_export_urdf(fw_cli *c, int argc, char **argv)
{
    const char *out_path = NULL;
    double arm = 0, load = -1, roll = NAN, pitch = NAN;
    int hint = 1, do_check = 0, limits = -1, moving = 0;
    fs_cli_parser g;
    if (fw_begin(c, &g, argc, argv, "o:", options))
        return 2;
    for (int id; (id = fs_cli_next(&g)) != FS_CLI_END;) {
        int r = fw_common_option(c, id, g.arg);
        if (r < 0)
            return 2;
        if (r)
            continue;
        switch (id) {
        case FS_CLI_HELP:
            help();
            return 0;
        case OPT_NO_LIMITS:
            limits = 0;
            break;
        case OPT_NO_MUJOCO_HINT:
            hint = 0;
            break;
        case OPT_MOVING_BASE:
            moving = 1;
            break;
        case OPT_CHECK:
            do_check = 1;
            break;
        case 'o':
            out_path = g.arg;
            break;
        case OPT_ARM:
            if (fw_number(c, "--arm", g.arg, 3, 5, &arm))
                return 2;
            if (arm != 3 && arm != 5)
                return fw_fail(c, "--arm must be 3 or 5");
            break;
        case OPT_LOAD_KG:
            if (fw_number(c, "--load-kg", g.arg, 0, 1e5, &load))
                return 2;
            break;
        case OPT_ROLL_DEG:
            if (fw_number(c, "--roll-deg", g.arg, -57, 57, &roll))
                return 2;
            break;
        case OPT_PITCH_DEG:
            if (fw_number(c, "--pitch-deg", g.arg, -57, 57, &pitch))
                return 2;
            break;
        default: /* FS_CLI_USAGE, printed */
            return 2;
        }
    }
    if (!isnan(roll))
        c->p.tilt_roll = roll * DEG;
    if (!isnan(pitch))
        c->p.tilt_pitch = pitch * DEG;
    if (limits >= 0)
        c->p.limits = limits;
    if (fw_finalize(c))
        return 2;
    int n_arm = arm ? (int)arm : c->p.n_arm;
    if (load < 0)
        load = n_arm == 3 ? c->p.tip_load + c->p.tree_mass : c->p.tree_mass;
    if (c->p.compliant && !moving)
        fprintf(stderr,
                "export-urdf: note: URDF has no springs; the %s variant's compliant "
                "base is exported as a fixed base (see --moving-base)\n",
                fw_variant_name(c->p.variant));
    char *urdf = moving ? fs_fw_urdf_string_moving_base(&c->p, n_arm, load, hint ? 1e-9 : 0.0)
                        : fs_fw_urdf_string(&c->p, n_arm, load, hint ? 1e-9 : 0.0);
    if (!urdf)
        return fw_fail(c, "could not write the URDF");
    int status = 0;
    FILE *f = fw_open_out(c, out_path);
    if (!f) {
        free(urdf);
        return 1;
    }
    fputs(urdf, f);
    fw_close_out(f);
    if (do_check) {
        double dm, dg;
        if (check(c, urdf, n_arm, moving, load, &dm, &dg))
            status = 1;
        else if (!(dm < 1e-6 && dg < 1e-6)) {
            fprintf(stderr, "export-urdf --check: MuJoCo disagrees with the model\n");
            status = 1;
        }
    }
    free(urdf);
    return status;
}
