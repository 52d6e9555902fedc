/* rig_stats.h — latency samples and their percentiles, for the latency and
 * soak rigs.
 *
 * Percentiles use the nearest-rank definition: p-th percentile = the
 * smallest sample such that at least p % of the samples are <= it (so p100
 * = max, and every reported figure is a value that was measured).
 *
 * Ownership: a rig_samples owns its array; rig_samples_free releases it.
 * Threading: none inside (callers that share one lock it). Units: whatever
 * the caller stores (the rigs store seconds).
 */
#ifndef FS_RIG_STATS_H
#define FS_RIG_STATS_H

#include <stddef.h>

typedef struct rig_samples {
    double *v;
    size_t n, cap;
    int sorted;
} rig_samples;

/* 0, or -1 when out of memory (the sample is dropped). */
int rig_samples_add(rig_samples *s, double x);
void rig_samples_clear(rig_samples *s); /* keeps the memory */
void rig_samples_free(rig_samples *s);
/* Append every sample of src to dst. */
int rig_samples_merge(rig_samples *dst, const rig_samples *src);

/* Nearest-rank percentile, p in [0, 100]; sorts s in place. NAN if empty. */
double rig_percentile(rig_samples *s, double p);
double rig_mean(const rig_samples *s); /* NAN if empty */

typedef struct rig_summary {
    size_t n;
    double mean, p50, p90, p99, p999, max;
} rig_summary;
void rig_summarize(rig_samples *s, rig_summary *out);

#endif
