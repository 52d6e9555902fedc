/* json_util.c — strict JSON number reading and parameter application. */
#include "json_util.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int fs_json_number(const json_t *v, const char *what, double *out, char *err, size_t errlen)
{
    double x;
    if (json_is_number(v))
        x = json_number_value(v);
    else if (json_is_boolean(v))
        x = json_is_true(v) ? 1.0 : 0.0;
    else {
        snprintf(err, errlen, "%s is not a number", what);
        return -1;
    }
    if (!isfinite(x)) {
        snprintf(err, errlen, "%s is not a finite number", what);
        return -1;
    }
    *out = x;
    return 0;
}

int fs_json_numbers(const json_t *v, const char *what, int n, double *out, char *err, size_t errlen)
{
    if (!json_is_array(v)) {
        snprintf(err, errlen, "%s must be an array of %d numbers", what, n);
        return -1;
    }
    if ((int)json_array_size(v) != n) {
        snprintf(err, errlen, "%s must have %d numbers, got %d", what, n, (int)json_array_size(v));
        return -1;
    }
    for (int i = 0; i < n; i++) {
        char name[96];
        snprintf(name, sizeof name, "%s[%d]", what, i);
        if (fs_json_number(json_array_get(v, (size_t)i), name, &out[i], err, errlen))
            return -1;
    }
    return 0;
}

int fs_json_opt_number(const json_t *obj, const char *key, double *out, char *err, size_t errlen)
{
    const json_t *v = json_object_get(obj, key);
    return v ? fs_json_number(v, key, out, err, errlen) : 0;
}

json_t *fs_json_load(const char *path, char *err, size_t errlen)
{
    json_error_t je;
    json_t *v = strcmp(path, "-") == 0 ? json_loadf(stdin, 0, &je) : json_load_file(path, 0, &je);
    if (!v)
        snprintf(err, errlen, "%s: malformed JSON at line %d: %s", path, je.line, je.text);
    return v;
}

int fs_json_apply_assignment(const char *assignment, fs_json_param_set set, void *params, char *err,
                             size_t errlen)
{
    const char *eq = strchr(assignment, '=');
    if (!eq || eq == assignment || !eq[1]) {
        snprintf(err, errlen, "expected key=value, got \"%s\"", assignment);
        return -1;
    }
    char key[128];
    size_t klen = (size_t)(eq - assignment);
    if (klen >= sizeof key) {
        snprintf(err, errlen, "parameter name too long");
        return -1;
    }
    memcpy(key, assignment, klen);
    key[klen] = '\0';
    const char *val = eq + 1;
    char *end;
    errno = 0;
    double x = strtod(val, &end);
    if (end != val && *end == '\0') {
        if (errno == ERANGE || !isfinite(x)) {
            snprintf(err, errlen, "parameter \"%s\": %s is not a finite number", key, val);
            return -1;
        }
        return set(params, key, x, NULL, err, errlen);
    }
    return set(params, key, 0.0, val, err, errlen);
}
