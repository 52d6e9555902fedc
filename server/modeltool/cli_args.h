/* cli_args.h — option and number parsing shared by the verbs of every
 * machine of fieldsim-model. Pure helpers: they print nothing; callers turn
 * a failure into their one-line "fieldsim-model <machine> <verb>: ..." error.
 * Threading: reentrant. */
#ifndef FS_CLI_ARGS_H
#define FS_CLI_ARGS_H

#include <stddef.h>

/* Match argv[*i] against option `name`, as "--name VALUE" or "--name=VALUE".
 * Returns 1 and sets *val (advancing *i past a separate value), 0 when
 * argv[*i] is another option, -1 when the value is missing. */
int fs_cli_opt_value(int argc, char **argv, int *i, const char *name, const char **val);

/* Parse a finite number in [lo, hi]. Returns 0, or -1 with the reason in err
 * ("\"x\" is not a number", "... is outside [lo, hi]"). */
int fs_cli_parse_number(const char *text, double lo, double hi, double *out, char *err,
                        size_t errlen);

#endif
