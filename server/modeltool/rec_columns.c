/* rec_columns.c — see rec_columns.h. The MCAP side decodes each state
 * message's JSON with jansson and picks the named fields; nothing else of
 * the recording (commands, events) is needed to read signals. */
#include "rec_columns.h"

#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mcap_format.h"
#include "mcap_reader.h"

typedef struct column_sink {
    const char *const *names;
    int nnames;
    double **cols;
    int rows, cap;
    char *err;
    size_t errlen;
} column_sink;

static int sink_grow(column_sink *s)
{
    if (s->rows >= FS_COLUMNS_MAX_ROWS) {
        snprintf(s->err, s->errlen, "more than %d rows", FS_COLUMNS_MAX_ROWS);
        return -1;
    }
    if (s->rows < s->cap)
        return 0;
    s->cap = s->cap ? 2 * s->cap : 4096;
    for (int i = 0; i < s->nnames; i++) {
        double *n = realloc(s->cols[i], sizeof(double) * (size_t)s->cap);
        if (!n) {
            snprintf(s->err, s->errlen, "out of memory");
            return -1;
        }
        s->cols[i] = n;
    }
    return 0;
}

/* A CSV header cell names column `name` as "name" or "name [unit]" (the
 * header fieldsim-model's simulate verbs write, series_out.h). */
static int header_names(const char *cell, const char *name)
{
    size_t n = strlen(name);
    return !strncmp(cell, name, n) && (cell[n] == '\0' || !strncmp(cell + n, " [", 2));
}

static int read_csv(const char *path, column_sink *s)
{
    FILE *f = strcmp(path, "-") ? fopen(path, "r") : stdin;
    if (!f) {
        snprintf(s->err, s->errlen, "%s: %s", path, strerror(errno));
        return -1;
    }
    enum { MAX_COLS = 256 };
    static _Thread_local char line[1 << 16];
    int idx[FS_COLUMNS_MAX], rc = -1;
    for (int i = 0; i < s->nnames; i++)
        idx[i] = -1;
    if (!fgets(line, sizeof line, f)) {
        snprintf(s->err, s->errlen, "%s: empty file", path);
        goto out;
    }
    {
        int col = 0;
        char *save = NULL;
        for (char *tok = strtok_r(line, ",\r\n", &save); tok && col < MAX_COLS;
             tok = strtok_r(NULL, ",\r\n", &save), col++)
            for (int i = 0; i < s->nnames; i++)
                if (idx[i] < 0 && header_names(tok, s->names[i]))
                    idx[i] = col;
    }
    for (int i = 0; i < s->nnames; i++)
        if (idx[i] < 0) {
            snprintf(s->err, s->errlen, "%s: no column \"%s\"", path, s->names[i]);
            goto out;
        }
    while (fgets(line, sizeof line, f)) {
        if (sink_grow(s))
            goto out;
        int col = 0, got = 0;
        char *p = line;
        while (*p && col < MAX_COLS) {
            char *end;
            double v = strtod(p, &end);
            for (int i = 0; i < s->nnames; i++)
                if (idx[i] == col) {
                    if (end == p || !isfinite(v)) {
                        snprintf(s->err, s->errlen, "%s: row %d column \"%s\" is not a number",
                                 path, s->rows + 2, s->names[i]);
                        goto out;
                    }
                    s->cols[i][s->rows] = v;
                    got++;
                }
            p = strchr(end, ',');
            if (!p)
                break;
            p++, col++;
        }
        if (got != s->nnames) {
            snprintf(s->err, s->errlen, "%s: row %d is short", path, s->rows + 2);
            goto out;
        }
        s->rows++;
    }
    rc = 0;
out:
    if (f != stdin)
        fclose(f);
    return rc;
}

/* --- MCAP ----------------------------------------------------------------- */

typedef struct mcap_ctx {
    column_sink *sink;
    uint32_t instance; /* wanted; 0 = the first with a state channel */
    int channel;       /* its state channel id, -1 until seen */
    char field[FS_COLUMNS_MAX][64];
    int index[FS_COLUMNS_MAX]; /* array element, -1 for a scalar */
} mcap_ctx;

static int on_channel(void *user, uint16_t id, uint16_t schema_id, const char *topic,
                      const char *enc)
{
    (void)schema_id, (void)enc;
    mcap_ctx *c = user;
    unsigned inst;
    char tail[16];
    if (c->channel >= 0 || sscanf(topic, "/fieldsim/%u/%15s", &inst, tail) != 2 ||
        strcmp(tail, "state") || (c->instance && inst != c->instance))
        return 0;
    c->channel = id;
    c->instance = inst;
    return 0;
}

static int on_message(void *user, uint16_t channel, uint32_t seq, uint64_t log_time,
                      const uint8_t *data, size_t len)
{
    (void)seq, (void)log_time;
    mcap_ctx *c = user;
    column_sink *s = c->sink;
    if (c->channel < 0 || channel != c->channel)
        return 0;
    json_error_t je;
    json_t *j = json_loadb((const char *)data, len, 0, &je);
    if (!j || !json_is_object(j)) {
        json_decref(j);
        snprintf(s->err, s->errlen, "state %d: not a JSON object", s->rows);
        return -1;
    }
    int rc = sink_grow(s);
    for (int i = 0; i < s->nnames && !rc; i++) {
        const json_t *v = json_object_get(j, c->field[i]);
        if (v && c->index[i] >= 0)
            v = json_is_array(v) ? json_array_get(v, (size_t)c->index[i]) : NULL;
        /* non-finite numbers are recorded as null */
        double x = json_is_number(v) ? json_number_value(v) : (json_is_null(v) ? NAN : INFINITY);
        if (isinf(x)) {
            snprintf(s->err, s->errlen, "state %d has no number \"%s\"", s->rows, s->names[i]);
            rc = -1;
        }
        s->cols[i][s->rows] = x;
    }
    json_decref(j);
    if (!rc)
        s->rows++;
    return rc;
}

static int read_mcap(const char *path, uint32_t instance, column_sink *s)
{
    mcap_ctx c = {.sink = s, .instance = instance, .channel = -1};
    for (int i = 0; i < s->nnames; i++) {
        const char *n = !strcmp(s->names[i], "t") ? "sim_time" : s->names[i];
        const char *br = strchr(n, '[');
        size_t len = br ? (size_t)(br - n) : strlen(n);
        char *end = NULL;
        long k = br ? strtol(br + 1, &end, 10) : -1;
        if (len == 0 || len >= sizeof c.field[i] ||
            (br && (end == br + 1 || *end != ']' || end[1] || k < 0 || k > 4096))) {
            snprintf(s->err, s->errlen, "%s: bad column name \"%s\"", path, s->names[i]);
            return -1;
        }
        memcpy(c.field[i], n, len);
        c.field[i][len] = '\0';
        c.index[i] = (int)k;
    }
    fs_mcap_visitor v = {.channel = on_channel, .message = on_message};
    char err[200] = "";
    int rc = fs_mcap_read_file(path, &v, &c, NULL, err, sizeof err);
    if (rc == -1 && err[0]) {
        snprintf(s->err, s->errlen, "%s: %s", path, err);
        return -1;
    }
    if (rc) {
        char why[200];
        snprintf(why, sizeof why, "%s", s->err);
        snprintf(s->err, s->errlen, "%s: %s", path, why);
        return -1;
    }
    if (c.channel < 0) {
        if (instance)
            snprintf(s->err, s->errlen, "%s: no states of instance %u", path, instance);
        else
            snprintf(s->err, s->errlen, "%s: no recorded states", path);
        return -1;
    }
    return 0;
}

int fs_file_is_mcap(const char *path)
{
    if (!strcmp(path, "-"))
        return 0;
    FILE *f = fopen(path, "rb");
    if (!f)
        return 0;
    char magic[FS_MCAP_MAGIC_LEN];
    int is = fread(magic, 1, sizeof magic, f) == sizeof magic &&
             !memcmp(magic, FS_MCAP_MAGIC, FS_MCAP_MAGIC_LEN);
    fclose(f);
    return is;
}

int fs_read_columns(const char *path, uint32_t instance, const char *const *names, int nnames,
                    double **cols, char *err, size_t errlen)
{
    if (nnames < 1 || nnames > FS_COLUMNS_MAX) {
        snprintf(err, errlen, "%d columns asked for (1..%d)", nnames, FS_COLUMNS_MAX);
        return -1;
    }
    column_sink s = {.names = names, .nnames = nnames, .cols = cols, .err = err, .errlen = errlen};
    for (int i = 0; i < nnames; i++)
        cols[i] = NULL;
    int rc = fs_file_is_mcap(path) ? read_mcap(path, instance, &s) : read_csv(path, &s);
    if (rc) {
        for (int i = 0; i < nnames; i++)
            free(cols[i]), cols[i] = NULL;
        return -1;
    }
    return s.rows;
}

static int cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

double fs_columns_interval(const double *t, int n)
{
    if (n < 2)
        return 0.0;
    double *d = malloc(sizeof(double) * (size_t)(n - 1));
    if (!d)
        return t[1] - t[0];
    for (int i = 0; i + 1 < n; i++)
        d[i] = t[i + 1] - t[i];
    qsort(d, (size_t)(n - 1), sizeof *d, cmp_double);
    const double m = d[(n - 1) / 2];
    free(d);
    return m;
}
