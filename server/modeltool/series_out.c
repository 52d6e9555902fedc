/* series_out.c — observations as CSV with units, JSON Lines or MCAP. */
#include "series_out.h"

#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mcap_buf.h"
#include "mcap_writer.h"
#include "rec_json.h"
#include "sim_util.h"

#define MAX_FIELDS 128

struct fs_series_writer {
    fs_series_format fmt;
    const fs_model *model;
    unsigned char mask[MAX_FIELDS];
    FILE *f;              /* csv, jsonl */
    fs_mcap_writer *mcap; /* mcap */
    uint16_t channel;
    uint32_t sequence;
    fs_field selected[MAX_FIELDS]; /* the masked fields, for the JSON record */
    unsigned n_selected;
    int failed;
    char why[200];
};

int fs_series_format_pick(const char *name, const char *path, fs_series_format *out, char *err,
                          size_t errlen)
{
    static const struct {
        const char *name, *ext;
        fs_series_format fmt;
    } formats[] = {{"csv", ".csv", FS_SERIES_CSV},
                   {"jsonl", ".jsonl", FS_SERIES_JSONL},
                   {"jsonl", ".ndjson", FS_SERIES_JSONL},
                   {"mcap", ".mcap", FS_SERIES_MCAP}};
    const size_t n = sizeof formats / sizeof formats[0];
    if (name) {
        for (size_t i = 0; i < n; i++)
            if (!strcmp(name, formats[i].name)) {
                *out = formats[i].fmt;
                return 0;
            }
        snprintf(err, errlen, "--format %s: want csv, jsonl or mcap", name);
        return -1;
    }
    *out = FS_SERIES_CSV;
    size_t len = path ? strlen(path) : 0;
    for (size_t i = 0; i < n; i++) {
        size_t el = strlen(formats[i].ext);
        if (len > el && !strcmp(path + len - el, formats[i].ext))
            *out = formats[i].fmt;
    }
    return 0;
}

/* The unit of element k of a field: the tables give one unit for all its
 * values ("rad"), or one per element separated by '|' ("rad|rad|m") or by
 * ", " with the last one repeated ("m, rad": z in m, roll and pitch in rad).
 * Writes "" for a counter. */
static void element_unit(const fs_field *fld, unsigned k, char *out, size_t cap)
{
    const char *u = fld->unit ? fld->unit : "";
    for (unsigned part = 0;; part++) {
        size_t len = strcspn(u, ",|");
        if (part == k || u[len] == '\0') {
            snprintf(out, cap, "%.*s", (int)len, u);
            return;
        }
        u += len + 1;
        while (*u == ' ')
            u++;
    }
}

static void csv_header(fs_series_writer *w)
{
    fputs("t [s]", w->f);
    for (unsigned i = 0; i < w->n_selected; i++) {
        const fs_field *fld = &w->selected[i];
        for (unsigned k = 0; k < fld->count; k++) {
            char unit[32];
            element_unit(fld, k, unit, sizeof unit);
            if (fld->count == 1)
                fprintf(w->f, ",%s", fld->name);
            else
                fprintf(w->f, ",%s[%u]", fld->name, k);
            if (unit[0])
                fprintf(w->f, " [%s]", unit);
        }
    }
    fputc('\n', w->f);
}

static int open_mcap(fs_series_writer *w, const char *path, char *err, size_t errlen)
{
    w->mcap = fs_mcap_open(path, NULL, err, errlen);
    if (!w->mcap)
        return -1;
    /* the schema of a record: "t" first, then the selected fields */
    fs_field fields[MAX_FIELDS + 1];
    fields[0] = (fs_field){.name = "t",
                           .type = FS_FIELD_F64,
                           .count = 1,
                           .unit = "s",
                           .doc = "simulated time since the start of the run"};
    memcpy(fields + 1, w->selected, w->n_selected * sizeof fields[0]);
    char title[96], topic[96];
    snprintf(title, sizeof title, "fieldsim.%s.observation", w->model->name);
    snprintf(topic, sizeof topic, "/%s/observation", w->model->name);
    char *schema = fs_rec_schema(title, "one sample of fieldsim-model's time series", fields,
                                 w->n_selected + 1, NULL, NULL, 1);
    uint16_t sid =
        schema ? fs_mcap_add_schema(w->mcap, title, "jsonschema", schema, strlen(schema)) : 0;
    free(schema);
    static const char *const keys[] = {"machine"};
    const char *values[] = {w->model->name};
    w->channel = sid ? fs_mcap_add_channel(w->mcap, sid, topic, "json", keys, values, 1) : 0;
    if (!w->channel) {
        snprintf(err, errlen, "%s: %s", path, fs_mcap_error(w->mcap));
        fs_mcap_abandon(w->mcap);
        return -1;
    }
    return 0;
}

fs_series_writer *fs_series_open(fs_series_format fmt, const char *path, const fs_model *model,
                                 const unsigned char *mask, char *err, size_t errlen)
{
    if (model->n_obs_fields > MAX_FIELDS) {
        snprintf(err, errlen, "too many observation fields");
        return NULL;
    }
    const int to_stdout = !path || !strcmp(path, "-");
    if (fmt == FS_SERIES_MCAP && to_stdout) {
        snprintf(err, errlen, "MCAP output needs a file (-o FILE.mcap)");
        return NULL;
    }
    fs_series_writer *w = calloc(1, sizeof *w);
    if (!w) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    w->fmt = fmt;
    w->model = model;
    memcpy(w->mask, mask, model->n_obs_fields);
    for (unsigned i = 0; i < model->n_obs_fields; i++)
        if (mask[i])
            w->selected[w->n_selected++] = model->obs_fields[i];
    if (fmt == FS_SERIES_MCAP) {
        if (open_mcap(w, path, err, errlen)) {
            free(w);
            return NULL;
        }
        return w;
    }
    w->f = to_stdout ? stdout : fopen(path, "w");
    if (!w->f) {
        snprintf(err, errlen, "cannot write %s: %s", path, strerror(errno));
        free(w);
        return NULL;
    }
    if (fmt == FS_SERIES_CSV)
        csv_header(w);
    return w;
}

static json_t *number(const fs_field *fld, const void *obs, unsigned k)
{
    double x = fs_sim_field_value(fld, obs, k);
    if (fld->type == FS_FIELD_U32)
        return json_integer((json_int_t)x);
    return isfinite(x) ? json_real(x) : json_null();
}

static int jsonl_row(fs_series_writer *w, double t, const void *obs)
{
    json_t *row = json_object();
    json_object_set_new(row, "t", isfinite(t) ? json_real(t) : json_null());
    for (unsigned i = 0; i < w->n_selected; i++) {
        const fs_field *fld = &w->selected[i];
        if (fld->count == 1) {
            json_object_set_new(row, fld->name, number(fld, obs, 0));
            continue;
        }
        json_t *a = json_array();
        for (unsigned k = 0; k < fld->count; k++)
            json_array_append_new(a, number(fld, obs, k));
        json_object_set_new(row, fld->name, a);
    }
    /* 17 significant digits: the doubles read back bit for bit */
    int rc = json_dumpf(row, w->f, JSON_COMPACT | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(17));
    json_decref(row);
    return rc == 0 && fputc('\n', w->f) != EOF ? 0 : -1;
}

static int mcap_row(fs_series_writer *w, double t, const void *obs)
{
    fs_buf b = {0};
    int first = 1;
    fs_buf_u8(&b, '{');
    fs_rec_put_num(&b, "t", t, &first);
    fs_rec_put_fields(&b, w->selected, w->n_selected, obs, &first);
    fs_buf_u8(&b, '}');
    uint64_t ns = t > 0 ? (uint64_t)llround(t * 1e9) : 0;
    int rc = b.oom ? -1 : fs_mcap_write(w->mcap, w->channel, w->sequence++, ns, ns, b.p, b.n);
    fs_buf_free(&b);
    return rc;
}

int fs_series_row(fs_series_writer *w, double t, const void *obs)
{
    int rc;
    switch (w->fmt) {
    case FS_SERIES_CSV:
        fs_sim_csv_row(w->model, w->mask, t, obs, w->f);
        rc = ferror(w->f) ? -1 : 0;
        break;
    case FS_SERIES_JSONL:
        rc = jsonl_row(w, t, obs);
        break;
    default:
        rc = mcap_row(w, t, obs);
        break;
    }
    if (rc && !w->failed) {
        w->failed = 1;
        snprintf(w->why, sizeof w->why, "%s",
                 w->fmt == FS_SERIES_MCAP ? fs_mcap_error(w->mcap) : strerror(errno));
    }
    return rc;
}

int fs_series_close(fs_series_writer *w, char *err, size_t errlen)
{
    if (!w)
        return 0;
    int rc = w->failed ? -1 : 0;
    if (w->fmt == FS_SERIES_MCAP) {
        if (fs_mcap_close(w->mcap) && !w->failed)
            rc = -1, snprintf(w->why, sizeof w->why, "the MCAP file could not be finished");
    } else if (w->f == stdout) {
        if (fflush(stdout) && !w->failed)
            rc = -1, snprintf(w->why, sizeof w->why, "%s", strerror(errno));
    } else if (fclose(w->f) && !w->failed) {
        rc = -1, snprintf(w->why, sizeof w->why, "%s", strerror(errno));
    }
    if (rc)
        snprintf(err, errlen, "writing the output failed: %s", w->why);
    free(w);
    return rc;
}
