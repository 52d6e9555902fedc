/* soak_series.h — the server's heap after warm-up, one sample a second, as
 * one series that several fieldsim-soak runs ("chunks") against the same
 * server process can continue, so that a long soak need not be one long
 * command: each chunk appends to the file and judges the whole series.
 *
 * File: a first line "# fieldsim-soak series v1 pid <pid> start <ticks>"
 * naming the server process (pid + its /proc starttime, so a reused pid is
 * not mistaken for it), then "t_s,heap_mb,rss_mb" rows with the series'
 * own time (continued across chunks). A file naming another (or a dead)
 * server is started afresh.
 *
 * Ownership: soak_series owns its samples and its FILE. Threading: none.
 */
#ifndef FS_SOAK_SERIES_H
#define FS_SOAK_SERIES_H

#include <stdio.h>
#include <sys/types.h>

#include "rig_stats.h"

typedef struct soak_series {
    rig_samples t, heap_mb; /* series time (s), allocator-owned MB */
    rig_samples rss_mb;     /* the server's resident set (MB) at each t */
    double t_offset;        /* series time at this run's start */
    int continued;          /* 1 when this run continues an earlier one */
    FILE *f;                /* NULL: in memory only */
} soak_series;

/* Open path (NULL = in memory only) for the server pid/start_ticks:
 * continue it when it names that server, else start it afresh. 0, or -1
 * when the file cannot be written. */
int soak_series_open(soak_series *s, const char *path, pid_t pid, unsigned long long start_ticks);
/* One sample at this run's time t_run (s). */
void soak_series_add(soak_series *s, double t_run, double heap_mb, double rss_mb);
void soak_series_close(soak_series *s);

#endif
