/* gw_metrics.c — counters and their Prometheus text form. */
#include "gw_metrics.h"

#include "engine.h" /* fs_hold_reason */

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "gw_prom.h"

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

uint64_t gw_metrics_late_steps(gw_metrics *m, uint64_t sum)
{
    if (sum < m->late_steps_last)
        m->late_steps_gone += m->late_steps_last - sum;
    m->late_steps_last = sum;
    return m->late_steps_gone + sum;
}

/* fieldsim_instances{machine, server}: the directory grouped, one pass and a
 * small table (a few machines times the servers). */
#define MAX_GROUPS 256
static void instances_by_group(gw_prom *p, const json_t *dir)
{
    struct group {
        const char *machine, *server;
        unsigned n;
    } g[MAX_GROUPS];
    unsigned ng = 0;
    size_t i;
    json_t *row;
    json_array_foreach(dir, i, row)
    {
        const char *mc = json_string_value(json_object_get(row, "model"));
        const char *sv = json_string_value(json_object_get(row, "server"));
        mc = mc ? mc : "";
        sv = sv ? sv : "";
        unsigned k = 0;
        while (k < ng && (strcmp(g[k].machine, mc) || strcmp(g[k].server, sv)))
            k++;
        if (k == ng && ng < MAX_GROUPS)
            g[ng++] = (struct group){mc, sv, 0};
        if (k < ng)
            g[k].n++;
    }
    gw_prom_family(p, "fieldsim_instances", "gauge",
                   "Simulation instances visible here, by machine and server.");
    for (unsigned k = 0; k < ng; k++) {
        const char *const l[] = {"machine", g[k].machine, "server", g[k].server};
        gw_prom_sample(p, "fieldsim_instances", l, 2, g[k].n);
    }
}

/* Per instance: its real-time factor as set, sim time and steps (so
 * rate(fieldsim_instance_sim_time_seconds[1m]) is the real-time factor
 * achieved and rate(steps)/that the step rate), its late steps and the wall
 * time of one step (its ratio to dt / rtf is the worker's headroom). */
static void per_instance(gw_prom *p, const json_t *dir)
{
    static const struct {
        const char *key, *name, *type, *help;
    } F[] = {
        {"rtf", "fieldsim_instance_rtf", "gauge",
         "Real-time factor set (0 = as fast as possible)."},
        {"sim_time", "fieldsim_instance_sim_time_seconds", "counter",
         "Simulated time; its rate is the real-time factor achieved."},
        {"step", "fieldsim_instance_steps_total", "counter", "Steps taken."},
        {"late_steps", "fieldsim_instance_late_steps_total", "counter",
         "Steps started more than one step period after their deadline."},
        /* Only where the engine is local (a DDS directory entry carries no
         * step cost: null, no sample). */
        {"step_cost_s", "fieldsim_instance_step_seconds", "gauge",
         "Wall time one model step takes (smoothed, EWMA)."},
    };
    for (size_t f = 0; f < sizeof F / sizeof F[0]; f++) {
        gw_prom_family(p, F[f].name, F[f].type, F[f].help);
        size_t i;
        json_t *row;
        json_array_foreach(dir, i, row)
        {
            const json_t *v = json_object_get(row, F[f].key);
            if (!json_is_number(v))
                continue;
            const char *id = json_string_value(json_object_get(row, "id"));
            const char *mc = json_string_value(json_object_get(row, "model"));
            const char *sv = json_string_value(json_object_get(row, "server"));
            const char *const l[] = {"instance",   id ? id : "", "machine",
                                     mc ? mc : "", "server",     sv ? sv : ""};
            gw_prom_sample(p, F[f].name, l, 3, json_number_value(v));
        }
    }
}

size_t gw_metrics_render(const gw_metrics *m, const gw_metrics_view *v, char *buf, size_t cap)
{
    gw_prom o;
    gw_prom_init(&o, buf, cap);
    gw_prom_process(&o, v->role ? v->role : "gateway");
    instances_by_group(&o, v->directory);
    per_instance(&o, v->directory);
    gw_prom_counter(&o, "fieldsim_late_steps_total",
                    "Late steps over every instance seen, including destroyed ones and servers "
                    "that left.",
                    v->late_steps);
    gw_prom_gauge(&o, "fieldsim_gateway_clients", "Open WebSocket connections.", v->clients);
    gw_prom_gauge(&o, "fieldsim_gateway_sessions",
                  "Sessions, attached or within their grace period.", v->sessions);
    gw_prom_gauge(&o, "fieldsim_gateway_subscriptions", "State subscriptions.", v->subscriptions);
    gw_prom_gauge(&o, "fieldsim_gateway_queued_bytes", "Replies and events queued, not yet sent.",
                  (double)v->queued_bytes);
    gw_prom_counter(&o, "fieldsim_gateway_messages_in_total", "WebSocket messages received.",
                    m->msgs_in);
    gw_prom_counter(&o, "fieldsim_gateway_messages_out_total", "WebSocket messages sent.",
                    m->msgs_out);
    gw_prom_counter(&o, "fieldsim_gateway_bytes_in_total", "Payload bytes received.", m->bytes_in);
    gw_prom_counter(&o, "fieldsim_gateway_bytes_out_total", "Payload bytes sent.", m->bytes_out);
    gw_prom_counter(&o, "fieldsim_gateway_states_out_total", "State messages sent.", m->states_out);
    gw_prom_counter(&o, "fieldsim_gateway_state_drops_total",
                    "State messages replaced by a newer one before a slow client read them.",
                    m->states_coalesced);
    gw_prom_counter(&o, "fieldsim_gateway_errors_total", "Error messages sent.", m->errors_out);
    gw_prom_counter(&o, "fieldsim_gateway_rate_limited_total",
                    "Messages refused by the rate limit.", m->rate_limited);
    gw_prom_family(&o, "fieldsim_gateway_closed_total", "counter",
                   "Connections the gateway closed, by reason: too_large (1009), policy (1008), "
                   "overflow (reply queue full).");
    static const char *const reasons[] = {"too_large", "policy", "overflow"};
    const uint64_t closed[] = {m->closed_too_large, m->closed_policy, m->closed_overflow};
    for (int i = 0; i < 3; i++) {
        const char *const l[] = {"reason", reasons[i]};
        gw_prom_sample_u64(&o, "fieldsim_gateway_closed_total", l, 1, closed[i]);
    }
    gw_prom_counter(&o, "fieldsim_gateway_commands_total", "Commands forwarded.", m->commands);
    gw_prom_counter(&o, "fieldsim_gateway_sessions_resumed_total", "Sessions resumed.",
                    m->sessions_resumed);
    gw_prom_counter(&o, "fieldsim_gateway_sessions_expired_total",
                    "Sessions whose grace period ran out.", m->sessions_expired);
    gw_prom_counter(&o, "fieldsim_gateway_reloads_total", "Configuration reloads applied (SIGHUP).",
                    m->reloads);
    const char *h = "fieldsim_gateway_command_to_state_seconds";
    gw_prom_family(&o, h, "histogram", "Gateway command in to first state out that applied it.");
    uint64_t cum = 0;
    char le[32];
    for (unsigned i = 0; i <= GW_LAT_BUCKETS; i++) {
        cum += m->lat_counts[i];
        if (i < GW_LAT_BUCKETS)
            snprintf(le, sizeof le, "%g", gw_lat_bounds[i]);
        else
            snprintf(le, sizeof le, "+Inf");
        const char *const l[] = {"le", le};
        gw_prom_sample_u64(&o, "fieldsim_gateway_command_to_state_seconds_bucket", l, 1, cum);
    }
    gw_prom_sample(&o, "fieldsim_gateway_command_to_state_seconds_sum", NULL, 0, m->lat_sum);
    gw_prom_sample_u64(&o, "fieldsim_gateway_command_to_state_seconds_count", NULL, 0, m->lat_n);
    return o.len;
}

__attribute__((format(printf, 4, 5))) static void append(char *buf, size_t cap, size_t *len,
                                                         const char *fmt, ...)
{
    if (*len >= cap)
        return;
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(buf + *len, cap - *len, fmt, ap);
    va_end(ap);
    if (n > 0)
        *len += (size_t)n < cap - *len ? (size_t)n : cap - *len - 1;
}

size_t gw_metrics_render_holds(char *buf, size_t cap, const uint64_t counts[], size_t held)
{
    size_t len = 0;
    const char *h = "fieldsim_holds_total";
    append(buf, cap, &len,
           "# HELP %s Instances put on hold because their controller went away, by route.\n"
           "# TYPE %s counter\n",
           h, h);
    for (int r = FS_HOLD_NONE + 1; r < FS_HOLD_N; r++)
        append(buf, cap, &len, "%s{reason=\"%s\"} %llu\n", h,
               fs_hold_reason_name((fs_hold_reason)r), (unsigned long long)counts[r]);
    append(buf, cap, &len,
           "# HELP fieldsim_instances_held Instances on hold now (no controller drives them).\n"
           "# TYPE fieldsim_instances_held gauge\nfieldsim_instances_held %zu\n",
           held);
    return len;
}
