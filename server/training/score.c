/* score.c — metrics, rules and goal of an exercise run (score.h). */
#include "score.h"

#include <math.h>
#include <string.h>

void fs_scorer_init(fs_scorer *s, const fs_exercise *ex)
{
    memset(s, 0, sizeof *s);
    s->ex = ex;
    s->score = ex->base_score;
    for (unsigned i = 0; i < ex->n_metrics; i++)
        s->m[i].bucket = -1;
    for (unsigned i = 0; i < ex->n_rules; i++)
        s->r[i].armed = 1;
}

static double ref(const fs_fieldref *f, const void *obs, const void *cmd)
{
    return fs_fieldref_value(f, obs, cmd, 0);
}

/* The passes: a rising edge of the cycle field above its level. Updates the
 * cycle counters before the metrics read them. */
static void update_cycles(fs_scorer *s, double t, const void *obs, const void *cmd)
{
    const fs_exercise *ex = s->ex;
    if (!ex->has_cycle)
        return;
    int above = ref(&ex->cycle_field, obs, cmd) > ex->cycle_above;
    if (above && !s->cycle_above) {
        if (s->cycles == 0)
            s->first_cycle_t = t;
        s->last_cycle_t = t;
        s->cycles++;
        s->load_sum += ref(&ex->load_field, obs, cmd);
        if (ex->task.has_truck && fabs(ref(&ex->task.truck_field, obs, cmd) -
                                       ex->task.truck_swing) > ex->task.truck_tolerance)
            s->off_truck++;
    }
    s->cycle_above = above;
}

static void update_truck(fs_scorer *s, const void *obs, const void *cmd)
{
    const fs_ex_task *tk = &s->ex->task;
    if (tk->kind != FS_TASK_PASSES || !tk->has_truck)
        return;
    int low = fabs(ref(&tk->truck_field, obs, cmd) - tk->truck_swing) <= tk->truck_tolerance &&
              ref(&tk->truck_height, obs, cmd) < tk->truck_rim;
    if (low && !s->over_truck_low)
        s->truck_contacts++;
    s->over_truck_low = low;
}

static void update_task(fs_scorer *s, double t, const void *obs, const void *cmd)
{
    const fs_ex_task *tk = &s->ex->task;
    int goal = 0;
    switch (tk->kind) {
    case FS_TASK_ZONES:
        if (s->zones_reached < tk->n_zones) {
            const fs_ex_zone *z = &tk->zones[s->zones_reached];
            double d2 = 0;
            for (unsigned i = 0; i < 3; i++) {
                double d = fs_fieldref_value(&tk->point, obs, cmd, i) - z->center[i];
                d2 += d * d;
            }
            if (d2 <= z->radius * z->radius)
                s->zones_reached++;
        }
        goal = s->zones_reached == tk->n_zones;
        break;
    case FS_TASK_TARGETS: {
        int in = 1;
        for (unsigned i = 0; i < tk->n_targets; i++)
            if (fabs(ref(&tk->targets[i].field, obs, cmd) - tk->targets[i].value) >
                tk->targets[i].tolerance)
                in = 0;
        if (in && !s->targets_in)
            s->targets_since = t;
        s->targets_in = in;
        goal = in && t - s->targets_since >= tk->hold_s;
        break;
    }
    case FS_TASK_PASSES:
        goal = s->cycles >= tk->passes;
        break;
    }
    if (goal && !s->goal) {
        s->goal = 1;
        s->goal_t = t;
    }
}

static double amplitude(fs_metric_state *ms, const fs_ex_metric *m, double t, double v)
{
    double width = m->window_s / FS_SCORE_BUCKETS;
    long b = (long)floor(t / width);
    if (ms->bucket < 0 || b - ms->bucket >= FS_SCORE_BUCKETS) {
        for (unsigned i = 0; i < FS_SCORE_BUCKETS; i++)
            ms->bmin[i] = INFINITY, ms->bmax[i] = -INFINITY;
    } else {
        for (long k = ms->bucket + 1; k <= b; k++) {
            unsigned i = (unsigned)(k % FS_SCORE_BUCKETS);
            ms->bmin[i] = INFINITY, ms->bmax[i] = -INFINITY;
        }
    }
    if (b > ms->bucket)
        ms->bucket = b;
    unsigned cur = (unsigned)(ms->bucket % FS_SCORE_BUCKETS);
    if (v < ms->bmin[cur])
        ms->bmin[cur] = v;
    if (v > ms->bmax[cur])
        ms->bmax[cur] = v;
    double lo = INFINITY, hi = -INFINITY;
    for (unsigned i = 0; i < FS_SCORE_BUCKETS; i++) {
        if (ms->bmin[i] < lo)
            lo = ms->bmin[i];
        if (ms->bmax[i] > hi)
            hi = ms->bmax[i];
    }
    return (hi - lo) / 2;
}

static void update_metric(fs_scorer *s, unsigned i, double t, double dt, const void *obs,
                          const void *cmd)
{
    const fs_ex_metric *m = &s->ex->metrics[i];
    fs_metric_state *ms = &s->m[i];
    int first = dt < 0;
    double elapsed = t - s->t0;
    switch (m->kind) {
    case FS_MET_VALUE:
        ms->value = ref(&m->field, obs, cmd);
        break;
    case FS_MET_MIN: {
        double v = ref(&m->field, obs, cmd);
        ms->value = first || v < ms->value ? v : ms->value;
        break;
    }
    case FS_MET_MAX: {
        double v = ref(&m->field, obs, cmd);
        ms->value = first || v > ms->value ? v : ms->value;
        break;
    }
    case FS_MET_MAX_ABS: {
        double v = fs_fieldref_norm(&m->field, obs, cmd);
        ms->value = first || v > ms->value ? v : ms->value;
        break;
    }
    case FS_MET_WORK: {
        double p = 0;
        for (unsigned k = 0; k < fs_fieldref_count(&m->field); k++) {
            double f = fs_fieldref_value(&m->field, obs, cmd, k);
            p += fabs(m->has_times ? f * fs_fieldref_value(&m->times, obs, cmd, k) : f);
        }
        if (!first)
            ms->acc += 0.5 * (p + ms->prev) * dt;
        ms->prev = p;
        ms->value = ms->acc;
        break;
    }
    case FS_MET_CONTACTS: {
        int above = fs_fieldref_norm(&m->field, obs, cmd) > m->threshold;
        if (above && !ms->above)
            ms->acc += 1;
        ms->above = above;
        ms->value = ms->acc;
        break;
    }
    case FS_MET_AMPLITUDE:
        ms->value = amplitude(ms, m, elapsed, ref(&m->field, obs, cmd));
        break;
    case FS_MET_ACTIVE:
    case FS_MET_IDLE_TIME: {
        unsigned n = 0;
        for (unsigned k = 0; k < fs_fieldref_count(&m->field); k++)
            n += fabs(fs_fieldref_value(&m->field, obs, cmd, k)) > m->threshold;
        if (m->kind == FS_MET_ACTIVE) {
            ms->value = n;
        } else {
            if (!first && n == 0)
                ms->acc += dt;
            ms->value = ms->acc;
        }
        break;
    }
    case FS_MET_CYCLES:
        ms->value = s->cycles;
        break;
    case FS_MET_CYCLE_TIME:
        ms->value = s->cycles == 0   ? 0
                    : s->cycles == 1 ? s->first_cycle_t - s->t0
                                     : (s->last_cycle_t - s->first_cycle_t) / (s->cycles - 1);
        break;
    case FS_MET_PAYLOAD_PER_PASS:
        ms->value = s->cycles ? s->load_sum / s->cycles : 0;
        break;
    case FS_MET_PAYLOAD_MOVED:
        ms->value = s->load_sum;
        break;
    case FS_MET_PRODUCTIVITY: /* kg / s -> t / h: / 1000 * 3600 */
        ms->value = elapsed > 0 ? s->load_sum / elapsed * 3.6 : 0;
        break;
    case FS_MET_RATIO: {
        double den = s->m[m->den].value;
        ms->value = den != 0 ? s->m[m->num].value / den : 0;
        break;
    }
    case FS_MET_ZONES:
        ms->value = s->zones_reached;
        break;
    case FS_MET_DUMPS_OFF_TRUCK:
        ms->value = s->off_truck;
        break;
    case FS_MET_TRUCK_CONTACTS:
        ms->value = s->truck_contacts;
        break;
    case FS_MET_N_KINDS:
        break;
    }
}

static int condition(const fs_ex_rule *r, double v)
{
    switch (r->when) {
    case FS_TRIG_GREATER:
    case FS_TRIG_GREATER_FOR:
        return v > r->value;
    case FS_TRIG_SMALLER:
    case FS_TRIG_SMALLER_FOR:
        return v < r->value;
    case FS_TRIG_EQUAL:
        return fabs(v - r->value) <= r->tolerance;
    case FS_TRIG_RISES: /* handled by the caller: it needs the previous value */
    case FS_TRIG_N:
        break;
    }
    return 0;
}

static int fire(fs_scorer *s, unsigned i, double t, fs_score_event *out, int cap, int n)
{
    const fs_ex_rule *r = &s->ex->rules[i];
    s->score += r->points;
    s->r[i].fired++;
    if (n < cap)
        out[n] = (fs_score_event){.t = t - s->t0,
                                  .rule = i,
                                  .value = s->m[r->metric].value,
                                  .points = r->points,
                                  .score = s->score};
    return n + 1;
}

int fs_scorer_sample(fs_scorer *s, double t, const void *obs, const void *cmd, fs_score_event *out,
                     int cap)
{
    if (s->finished)
        return 0;
    double dt = -1;
    if (!s->started) {
        s->started = 1;
        s->t0 = t;
    } else {
        s->started = 2;
        dt = t - s->t;
    }
    s->t = t;
    update_cycles(s, t, obs, cmd);
    update_truck(s, obs, cmd);
    update_task(s, t, obs, cmd);
    for (unsigned i = 0; i < s->ex->n_metrics; i++)
        update_metric(s, i, t, dt, obs, cmd);
    int n = 0;
    for (unsigned i = 0; i < s->ex->n_rules; i++) {
        const fs_ex_rule *r = &s->ex->rules[i];
        fs_rule_state *rs = &s->r[i];
        if (r->at_end)
            continue;
        double v = s->m[r->metric].value;
        if (r->when == FS_TRIG_RISES) {
            if (v > rs->last) /* last starts at 0: a count that starts at 1 fired */
                n = fire(s, i, t, out, cap, n);
            rs->last = v;
            continue;
        }
        int c = condition(r, v);
        if (c && !rs->cond)
            rs->since = t;
        if (!c && r->repeat)
            rs->armed = 1;
        rs->cond = c;
        int windowed = r->when == FS_TRIG_GREATER_FOR || r->when == FS_TRIG_SMALLER_FOR;
        int due = c && (!windowed || t - rs->since >= r->window_s);
        if (due && rs->armed) {
            rs->armed = 0;
            n = fire(s, i, t, out, cap, n);
        }
    }
    return n < cap ? n : cap;
}

int fs_scorer_finish(fs_scorer *s, fs_score_event *out, int cap)
{
    if (s->finished)
        return 0;
    s->finished = 1;
    int n = 0;
    for (unsigned i = 0; i < s->ex->n_rules; i++) {
        const fs_ex_rule *r = &s->ex->rules[i];
        if (r->at_end && condition(r, s->m[r->metric].value))
            n = fire(s, i, s->t, out, cap, n);
    }
    return n < cap ? n : cap;
}

int fs_scorer_done(const fs_scorer *s)
{
    return s->goal || (s->started && s->t - s->t0 >= s->ex->time_limit_s);
}
