/* rec_columns.h — named columns of a recorded run, from a CSV file (a header
 * row of column names, as `fieldsim-model ... simulate` writes) or from an
 * MCAP recording written by fieldsimd's recorder (docs/recording.md: the
 * states on /fieldsim/<id>/state, read with server/record/mcap_reader.h).
 *
 * Column names are the CSV header's, without a trailing " [unit]": "t"
 * (simulated time [s]; in MCAP the state's sim_time), a scalar field by its
 * name ("phase"), one element of an array field as name[k] with k from 0
 * ("voltage_reported[1]"). A file is taken as MCAP when it starts with the
 * MCAP magic, else as CSV ("-" reads CSV from stdin).
 *
 * Ownership: cols[i] are malloc'd arrays the caller frees. Threading: no
 * shared state; any thread. Units: as recorded (SI).
 */
#ifndef FS_REC_COLUMNS_H
#define FS_REC_COLUMNS_H

#include <stddef.h>
#include <stdint.h>

#define FS_COLUMNS_MAX      16 /* names per call */
#define FS_COLUMNS_MAX_ROWS 2000000

/* Read the named columns of instance `instance` (MCAP: its id; 0 = the
 * first instance whose states the file holds; CSV: ignored) into cols[0..n).
 * Returns the row count, or -1 with a one-line reason in err. */
int fs_read_columns(const char *path, uint32_t instance, const char *const *names, int nnames,
                    double **cols, char *err, size_t errlen);

/* 1 if the file at path starts with the MCAP magic. */
int fs_file_is_mcap(const char *path);

/* The sample interval of a time column: the median of its differences
 * (a recording's states are evenly spaced; a reset sends the time back,
 * which the median ignores). 0 for fewer than two rows. */
double fs_columns_interval(const double *t, int n);

#endif
