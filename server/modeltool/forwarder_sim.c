/* forwarder_sim.c — `fieldsim-model forwarder simulate`: step the model
 * (fs_forwarder_model) through a scenario and write its observations as CSV
 * through the model's field table.
 *
 * Scenario JSON (file or "-" for stdin), every member optional:
 *   {"params": {"variant": "8dof", "control": "setpoint", "limits": 0, ...},
 *    "duration": 20, "dt": 0.01, "rate": 10,
 *    "commands": [{"t": 0, "setpoint": [0.17, -0.17, -0.17]},
 *                 {"t": 5, "tree_mass": 545}]}
 * A command entry changes the named command fields from time t on (latest
 * wins; the others keep their values). Command-line options override the
 * scenario. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "forwarder/forwarder.h"
#include "forwarder_verbs.h"
#include "json_util.h"
#include "series_out.h"
#include "sim_util.h"

static void help(void)
{
    printf("usage: fieldsim-model forwarder simulate [options]\n"
           "  --scenario FILE|-   scenario JSON (see below); default: the parameters'\n"
           "                      initial state under the neutral command\n"
           "  -T SECONDS          duration (default 10, or the scenario's)\n"
           "  --dt SECONDS        integration step (default 0.01, or the scenario's)\n"
           "  --rate HZ           CSV rows per simulated second (default 1/dt)\n"
           "  --fields a,b,...    observation fields to write (default all; see below)\n"
           "  -o FILE             output (default stdout)\n"
           "  --format csv|jsonl|mcap  output format (default: from -o's extension .csv,\n"
           "                      .jsonl/.ndjson, .mcap; else csv). CSV: a header row of\n"
           "                      \"name [unit]\"; JSON Lines: one object per sample,\n"
           "                      non-finite as null; MCAP: one JSON channel with its\n"
           "                      JSON Schema (needs -o FILE)\n"
           "scenario: {\"params\": {name: value}, \"duration\": s, \"dt\": s, \"rate\": Hz,\n"
           "           \"commands\": [{\"t\": s, <command field>: value, ...}, ...]}\n"
           "command fields:");
    for (unsigned i = 0; i < fs_forwarder_model.n_command_fields; i++)
        printf(" %s", fs_forwarder_model.command_fields[i].name);
    printf("\nobservation fields:");
    for (unsigned i = 0; i < fs_forwarder_model.n_obs_fields; i++)
        printf(" %s", fs_forwarder_model.obs_fields[i].name);
    printf("\n%s", fw_common_help);
}

static int set_param(void *p, const char *key, double number, const char *text, char *err,
                     size_t errlen)
{
    return fs_fw_params_set(p, key, number, text, err, errlen);
}

enum { OPT_SCENARIO = FS_CLI_VERB_ID, OPT_DT, OPT_RATE, OPT_FIELDS, OPT_FORMAT };

static const struct option options[] = {
    {"scenario", required_argument, NULL, OPT_SCENARIO},
    {"dt", required_argument, NULL, OPT_DT},
    {"rate", required_argument, NULL, OPT_RATE},
    {"fields", required_argument, NULL, OPT_FIELDS},
    {"format", required_argument, NULL, OPT_FORMAT},
    {NULL, 0, NULL, 0},
};

int fw_verb_simulate(fw_cli *c, int argc, char **argv)
{
    const fs_model *M = &fs_forwarder_model;
    const char *scen_path = NULL, *fields = NULL, *out_path = NULL, *format = NULL;
    double T = NAN, dt = NAN, rate = NAN;
    char err[256];
    /* First pass: the scenario, whose parameters the command line overrides. */
    /* First pass: the scenario, whose parameters the command line overrides
     * (usage errors are reported by the second pass). */
    fs_cli_parser g;
    if (fw_begin(c, &g, argc, argv, "T:o:", options))
        return 2;
    g.quiet = 1;
    for (int id; (id = fs_cli_next(&g)) != FS_CLI_END && id != FS_CLI_USAGE;)
        if (id == OPT_SCENARIO)
            scen_path = g.arg;
    json_t *scen = NULL, *cmds = NULL;
    if (scen_path) {
        scen = fs_json_load(scen_path, err, sizeof err);
        if (!scen)
            return fw_fail(c, "%s", err);
        if (!json_is_object(scen)) {
            json_decref(scen);
            return fw_fail(c, "%s: the scenario must be a JSON object", scen_path);
        }
        const json_t *jp = json_object_get(scen, "params");
        if ((jp && fs_catalog_apply(set_param, &c->p, jp, err, sizeof err)) ||
            fs_json_opt_number(scen, "duration", &T, err, sizeof err) ||
            fs_json_opt_number(scen, "dt", &dt, err, sizeof err) ||
            fs_json_opt_number(scen, "rate", &rate, err, sizeof err)) {
            json_decref(scen);
            return fw_fail(c, "%s: %s", scen_path, err);
        }
        cmds = json_object_get(scen, "commands");
        if (cmds && !json_is_array(cmds)) {
            json_decref(scen);
            return fw_fail(c, "%s: commands must be an array", scen_path);
        }
    }
    int status = 0;
#define BAIL(...)                                                                                  \
    do {                                                                                           \
        status = fw_fail(c, __VA_ARGS__);                                                          \
        goto out;                                                                                  \
    } while (0)
    fw_begin(c, &g, argc, argv, "T:o:", options);
    for (int id; (id = fs_cli_next(&g)) != FS_CLI_END;) {
        int r = fw_common_option(c, id, g.arg);
        if (r < 0) {
            status = 2;
            goto out;
        }
        if (r)
            continue;
        switch (id) {
        case FS_CLI_HELP:
            help();
            goto out;
        case OPT_SCENARIO: /* read in the first pass */
            break;
        case 'T':
            if (fw_number(c, "-T", g.arg, 0, 1e6, &T)) {
                status = 2;
                goto out;
            }
            break;
        case OPT_DT:
            if (fw_number(c, "--dt", g.arg, 1e-6, 0.1, &dt)) {
                status = 2;
                goto out;
            }
            break;
        case OPT_RATE:
            if (fw_number(c, "--rate", g.arg, 1e-6, 1e7, &rate)) {
                status = 2;
                goto out;
            }
            break;
        case OPT_FIELDS:
            fields = g.arg;
            break;
        case OPT_FORMAT:
            format = g.arg;
            break;
        case 'o':
            out_path = g.arg;
            break;
        default: /* FS_CLI_USAGE, printed */
            status = 2;
            goto out;
        }
    }
    if (isnan(T))
        T = 10.0;
    if (isnan(dt))
        dt = 0.01;
    if (!(T >= 0 && T <= 1e6))
        BAIL("duration %g s is outside [0, 1e6]", T);
    if (!(dt >= 1e-6 && dt <= 0.1))
        BAIL("dt %g s is outside [1e-6, 0.1]", dt);
    if (isnan(rate))
        rate = 1.0 / dt;
    if (!(rate > 0))
        BAIL("rate must be positive");
    if (fw_finalize(c)) {
        status = 2;
        goto out;
    }
    unsigned char mask[64];
    if (M->n_obs_fields > sizeof mask)
        BAIL("too many observation fields");
    if (fs_sim_select_fields(M, fields, mask, err, sizeof err))
        BAIL("--fields: %s", err);
    fs_series_format fmt;
    if (fs_series_format_pick(format, out_path, &fmt, err, sizeof err))
        BAIL("%s", err);

    /* Validate every command before stepping, so bad input fails fast. */
    size_t n_cmds = cmds ? json_array_size(cmds) : 0;
    static const char *const ignore[] = {"t", NULL};
    double t_prev = -INFINITY;
    fs_fw_command probe;
    for (size_t k = 0; k < n_cmds; k++) {
        const json_t *e = json_array_get(cmds, k);
        double tk = 0;
        if (!json_is_object(e) || fs_json_opt_number(e, "t", &tk, err, sizeof err) ||
            fs_sim_command_from_json(M, &probe, e, ignore, err, sizeof err))
            BAIL("%s: commands[%zu]: %s", scen_path, k, json_is_object(e) ? err : "not an object");
        if (tk < t_prev)
            BAIL("%s: commands[%zu]: times must not decrease", scen_path, k);
        t_prev = tk;
    }

    fs_series_writer *f = fs_series_open(fmt, out_path, M, mask, err, sizeof err);
    if (!f) {
        fw_fail(c, "%s", err);
        status = 1; /* the output could not be opened: a runtime error */
        goto out;
    }
    fs_fw_state s;
    fs_fw_command cmd;
    fs_fw_obs obs;
    M->state_init(&c->p, &s);
    M->command_neutral(&c->p, &cmd);
    long steps = lround(T / dt), every = lround(1.0 / (rate * dt));
    if (every < 1)
        every = 1;
    size_t next = 0;
    for (long k = 0; k <= steps; k++) {
        double t = k * dt;
        while (next < n_cmds) {
            const json_t *e = json_array_get(cmds, next);
            double tk = 0;
            fs_json_opt_number(e, "t", &tk, err, sizeof err);
            if (tk > t + 1e-9 * dt)
                break;
            fs_sim_command_from_json(M, &cmd, e, ignore, err, sizeof err);
            next++;
        }
        if (k % every == 0) {
            M->observe(&c->p, &s, &obs);
            fs_series_row(f, t, &obs);
            if (obs.fault) {
                fs_series_close(f, err, sizeof err);
                status = 1;
                fprintf(stderr,
                        "fieldsim-model forwarder simulate: the dynamics failed at t = %g s "
                        "(mass matrix not positive definite); state frozen\n",
                        t);
                goto out;
            }
        }
        if (k < steps)
            M->step(&c->p, &s, &cmd, dt);
    }
    if (fs_series_close(f, err, sizeof err)) {
        fw_fail(c, "%s", err);
        status = 1;
        goto out;
    }
out:
#undef BAIL
    json_decref(scen);
    return status;
}
