/* bench_capacity.c — fieldsim-bench-engine: how many instances one process
 * holds at 1 kHz with under 0.1 % late steps and 50 Hz publication to a
 * no-op listener; memory per instance; idle CPU. A benchmark, not a test: it
 * prints figures (docs/benchmarks.md "## Engine").
 *
 *   fieldsim-bench-engine [--machines toy|forwarder|shovel|mixed] [--instances N]
 *                         [--search] [--seconds S] [--workers W] [--publish-hz HZ]
 *                         [--max-late 0.001] [--net] [--idle] [--rt PRIO]
 *                         [--lockstep ROUNDS] [--record HZ] [--dds] [--dds-reader]
 *                         [--rtf F] [--batch ROUNDS] [--pin] [--private-params]
 *                         [--ungrouped]
 *
 * --rtf F: instances at real-time factor F (under callgrind, F = 0.01 keeps
 * a slowed worker on its deadlines; scale --publish-hz with it).
 * --batch ROUNDS: no pacing: ROUNDS times, one step for every (paused)
 * instance, then wait until all are done; prints the CPU per instance-step.
 * Each such step ends a batch and is therefore published.
 * --pin, --private-params, --ungrouped: fs_engine_config.pin_workers,
 * .private_params, .ungrouped (the last two to compare with the defaults).
 *
 * --lockstep: in-process lock-step round trip — a controller thread asks one
 * lock-step instance for 1 step and waits until the listener has the state
 * of that step, ROUNDS times (the engine's share of a lock-step controller's
 * cycle, without any transport), beside the capacity load if --instances.
 *
 * Each point also runs a bare 1 kHz probe thread (same scheduling class and
 * timer slack) and prints how often the host alone makes it more than 1 ms
 * late; --net judges
 * the engine's late steps beyond that floor instead of absolutely.
 * --record HZ: also record every instance into one MCAP file (states at HZ
 * of sim time, 0 = every step; server/record) during the run, and print its
 * size per instance-hour and what the recorder dropped.
 * --dds: the DDS server adapter (server/dds) is an engine listener too, on a
 * private domain, so every publication is also converted and written by
 * dds_write on the worker thread, as in fieldsimd; two timing listeners
 * bracket it (the engine calls listeners in the order they were added) and
 * the run prints what those writes cost the workers: per write (p50, p99,
 * max) and as a share of the workers' time. --dds-reader adds a state
 * subscriber in a child process (a station on the same host), so each write
 * also goes out on the loopback network (Cyclone sends on the writer's
 * thread).
 * --search ramps the instance count (adding instances to the running engine)
 * until a run exceeds --max-late late steps or slips, then bisects.
 */
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <time.h>
#include <unistd.h>

#include "engine.h"
#include "recorder.h"
/* Under callgrind (scripts/engine-instructions.sh) the counts start where
 * the measured interval does, after the creates and the settling; natively
 * the request is a no-op. */
#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#define PROFILE_FROM_HERE() CALLGRIND_ZERO_STATS
#else
#define PROFILE_FROM_HERE() ((void)0)
#endif
#ifdef FS_BENCH_DDS
#include <signal.h>
#include <sys/wait.h>

#include "dds_client.h"
#include "dds_domain.h"
#include "dds_server.h"
#endif
#include "toy_model.h"

extern const fs_model fs_forwarder_model;
extern const fs_model fs_shovel_model;

typedef struct bench_opts {
    const char *machines;
    unsigned instances, workers;
    double seconds, publish_hz, max_late;
    int search, idle, rt;
    unsigned lockstep_rounds, batch_rounds;
    int pin, private_params, ungrouped;
    double record_hz; /* < 0: not recording */
    int dds, dds_reader;
} bench_opts;

typedef struct machine {
    const fs_model *model;
    void *params;
} machine;

static machine machines[3];
static unsigned n_machines;
static double alone_cost_s[3]; /* each machine's step measured alone (step_cost_s) */

/* The no-op listener does what a transport would do at minimum: copy the
 * record into its own buffer. */
static atomic_uint_least64_t records;
static _Thread_local unsigned char sink[65536];
static void on_state(void *user, const fs_state_record *rec)
{
    (void)user;
    size_t n = rec->obs_size < sizeof sink ? rec->obs_size : sizeof sink;
    memcpy(sink, rec->obs, n);
    atomic_fetch_add_explicit(&records, 1, memory_order_relaxed);
}

/* --dds: the cost of the DDS listener on the workers, bracketed by two
 * listeners (added before and after it). Histogram of 1 us bins. */
#define DDS_BINS 20000
static _Thread_local int64_t dds_t0, dds_cpu0;
static atomic_uint_least64_t dds_hist[DDS_BINS], dds_sum_ns, dds_cpu_ns, dds_n;
/* The worker thread's own CPU time: on a loaded host the wall time of a
 * write includes being preempted, its CPU time does not. */
static int64_t thread_cpu_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}
static void on_state_before(void *user, const fs_state_record *rec)
{
    (void)user;
    (void)rec;
    dds_cpu0 = thread_cpu_ns();
    dds_t0 = fs_engine_now_ns();
}
static void on_state_after(void *user, const fs_state_record *rec)
{
    (void)user;
    (void)rec;
    int64_t d = fs_engine_now_ns() - dds_t0;
    atomic_fetch_add_explicit(&dds_cpu_ns, (uint64_t)(thread_cpu_ns() - dds_cpu0),
                              memory_order_relaxed);
    size_t bin = (size_t)(d / 1000);
    atomic_fetch_add_explicit(&dds_hist[bin < DDS_BINS ? bin : DDS_BINS - 1], 1,
                              memory_order_relaxed);
    atomic_fetch_add_explicit(&dds_sum_ns, (uint64_t)d, memory_order_relaxed);
    atomic_fetch_add_explicit(&dds_n, 1, memory_order_relaxed);
}

static void dds_cost_reset(void)
{
    for (size_t i = 0; i < DDS_BINS; i++)
        atomic_store(&dds_hist[i], 0);
    atomic_store(&dds_sum_ns, 0);
    atomic_store(&dds_cpu_ns, 0);
    atomic_store(&dds_n, 0);
}

/* Upper edge (us) of the bin holding the p-th percentile. */
static double dds_cost_percentile(double p)
{
    uint64_t n = atomic_load(&dds_n), want = (uint64_t)(p / 100.0 * (double)n + 0.999999), seen = 0;
    for (size_t i = 0; i < DDS_BINS; i++) {
        seen += atomic_load(&dds_hist[i]);
        if (seen >= want && seen > 0)
            return (double)(i + 1);
    }
    return NAN;
}

static double now_s(void)
{
    return (double)fs_engine_now_ns() * 1e-9;
}

static double cpu_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static long rss_kb(void)
{
    FILE *f = fopen("/proc/self/statm", "r");
    long pages = 0, resident = 0;
    if (f) {
        if (fscanf(f, "%ld %ld", &pages, &resident) != 2)
            resident = 0;
        fclose(f);
    }
    return resident * (sysconf(_SC_PAGESIZE) / 1024);
}

static void sleep_s(double s)
{
    struct timespec ts = {(time_t)s, (long)((s - (double)(time_t)s) * 1e9)};
    while (nanosleep(&ts, &ts) == -1 && errno == EINTR) {
    }
}

static int add_machine(const fs_model *m)
{
    void *p = calloc(1, m->params_size);
    char err[256] = "";
    m->params_default(p);
    if (m->params_finalize(p, err, sizeof err) != 0) {
        fprintf(stderr, "bench: %s params: %s\n", m->name, err);
        free(p);
        return -1;
    }
    machines[n_machines++] = (machine){m, p};
    return 0;
}

static int pick_machines(const char *which)
{
    int any = !strcmp(which, "mixed");
    if (!strcmp(which, "toy"))
        return add_machine(&toy_model);
    if (any || !strcmp(which, "forwarder"))
        if (add_machine(&fs_forwarder_model) != 0)
            return -1;
    if (any || !strcmp(which, "shovel"))
        if (add_machine(&fs_shovel_model) != 0)
            return -1;
    if (n_machines == 0) {
        fprintf(stderr, "bench: machine set '%s' not available in this build\n", which);
        return -1;
    }
    return 0;
}

/* Wall cost of one model step, measured outside the engine (1 s of steps
 * from the initial state with the neutral command). */
static double step_cost_s(const machine *m)
{
    void *s = malloc(m->model->state_size), *c = malloc(m->model->command_size);
    m->model->state_init(m->params, s);
    m->model->command_neutral(m->params, c);
    unsigned n = 0;
    double t0 = now_s(), t;
    do {
        for (unsigned i = 0; i < 100; i++)
            m->model->step(m->params, s, c, 0.001);
        n += 100;
        t = now_s();
    } while (t - t0 < 0.5);
    free(s);
    free(c);
    return (t - t0) / n;
}

typedef struct totals {
    uint64_t steps, late, slips, pubs;
    double worst;
    size_t memory;
    /* Per machine (index into machines[]): the engine's smoothed in-engine
     * wall cost of one step (fs_instance_info.step_cost_s), summed, and how
     * many instances it is summed over. */
    double engine_cost_s[3];
    unsigned engine_cost_n[3];
} totals;

static totals sum(fs_engine *e, fs_instance_info *buf, size_t cap)
{
    totals t = {0};
    size_t n = fs_engine_list(e, buf, cap);
    if (n > cap)
        n = cap;
    for (size_t i = 0; i < n; i++) {
        t.steps += buf[i].step;
        t.late += buf[i].late_steps;
        t.slips += buf[i].slips;
        t.pubs += buf[i].publications;
        t.memory += buf[i].memory_bytes;
        if (buf[i].worst_lateness_s > t.worst)
            t.worst = buf[i].worst_lateness_s;
        for (unsigned k = 0; k < n_machines; k++) {
            if (buf[i].model == machines[k].model && buf[i].step_cost_s > 0) {
                t.engine_cost_s[k] += buf[i].step_cost_s;
                t.engine_cost_n[k]++;
            }
        }
    }
    return t;
}

typedef struct run_result {
    unsigned n;
    double late_frac, worst_s, cpu_frac, steps_per_s, pubs_per_s;
    uint64_t slips;
    double probe_late_frac, probe_worst_s; /* the host's own floor, same interval */
    uint64_t dds_writes, dds_ns,
        dds_cpu_ns; /* --dds: publications through the DDS listener, their cost */
    double seconds;
    unsigned workers;
    totals end; /* the counters at the end of the run (engine step costs) */
} run_result;

/* The platform floor: a bare thread with the workers' scheduling class that
 * only sleeps to 1 ms absolute deadlines, counting wake-ups more than 1 ms
 * late (the engine's definition of a late step). Whatever it sees, the host
 * imposes on any 1 kHz loop; the engine's own share is the difference. */
typedef struct probe {
    pthread_t thread;
    int rt;
    atomic_int stop;
    atomic_uint_least64_t wakes, late, worst_ns;
} probe;

static void *probe_main(void *arg)
{
    probe *p = arg;
    /* The workers' timer slack (worker.c): the floor is what the host
     * imposes on a thread that sleeps like them. */
    (void)prctl(PR_SET_TIMERSLACK, 1, 0, 0, 0);
    int64_t due = fs_engine_now_ns() + 1000000;
    while (!atomic_load(&p->stop)) {
        struct timespec ts = {due / 1000000000, due % 1000000000};
        clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL);
        int64_t late = fs_engine_now_ns() - due;
        atomic_fetch_add(&p->wakes, 1);
        if (late > 1000000)
            atomic_fetch_add(&p->late, 1);
        if (late > 0 && (uint64_t)late > atomic_load(&p->worst_ns))
            atomic_store(&p->worst_ns, (uint64_t)late);
        due += 1000000;
        if (fs_engine_now_ns() - due > 10000000)
            due = fs_engine_now_ns(); /* slip like the engine does */
    }
    return NULL;
}

static void probe_start(probe *p, int rt)
{
    memset(p, 0, sizeof *p);
    p->rt = rt;
    pthread_attr_t attr;
    pthread_attr_init(&attr);
    if (rt > 0) {
        /* one above the workers: it sees the host's interference, not theirs */
        struct sched_param sp = {.sched_priority = rt + 1};
        pthread_attr_setinheritsched(&attr, PTHREAD_EXPLICIT_SCHED);
        pthread_attr_setschedpolicy(&attr, SCHED_FIFO);
        pthread_attr_setschedparam(&attr, &sp);
    }
    pthread_create(&p->thread, &attr, probe_main, p);
    pthread_attr_destroy(&attr);
}

static void probe_stop(probe *p)
{
    atomic_store(&p->stop, 1);
    pthread_join(p->thread, NULL);
}

static fs_instance_id *ids;
static unsigned n_ids;

static double run_rtf = 1.0; /* --rtf */
static int run_paused;       /* --batch: instances created paused */

static int grow_to(fs_engine *e, unsigned n, double publish_hz)
{
    fs_instance_options o;
    fs_instance_options_default(&o);
    o.publish_hz = publish_hz;
    o.rtf = run_rtf;
    o.start_paused = run_paused;
    while (n_ids < n) {
        const machine *m = &machines[n_ids % n_machines];
        if (fs_engine_create_instance(e, m->model, m->params, &o, &ids[n_ids]) != FS_OK)
            return -1;
        n_ids++;
    }
    while (n_ids > n)
        fs_engine_destroy_instance(e, ids[--n_ids]);
    return 0;
}

static run_result measure(fs_engine *e, const bench_opts *o, fs_instance_info *buf, size_t cap)
{
    sleep_s(1.0); /* settle: new instances, placement estimates */
    PROFILE_FROM_HERE();
    dds_cost_reset();
    probe pr;
    probe_start(&pr, o->rt);
    totals a = sum(e, buf, cap);
    double c0 = cpu_s(), t0 = now_s();
    sleep_s(o->seconds);
    totals b = sum(e, buf, cap);
    double c1 = cpu_s(), t1 = now_s();
    probe_stop(&pr);
    run_result r = {0};
    r.dds_writes = atomic_load(&dds_n);
    r.dds_ns = atomic_load(&dds_sum_ns);
    r.dds_cpu_ns = atomic_load(&dds_cpu_ns);
    uint64_t wakes = atomic_load(&pr.wakes);
    r.probe_late_frac = wakes ? (double)atomic_load(&pr.late) / (double)wakes : 0;
    r.probe_worst_s = (double)atomic_load(&pr.worst_ns) * 1e-9;
    r.n = n_ids;
    uint64_t steps = b.steps - a.steps;
    r.late_frac = steps ? (double)(b.late - a.late) / (double)steps : 1.0;
    r.slips = b.slips - a.slips;
    r.worst_s = b.worst;
    r.cpu_frac = (c1 - c0 - 0.0) / (t1 - t0); /* includes the probe's tiny share */
    r.steps_per_s = (double)steps / (t1 - t0);
    r.pubs_per_s = (double)(b.pubs - a.pubs) / (t1 - t0);
    r.seconds = t1 - t0;
    r.workers = fs_engine_n_workers(e);
    r.end = b;
    return r;
}

static void print_run(const run_result *r)
{
    printf("  %5u instances: %9.0f steps/s (%.3f of 1 kHz x N), late %.4f %%, slips %llu, "
           "worst lateness %.2f ms (since start), pub %.0f/s, CPU %.2f cores | "
           "host floor: bare 1 kHz thread late %.4f %%, worst %.2f ms\n",
           r->n, r->steps_per_s, r->steps_per_s / (1000.0 * run_rtf * r->n), 100.0 * r->late_frac,
           (unsigned long long)r->slips, r->worst_s * 1e3, r->pubs_per_s, r->cpu_frac,
           100.0 * r->probe_late_frac, r->probe_worst_s * 1e3);
    /* What one instance-step costs the process (all threads' CPU over all
     * steps: model, engine, publication, listener, probe), and the step's
     * wall cost as the engine times it in place (cache as the worker leaves
     * it, clock read included) beside the same model stepped alone. */
    printf("  CPU per instance-step %.0f ns",
           r->steps_per_s > 0 ? r->cpu_frac * 1e9 / r->steps_per_s : 0.0);
    for (unsigned k = 0; k < n_machines; k++)
        if (r->end.engine_cost_n[k])
            printf("; %s step in the engine %.2f us (alone %.2f us)", machines[k].model->name,
                   r->end.engine_cost_s[k] / r->end.engine_cost_n[k] * 1e6, alone_cost_s[k] * 1e6);
    printf("\n");
    if (r->dds_writes)
        printf("  DDS state writes on the workers: %llu (%.0f/s), per write mean %.2f us, "
               "p50 <= %.0f us, p99 <= %.0f us, p99.9 <= %.0f us, max <= %.0f us (wall, 1 us "
               "bins); CPU per write %.2f us (the thread's own); %.2f %% of the workers' wall "
               "time, %.2f %% of one core's CPU\n",
               (unsigned long long)r->dds_writes, (double)r->dds_writes / r->seconds,
               (double)r->dds_ns / (double)r->dds_writes * 1e-3, dds_cost_percentile(50),
               dds_cost_percentile(99), dds_cost_percentile(99.9), dds_cost_percentile(100),
               (double)r->dds_cpu_ns / (double)r->dds_writes * 1e-3,
               100.0 * (double)r->dds_ns * 1e-9 / (r->seconds * r->workers),
               100.0 * (double)r->dds_cpu_ns * 1e-9 / r->seconds);
    fflush(stdout);
}

/* Held: no slips, the full step rate, and late steps under max_late — either
 * absolutely (strict) or beyond what the host imposes on a bare 1 kHz thread
 * in the same interval (--net). */
static int net_mode;
static int ok(const run_result *r, const bench_opts *o)
{
    double late = net_mode ? r->late_frac - r->probe_late_frac : r->late_frac;
    return late < o->max_late && r->slips == 0 && r->steps_per_s > 0.99 * 1000.0 * run_rtf * r->n;
}

static void idle_figures(const bench_opts *o)
{
    fs_engine_config c;
    fs_engine_config_default(&c);
    c.n_workers = o->workers;
    fs_engine *e = fs_engine_create(&c, NULL, 0);
    fs_engine_start(e);
    sleep_s(0.5);
    double c0 = cpu_s(), t0 = now_s();
    sleep_s(o->seconds);
    printf("idle CPU, no instances: %.4f %% of one core\n",
           100.0 * (cpu_s() - c0) / (now_s() - t0));
    fs_instance_options io;
    fs_instance_options_default(&io);
    io.start_paused = 1;
    for (unsigned i = 0; i < 100; i++) {
        fs_instance_id id;
        fs_engine_create_instance(e, machines[i % n_machines].model,
                                  machines[i % n_machines].params, &io, &id);
    }
    sleep_s(0.5);
    c0 = cpu_s();
    t0 = now_s();
    sleep_s(o->seconds);
    printf("idle CPU, 100 paused instances: %.4f %% of one core\n",
           100.0 * (cpu_s() - c0) / (now_s() - t0));
    fs_engine_destroy(e);
}

static atomic_uint_least64_t ls_step; /* last published step of the lock-step instance */
static fs_instance_id ls_id;
static void on_state_ls(void *user, const fs_state_record *rec)
{
    (void)user;
    if (rec->id == ls_id)
        atomic_store_explicit(&ls_step, rec->step, memory_order_release);
}

static int cmp_i64(const void *a, const void *b)
{
    int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return (x > y) - (x < y);
}

static void lockstep_figures(fs_engine *e, unsigned rounds)
{
    fs_listener l = {on_state_ls, NULL, NULL};
    int h = fs_engine_add_listener(e, &l);
    fs_instance_options io;
    fs_instance_options_default(&io);
    io.lockstep = 1;
    io.publish_hz = -1; /* only the end of each request */
    if (fs_engine_create_instance(e, machines[0].model, machines[0].params, &io, &ls_id) != FS_OK)
        return;
    int64_t *lat = calloc(rounds, sizeof *lat);
    for (unsigned k = 1; k <= rounds; k++) {
        int64_t t0 = fs_engine_now_ns();
        fs_engine_step(e, ls_id, 1);
        while (atomic_load_explicit(&ls_step, memory_order_acquire) < k) {
        }
        lat[k - 1] = fs_engine_now_ns() - t0;
    }
    qsort(lat, rounds, sizeof *lat, cmp_i64);
    printf("lock-step round trip (%s, step 1, until the listener has it), %u rounds: "
           "p50 %.1f us, p90 %.1f us, p99 %.1f us, max %.1f us\n",
           machines[0].model->name, rounds, lat[rounds / 2] * 1e-3, lat[rounds * 9 / 10] * 1e-3,
           lat[rounds * 99 / 100] * 1e-3, lat[rounds - 1] * 1e-3);
    free(lat);
    fs_engine_destroy_instance(e, ls_id);
    fs_engine_remove_listener(e, h);
}

static uint64_t worker_steps(fs_engine *e)
{
    uint64_t n = 0;
    for (unsigned i = 0; i < fs_engine_n_workers(e); i++) {
        fs_worker_info wi;
        fs_engine_worker_info(e, i, &wi);
        n += wi.steps;
    }
    return n;
}

/* --batch ROUNDS: every instance paused; each round asks each one for one
 * step while the workers are stopped, then starts them and waits until all
 * are done: a worker's first pass then serves every instance once, in its
 * stepping order, as at a shared deadline — but with no clock deciding
 * anything, so the instructions and cache traffic are the same on any
 * machine, loaded or not, and under callgrind (scripts/engine-instructions.sh).
 * Each step ends a batch and is therefore published. */
static void batch_figures(fs_engine *e, unsigned rounds)
{
    uint64_t s0 = worker_steps(e);
    PROFILE_FROM_HERE();
    double c0 = cpu_s(), t0 = now_s();
    for (unsigned r = 1; r <= rounds; r++) {
        fs_engine_stop(e);
        for (unsigned i = 0; i < n_ids; i++)
            fs_engine_step(e, ids[i], 1);
        fs_engine_start(e);
        while (worker_steps(e) - s0 < (uint64_t)r * n_ids)
            sleep_s(0.0002);
    }
    double c1 = cpu_s(), t1 = now_s();
    uint64_t steps = worker_steps(e) - s0;
    printf("batch: %u rounds of one step for each of %u instances: %llu steps in %.2f s, "
           "CPU per instance-step %.0f ns (all threads, the requesting one included; each "
           "step published)\n",
           rounds, n_ids, (unsigned long long)steps, t1 - t0,
           steps ? (c1 - c0) * 1e9 / (double)steps : 0.0);
}

int main(int argc, char **argv)
{
    bench_opts o = {.machines = "mixed",
                    .seconds = 3.0,
                    .publish_hz = 50.0,
                    .max_late = 0.001,
                    .record_hz = -1};
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--machines") && v)
            o.machines = argv[++i];
        else if (!strcmp(a, "--instances") && v)
            o.instances = (unsigned)atoi(argv[++i]);
        else if (!strcmp(a, "--workers") && v)
            o.workers = (unsigned)atoi(argv[++i]);
        else if (!strcmp(a, "--seconds") && v)
            o.seconds = atof(argv[++i]);
        else if (!strcmp(a, "--publish-hz") && v)
            o.publish_hz = atof(argv[++i]);
        else if (!strcmp(a, "--max-late") && v)
            o.max_late = atof(argv[++i]);
        else if (!strcmp(a, "--batch") && v)
            o.batch_rounds = (unsigned)atoi(argv[++i]);
        else if (!strcmp(a, "--pin"))
            o.pin = 1;
        else if (!strcmp(a, "--private-params"))
            o.private_params = 1;
        else if (!strcmp(a, "--ungrouped"))
            o.ungrouped = 1;
        else if (!strcmp(a, "--rtf") && v)
            run_rtf = atof(argv[++i]);
        else if (!strcmp(a, "--rt") && v)
            o.rt = atoi(argv[++i]);
        else if (!strcmp(a, "--lockstep") && v)
            o.lockstep_rounds = (unsigned)atoi(argv[++i]);
        else if (!strcmp(a, "--record") && v)
            o.record_hz = atof(argv[++i]);
        else if (!strcmp(a, "--net"))
            net_mode = 1;
        else if (!strcmp(a, "--search"))
            o.search = 1;
        else if (!strcmp(a, "--idle"))
            o.idle = 1;
        else if (!strcmp(a, "--dds"))
            o.dds = 1;
        else if (!strcmp(a, "--dds-reader"))
            o.dds = o.dds_reader = 1;
        else {
            fprintf(stderr,
                    "usage: %s [--machines toy|forwarder|shovel|mixed] [--instances N] "
                    "[--search] [--seconds S] [--workers W] [--publish-hz HZ] "
                    "[--max-late F] [--net] [--idle] [--rt PRIO] [--lockstep ROUNDS] "
                    "[--record HZ] [--dds] [--dds-reader] [--rtf F] [--batch ROUNDS] [--pin] "
                    "[--private-params] [--ungrouped]\n",
                    argv[0]);
            return 2;
        }
    }
    if (pick_machines(o.machines) != 0)
        return 2;
#ifdef FS_BENCH_DDS
    /* A private domain (loopback config: fs_dds_default_uri), claimed
     * before the fork so the reader shares it (dds_domain.h). */
    int domain = fs_dds_private_domain();
    pid_t reader = -1;
    if (o.dds_reader) {
        /* Forked before any thread exists: a station subscribed to every state. */
        reader = fork();
        if (reader == 0) {
            prctl(PR_SET_PDEATHSIG, SIGKILL);
            char e2[128];
            fs_dds_client *dc = fs_dds_client_create(domain, "bench-reader", true, e2, sizeof e2);
            if (!dc) {
                fprintf(stderr, "bench: reader: %s\n", e2);
                _exit(1);
            }
            for (;;)
                pause();
        }
    }
#else
    if (o.dds) {
        fprintf(stderr, "bench: --dds: this build has no DDS\n");
        return 2;
    }
#endif
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    printf("fieldsim-bench-engine: %ld cores, workers %u (0 = one per core), machines %s, "
           "dt 1 ms, rtf 1, publish %.0f Hz, run %.1f s per point, %s\n",
           cores, o.workers, o.machines, o.publish_hz, o.seconds,
           o.rt ? "SCHED_FIFO workers" : "normal scheduling");
    double mean_cost = 0;
    for (unsigned i = 0; i < n_machines; i++) {
        double c = step_cost_s(&machines[i]);
        alone_cost_s[i] = c;
        mean_cost += c / n_machines;
        printf("step cost %-10s %.2f us (measured alone)\n", machines[i].model->name, c * 1e6);
    }
    if (o.idle) {
        idle_figures(&o);
        return 0;
    }

    fs_engine_config c;
    fs_engine_config_default(&c);
    c.n_workers = o.workers;
    c.max_instances = 20000;
    c.rt_priority = o.rt;
    c.pin_workers = o.pin;
    c.private_params = o.private_params;
    c.ungrouped = o.ungrouped;
    char err[128] = "";
    fs_engine *e = fs_engine_create(&c, err, sizeof err);
    if (!e) {
        fprintf(stderr, "bench: %s\n", err);
        return 1;
    }
    fs_listener l = {on_state, NULL, NULL};
    fs_engine_add_listener(e, &l);
#ifdef FS_BENCH_DDS
    fs_dds_server *ds = NULL;
    if (o.dds) {
        fs_listener before = {on_state_before, NULL, NULL}, after = {on_state_after, NULL, NULL};
        fs_engine_add_listener(e, &before);
        fs_dds_server_config dc = {.domain = domain, .directory_period_s = 1.0};
        ds = fs_dds_server_create(e, &dc, err, sizeof err);
        if (!ds || fs_dds_server_start(ds, err, sizeof err) != 0) {
            fprintf(stderr, "bench: dds: %s\n", err);
            return 1;
        }
        fs_engine_add_listener(e, &after);
        printf("DDS server adapter on domain %d%s\n", domain,
               o.dds_reader ? ", a state subscriber in another process" : ", no remote reader");
    }
#endif
    ids = calloc(c.max_instances, sizeof *ids);
    size_t cap = c.max_instances;
    fs_instance_info *buf = calloc(cap, sizeof *buf);
    int rc = fs_engine_start(e);
    if (rc != FS_OK) {
        fprintf(stderr, "bench: start: %s\n", fs_engine_strerror(rc));
        return 1;
    }

    long rss0 = rss_kb();
    if (o.batch_rounds) {
        run_paused = 1;
        grow_to(e, o.instances ? o.instances : 100, o.publish_hz);
        batch_figures(e, o.batch_rounds);
    } else if (o.lockstep_rounds) {
        if (o.instances)
            grow_to(e, o.instances, o.publish_hz);
        sleep_s(0.5);
        lockstep_figures(e, o.lockstep_rounds);
    } else if (!o.search) {
        unsigned n = o.instances ? o.instances : 100;
        grow_to(e, n, o.publish_hz);
        long rss1 = rss_kb();
        fs_recorder *rec = NULL;
        uint32_t rec_id = 0;
        double rec_t0 = now_s();
        char rec_path[] = "/tmp/fieldsim-bench-record.mcap";
        if (o.record_hz >= 0) {
            rec = fs_recorder_create(e, NULL, err, sizeof err);
            if (!rec || fs_recorder_start(rec, ids, n_ids, rec_path, o.record_hz, &rec_id, NULL, 0,
                                          err, sizeof err) != 0) {
                fprintf(stderr, "bench: recording: %s\n", err);
                return 1;
            }
        }
        run_result r = measure(e, &o, buf, cap);
        print_run(&r);
        if (rec) {
            fs_recording_info ri;
            fs_recorder_stop(rec, rec_id, &ri);
            fs_recorder_stats rs;
            fs_recorder_get_stats(rec, &rs);
            double span = now_s() - rec_t0;
            printf("recording at %g Hz (%s): %llu messages, %.1f MB in %.1f s = %.1f MB per "
                   "instance-hour; writer thread %.3f s CPU = %.1f us per message; "
                   "%llu records dropped%s%s\n",
                   o.record_hz, o.record_hz == 0 ? "every step" : "states",
                   (unsigned long long)ri.messages, (double)ri.bytes / 1e6, span,
                   (double)ri.bytes / 1e6 * 3600.0 / (span * n_ids), rs.writer_cpu_s,
                   ri.messages ? rs.writer_cpu_s * 1e6 / (double)ri.messages : 0.0,
                   (unsigned long long)ri.dropped, ri.error[0] ? "; stopped: " : "", ri.error);
            fs_recorder_destroy(rec);
            remove(rec_path);
        }
        totals t = sum(e, buf, cap);
        printf("memory per instance: %.0f bytes allocated by the engine, %.0f bytes RSS growth\n",
               (double)t.memory / n_ids, 1024.0 * (double)(rss1 - rss0) / n_ids);
    } else {
        /* Ramp from a guess at 50 % of the cores, then bisect. */
        unsigned lo = 0, hi = 0;
        unsigned n = (unsigned)(0.5 * (double)fs_engine_n_workers(e) / (mean_cost * 1000.0));
        if (n < 10)
            n = 10;
        if (n > 1000)
            n = 1000;
        while (!hi) {
            grow_to(e, n, o.publish_hz);
            run_result r = measure(e, &o, buf, cap);
            print_run(&r);
            if (ok(&r, &o)) {
                lo = n;
                n = n + n / 4 + 1;
                if (n > c.max_instances)
                    break;
            } else {
                hi = n;
            }
        }
        while (hi && hi - lo > (lo / 50 > 1 ? lo / 50 : 1)) {
            unsigned mid = (lo + hi) / 2;
            grow_to(e, mid, o.publish_hz);
            /* Recent history only: restart counters by recreating nothing;
             * measure() works on deltas, worst lateness is since start. */
            run_result r = measure(e, &o, buf, cap);
            print_run(&r);
            if (ok(&r, &o))
                lo = mid;
            else
                hi = mid;
        }
        grow_to(e, lo, o.publish_hz);
        totals t = sum(e, buf, cap);
        printf("held at 1 kHz with < %.2f %% late%s and no slips: %u instances (%s)\n",
               100.0 * o.max_late, net_mode ? " beyond the host floor" : "", lo, o.machines);
        if (n_ids)
            printf("memory per instance: %.0f bytes allocated by the engine\n",
                   (double)t.memory / n_ids);
    }
    for (unsigned i = 0; i < fs_engine_n_workers(e); i++) {
        fs_worker_info wi;
        fs_engine_worker_info(e, i, &wi);
        printf("worker %u: %u instances, load %.2f, late %llu, slips %llu, worst %.2f ms\n", i,
               wi.n_instances, wi.load, (unsigned long long)wi.late_steps,
               (unsigned long long)wi.slips, wi.worst_lateness_s * 1e3);
    }
#ifdef FS_BENCH_DDS
    fs_dds_server_destroy(ds);
    if (reader > 0) {
        kill(reader, SIGKILL);
        waitpid(reader, NULL, 0);
    }
#endif
    fs_engine_destroy(e);
    free(buf);
    free(ids);
    return 0;
}
