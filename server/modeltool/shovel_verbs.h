/* shovel_verbs.h — the verbs of `fieldsim-model shovel` and the option
 * handling they share (internal to the CLI).
 *
 * Conventions (as the forwarder's): every verb returns the exit status of
 * cli.h (0 ok, 1 runtime error, 2 usage or bad input); a failure prints one
 * line on stderr, "fieldsim-model shovel <verb>: <what is wrong>". Results go
 * to stdout (or -o FILE); human notes to stderr.
 */
#ifndef FS_SHOVEL_VERBS_H
#define FS_SHOVEL_VERBS_H

#include <stdio.h>

#include "cli_args.h"
#include "shovel/shovel_params.h"

typedef struct sh_cli {
    const char *verb;
    fs_shovel_params p;
} sh_cli;

/* Print "fieldsim-model shovel <verb>: <message>" and return 2. */
int sh_fail(const sh_cli *c, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* Begin parsing a verb's options (getopt_long, cli_args.h): the verb's own
 * table `opts` and short options `shorts` (may be NULL) joined with the
 * common options below. Returns 0, or -1 (printed). */
int sh_begin(const sh_cli *c, fs_cli_parser *g, int argc, char **argv, const char *shorts,
             const struct option *opts);

/* A finite number in [lo, hi]; 0, or prints and returns -1. */
int sh_number(const sh_cli *c, const char *name, const char *text, double lo, double hi,
              double *out);

/* Options every verb accepts: --variant thesis|recommended, --motors
 * consistent|analytical|empirical, --set key=value (repeatable), --params
 * FILE.json. Applies option `id` (from fs_cli_next) with value `v`:
 * 1 consumed, 0 not common, -1 error (printed). */
int sh_common_option(sh_cli *c, int id, const char *v);
extern const char sh_common_help[];

int sh_finalize(sh_cli *c);
FILE *sh_open_out(const sh_cli *c, const char *path);
void sh_close_out(FILE *f);

/* The rigid chain of the model as URDF (malloc'd, caller frees), joints
 * named swing, boom_foot, hoist, saddle, crowd; NULL on failure. With
 * limits, the θ3 and d4 limits of the parameters are written. */
char *sh_urdf_string(const fs_shovel_params *p, int limits);

int sh_verb_simulate(sh_cli *c, int argc, char **argv);
int sh_verb_inverse_dynamics(sh_cli *c, int argc, char **argv);
int sh_verb_export_urdf(sh_cli *c, int argc, char **argv);
int sh_verb_bench(sh_cli *c, int argc, char **argv);
int sh_verb_identify(sh_cli *c, int argc, char **argv);
int sh_verb_spectrum(sh_cli *c, int argc, char **argv);
int sh_verb_cycle(sh_cli *c, int argc, char **argv);

#endif
