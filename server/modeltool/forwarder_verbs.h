/* forwarder_verbs.h — the verbs of `fieldsim-model forwarder` and the option
 * handling they share (internal to the CLI).
 *
 * Conventions: every verb returns the exit status of cli.h (0 ok, 1 runtime
 * error, 2 usage or bad input); a failure prints exactly one line on stderr,
 * "fieldsim-model forwarder <verb>: <what is wrong>". Results go to stdout
 * (or -o FILE); human notes to stderr.
 */
#ifndef FS_FORWARDER_VERBS_H
#define FS_FORWARDER_VERBS_H

#include <stdio.h>

#include "cli_args.h"
#include "forwarder/fw_params.h"

typedef struct fw_cli {
    const char *verb;
    fs_fw_params p;
    int variant_given; /* --variant was on the command line */
} fw_cli;

/* Print "fieldsim-model forwarder <verb>: <message>" and return 2. */
int fw_fail(const fw_cli *c, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* Begin parsing a verb's options (getopt_long, cli_args.h): the verb's own
 * table `opts` and short options `shorts` ("T:o:", may be NULL) joined with
 * the common options below. Returns 0, or -1 (printed). */
int fw_begin(const fw_cli *c, fs_cli_parser *g, int argc, char **argv, const char *shorts,
             const struct option *opts);

/* Parse a finite number in [lo, hi]; returns 0, or prints and returns -1. */
int fw_number(const fw_cli *c, const char *name, const char *text, double lo, double hi,
              double *out);

/* Options every verb accepts: --variant 3dof|5dof|6dof|8dof,
 * --base-mode faithful|exact, --control setpoint|joystick|hydraulic|torque,
 * --set key=value (repeatable; any fs_fw_params name, SI units),
 * --params FILE.json ({"key": value, ...}), --terrain FILE. Applies option
 * `id` (from fs_cli_next) with value `v`: 1 consumed, 0 not a common option,
 * -1 error (printed). */
int fw_common_option(fw_cli *c, int id, const char *v);
extern const char fw_common_help[];

/* Finalize c->p; prints and returns -1 on a bad parameter set. */
int fw_finalize(fw_cli *c);

/* Open -o FILE (or stdout for NULL / "-"); prints and returns NULL on failure. */
FILE *fw_open_out(const fw_cli *c, const char *path);
void fw_close_out(FILE *f);

/* Number of a variant as given on the command line, for messages. */
const char *fw_variant_name(fs_fw_variant v);

int fw_verb_inverse_dynamics(fw_cli *c, int argc, char **argv);
int fw_verb_profile(fw_cli *c, int argc, char **argv); /* also size-valves */
int fw_verb_export_urdf(fw_cli *c, int argc, char **argv);
int fw_verb_simulate(fw_cli *c, int argc, char **argv);
int fw_verb_bench(fw_cli *c, int argc, char **argv);
int fw_verb_demo(fw_cli *c, int argc, char **argv);
int fw_verb_bogie(fw_cli *c, int argc, char **argv);

#endif
