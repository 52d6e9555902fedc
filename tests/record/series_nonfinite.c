/* series_nonfinite.c — series-nonfinite DIR: the time-series writer of
 * fieldsim-model (series_out.h) over a small model whose observations hold
 * NaN and ±infinity next to ordinary numbers, in all three formats
 * (DIR/nonfinite.csv, .jsonl, .mcap), for check_model_output.py. The values
 * are listed in that script too (a hand-written expectation). */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "series_out.h"

typedef struct probe_obs {
    double x[3];   /* m, rad, 1 */
    double y;      /* m/s */
    uint32_t hits; /* counter */
} probe_obs;

static const fs_field probe_fields[] = {
    {"x", FS_FIELD_F64, offsetof(probe_obs, x), 3, "m|rad|1", "three values"},
    {"y", FS_FIELD_F64, offsetof(probe_obs, y), 1, "m/s", "one value"},
    {"hits", FS_FIELD_U32, offsetof(probe_obs, hits), 1, "", "a counter"},
};

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: series-nonfinite DIR\n");
        return 2;
    }
    const fs_model probe = {.name = "probe",
                            .obs_size = sizeof(probe_obs),
                            .obs_fields = probe_fields,
                            .n_obs_fields = 3};
    const unsigned char mask[3] = {1, 1, 1};
    const probe_obs rows[3] = {{{1.5, NAN, -2.25}, INFINITY, 7},
                               {{-INFINITY, 0.1, 3.0}, 1e-300, 8},
                               {{0.0, -0.0, 1e300}, NAN, 4294967295u}};
    static const char *const ext[3] = {"csv", "jsonl", "mcap"};
    for (int f = 0; f < 3; f++) {
        char path[4096], err[256];
        snprintf(path, sizeof path, "%s/nonfinite.%s", argv[1], ext[f]);
        fs_series_format fmt;
        fs_series_writer *w = NULL;
        if (fs_series_format_pick(NULL, path, &fmt, err, sizeof err) == 0)
            w = fs_series_open(fmt, path, &probe, mask, err, sizeof err);
        if (!w) {
            fprintf(stderr, "series-nonfinite: %s\n", err);
            return 1;
        }
        for (int r = 0; r < 3; r++)
            fs_series_row(w, 0.5 * r, &rows[r]);
        if (fs_series_close(w, err, sizeof err)) {
            fprintf(stderr, "series-nonfinite: %s\n", err);
            return 1;
        }
    }
    return 0;
}
