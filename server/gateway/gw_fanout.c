/* gw_fanout.c — from "an instance published" to "each subscriber has the
 * latest state in its slot". Encoding happens here, on the service thread,
 * once per (publication, field set), and the encoded message is shared by
 * every subscriber with that field set. A subscriber whose previous state is
 * still unsent gets it replaced (latest wins), which is what bounds a slow
 * client's memory to one message per subscription. */
#include "gw_internal.h"
#include "gw_directory.h"
#include "gw_foxglove.h"

#include <stdlib.h>
#include <string.h>

void gw_sink_on_state(void *cookie, const gw_state_in *st)
{
    gw_pub *p = cookie;
    fs_gateway *gw = p->gw;
    pthread_mutex_lock(&p->mu);
    memcpy(p->obs, st->obs, p->obs_size);
    p->step = st->step;
    p->seq = st->seq;
    p->t = st->sim_time;
    p->cmd_taken_ns = st->cmd_taken_ns;
    p->published_ns = st->published_ns;
    p->dirty = 1;
    pthread_mutex_unlock(&p->mu);
    /* A state nobody waits for leaves the wake-up to the end of the worker's
     * pass (gw_sink_on_flush): one per pass, and the service thread does not
     * take a core from the worker mid-pass. */
    if (st->defer_wake) {
        atomic_store(&gw->wake_deferred, 1);
        return;
    }
    /* One wake-up per service pass is enough, however many instances publish. */
    if (!atomic_exchange(&gw->wake_pending, 1))
        gw_wake(gw);
}

void gw_sink_on_flush(void *ctx)
{
    fs_gateway *gw = ctx;
    if (atomic_load_explicit(&gw->wake_deferred, memory_order_relaxed) &&
        atomic_exchange(&gw->wake_deferred, 0) && !atomic_exchange(&gw->wake_pending, 1))
        gw_wake(gw);
}

void gw_sink_on_directory(void *ctx)
{
    fs_gateway *gw = ctx;
    atomic_store(&gw->dir_dirty, 1);
    if (!atomic_exchange(&gw->wake_pending, 1))
        gw_wake(gw);
}

gw_inst *gw_inst_get(fs_gateway *gw, gw_iid id, gw_error *err)
{
    for (gw_inst *in = gw->insts; in; in = in->next)
        if (in->iid == id)
            return in;
    const fs_model *m = id ? gw->be.ops->model_of(gw->be.impl, id) : NULL;
    if (!m) {
        gw_fail(err, GW_E_NOT_FOUND, "no instance \"%llu\"", (unsigned long long)id);
        return NULL;
    }
    gw_inst *in = calloc(1, sizeof *in);
    gw_pub *p = calloc(1, sizeof *p);
    unsigned char *a = calloc(1, m->obs_size + 1), *b = calloc(1, m->obs_size + 1);
    if (!in || !p || !a || !b) {
        free(in), free(p), free(a), free(b);
        gw_fail(err, GW_E_INTERNAL, "out of memory");
        return NULL;
    }
    in->iid = id;
    snprintf(in->id, sizeof in->id, "%llu", (unsigned long long)id);
    in->model = m;
    p->gw = gw;
    pthread_mutex_init(&p->mu, NULL);
    p->obs = a;
    p->obs_size = m->obs_size;
    in->pub = p;
    in->obs = b;
    in->next = gw->insts;
    gw->insts = in;
    return in;
}

static void cache_clear(gw_inst *in)
{
    for (unsigned i = 0; i < in->n_cache; i++)
        gw_msg_unref(in->cache[i].msg);
    in->n_cache = 0;
    gw_msg_unref(in->fox_state);
    in->fox_state = NULL;
    gw_msg_unref(in->fox_tf);
    in->fox_tf = NULL;
}

/* An instance nobody uses any more: stop watching; free it. */
void gw_inst_release(fs_gateway *gw, gw_inst *in)
{
    if (in->n_subs)
        return;
    for (gw_session *s = gw->sessions; s; s = s->next)
        if (gw_session_lease(s, in->iid))
            return;
    gw_error e;
    if (in->watched)
        gw->be.ops->watch(gw->be.impl, in->iid, 0, in->pub, &e);
    /* After watch(off) no backend thread holds in->pub. */
    cache_clear(in);
    for (gw_inst **p = &gw->insts; *p; p = &(*p)->next) {
        if (*p == in) {
            *p = in->next;
            break;
        }
    }
    pthread_mutex_destroy(&in->pub->mu);
    free(in->pub->obs);
    free(in->pub);
    free(in->obs);
    free(in->fox_params);
    free(in->subs);
    free(in);
}

int gw_inst_add_sub(fs_gateway *gw, gw_inst *in, gw_sub *sub, gw_error *err)
{
    if (in->n_subs == in->cap_subs) {
        unsigned cap = in->cap_subs ? 2 * in->cap_subs : 8;
        gw_sub **a = realloc(in->subs, cap * sizeof *a);
        if (!a)
            return gw_fail(err, GW_E_INTERNAL, "out of memory");
        in->subs = a;
        in->cap_subs = cap;
    }
    if (!in->watched) {
        if (gw->be.ops->watch(gw->be.impl, in->iid, 1, in->pub, err) != 0)
            return -1;
        in->watched = 1;
    }
    in->subs[in->n_subs++] = sub;
    gw_inst_rates_changed(gw, in);
    /* A paused instance publishes nothing new: hand over the latest now. */
    gw->be.ops->snapshot(gw->be.impl, in->iid, in->pub);
    if (in->have_state)
        sub->next_due = 0;
    return 0;
}

void gw_want_rate(fs_gateway *gw, gw_inst *in, double hz)
{
    gw_job *j;
    if (gw_async_blocks(gw, in->iid, NULL) && (j = gw_job_new(GW_JOB_WANT_RATE, in->iid, 0))) {
        j->arg = hz; /* a remote server: nobody waits for its answer */
        gw_async_submit(gw, NULL, j);
        return;
    }
    gw->be.ops->want_rate(gw->be.impl, in->iid, hz);
}

/* The publication rate the subscribers of in need: the highest asked, rate 0
 * (every publication) counting as max_rate_hz; 0 when nobody subscribes. */
static double rate_needed(const fs_gateway *gw, const gw_inst *in)
{
    double hz = 0;
    for (unsigned i = 0; i < in->n_subs; i++) {
        double r = in->subs[i]->rate > 0 ? in->subs[i]->rate : gw->cfg.max_rate_hz;
        if (r > hz)
            hz = r;
    }
    return hz;
}

void gw_inst_rates_changed(fs_gateway *gw, gw_inst *in)
{
    double hz = rate_needed(gw, in);
    if (hz == in->max_rate_asked)
        return;
    /* Up at once when someone needs more; down again (to the instance's own
     * rate when hz is 0) when the subscriber that raised it leaves. */
    in->max_rate_asked = hz;
    gw_want_rate(gw, in, hz);
}

void gw_inst_remove_sub(fs_gateway *gw, gw_inst *in, gw_sub *sub)
{
    for (unsigned i = 0; i < in->n_subs; i++) {
        if (in->subs[i] == sub) {
            in->subs[i] = in->subs[--in->n_subs];
            break;
        }
    }
    gw_inst_rates_changed(gw, in);
    gw_inst_release(gw, in);
}

static gw_msg *encode(gw_inst *in, const gw_mask *mask)
{
    for (unsigned i = 0; i < in->n_cache; i++)
        if (gw_mask_equal(&in->cache[i].mask, mask))
            return in->cache[i].msg;
    const fs_model *m = in->model;
    json_t *fields = gw_encode_fields(m->obs_fields, m->n_obs_fields, in->obs, mask);
    json_t *o =
        json_pack("{s:s, s:s, s:I, s:f, s:I, s:o}", "type", "state", "instance", in->id, "step",
                  (json_int_t)in->step, "t", in->t, "seq", (json_int_t)in->seq, "fields", fields);
    gw_msg *msg = o ? gw_msg_from_json(o) : NULL;
    json_decref(o);
    if (!msg)
        return NULL;
    if (in->n_cache == GW_ENC_CACHE) { /* many distinct field sets: evict the oldest */
        gw_msg_unref(in->cache[0].msg);
        memmove(&in->cache[0], &in->cache[1], (GW_ENC_CACHE - 1) * sizeof in->cache[0]);
        in->n_cache--;
    }
    in->cache[in->n_cache].mask = *mask;
    in->cache[in->n_cache].msg = msg;
    in->n_cache++;
    return msg;
}

static void deliver(fs_gateway *gw, gw_inst *in, double now)
{
    cache_clear(in);
    if (in->lat_seq && in->seq >= in->lat_seq) {
        gw_metrics_latency(&gw->m, now - in->lat_t0);
        in->lat_seq = 0;
    }
    for (unsigned i = 0; i < in->n_subs; i++) {
        gw_sub *sub = in->subs[i];
        gw_conn *c = sub->s->conn;
        if (!c || c->close_code)
            continue;
        /* The operator's own view: the first state that applied a new
         * command of its session goes out at once, off the rate schedule, so
         * command-to-state latency is not padded by the subscription period. */
        int echo = in->seq > sub->seq_sent && gw_session_lease(sub->s, in->iid) != NULL;
        if (now < sub->next_due && !echo)
            continue;
        /* A Foxglove frame carries its subscription's id: one per subscriber
         * (the JSON inside is encoded once), owned by the slot. */
        gw_msg *own = c->fox ? gw_fox_state_msg(in, sub) : NULL;
        gw_msg *msg = own ? own : c->fox ? NULL : encode(in, &sub->mask);
        if (!msg)
            continue;
        if (sub->pending) {
            gw_msg_unref(sub->pending);
            sub->coalesced++;
            gw->m.states_coalesced++;
        } else {
            c->n_state_pending++;
        }
        sub->pending = own ? own : gw_msg_ref(msg);
        sub->seq_sent = in->seq;
        if (gw->trace && echo && in->trace.seq && in->seq >= in->trace.seq) {
            sub->trace = in->trace; /* its write completes the line */
            sub->trace.t[GW_HOP_STEP] = in->cmd_taken_ns;
            sub->trace.t[GW_HOP_PUBLISH] = in->published_ns;
            sub->trace.t[GW_HOP_FANOUT] = gw_trace_now_ns();
            in->trace.seq = 0;
        }
        if (now >= sub->next_due) {
            /* Keep the average rate; never bunch up after a gap. */
            sub->next_due += sub->period;
            if (sub->next_due < now - sub->period)
                sub->next_due = now;
        }
        if (c->wsi)
            lws_callback_on_writable(c->wsi);
    }
}

void gw_fanout(fs_gateway *gw)
{
    double now = gw_now();
    for (gw_inst *in = gw->insts; in; in = in->next) {
        gw_pub *p = in->pub;
        pthread_mutex_lock(&p->mu);
        in->fresh = p->dirty;
        if (p->dirty) {
            memcpy(in->obs, p->obs, p->obs_size);
            in->step = p->step;
            in->seq = p->seq;
            in->t = p->t;
            in->cmd_taken_ns = p->cmd_taken_ns;
            in->published_ns = p->published_ns;
            in->have_state = 1;
            p->dirty = 0;
        }
        pthread_mutex_unlock(&p->mu);
    }
    for (gw_inst *in = gw->insts; in; in = in->next)
        if (in->fresh)
            deliver(gw, in, now);
}

static int listed(const gw_instance_row *rows, size_t n, gw_iid id)
{
    for (size_t i = 0; i < n; i++)
        if (rows[i].id == id)
            return 1;
    return 0;
}

void gw_directory_refresh(fs_gateway *gw)
{
    size_t n;
    gw_instance_row *rows = gw_list_instances(&gw->be, &n);
    if (!rows)
        return;
    json_t *list = gw_encode_instances(rows, n);
    json_decref(gw->directory);
    gw->directory = list;
    /* Instances that went away: tell their users, drop subscriptions/leases. */
    gw_inst *in = gw->insts;
    while (in) {
        gw_inst *next = in->next;
        if (!listed(rows, n, in->iid)) {
            gw_iid iid = in->iid;
            char id[GW_ID_MAX];
            snprintf(id, sizeof id, "%s", in->id);
            for (gw_session *s = gw->sessions; s; s = s->next) {
                gw_sub *sub = gw_session_sub(s, iid);
                gw_lease *l = gw_session_lease(s, iid);
                if ((sub || l) && s->conn && !s->conn->fox) /* Foxglove: unadvertise */
                    gw_conn_send(s->conn, json_pack("{s:s, s:s, s:s}", "type", "event", "event",
                                                    "instance_gone", "instance", id));
                if (l)
                    gw_session_drop_lease(gw, s, l, 0);
                if (sub)
                    gw_session_drop_sub(gw, s, sub); /* may free in */
            }
            for (gw_inst *x = gw->insts; x; x = x->next) {
                if (x->iid == iid) {
                    gw_inst_release(gw, x);
                    break;
                }
            }
        }
        in = next;
    }
    free(rows);
    gw_fox_directory_changed(gw);
    json_t *msg = json_pack("{s:s, s:O, s:o}", "type", "directory", "instances", list, "servers",
                            gw_directory_servers(&gw->be));
    gw_msg *m = msg ? gw_msg_from_json(msg) : NULL;
    json_decref(msg);
    if (!m)
        return;
    for (gw_conn *c = gw->conns; c; c = c->next) {
        if (!c->s || !c->s->watching)
            continue;
        gw_msg_unref(c->dir_pending);
        c->dir_pending = gw_msg_ref(m);
        if (c->wsi)
            lws_callback_on_writable(c->wsi);
    }
    gw_msg_unref(m);
}
