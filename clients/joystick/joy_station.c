/* joy_station.c — the station loop (see joy_station.h). */
#include "joy_station.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#define JOY_BACKOFF_MIN 0.2 /* DEFAULT [P] s: first retry after a failure */
#define JOY_BACKOFF_MAX 2.0 /* DEFAULT [P] s */

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void joy_station_init(joy_station *s, const joy_config *cfg, joy_pad *pad, joy_transport *tr,
                      const char *instance, int may_create, int force)
{
    memset(s, 0, sizeof *s);
    s->cfg = *cfg;
    s->pad = pad;
    s->tr = tr;
    s->may_create = may_create;
    s->force = force;
    s->sub_rate_hz = cfg->rate_hz;
    s->backoff = JOY_BACKOFF_MIN;
    snprintf(s->st.instance, sizeof s->st.instance, "%s", instance ? instance : "");
    s->st.latency_s = s->st.latency_avg_s = NAN;
    joy_map_reset(&s->ms);
}

static int outputs_neutral(const joy_mapping *m, const joy_output *o)
{
    for (unsigned i = 0; i < m->n_axes; i++)
        if (fabs(o->value[i] - m->axes[i].neutral) > 1e-12)
            return 0;
    return 1;
}

static void lose(joy_station *s, double now, const char *why)
{
    s->st.attached = 0;
    s->st.armed = 0;
    s->st.failures++;
    snprintf(s->st.error, sizeof s->st.error, "%s", why);
    s->next_attach = now + s->backoff;
    s->backoff = fmin(2 * s->backoff, JOY_BACKOFF_MAX);
}

static void try_attach(joy_station *s, double now)
{
    char err[160];
    if (s->tr->ops->attach(s->tr->impl, s->cfg.map.machine, s->cfg.create_params, s->may_create,
                           s->force, s->sub_rate_hz, s->st.instance, sizeof s->st.instance, err,
                           sizeof err) != 0) {
        lose(s, now, err);
        return;
    }
    s->st.attached = 1;
    s->st.armed = 0;
    s->st.attaches++;
    s->st.error[0] = 0;
    s->backoff = JOY_BACKOFF_MIN;
}

void joy_station_tick(joy_station *s, double now, double wait_s)
{
    joy_input in;
    s->st.pad = joy_pad_read(s->pad, &in);
    if (s->st.pad && !s->had_pad)
        s->st.armed = 0; /* a (re)plugged pad must be centred first */
    s->had_pad = s->st.pad;

    double dt = 1.0 / s->cfg.rate_hz;
    if (s->st.pad) {
        joy_map_step(&s->cfg.map, &in, dt, &s->ms, &s->out);
        /* Armed by the operator, never by itself: every output neutral AND
         * the mapping's arm button pressed (as the browser station). */
        if (!s->st.armed && s->st.attached && outputs_neutral(&s->cfg.map, &s->out) &&
            in.button[s->cfg.map.arm_button])
            s->st.armed = 1;
    }
    if (!s->st.pad || !s->st.armed)
        joy_map_neutral(&s->cfg.map, &s->ms, &s->out);

    if (!s->st.attached && now >= s->next_attach)
        try_attach(s, now);
    if (!s->st.attached)
        return;

    uint64_t seq = ++s->st.seq;
    s->sent_at[seq % JOY_SEQ_RING] = now;
    if (s->tr->ops->send(s->tr->impl, &s->cfg.map, &s->out, seq) != 0) {
        lose(s, now, "send failed: server lost");
        return;
    }
    s->st.sent++;
    joy_seen seen;
    if (s->tr->ops->poll(s->tr->impl, wait_s, &seen) != 0) {
        lose(s, now, "server lost");
        return;
    }
    s->st.states += seen.states;
    if (seen.seq > s->st.applied_seq && seen.seq <= s->st.seq &&
        s->st.seq - seen.seq < JOY_SEQ_RING) {
        /* Time from sending seq to the first state that shows it applied,
         * measured at the end of this poll (an upper bound within one tick). */
        double lat = now_s() - s->sent_at[seen.seq % JOY_SEQ_RING];
        s->st.latency_s = lat;
        s->st.latency_avg_s =
            isnan(s->st.latency_avg_s) ? lat : 0.9 * s->st.latency_avg_s + 0.1 * lat;
    }
    if (seen.seq > s->st.applied_seq)
        s->st.applied_seq = seen.seq;
    s->st.step = seen.step;
    s->st.sim_time = seen.sim_time;
}

void joy_station_stop(joy_station *s)
{
    if (s->st.attached) {
        joy_map_neutral(&s->cfg.map, &s->ms, &s->out);
        s->tr->ops->send(s->tr->impl, &s->cfg.map, &s->out, ++s->st.seq);
    }
    s->tr->ops->detach(s->tr->impl);
    s->st.attached = 0;
    s->st.stopped = 1;
}

void joy_status_line(const joy_station *s, char *buf, size_t cap)
{
    const joy_status *t = &s->st;
    int n =
        snprintf(buf, cap, "%s %s | %s | %s | pad: %s | step %llu t %.2f s | ", s->cfg.map.machine,
                 t->instance[0] ? t->instance : "-", t->attached ? "lease" : "no lease",
                 t->stopped     ? "stopped"
                 : !t->attached ? (t->error[0] ? t->error : "connecting")
                 : t->armed     ? "armed"
                                : "centre the sticks",
                 t->pad ? joy_pad_name(s->pad) : "none", (unsigned long long)t->step, t->sim_time);
    if (n < 0 || (size_t)n >= cap)
        return;
    if (isnan(t->latency_s))
        n += snprintf(buf + n, cap - (size_t)n, "lat - |");
    else
        n += snprintf(buf + n, cap - (size_t)n, "lat %.1f ms (avg %.1f) |", t->latency_s * 1e3,
                      t->latency_avg_s * 1e3);
    for (unsigned i = 0; i < s->cfg.map.n_axes && n > 0 && (size_t)n < cap; i++)
        n += snprintf(buf + n, cap - (size_t)n, " %s %+.2f", s->cfg.map.axes[i].label,
                      s->out.value[i]);
}
