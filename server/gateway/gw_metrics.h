/* gw_metrics.h — counters for /metrics (Prometheus text). Service thread only. */
#ifndef FS_GW_METRICS_H
#define FS_GW_METRICS_H

#include <stddef.h>
#include <stdint.h>

#define GW_LAT_BUCKETS 14

typedef struct gw_metrics {
    uint64_t msgs_in, msgs_out, bytes_in, bytes_out;
    uint64_t states_out, states_coalesced;
    uint64_t errors_out, rate_limited;
    uint64_t closed_too_large, closed_policy, closed_overflow;
    uint64_t commands, sessions_resumed, sessions_expired;
    uint64_t reloads;                        /* SIGHUP reloads applied (gw_reload.c) */
    uint64_t lat_counts[GW_LAT_BUCKETS + 1]; /* last = +Inf */
    double lat_sum;
    uint64_t lat_n;
} gw_metrics;

/* Upper bounds of the latency buckets, s. */
extern const double gw_lat_bounds[GW_LAT_BUCKETS];

void gw_metrics_latency(gw_metrics *m, double seconds);

/* Prometheus text for the counters plus the gauges given. Returns bytes
 * written (truncated to cap). */
size_t gw_metrics_render(const gw_metrics *m, char *buf, size_t cap, unsigned clients,
                         unsigned sessions, unsigned subscriptions, size_t queued_bytes,
                         size_t instances, uint64_t late_steps);

#endif
