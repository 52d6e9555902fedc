/* cli_args.c — option and number parsing shared by the machines' verbs. */
#include "cli_args.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int fs_cli_opt_value(int argc, char **argv, int *i, const char *name, const char **val)
{
    const char *a = argv[*i];
    size_t n = strlen(name);
    if (strncmp(a, name, n) != 0)
        return 0;
    if (a[n] == '=') {
        *val = a + n + 1;
        return 1;
    }
    if (a[n] != '\0')
        return 0;
    if (*i + 1 >= argc)
        return -1;
    *val = argv[++*i];
    return 1;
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
