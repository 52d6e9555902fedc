/* report.h — the report of one exercise run: an HTML page with an SVG
 * plot per metric (no scripts, no external files: it opens anywhere) and
 * the JSON result with the metric series (docs/training.md).
 *
 * Ownership: writes to a caller's FILE; returns JSON the caller owns.
 * Threading: pure apart from the FILE.
 */
#ifndef FS_REPORT_H
#define FS_REPORT_H

#include <stdio.h>

#include "run.h"

/* The HTML report: trainee (NULL: "—"), exercise, machine, score and its
 * breakdown, every metric with its time series plot (fired rules marked),
 * the rules that fired with their time, a link to the recording. 0 or -1
 * (a write error). */
int fs_report_html(FILE *f, const fs_scorer *s, const fs_score_log *log,
                   const fs_score_series *series, const char *trainee, const char *recording);

/* fs_score_result_json plus "series": {"t": [...], "<metric>": [...]}. */
json_t *fs_report_json(const fs_scorer *s, const fs_score_log *log, const fs_score_series *series,
                       const char *trainee, const char *recording);

#endif
