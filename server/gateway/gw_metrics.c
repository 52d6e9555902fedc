/* gw_metrics.c — counters and their Prometheus text form. */
#include "gw_metrics.h"

#include <stdarg.h>
#include <stdio.h>

const double gw_lat_bounds[GW_LAT_BUCKETS] = {0.0001, 0.00025, 0.0005, 0.001, 0.002, 0.005, 0.01,
                                              0.02,   0.05,    0.1,    0.25,  0.5,   1.0,   2.5};

void gw_metrics_latency(gw_metrics *m, double s)
{
    unsigned i = 0;
    while (i < GW_LAT_BUCKETS && s > gw_lat_bounds[i])
        i++;
    m->lat_counts[i]++;
    m->lat_sum += s;
    m->lat_n++;
}

typedef struct {
    char *buf;
    size_t cap, len;
} out_t;

__attribute__((format(printf, 2, 3))) static void put(out_t *o, const char *fmt, ...)
{
    if (o->len >= o->cap)
        return;
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(o->buf + o->len, o->cap - o->len, fmt, ap);
    va_end(ap);
    if (n > 0)
        o->len += (size_t)n < o->cap - o->len ? (size_t)n : o->cap - o->len - 1;
}

static void counter(out_t *o, const char *name, const char *help, uint64_t v)
{
    put(o, "# HELP %s %s\n# TYPE %s counter\n%s %llu\n", name, help, name, name,
        (unsigned long long)v);
}

static void gauge(out_t *o, const char *name, const char *help, double v)
{
    put(o, "# HELP %s %s\n# TYPE %s gauge\n%s %.17g\n", name, help, name, name, v);
}

size_t gw_metrics_render(const gw_metrics *m, char *buf, size_t cap, unsigned clients,
                         unsigned sessions, unsigned subscriptions, size_t queued_bytes,
                         size_t instances, uint64_t late_steps)
{
    out_t o = {buf, cap, 0};
    if (cap)
        buf[0] = 0;
    gauge(&o, "fieldsim_instances", "Simulation instances visible to the gateway.",
          (double)instances);
    gauge(&o, "fieldsim_gateway_clients", "Open WebSocket connections.", clients);
    gauge(&o, "fieldsim_gateway_sessions", "Sessions, attached or within their grace period.",
          sessions);
    gauge(&o, "fieldsim_gateway_subscriptions", "State subscriptions.", subscriptions);
    gauge(&o, "fieldsim_gateway_queued_bytes", "Replies and events queued, not yet sent.",
          (double)queued_bytes);
    counter(&o, "fieldsim_gateway_messages_in_total", "WebSocket messages received.", m->msgs_in);
    counter(&o, "fieldsim_gateway_messages_out_total", "WebSocket messages sent.", m->msgs_out);
    counter(&o, "fieldsim_gateway_bytes_in_total", "Payload bytes received.", m->bytes_in);
    counter(&o, "fieldsim_gateway_bytes_out_total", "Payload bytes sent.", m->bytes_out);
    counter(&o, "fieldsim_gateway_states_out_total", "State messages sent.", m->states_out);
    counter(&o, "fieldsim_gateway_state_drops_total",
            "State messages replaced by a newer one before a slow client read them.",
            m->states_coalesced);
    counter(&o, "fieldsim_gateway_errors_total", "Error messages sent.", m->errors_out);
    counter(&o, "fieldsim_gateway_rate_limited_total", "Messages refused by the rate limit.",
            m->rate_limited);
    counter(&o, "fieldsim_gateway_closed_too_large_total", "Connections closed 1009.",
            m->closed_too_large);
    counter(&o, "fieldsim_gateway_closed_policy_total", "Connections closed 1008.",
            m->closed_policy);
    counter(&o, "fieldsim_gateway_closed_overflow_total",
            "Connections closed because their reply queue overflowed.", m->closed_overflow);
    counter(&o, "fieldsim_gateway_commands_total", "Commands forwarded.", m->commands);
    counter(&o, "fieldsim_gateway_sessions_resumed_total", "Sessions resumed.",
            m->sessions_resumed);
    counter(&o, "fieldsim_gateway_sessions_expired_total", "Sessions whose grace period ran out.",
            m->sessions_expired);
    counter(&o, "fieldsim_late_steps_total", "Late steps summed over the instances.", late_steps);
    const char *h = "fieldsim_gateway_command_to_state_seconds";
    put(&o, "# HELP %s Gateway command in to first state out that applied it.\n", h);
    put(&o, "# TYPE %s histogram\n", h);
    uint64_t cum = 0;
    for (unsigned i = 0; i < GW_LAT_BUCKETS; i++) {
        cum += m->lat_counts[i];
        put(&o, "%s_bucket{le=\"%g\"} %llu\n", h, gw_lat_bounds[i], (unsigned long long)cum);
    }
    cum += m->lat_counts[GW_LAT_BUCKETS];
    put(&o, "%s_bucket{le=\"+Inf\"} %llu\n", h, (unsigned long long)cum);
    put(&o, "%s_sum %.9g\n%s_count %llu\n", h, m->lat_sum, h, (unsigned long long)m->lat_n);
    return o.len;
}
