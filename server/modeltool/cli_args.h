/* cli_args.h — option and number parsing shared by the verbs of every
 * machine of fieldsim-model.
 *
 * Options are parsed with getopt_long: each verb declares its own option
 * table, the machine adds the options every verb of it accepts, and
 * fs_cli_next walks argv ("--opt=value" and "--opt value"; short options
 * "-T 5" and "-T5"). Usage errors (unknown option, missing or unexpected
 * value, a stray operand) print one line "<who>: <what> (try --help)" on
 * stderr; the caller returns exit status 2.
 *
 * Threading: getopt_long keeps global state (optind, optarg), so a parser is
 * used by one thread at a time and one parser at a time — fieldsim-model is
 * single-threaded. */
#ifndef FS_CLI_ARGS_H
#define FS_CLI_ARGS_H

#include <getopt.h>
#include <stddef.h>

/* Ids of the options a machine adds to every verb start here; a verb's own
 * long-only options use ids from FS_CLI_VERB_ID (short options their char). */
#define FS_CLI_VERB_ID   0x100
#define FS_CLI_COMMON_ID 0x200
/* fs_cli_next's answers besides an option id. */
#define FS_CLI_END   (-1)
#define FS_CLI_USAGE '?' /* usage error, message printed */
#define FS_CLI_HELP  'h' /* --help or -h, always accepted */

#define FS_CLI_MAX_OPTIONS 48
#define FS_CLI_WHO_MAX     96 /* a verb's name for messages (fs_cli_who), with its NUL */

typedef struct fs_cli_parser {
    int argc;
    char **argv;
    char who[FS_CLI_WHO_MAX]; /* "fieldsim-model forwarder simulate", for messages */
    int quiet;                /* 1: no messages (a first pass reading one option) */
    struct option table[FS_CLI_MAX_OPTIONS + 1];
    char shorts[40];
    const char *arg; /* the value of the option fs_cli_next returned */
} fs_cli_parser;

/* Prepare a parse of argv[1..argc-1] (argv[0] is the verb) with the verb's
 * options `verb` and the machine's `common` (each {NULL} terminated, either
 * may be NULL) and the verb's short options `shorts` in getopt syntax ("T:o:",
 * may be NULL). Resets getopt's state. Returns 0, or -1 when the tables do
 * not fit (a programming error, printed). */
int fs_cli_begin(fs_cli_parser *p, const char *who, int argc, char **argv, const char *shorts,
                 const struct option *verb, const struct option *common);

/* The next option: its id (the table's val; p->arg holds its value or NULL),
 * FS_CLI_HELP, FS_CLI_END after the last one, or FS_CLI_USAGE on a usage
 * error (printed unless quiet). Operands are usage errors: no verb takes
 * any. */
int fs_cli_next(fs_cli_parser *p);

/* The spelling of option `id` for messages ("--dt", "-T"). */
const char *fs_cli_name(const fs_cli_parser *p, int id, char *buf, size_t len);

/* Parse a finite number in [lo, hi]. Returns 0, or -1 with the reason in err
 * ("\"x\" is not a number", "... is outside [lo, hi]"). */
int fs_cli_parse_number(const char *text, double lo, double hi, double *out, char *err,
                        size_t errlen);

/* The name a verb's messages begin with, "fieldsim-model <machine> <verb>",
 * in who (FS_CLI_WHO_MAX bytes, the size of fs_cli_parser.who). */
void fs_cli_who(char *who, const char *machine, const char *verb);

/* fs_cli_parse_number for option `name` of the verb `who` names: 0, or
 * prints "<who>: <name>: <reason>" on stderr and returns -1. */
int fs_cli_number(const char *who, const char *name, const char *text, double lo, double hi,
                  double *out);

#endif
