/* gw_metrics.h — counters for /metrics (Prometheus text). Service thread only. */
#ifndef FS_GW_METRICS_H
#define FS_GW_METRICS_H

#include <stddef.h>
#include <stdint.h>
#include <jansson.h>

#define GW_LAT_BUCKETS 14

typedef struct gw_metrics {
    uint64_t msgs_in, msgs_out, bytes_in, bytes_out;
    uint64_t states_out, states_coalesced;
    uint64_t errors_out, rate_limited;
    uint64_t closed_too_large, closed_policy, closed_overflow;
    uint64_t commands, sessions_resumed, sessions_expired;
    uint64_t late_steps_last, late_steps_gone; /* gw_metrics_late_steps */
    uint64_t reloads;                          /* SIGHUP reloads applied (gw_reload.c) */
    uint64_t lat_counts[GW_LAT_BUCKETS + 1];   /* last = +Inf */
    double lat_sum;
    uint64_t lat_n;
} gw_metrics;

/* Upper bounds of the latency buckets, s. */
extern const double gw_lat_bounds[GW_LAT_BUCKETS];

void gw_metrics_latency(gw_metrics *m, double seconds);

/* What one /metrics answer shows besides the counters. */
typedef struct gw_metrics_view {
    const char *role; /* fieldsim_build_info's role: "server", "gateway" */
    unsigned clients, sessions, subscriptions;
    size_t queued_bytes;
    const json_t *directory; /* the instance rows the service thread keeps */
    uint64_t late_steps;     /* never decreasing (gw_metrics_late_steps) */
} gw_metrics_view;

/* Prometheus text (format 0.0.4) for the counters and the view. Returns the
 * length the text needs: more than cap - 1 means it was cut at a line
 * boundary and the caller should retry with a larger buffer. */
size_t gw_metrics_render(const gw_metrics *m, const gw_metrics_view *v, char *buf, size_t cap);

/* The backend's late-step sum turned into a counter: over DDS the sum is
 * over the servers alive now, and drops when one leaves; whatever dropped is
 * kept in m->late_steps_gone, so the result never decreases. */
uint64_t gw_metrics_late_steps(gw_metrics *m, uint64_t backend_sum);

/* The hold counters (fieldsim_holds_total{reason=...}, from
 * fs_engine_hold_counts) and the gauge of instances on hold now, appended
 * after gw_metrics_render. Returns bytes written (truncated to cap). */
size_t gw_metrics_render_holds(char *buf, size_t cap, const uint64_t counts[], size_t held);

#endif
