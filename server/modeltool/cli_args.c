/* cli_args.c — option and number parsing shared by the machines' verbs:
 * getopt_long over a verb's table joined with its machine's common one. */
#include "cli_args.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int append(fs_cli_parser *p, int *n, const struct option *opts)
{
    for (; opts && opts->name; opts++) {
        if (*n >= FS_CLI_MAX_OPTIONS) {
            fprintf(stderr, "%s: too many options for the parser\n", p->who);
            return -1;
        }
        p->table[(*n)++] = *opts;
    }
    return 0;
}

int fs_cli_begin(fs_cli_parser *p, const char *who, int argc, char **argv, const char *shorts,
                 const struct option *verb, const struct option *common)
{
    memset(p, 0, sizeof *p);
    p->argc = argc;
    p->argv = argv;
    snprintf(p->who, sizeof p->who, "%s", who);
    int n = 0;
    static const struct option help = {"help", no_argument, NULL, FS_CLI_HELP};
    p->table[n++] = help;
    if (append(p, &n, verb) || append(p, &n, common))
        return -1;
    /* leading ':' tells a missing value (':') from an unknown option ('?') */
    int len = snprintf(p->shorts, sizeof p->shorts, ":h%s", shorts ? shorts : "");
    if (len < 0 || (size_t)len >= sizeof p->shorts) {
        fprintf(stderr, "%s: too many short options for the parser\n", p->who);
        return -1;
    }
    optind = 0; /* GNU: a full reset, also of a previous parse's permutation state */
    opterr = 0;
    return 0;
}

const char *fs_cli_name(const fs_cli_parser *p, int id, char *buf, size_t len)
{
    for (const struct option *o = p->table; o->name; o++)
        if (o->val == id) {
            snprintf(buf, len, "--%s", o->name);
            return buf;
        }
    snprintf(buf, len, "-%c", id > 0 && id < 0x80 ? id : '?');
    return buf;
}

/* Print "<who>: <message> (try --help)" unless quiet; FS_CLI_USAGE. */
static int usage_error(const fs_cli_parser *p, const char *what, const char *name)
{
    if (!p->quiet)
        fprintf(stderr, "%s: %s '%s' (try --help)\n", p->who, what, name);
    return FS_CLI_USAGE;
}

int fs_cli_next(fs_cli_parser *p)
{
    char name[64];
    p->arg = NULL;
    int c = getopt_long(p->argc, p->argv, p->shorts, p->table, NULL);
    p->arg = optarg;
    if (c == -1) {
        if (optind < p->argc)
            return usage_error(p, "unexpected argument", p->argv[optind]);
        return FS_CLI_END;
    }
    if (c == ':')
        return usage_error(p, "a value is missing for option",
                           fs_cli_name(p, optopt, name, sizeof name));
    if (c == '?') {
        const char *bad = optind > 0 && optind <= p->argc ? p->argv[optind - 1] : "?";
        if (optopt > 0 && optopt < 0x80 && strncmp(bad, "--", 2) != 0) {
            snprintf(name, sizeof name, "-%c", optopt);
            return usage_error(p, "unknown option", name);
        }
        if (optopt != 0) /* a known long option given a value it does not take */
            return usage_error(p, "no value is taken by option",
                               fs_cli_name(p, optopt, name, sizeof name));
        return usage_error(p, "unknown option", bad);
    }
    return c;
}

int fs_cli_parse_number(const char *text, double lo, double hi, double *out, char *err,
                        size_t errlen)
{
    char *end;
    errno = 0;
    double x = strtod(text, &end);
    if (end == text || *end != '\0') {
        snprintf(err, errlen, "\"%s\" is not a number", text);
        return -1;
    }
    if (errno == ERANGE || !isfinite(x)) {
        snprintf(err, errlen, "%s is not a finite number", text);
        return -1;
    }
    if (x < lo || x > hi) {
        snprintf(err, errlen, "%g is outside [%g, %g]", x, lo, hi);
        return -1;
    }
    *out = x;
    return 0;
}

void fs_cli_who(char *who, const char *machine, const char *verb)
{
    snprintf(who, FS_CLI_WHO_MAX, "fieldsim-model %s %s", machine, verb);
}

int fs_cli_number(const char *who, const char *name, const char *text, double lo, double hi,
                  double *out)
{
    char err[160];
    if (fs_cli_parse_number(text, lo, hi, out, err, sizeof err) == 0)
        return 0;
    fprintf(stderr, "%s: %s: %s\n", who, name, err);
    return -1;
}
