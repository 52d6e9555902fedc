/* forwarder_cli.c — `fieldsim-model forwarder <verb>`: dispatch and the
 * option handling the verbs share. */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "cli_args.h"
#include "forwarder_verbs.h"
#include "json_util.h"

int fw_fail(const fw_cli *c, const char *fmt, ...)
{
    char who[FS_CLI_WHO_MAX];
    fs_cli_who(who, "forwarder", c->verb);
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "%s: ", who);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
    return 2;
}

enum {
    FW_OPT_VARIANT = FS_CLI_COMMON_ID,
    FW_OPT_BASE_MODE,
    FW_OPT_CONTROL,
    FW_OPT_SET,
    FW_OPT_PARAMS,
    FW_OPT_TERRAIN,
};

static const struct option common_options[] = {
    {"variant", required_argument, NULL, FW_OPT_VARIANT},
    {"base-mode", required_argument, NULL, FW_OPT_BASE_MODE},
    {"control", required_argument, NULL, FW_OPT_CONTROL},
    {"set", required_argument, NULL, FW_OPT_SET},
    {"params", required_argument, NULL, FW_OPT_PARAMS},
    {"terrain", required_argument, NULL, FW_OPT_TERRAIN},
    {NULL, 0, NULL, 0},
};

int fw_begin(const fw_cli *c, fs_cli_parser *g, int argc, char **argv, const char *shorts,
             const struct option *opts)
{
    char who[FS_CLI_WHO_MAX];
    fs_cli_who(who, "forwarder", c->verb);
    return fs_cli_begin(g, who, argc, argv, shorts, opts, common_options);
}

int fw_number(const fw_cli *c, const char *name, const char *text, double lo, double hi,
              double *out)
{
    char who[FS_CLI_WHO_MAX];
    fs_cli_who(who, "forwarder", c->verb);
    return fs_cli_number(who, name, text, lo, hi, out);
}

static int set_param(void *p, const char *key, double number, const char *text, char *err,
                     size_t errlen)
{
    return fs_fw_params_set(p, key, number, text, err, errlen);
}

const char fw_common_help[] =
    "common options:\n"
    "  --variant 3dof|5dof|6dof|8dof   model variant (thesis Sec. 2.2, 3, 6.1, docs/models.md F1)\n"
    "  --base-mode faithful|exact      compliant-base kinematics (thesis Sec. 3.3, Eq. 3.53–3.72, "
    "App. B, docs/models.md F3)\n"
    "  --control setpoint|joystick|hydraulic|torque\n"
    "  --set key=value                 any model parameter, SI units (repeatable)\n"
    "  --params FILE.json              {\"key\": value, ...} (arrays: key[i])\n"
    "  --terrain FILE.csv|FILE.pgm     height field (ground = grid; a PGM uses terrain_scale set\n"
    "                                  before it; terrain_cell, place_x/y/yaw with --set;\n"
    "                                  docs/models.md F12)\n";

int fw_common_option(fw_cli *c, int id, const char *v)
{
    static const char *const enums[][2] = {
        {"--variant", "variant"}, {"--base-mode", "base_mode"}, {"--control", "control"}};
    char err[200];
    switch (id) {
    case FW_OPT_VARIANT:
    case FW_OPT_BASE_MODE:
    case FW_OPT_CONTROL: {
        const int k = id - FW_OPT_VARIANT;
        if (fs_fw_params_set(&c->p, enums[k][1], 0.0, v, err, sizeof err)) {
            fw_fail(c, "%s %s: unknown value", enums[k][0], v);
            return -1;
        }
        if (id == FW_OPT_VARIANT)
            c->variant_given = 1;
        return 1;
    }
    case FW_OPT_SET:
        if (fs_json_apply_assignment(v, set_param, &c->p, err, sizeof err)) {
            fw_fail(c, "%s", err);
            return -1;
        }
        return 1;
    case FW_OPT_PARAMS: {
        json_t *j = fs_json_load(v, err, sizeof err);
        if (!j) {
            fw_fail(c, "%s", err);
            return -1;
        }
        int rc = fs_catalog_apply(set_param, &c->p, j, err, sizeof err);
        json_decref(j);
        if (rc) {
            fw_fail(c, "%s: %s", v, err);
            return -1;
        }
        return 1;
    }
    case FW_OPT_TERRAIN:
        /* a height field from a local file (docs/models.md F12) */
        if (fs_fw_terrain_load_file(&c->p.terrain, v, err, sizeof err)) {
            fw_fail(c, "%s", err);
            return -1;
        }
        c->p.finalized = 0;
        return 1;
    }
    return 0;
}

int fw_finalize(fw_cli *c)
{
    char err[200];
    if (fs_fw_params_finalize(&c->p, err, sizeof err)) {
        fw_fail(c, "%s", err);
        return -1;
    }
    return 0;
}

FILE *fw_open_out(const fw_cli *c, const char *path)
{
    if (!path || !strcmp(path, "-"))
        return stdout;
    FILE *f = fopen(path, "w");
    if (!f)
        fw_fail(c, "cannot write %s: %s", path, strerror(errno));
    return f;
}

void fw_close_out(FILE *f)
{
    if (f && f != stdout)
        fclose(f);
    else
        fflush(stdout);
}

const char *fw_variant_name(fs_fw_variant v)
{
    switch (v) {
    case FS_FW_3DOF:
        return "3dof";
    case FS_FW_5DOF:
        return "5dof";
    case FS_FW_6DOF:
        return "6dof";
    case FS_FW_8DOF:
        return "8dof";
    }
    return "?";
}

static const struct {
    const char *name;
    int (*fn)(fw_cli *, int, char **);
    const char *help;
} verbs[] = {
    {"simulate", fw_verb_simulate, "run a scenario for T seconds, CSV out"},
    {"inverse-dynamics", fw_verb_inverse_dynamics,
     "JSON lines of q, qd, qdd (and load) in, generalized forces out"},
    {"profile", fw_verb_profile,
     "inverse-dynamics profile of thesis Sec. 5.2–5.3, docs/models.md F5 (or a given) trajectory"},
    {"size-valves", fw_verb_profile, "valve sizing verdict for a trajectory, load and supply"},
    {"export-urdf", fw_verb_export_urdf, "the crane as URDF (masses, COMs, inertias)"},
    {"bench", fw_verb_bench, "step cost per variant, side by side with MuJoCo"},
    {"demo", fw_verb_demo, "a set-point run with a readable summary (make run)"},
    {"bogie", fw_verb_bogie, "gauge readings to link shift/turn and bogie angles (Sec. 2.2.1)"},
};
#define N_VERBS (sizeof verbs / sizeof verbs[0])

static void usage(FILE *f)
{
    fprintf(f, "usage: fieldsim-model forwarder <verb> [options]   (<verb> --help for more)\n");
    for (size_t i = 0; i < N_VERBS; i++)
        fprintf(f, "  %-17s %s\n", verbs[i].name, verbs[i].help);
}

int forwarder_cli(int argc, char **argv)
{
    if (argc < 2 || !strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) {
        usage(argc < 2 ? stderr : stdout);
        return argc < 2 ? 2 : 0;
    }
    for (size_t i = 0; i < N_VERBS; i++)
        if (!strcmp(argv[1], verbs[i].name)) {
            fw_cli c = {.verb = verbs[i].name};
            fs_fw_params_default(&c.p);
            return verbs[i].fn(&c, argc - 1, argv + 1);
        }
    fprintf(stderr, "fieldsim-model forwarder: unknown verb '%s' (try --help)\n", argv[1]);
    return 2;
}
