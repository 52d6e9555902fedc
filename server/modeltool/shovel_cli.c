/* shovel_cli.c — `fieldsim-model shovel <verb>`: dispatch and the option
 * handling the verbs share. */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "cli_args.h"
#include "json_util.h"
#include "shovel_verbs.h"

int sh_fail(const sh_cli *c, const char *fmt, ...)
{
    char who[FS_CLI_WHO_MAX];
    fs_cli_who(who, "shovel", c->verb);
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "%s: ", who);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
    return 2;
}

enum {
    SH_OPT_VARIANT = FS_CLI_COMMON_ID,
    SH_OPT_MOTORS,
    SH_OPT_SET,
    SH_OPT_PARAMS,
};

static const struct option common_options[] = {
    {"variant", required_argument, NULL, SH_OPT_VARIANT},
    {"motors", required_argument, NULL, SH_OPT_MOTORS},
    {"set", required_argument, NULL, SH_OPT_SET},
    {"params", required_argument, NULL, SH_OPT_PARAMS},
    {NULL, 0, NULL, 0},
};

int sh_begin(const sh_cli *c, fs_cli_parser *g, int argc, char **argv, const char *shorts,
             const struct option *opts)
{
    char who[FS_CLI_WHO_MAX];
    fs_cli_who(who, "shovel", c->verb);
    return fs_cli_begin(g, who, argc, argv, shorts, opts, common_options);
}

int sh_number(const sh_cli *c, const char *name, const char *text, double lo, double hi,
              double *out)
{
    char who[FS_CLI_WHO_MAX];
    fs_cli_who(who, "shovel", c->verb);
    return fs_cli_number(who, name, text, lo, hi, out);
}

static int set_param(void *p, const char *key, double number, const char *text, char *err,
                     size_t errlen)
{
    return fs_shovel_params_set(p, key, number, text, err, errlen);
}

const char sh_common_help[] =
    "common options:\n"
    "  --variant thesis|recommended     every thesis-literal / recommended choice at once\n"
    "  --motors consistent|analytical|empirical   motor parameter set (default consistent,\n"
    "                                   set C: the one reaching rated speed within the supply)\n"
    "  --set key=value                  any model parameter, SI units (repeatable), e.g.\n"
    "                                   hoist.i_max=2000, soil.mu=0.5, transmission=gear\n"
    "  --params FILE.json               {\"key\": value, ...}\n";

int sh_common_option(sh_cli *c, int id, const char *v)
{
    static const char *const enums[][2] = {{"--variant", "variant"}, {"--motors", "motor_set"}};
    char err[200];
    switch (id) {
    case SH_OPT_VARIANT:
    case SH_OPT_MOTORS: {
        const int k = id - SH_OPT_VARIANT;
        if (fs_shovel_params_set(&c->p, enums[k][1], 0.0, v, err, sizeof err)) {
            sh_fail(c, "%s %s: unknown value", enums[k][0], v);
            return -1;
        }
        return 1;
    }
    case SH_OPT_SET:
        if (fs_json_apply_assignment(v, set_param, &c->p, err, sizeof err)) {
            sh_fail(c, "%s", err);
            return -1;
        }
        return 1;
    case SH_OPT_PARAMS: {
        json_t *j = fs_json_load(v, err, sizeof err);
        if (!j) {
            sh_fail(c, "%s", err);
            return -1;
        }
        int rc = fs_catalog_apply(set_param, &c->p, j, err, sizeof err);
        json_decref(j);
        if (rc) {
            sh_fail(c, "%s: %s", v, err);
            return -1;
        }
        return 1;
    }
    }
    return 0;
}

int sh_finalize(sh_cli *c)
{
    char err[256];
    if (fs_shovel_params_finalize(&c->p, err, sizeof err)) {
        sh_fail(c, "%s", err);
        return -1;
    }
    return 0;
}

FILE *sh_open_out(const sh_cli *c, const char *path)
{
    if (!path || !strcmp(path, "-"))
        return stdout;
    FILE *f = fopen(path, "w");
    if (!f)
        sh_fail(c, "%s: %s", path, strerror(errno));
    return f;
}

void sh_close_out(FILE *f)
{
    if (f && f != stdout)
        fclose(f);
    else
        fflush(stdout);
}

static void usage(FILE *f)
{
    fprintf(f,
            "usage: fieldsim-model shovel <verb> [options]   (<verb> --help for details)\n"
            "  simulate           a scenario JSON or the dig-cycle autopilot, CSV out\n"
            "  inverse-dynamics   JSON lines {q, qd, qdd, F5, payload} -> joint and motor loads\n"
            "  export-urdf        the rigid chain as URDF (--check: against MuJoCo)\n"
            "  bench              step cost, side by side with MuJoCo; struct sizes\n"
            "  cycle              autopilot dig cycle: time, payload, energy, currents\n"
            "  identify           least-squares ARX model of a drive from a recorded CSV\n"
            "  spectrum           SPA/ETFE spectra and diggability indices of a recorded CSV\n");
}

int shovel_cli(int argc, char **argv)
{
    if (argc < 2 || !strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) {
        usage(argc < 2 ? stderr : stdout);
        return argc < 2 ? 2 : 0;
    }
    static sh_cli c; /* params are a few kB: keep them off the stack */
    c.verb = argv[1];
    fs_shovel_params_default(&c.p);
    if (!strcmp(argv[1], "simulate"))
        return sh_verb_simulate(&c, argc - 1, argv + 1);
    if (!strcmp(argv[1], "inverse-dynamics"))
        return sh_verb_inverse_dynamics(&c, argc - 1, argv + 1);
    if (!strcmp(argv[1], "export-urdf"))
        return sh_verb_export_urdf(&c, argc - 1, argv + 1);
    if (!strcmp(argv[1], "bench"))
        return sh_verb_bench(&c, argc - 1, argv + 1);
    if (!strcmp(argv[1], "identify"))
        return sh_verb_identify(&c, argc - 1, argv + 1);
    if (!strcmp(argv[1], "spectrum"))
        return sh_verb_spectrum(&c, argc - 1, argv + 1);
    if (!strcmp(argv[1], "cycle"))
        return sh_verb_cycle(&c, argc - 1, argv + 1);
    fprintf(stderr,
            "fieldsim-model shovel: unknown verb '%s' (simulate, inverse-dynamics, "
            "export-urdf, bench, identify, spectrum, cycle)\n",
            argv[1]);
    return 2;
}
