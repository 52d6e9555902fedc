/* worker.c — one stepping thread: pacing against absolute CLOCK_MONOTONIC
 * deadlines, time control at step boundaries, lateness and slips, and a fair
 * share for as-fast-as-possible work. See docs/engine.md for the why.
 *
 * A pass: (1) apply queued adds/removes if the inbox lock is free (try-lock
 * only); (2) serve every instance: read its control requests if they changed,
 * step paced instances whose deadlines have passed (at most max_backlog per
 * pass; slip beyond that); (3) share a bounded slice among "greedy" work
 * (rtf 0, step-N batches) without running past the next paced deadline;
 * (4) sleep until the earliest deadline.
 */
#define _GNU_SOURCE /* sem_clockwait */
#include "engine_internal.h"

#include <errno.h>
#include <sched.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <time.h>

/* Sleeps longer than this, or while some instance waits for a request, use
 * the wakeable semaphore wait; shorter ones use clock_nanosleep. [P] */
#define WAKEABLE_SLEEP_NS 2000000
/* Nothing due: look again after this long (stats windows, timeouts). [P] */
#define IDLE_SLEEP_NS 100000000
/* Load (busy fraction) and placement estimates are refreshed this often. [P] */
#define WINDOW_NS 100000000
/* Lead: a paced step due within min(period / 5, 200 us) is taken now, and
 * the worker wakes that much before the deadline. A worker's tick steps its
 * instances one after another, so without a lead the last of them starts
 * late by the whole tick's work plus the host's wake-up delay; with it, the
 * sim runs at most this far ahead of the wall clock. [P] */
#define LEAD_MAX_NS 200000
/* Timer slack of a worker thread, ns. Linux lets a normal (SCHED_OTHER)
 * thread's timed sleeps end up to its slack late (50 us by default, to batch
 * wake-ups); a worker's sleep ends at a deadline, so any slack is lateness.
 * 1 is the least (0 would restore the default). SCHED_FIFO threads have no
 * slack either way. */
#define WORKER_TIMER_SLACK_NS 1
/* Smoothing of the per-instance step cost. [P] */
#define COST_EWMA 0.05

enum { CTL_RESET = 1, CTL_FALLBACK = 2 };

typedef struct pass_ctx {
    int64_t wake; /* earliest time something needs this worker */
    int waiter;   /* some instance waits for a request: sleep wakeable */
    unsigned n_greedy;
} pass_ctx;

int64_t fs_engine_now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

static inline int64_t min64(int64_t a, int64_t b)
{
    return a < b ? a : b;
}

static inline void relaxed_max(atomic_uint_least64_t *a, uint64_t v)
{
    if (v > atomic_load_explicit(a, memory_order_relaxed))
        atomic_store_explicit(a, v, memory_order_relaxed);
}

static inline void relaxed_inc(atomic_uint_least64_t *a)
{
    atomic_store_explicit(a, atomic_load_explicit(a, memory_order_relaxed) + 1,
                          memory_order_relaxed);
}

static int64_t due_ns(const fs_instance_run *r)
{
    return r->pace_base_ns + (int64_t)llround((double)r->pace_steps * r->period_ns);
}

/* Pacing restarts at the next point of this worker's grid on the absolute
 * CLOCK_MONOTONIC scale: multiples of the step period shifted by the
 * worker's phase. Instances of one worker with the same period share
 * deadlines, so a worker wakes once per period instead of once per instance
 * (every wake-up is a chance to lose the CPU on a loaded machine). Workers
 * are shifted against each other (worker i of n by i/n of a period) so that
 * their passes do not start together: with every worker stepping at once
 * every core is taken, and a state published early in a pass waited for the
 * end of a pass before the thread that sends it (DDS publisher, gateway
 * service thread) could run (docs/benchmarks.md). */
int64_t fs_pace_base(int64_t now, double period_ns, double phase)
{
    if (period_ns < 1000.0)
        return now;
    double shift = phase * period_ns;
    double k = ceil(((double)now - shift) / period_ns);
    return (int64_t)llround(k * period_ns + shift);
}

void fs_instance_rebase(fs_instance *in, int64_t now)
{
    int64_t base = fs_pace_base(now, in->run.period_ns, in->run.pace_phase);
    in->run.pace_base_ns = base;
    in->run.pace_steps = 0;
    /* Aligned deadlines must not mean aligned publications: spread each
     * instance's publication phase over its publication period (by id) so
     * that observe() work does not land on every instance in the same tick. */
    int64_t pp = in->run.pub_period_ns;
    in->run.next_pub_ns =
        base + (pp > 0 ? (int64_t)(((uint64_t)in->id * 2654435761u) % (uint64_t)pp) : 0);
}

static int64_t pub_period(double hz, double step_period_ns)
{
    if (hz < 0)
        return -1;
    if (hz == 0)
        return 0;
    double p = 1e9 / hz;
    if (step_period_ns > 0 && p <= step_period_ns)
        return 0;
    return (int64_t)llround(p);
}

static unsigned read_ctl(fs_instance *in, int64_t now)
{
    fs_instance_run *r = &in->run;
    unsigned g = atomic_load_explicit(&in->ctl.gen, memory_order_acquire);
    if (g == r->ctl_seen)
        return 0;
    r->ctl_seen = g;
    int paused = atomic_load_explicit(&in->ctl.paused, memory_order_relaxed);
    int lockstep = atomic_load_explicit(&in->ctl.lockstep, memory_order_relaxed);
    double rtf = fs_bitsd(atomic_load_explicit(&in->ctl.rtf, memory_order_relaxed));
    int mode_changed = paused != r->paused || lockstep != r->lockstep || rtf != r->rtf;
    if (lockstep && !r->lockstep)
        r->idle_since_ns = now;
    r->paused = paused;
    r->lockstep = lockstep;
    r->rtf = rtf;
    r->fallback = atomic_load_explicit(&in->ctl.fallback, memory_order_relaxed);
    r->ls_timeout_ns = atomic_load_explicit(&in->ctl.ls_timeout_ns, memory_order_relaxed);
    r->pub_hz = fs_bitsd(atomic_load_explicit(&in->ctl.pub_hz, memory_order_relaxed));
    r->period_ns = rtf > 0 ? in->dt * 1e9 / rtf : 0;
    r->pub_period_ns = pub_period(r->pub_hz, r->period_ns);
    if (mode_changed) {
        fs_instance_rebase(in, now);
        if (!paused && !lockstep) { /* running: pending step requests lapse */
            r->step_done = atomic_load_explicit(&in->ctl.step_req, memory_order_acquire);
            r->tap_step_req = r->step_done;
        }
        if (r->tap) {
            fs_tap_event ev = {.kind = FS_TAP_MODE,
                               .step = r->step,
                               .wall_ns = now,
                               .paused = paused,
                               .lockstep = lockstep,
                               .rtf = rtf};
            fs_tap_emit(in, &ev);
        }
    }
    unsigned flags = 0;
    uint64_t reset = atomic_load_explicit(&in->ctl.reset_req, memory_order_relaxed);
    if (reset != r->reset_done) {
        r->reset_done = reset;
        flags |= CTL_RESET;
    }
    uint64_t fb = atomic_load_explicit(&in->ctl.fallback_req, memory_order_relaxed);
    if (fb != r->fallback_done) {
        r->fallback_done = fb;
        flags |= CTL_FALLBACK;
    }
    return flags;
}

void fs_instance_read_ctl(fs_instance *in, int64_t now)
{
    (void)read_ctl(in, now);
}

static void set_status(fs_instance *in, fs_instance_status s)
{
    atomic_store_explicit(&in->st.status, (int)s, memory_order_relaxed);
}

static void step_once(fs_worker *w, fs_instance *in)
{
    if (fs_mailbox_take(&in->mbox)) {
        /* One clock read per new command (not per step): the record's
         * cmd_taken_ns, for per-hop latency tracing. */
        in->run.cmd_taken_ns = fs_engine_now_ns();
        in->run.cmd_unpublished = 1;
        uint64_t seq, client;
        const void *applied = fs_mailbox_front(&in->mbox, &seq, &client);
        relaxed_inc(&in->st.applied);
        atomic_store_explicit(&in->st.cmd_seq, seq, memory_order_relaxed);
        atomic_store_explicit(&in->st.cmd_client, client, memory_order_relaxed);
        in->run.hold_pending = 1; /* the hold's snapshot follows the new command */
        if (in->run.tap) {
            fs_tap_event ev = {.kind = FS_TAP_COMMAND,
                               .step = in->run.step,
                               .command = applied,
                               .seq = seq,
                               .client = client};
            fs_tap_emit(in, &ev);
        }
        fs_hold_end(w, in); /* a controller commands it again */
    }
    const void *cmd = fs_mailbox_front(&in->mbox, NULL, NULL);
    in->model->step(in->params, in->state, cmd, in->dt);
    in->run.step++;
    atomic_store_explicit(&in->st.step, in->run.step, memory_order_relaxed);
    relaxed_inc(&w->steps);
    if (in->run.tap) {
        fs_tap_event ev = {.kind = FS_TAP_STEPPED, .step = in->run.step, .state = in->state};
        fs_tap_emit(in, &ev);
    }
}

static void note_cost(fs_instance *in, int64_t cost)
{
    fs_instance_run *r = &in->run;
    r->cost_ns =
        r->cost_ns <= 0 ? (double)cost : r->cost_ns + COST_EWMA * ((double)cost - r->cost_ns);
    atomic_store_explicit(&in->st.cost_ns, (uint64_t)r->cost_ns, memory_order_relaxed);
}

static void do_reset(fs_worker *w, fs_instance *in, int64_t now)
{
    uint64_t steps_before = in->run.step;
    memcpy(in->state, in->state0, in->model->state_size);
    in->run.step = 0;
    atomic_store_explicit(&in->st.step, 0, memory_order_relaxed);
    if (in->run.tap) {
        fs_tap_event ev = {
            .kind = FS_TAP_RESET, .step = 0, .wall_ns = now, .state = in->state, .n = steps_before};
        fs_tap_emit(in, &ev);
    }
    fs_publish_state(w->e, in, now);
}

static void apply_fallback(fs_worker *w, fs_instance *in, int64_t now)
{
    int pause = in->run.fallback == FS_LOCKSTEP_FALLBACK_PAUSE;
    atomic_store_explicit(&in->ctl.lockstep, 0, memory_order_relaxed);
    atomic_store_explicit(&in->ctl.paused, pause, memory_order_relaxed);
    atomic_fetch_add_explicit(&in->ctl.gen, 1, memory_order_release);
    (void)read_ctl(in, now);
    relaxed_inc(&in->st.ls_timeouts);
    set_status(in, pause ? FS_STATUS_PAUSED : FS_STATUS_RUNNING);
    fs_instance_info info;
    fs_instance_fill_info(in, &info);
    fs_publish_event(w->e, FS_EVENT_CHANGED, &info, 1);
}

/* Periodic publication on the pacing clock (deterministic for paced runs).
 * Returns 1 if it published (the caller's clock reading is then stale). */
static int maybe_publish(fs_worker *w, fs_instance *in, int64_t at, int64_t now)
{
    fs_instance_run *r = &in->run;
    if (r->pub_period_ns < 0)
        return 0;
    if (r->pub_period_ns > 0) {
        if (at < r->next_pub_ns)
            return 0;
        r->next_pub_ns += r->pub_period_ns;
        if (r->next_pub_ns <= at)
            r->next_pub_ns = at + r->pub_period_ns;
    }
    fs_publish_state(w->e, in, now);
    return 1;
}

static void serve_paced(fs_worker *w, fs_instance *in, int64_t *now, pass_ctx *p)
{
    fs_instance_run *r = &in->run;
    unsigned max_backlog = w->e->cfg.max_backlog;
    int64_t due = due_ns(r);
    int64_t lead =
        (int64_t)(r->period_ns / 5) < LEAD_MAX_NS ? (int64_t)(r->period_ns / 5) : LEAD_MAX_NS;
    unsigned k = 0;
    while (due <= *now + lead && k < max_backlog) {
        int64_t late = *now - due;
        if ((double)late > r->period_ns) {
            relaxed_inc(&in->st.late);
            atomic_fetch_add_explicit(&w->late, 1, memory_order_relaxed);
            relaxed_max(&in->st.worst_late_ns, (uint64_t)late);
            relaxed_max(&w->worst_late_ns, (uint64_t)late);
        }
        step_once(w, in);
        int64_t t1 = fs_engine_now_ns();
        note_cost(in, t1 - *now);
        *now = t1;
        r->pace_steps++;
        if (maybe_publish(w, in, due, *now))
            *now = fs_engine_now_ns();
        due = due_ns(r);
        k++;
    }
    if ((double)(*now - due) > (double)max_backlog * r->period_ns) {
        atomic_store_explicit(&in->st.slipped_ns,
                              atomic_load_explicit(&in->st.slipped_ns, memory_order_relaxed) +
                                  (uint64_t)(*now - due),
                              memory_order_relaxed);
        relaxed_inc(&in->st.slips);
        atomic_fetch_add_explicit(&w->slips, 1, memory_order_relaxed);
        int64_t next_pub = r->next_pub_ns;
        fs_instance_rebase(in, *now);
        r->next_pub_ns = next_pub;
        due = due_ns(r);
    }
    p->wake = min64(p->wake, due - lead);
}

static void serve_mode(fs_worker *w, fs_instance *in, int64_t *now, pass_ctx *p)
{
    fs_instance_run *r = &in->run;
    unsigned flags = read_ctl(in, *now);
    if (flags & CTL_RESET)
        do_reset(w, in, *now);
    uint64_t hold_req = atomic_load_explicit(&in->ctl.hold_req, memory_order_acquire);
    if (hold_req != r->hold_done) { /* a controller went away: hold before the next step */
        r->hold_done = hold_req;
        fs_hold_apply(w, in, atomic_load_explicit(&in->ctl.hold_reason, memory_order_relaxed),
                      atomic_load_explicit(&in->ctl.hold_from, memory_order_relaxed), 1);
    }
    fs_fault_poll(in); /* before the next step, paused or not */
    if ((flags & CTL_FALLBACK) && r->lockstep)
        apply_fallback(w, in, *now);
    if (r->fresh) { /* subscribers see a new instance at once, even paused */
        r->fresh = 0;
        fs_publish_state(w->e, in, *now);
    }

    if (r->paused || r->lockstep) {
        uint64_t req = atomic_load_explicit(&in->ctl.step_req, memory_order_acquire);
        if (r->tap && req != r->tap_step_req) {
            fs_tap_event ev = {.kind = FS_TAP_BATCH, .step = r->step, .n = req - r->tap_step_req};
            r->tap_step_req = req;
            fs_tap_emit(in, &ev);
        }
        if (req != r->step_done) {
            set_status(in, FS_STATUS_STEPPING);
            w->greedy[p->n_greedy++] = in;
            return;
        }
        if (r->lockstep && *now - r->idle_since_ns >= r->ls_timeout_ns) {
            /* The lock-step controller went quiet: hold first (it may have
             * left a stick deflected), then fall back (which tells the
             * listeners, hold included). */
            atomic_fetch_add_explicit(&w->e->hold_counts[FS_HOLD_LOCKSTEP_TIMEOUT], 1,
                                      memory_order_relaxed);
            fs_hold_apply(w, in, FS_HOLD_LOCKSTEP_TIMEOUT,
                          atomic_load_explicit(&in->lease, memory_order_relaxed), 0);
            apply_fallback(w, in, *now);
            p->wake = *now; /* serve it in its new mode on the next pass */
            return;
        }
        if (r->lockstep) {
            set_status(in, FS_STATUS_LOCKSTEP);
            p->wake = min64(p->wake, r->idle_since_ns + r->ls_timeout_ns);
        } else {
            set_status(in, FS_STATUS_PAUSED);
        }
        p->waiter = 1;
        return;
    }
    set_status(in, FS_STATUS_RUNNING);
    if (r->rtf == 0) {
        w->greedy[p->n_greedy++] = in;
        return;
    }
    serve_paced(w, in, now, p);
}

static void serve(fs_worker *w, fs_instance *in, int64_t *now, pass_ctx *p)
{
    if (in->run.tap || atomic_load_explicit(&in->tap, memory_order_relaxed))
        fs_tap_poll(in);
    (void)fs_snapshot_update(in);
    serve_mode(w, in, now, p);
    if (in->run.snap_pending || in->run.hold_pending)
        p->wake = min64(p->wake, *now + 100000); /* retry the snapshot copy soon */
}

/* Step greedy work (rtf 0, step-N batches) until share_end; at least one
 * step. Returns nonzero if it has more work. */
static int serve_greedy(fs_worker *w, fs_instance *in, int64_t *now, int64_t share_end)
{
    fs_instance_run *r = &in->run;
    int batch = r->paused || r->lockstep;
    do {
        if (batch) {
            uint64_t req = atomic_load_explicit(&in->ctl.step_req, memory_order_acquire);
            if (req == r->step_done)
                break;
        }
        int64_t t0 = *now;
        step_once(w, in);
        *now = fs_engine_now_ns();
        note_cost(in, *now - t0);
        if (batch) {
            r->step_done++;
            if (r->step_done == atomic_load_explicit(&in->ctl.step_req, memory_order_acquire)) {
                set_status(in, r->lockstep ? FS_STATUS_LOCKSTEP : FS_STATUS_PAUSED);
                fs_publish_state(w->e, in, *now); /* the end of a batch is always published */
                r->idle_since_ns = *now;
                return 0;
            }
        }
        if (maybe_publish(w, in, *now, *now))
            *now = fs_engine_now_ns();
    } while (*now < share_end);
    if (batch)
        return atomic_load_explicit(&in->ctl.step_req, memory_order_acquire) != r->step_done;
    return 1;
}

static void run_greedy(fs_worker *w, int64_t *now, pass_ctx *p)
{
    int64_t budget_end = min64(*now + (int64_t)(w->e->cfg.afap_slice_s * 1e9), p->wake);
    int more = 0;
    for (unsigned i = 0; i < p->n_greedy; i++) {
        unsigned remaining = p->n_greedy - i;
        int64_t share_end = *now + (budget_end > *now ? (budget_end - *now) / remaining : 0);
        fs_instance *in = w->greedy[i];
        int left = serve_greedy(w, in, now, share_end);
        more |= left;
        /* A finished batch waits for the next request now: the sleep must be
         * wakeable, or a lock-step controller's next request would wait for
         * the next paced deadline. */
        if (!left && (in->run.paused || in->run.lockstep))
            p->waiter = 1;
    }
    if (more)
        p->wake = *now;
}

/* The stepping order: one machine's instances back to back, those sharing
 * a params copy together, then by id (deterministic: the keys are creation
 * orders, not addresses). Consecutive steps then run the same model code
 * over the same params, which stay in L1/L2 instead of being evicted by the
 * other machine's on every other instance. */
static int steps_before(const fs_instance *a, const fs_instance *b)
{
    if (a->model_ord != b->model_ord)
        return a->model_ord < b->model_ord;
    if (a->pblock->serial != b->pblock->serial)
        return a->pblock->serial < b->pblock->serial;
    return a->id < b->id;
}

static void list_insert(fs_worker *w, fs_instance *in)
{
    unsigned at = w->n;
    if (!w->e->cfg.ungrouped) { /* binary search for the first that steps after it */
        unsigned lo = 0, hi = w->n;
        while (lo < hi) {
            unsigned mid = lo + (hi - lo) / 2;
            if (steps_before(w->list[mid], in))
                lo = mid + 1;
            else
                hi = mid;
        }
        at = lo;
    }
    memmove(&w->list[at + 1], &w->list[at], (w->n - at) * sizeof *w->list);
    w->list[at] = in;
    w->n++;
}

static void list_remove(fs_worker *w, const fs_instance *in)
{
    for (unsigned j = 0; j < w->n; j++) {
        if (w->list[j] == in) { /* keep the order of the others */
            memmove(&w->list[j], &w->list[j + 1], (w->n - j - 1) * sizeof *w->list);
            w->n--;
            return;
        }
    }
}

double fs_worker_phase(const fs_worker *w)
{
    unsigned n = w->e->cfg.n_workers;
    return n > 1 ? (double)(w->index % n) / n : 0.0;
}

void fs_worker_apply_inbox(fs_worker *w, int64_t now)
{
    for (unsigned i = 0; i < w->n_add; i++) {
        fs_instance *in = w->add_q[i];
        in->run.pace_phase = fs_worker_phase(w);
        fs_instance_rebase(in, now);
        list_insert(w, in);
    }
    for (unsigned i = 0; i < w->n_del; i++) {
        fs_instance *in = w->del_q[i];
        list_remove(w, in);
        atomic_store_explicit(&in->unlinked, 1, memory_order_release);
    }
    w->n_add = w->n_del = 0;
    atomic_store_explicit(&w->inbox_dirty, 0, memory_order_relaxed);
    atomic_store_explicit(&w->n_inst, w->n, memory_order_relaxed);
}

/* Refresh the busy fraction and the placement estimate. */
static void end_window(fs_worker *w, int64_t now)
{
    int64_t span = now - w->window_start_ns;
    if (span < WINDOW_NS)
        return;
    atomic_store_explicit(&w->load_ppm, (uint64_t)(w->window_busy_ns * 1000000 / span),
                          memory_order_relaxed);
    int64_t est = 0;
    for (unsigned i = 0; i < w->n; i++) {
        fs_instance *in = w->list[i];
        const fs_instance_run *r = &in->run;
        if (r->cost_ns > 0 && in->cost_entry)
            atomic_store_explicit(&in->cost_entry->cost_ns, (int64_t)r->cost_ns,
                                  memory_order_relaxed);
        if (r->paused || r->lockstep)
            continue;
        est += r->rtf == 0 ? 1000000000 : (int64_t)(r->cost_ns * 1e9 / r->period_ns);
    }
    atomic_store_explicit(&w->load_est, est, memory_order_relaxed);
    w->window_start_ns = now;
    w->window_busy_ns = 0;
}

static void worker_sleep(fs_worker *w, const pass_ctx *p, uint64_t kick_seen)
{
    int64_t now = fs_engine_now_ns();
    if (p->wake <= now || atomic_load_explicit(&w->stop, memory_order_relaxed))
        return;
    struct timespec ts = {.tv_sec = p->wake / 1000000000, .tv_nsec = p->wake % 1000000000};
    if (!p->waiter && p->wake - now <= WAKEABLE_SLEEP_NS) {
        while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL) == EINTR) {
        }
        return;
    }
    /* Dekker pair with fs_worker_kick: either we see its kick or it sees us asleep. */
    atomic_store(&w->sleeping, 1);
    if (atomic_load(&w->kick) == kick_seen) {
        while (sem_clockwait(&w->wake, CLOCK_MONOTONIC, &ts) == -1 && errno == EINTR) {
        }
    }
    atomic_store(&w->sleeping, 0);
    while (sem_trywait(&w->wake) == 0) {
    }
}

/* One pass over the worker's instances: those with a new command in their
 * mailbox first, then the rest in stepping order. The state that shows a
 * new command is what a controller waits for; stepped first, it is
 * published (and its sender woken, cmd_fresh) before the pass's other
 * states are queued ahead of it. Instances are independent, so the order
 * changes no instance's results; a command that arrives during the pass is
 * still taken in it, at the instance's place in stepping order. */
static void serve_all(fs_worker *w, int64_t *now, pass_ctx *p)
{
    uint64_t pass = atomic_load_explicit(&w->passes, memory_order_relaxed) + 1;
    for (unsigned i = 0; i < w->n; i++) {
        fs_instance *in = w->list[i];
        if (fs_mailbox_fresh(&in->mbox)) {
            in->run.served_pass = pass;
            serve(w, in, now, p);
        }
    }
    for (unsigned i = 0; i < w->n; i++)
        if (w->list[i]->run.served_pass != pass)
            serve(w, w->list[i], now, p);
}

static _Thread_local const struct fs_engine *tl_engine; /* set on worker threads */

int fs_on_worker_thread(const struct fs_engine *e)
{
    return e && tl_engine == e;
}

static void *worker_main(void *arg)
{
    fs_worker *w = arg;
    tl_engine = w->e;
    (void)prctl(PR_SET_TIMERSLACK, WORKER_TIMER_SLACK_NS, 0, 0, 0); /* best effort */
    int64_t now = fs_engine_now_ns();
    for (unsigned i = 0; i < w->n; i++)
        fs_instance_rebase(w->list[i], now);
    w->window_start_ns = now;
    w->window_busy_ns = 0;
    while (!atomic_load_explicit(&w->stop, memory_order_acquire)) {
        uint64_t kick_seen = atomic_load(&w->kick);
        atomic_fetch_add_explicit(&w->epoch, 1, memory_order_acq_rel); /* odd: in a pass */
        int64_t t0 = fs_engine_now_ns();
        now = t0;
        pass_ctx p = {.wake = now + IDLE_SLEEP_NS, .waiter = 0, .n_greedy = 0};
        if (atomic_load_explicit(&w->inbox_dirty, memory_order_acquire)) {
            if (pthread_mutex_trylock(&w->inbox_mu) == 0) {
                fs_worker_apply_inbox(w, now);
                pthread_mutex_unlock(&w->inbox_mu);
            } else {
                p.wake = now + 100000; /* try again soon */
            }
        }
        serve_all(w, &now, &p);
        if (p.n_greedy)
            run_greedy(w, &now, &p);
        fs_publish_pass_end(w->e);
        atomic_fetch_add_explicit(&w->epoch, 1, memory_order_acq_rel); /* even: quiescent */
        relaxed_inc(&w->passes);
        w->window_busy_ns += now - t0;
        end_window(w, now);
        worker_sleep(w, &p, kick_seen);
    }
    return NULL;
}

int fs_worker_init(fs_worker *w, struct fs_engine *e, unsigned index)
{
    memset(w, 0, sizeof *w);
    w->e = e;
    w->index = index;
    atomic_store(&w->cpu, -1);
    pthread_mutex_init(&w->inbox_mu, NULL);
    sem_init(&w->wake, 0, 0);
    unsigned cap = e->cfg.max_instances;
    w->list = calloc(cap, sizeof *w->list);
    w->greedy = calloc(cap, sizeof *w->greedy);
    w->add_q = calloc(cap, sizeof *w->add_q);
    w->del_q = calloc(cap, sizeof *w->del_q);
    if (!w->list || !w->greedy || !w->add_q || !w->del_q)
        return -1;
    return 0;
}

void fs_worker_fini(fs_worker *w)
{
    free(w->list);
    free(w->greedy);
    free(w->add_q);
    free(w->del_q);
    if (w->e) {
        pthread_mutex_destroy(&w->inbox_mu);
        sem_destroy(&w->wake);
    }
}

/* pin_workers: the index-th CPU (wrapping) of the calling thread's affinity
 * set, or -1 when the set cannot be read. */
static int pick_cpu(unsigned index)
{
    cpu_set_t set;
    if (sched_getaffinity(0, sizeof set, &set) != 0)
        return -1;
    int n = CPU_COUNT(&set);
    if (n <= 0)
        return -1;
    int want = (int)(index % (unsigned)n);
    for (int c = 0; c < CPU_SETSIZE; c++)
        if (CPU_ISSET(c, &set) && want-- == 0)
            return c;
    return -1;
}

/* Returns 0 or an errno value (EPERM: real-time scheduling refused). */
int fs_worker_start(fs_worker *w)
{
    atomic_store(&w->stop, 0);
    pthread_attr_t attr;
    pthread_attr_init(&attr);
    int cpu = w->e->cfg.pin_workers ? pick_cpu(w->index) : -1;
    if (cpu >= 0) {
        cpu_set_t one;
        CPU_ZERO(&one);
        CPU_SET(cpu, &one);
        pthread_attr_setaffinity_np(&attr, sizeof one, &one);
    }
    atomic_store(&w->cpu, cpu);
    if (w->e->cfg.rt_priority > 0) {
        struct sched_param sp = {.sched_priority = w->e->cfg.rt_priority};
        pthread_attr_setinheritsched(&attr, PTHREAD_EXPLICIT_SCHED);
        pthread_attr_setschedpolicy(&attr, SCHED_FIFO);
        pthread_attr_setschedparam(&attr, &sp);
    }
    int err = pthread_create(&w->thread, &attr, worker_main, w);
    pthread_attr_destroy(&attr);
    if (err != 0)
        return err;
    w->thread_started = 1;
    return 0;
}

void fs_worker_stop(fs_worker *w)
{
    if (!w->thread_started)
        return;
    atomic_store_explicit(&w->stop, 1, memory_order_release);
    fs_worker_kick(w);
    pthread_join(w->thread, NULL);
    w->thread_started = 0;
}

void fs_worker_kick(fs_worker *w)
{
    atomic_fetch_add(&w->kick, 1);
    if (atomic_load(&w->sleeping))
        sem_post(&w->wake);
}
