/* series_out.h — a verb's time series of observations (t plus the selected
 * fields of a model's observation table) written as CSV, JSON Lines or MCAP.
 *
 *   csv    a header row naming each column and its SI unit from the field
 *          table, "t [s],q[0] [rad],...,phase" (no brackets for a counter,
 *          whose unit is ""; "[1]" for dimensionless), then one row per
 *          sample: %.10g, whole numbers for U32 fields;
 *   jsonl  one JSON object per line (encoded with jansson):
 *          {"t": 0.1, "q": [..], "tip_speed": 0.5}, a field of several values
 *          as an array; a non-finite value is null (JSON has no NaN);
 *   mcap   an MCAP file (server/record/mcap_writer.h) with one channel
 *          "/<machine>/observation", JSON messages whose JSON Schema comes
 *          from the field table (units and doc lines as descriptions), log
 *          time = t in nanoseconds from 0. Needs a file (not stdout).
 * The format is --format when given, else the output file's extension
 * (.csv, .jsonl or .ndjson, .mcap), else csv.
 *
 * Ownership: the writer owns its file and closes it in fs_series_close.
 * Threading: one writer per thread. */
#ifndef FS_SERIES_OUT_H
#define FS_SERIES_OUT_H

#include <stddef.h>

#include "model.h"

typedef enum { FS_SERIES_CSV, FS_SERIES_JSONL, FS_SERIES_MCAP } fs_series_format;

/* The format from `name` ("csv", "jsonl", "mcap"; NULL = from `path`'s
 * extension, csv when none matches or path is NULL or "-"). 0, or -1 with
 * the reason in err. */
int fs_series_format_pick(const char *name, const char *path, fs_series_format *out, char *err,
                          size_t errlen);

typedef struct fs_series_writer fs_series_writer;

/* Open `path` (NULL or "-" = stdout; not for mcap) for the fields of
 * model->obs_fields with mask[i] set, and write the header (csv) or the
 * schema and channel (mcap). NULL with the reason in err. */
fs_series_writer *fs_series_open(fs_series_format fmt, const char *path, const fs_model *model,
                                 const unsigned char *mask, char *err, size_t errlen);

/* One sample: time t [s] and the observation struct obs. 0 or -1 (a write
 * failed; fs_series_close reports it). */
int fs_series_row(fs_series_writer *w, double t, const void *obs);

/* Finish (mcap: the summary and footer), close and free. 0, or -1 with the
 * reason in err if any write failed. NULL is accepted. */
int fs_series_close(fs_series_writer *w, char *err, size_t errlen);

#endif
