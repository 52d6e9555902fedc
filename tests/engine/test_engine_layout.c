/* test_engine_layout.c — how a worker lays out and orders its instances:
 * grouped by machine and by shared params (then by id), each stepped exactly
 * once per request, the same order on every pass and after a destroy, the
 * arrival order when ungrouped; identical params shared in one copy that
 * outlives any one of its instances; results bit-identical with and without
 * grouping and sharing, and equal to stepping each model alone; workers
 * pinned one per CPU of the process's affinity set when asked. */
#define _GNU_SOURCE /* pthread_getaffinity_np */
#include <pthread.h>
#include <sched.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "engine_test_util.h"

/* Two machines the engine cannot tell apart except by descriptor: copies of
 * the toy whose step also logs which instance it stepped (the tag the test
 * put in the state's `sink`, which the toy leaves alone when work = 0). */
#define LOG_CAP 4096
static atomic_uint n_log;
static unsigned step_log[LOG_CAP];

static void logging_step(const void *p, void *s, const void *c, double dt)
{
    unsigned at = atomic_fetch_add(&n_log, 1);
    if (at < LOG_CAP)
        step_log[at] = (unsigned)((const toy_state *)s)->sink;
    toy_model.step(p, s, c, dt);
}

static fs_model machine_a, machine_b;

static void setup_machines(void)
{
    machine_a = toy_model;
    machine_a.name = "toy-a";
    machine_a.step = logging_step;
    machine_b = toy_model;
    machine_b.name = "toy-b";
    machine_b.step = logging_step;
}

/* The params of plan item i, built in zeroed memory as the catalog builds
 * them (padding bytes count in "byte-identical"). */
static toy_params plan_params[16];

static const toy_params *params_of(unsigned i, double k)
{
    toy_params *p = &plan_params[i];
    memset(p, 0, sizeof *p);
    toy_model.params_default(p);
    p->k = k;
    return p;
}

/* A paused instance whose state carries `tag` (and a position that differs
 * per tag, so a mix-up of states would show in the results). */
static fs_instance_id create_tagged(fs_engine *e, const fs_model *m, const toy_params *p,
                                    unsigned tag)
{
    toy_state s0;
    toy_model.state_init(p, &s0);
    s0.sink = (double)tag;
    s0.x = 0.01 * tag;
    fs_instance_options o;
    fs_instance_options_default(&o);
    o.start_paused = 1;
    o.publish_hz = -1; /* only the end of each step batch */
    o.initial_state = &s0;
    fs_instance_id id = 0;
    assert_int_equal(fs_engine_create_instance(e, m, p, &o, &id), FS_OK);
    return id;
}

static fs_engine *one_worker(int ungrouped, int private_params)
{
    fs_engine_config c;
    fs_engine_config_default(&c);
    c.n_workers = 1;
    c.max_instances = 64;
    c.ungrouped = ungrouped;
    c.private_params = private_params;
    fs_engine *e = fs_engine_create(&c, NULL, 0);
    assert_non_null(e);
    return e;
}

/* Request one step of each live instance while the worker is stopped, then
 * start it: its first pass sees every request and serves them in its list
 * order, one step each. Returns how many steps were logged. */
static unsigned one_round(fs_engine *e, const fs_instance_id *ids, const int *live, unsigned n)
{
    atomic_store(&n_log, 0);
    unsigned want = 0;
    for (unsigned i = 0; i < n; i++) {
        if (!live[i])
            continue;
        assert_int_equal(fs_engine_step(e, ids[i], 1), FS_OK);
        want++;
    }
    assert_int_equal(fs_engine_start(e), FS_OK);
    int ok;
    WAIT_UNTIL(atomic_load(&n_log) >= want, WAIT_S, ok);
    assert_true(ok);
    fs_engine_stop(e); /* joined: nothing steps any more */
    return atomic_load(&n_log);
}

/* The creation plan: machine and params of each instance, interleaved the
 * way a mixed fleet arrives. */
typedef struct plan_item {
    int machine; /* 0 = a, 1 = b */
    double k;    /* params: two variants per machine */
} plan_item;

static const plan_item plan[] = {
    {0, 100}, {1, 100}, {0, 50},  {1, 100}, {0, 100}, {1, 70},  {0, 50},
    {1, 70},  {0, 100}, {1, 100}, {0, 50},  {1, 70},  {1, 100},
};
#define N_PLAN (sizeof plan / sizeof plan[0])

static int key_after(const unsigned *x, const unsigned *y)
{
    for (int i = 0; i < 3; i++)
        if (x[i] != y[i])
            return x[i] > y[i];
    return 0;
}

/* The expected grouped order, computed here from the plan alone: by the
 * machine's first appearance, then the params variant's first appearance
 * (within that machine), then creation order. */
static void expected_grouped(const int *live, unsigned *order, unsigned *n_out)
{
    unsigned key[N_PLAN][3];
    for (unsigned i = 0; i < N_PLAN; i++) {
        unsigned mfirst = i, pfirst = i;
        for (unsigned j = 0; j < i; j++) {
            if (plan[j].machine == plan[i].machine && mfirst == i)
                mfirst = j;
            if (plan[j].machine == plan[i].machine && plan[j].k == plan[i].k && pfirst == i)
                pfirst = j;
        }
        key[i][0] = mfirst;
        key[i][1] = pfirst;
        key[i][2] = i;
    }
    unsigned n = 0;
    for (unsigned i = 0; i < N_PLAN; i++)
        if (live[i])
            order[n++] = i;
    for (unsigned a = 1; a < n; a++) { /* insertion sort, lexicographic on the keys */
        unsigned v = order[a], b = a;
        while (b > 0 && key_after(key[order[b - 1]], key[v])) {
            order[b] = order[b - 1];
            b--;
        }
        order[b] = v;
    }
    *n_out = n;
}

static void create_plan(fs_engine *e, fs_instance_id *ids)
{
    for (unsigned i = 0; i < N_PLAN; i++)
        ids[i] =
            create_tagged(e, plan[i].machine ? &machine_b : &machine_a, params_of(i, plan[i].k), i);
}

static void test_grouped_order_each_once_per_round(void **state)
{
    (void)state;
    setup_machines();
    fs_engine *e = one_worker(0, 0);
    fs_instance_id ids[N_PLAN];
    int live[N_PLAN];
    for (unsigned i = 0; i < N_PLAN; i++)
        live[i] = 1;
    create_plan(e, ids);
    unsigned want[N_PLAN], n_want;
    expected_grouped(live, want, &n_want);
    for (int round = 0; round < 3; round++) { /* the same order every pass */
        unsigned n = one_round(e, ids, live, N_PLAN);
        assert_int_equal(n, n_want);
        for (unsigned i = 0; i < n; i++)
            assert_int_equal(step_log[i], want[i]);
    }
    /* Destroying two keeps the others' order. */
    live[4] = live[5] = 0;
    assert_int_equal(fs_engine_destroy_instance(e, ids[4]), FS_OK);
    assert_int_equal(fs_engine_destroy_instance(e, ids[5]), FS_OK);
    expected_grouped(live, want, &n_want);
    unsigned n = one_round(e, ids, live, N_PLAN);
    assert_int_equal(n, n_want);
    for (unsigned i = 0; i < n; i++)
        assert_int_equal(step_log[i], want[i]);
    for (unsigned i = 0; i < N_PLAN; i++)
        if (live[i])
            assert_int_equal(info_of(e, ids[i]).step, 4);
    fs_engine_destroy(e);
}

static void test_ungrouped_is_arrival_order(void **state)
{
    (void)state;
    setup_machines();
    fs_engine *e = one_worker(1, 0);
    fs_instance_id ids[N_PLAN];
    int live[N_PLAN];
    for (unsigned i = 0; i < N_PLAN; i++)
        live[i] = 1;
    create_plan(e, ids);
    live[2] = 0;
    assert_int_equal(fs_engine_destroy_instance(e, ids[2]), FS_OK);
    unsigned n = one_round(e, ids, live, N_PLAN);
    assert_int_equal(n, N_PLAN - 1);
    unsigned k = 0;
    for (unsigned i = 0; i < N_PLAN; i++)
        if (live[i])
            assert_int_equal(step_log[k++], i);
    fs_engine_destroy(e);
}

/* Instances are independent: whatever the layout, each one's trajectory is
 * the one its model gives when stepped alone, bit for bit. */
static void run_layout(int ungrouped, int private_params, toy_obs *out)
{
    fs_engine *e = one_worker(ungrouped, private_params);
    fs_instance_id ids[N_PLAN];
    create_plan(e, ids);
    assert_int_equal(fs_engine_start(e), FS_OK);
    for (unsigned i = 0; i < N_PLAN; i++)
        assert_int_equal(fs_engine_step(e, ids[i], 500), FS_OK);
    for (unsigned i = 0; i < N_PLAN; i++)
        out[i] = obs_at_step(e, ids[i], 500, NULL);
    fs_engine_destroy(e);
}

static void test_results_identical_across_layouts(void **state)
{
    (void)state;
    setup_machines();
    toy_obs layouts[4][N_PLAN];
    for (int l = 0; l < 4; l++)
        run_layout(l & 1, l >> 1, layouts[l]);
    for (unsigned i = 0; i < N_PLAN; i++) {
        const toy_params *p = params_of(i, plan[i].k);
        toy_state s;
        toy_model.state_init(p, &s);
        s.sink = (double)i;
        s.x = 0.01 * i;
        toy_command c;
        toy_model.command_neutral(p, &c);
        for (int k = 0; k < 500; k++)
            toy_model.step(p, &s, &c, 0.001);
        toy_obs alone;
        toy_model.observe(p, &s, &alone);
        for (int l = 0; l < 4; l++) {
            assert_int_equal(layouts[l][i].steps, 500);
            assert_memory_equal(&layouts[l][i], &alone, sizeof alone);
        }
    }
}

/* Identical params are one copy: each instance still reads its own values,
 * the copy outlives the first of its sharers, and the memory the instances
 * report together is smaller than with private copies by the copies saved. */
static size_t total_memory(fs_engine *e)
{
    fs_instance_info list[N_PLAN];
    size_t n = fs_engine_list(e, list, N_PLAN), sum = 0;
    for (size_t i = 0; i < n && i < N_PLAN; i++)
        sum += list[i].memory_bytes;
    return sum;
}

static void test_identical_params_shared(void **state)
{
    (void)state;
    setup_machines();
    fs_engine *shared = one_worker(0, 0), *private = one_worker(0, 1);
    fs_instance_id ids[N_PLAN], pids[N_PLAN];
    create_plan(shared, ids);
    create_plan(private, pids);
    /* 13 instances, 4 distinct (machine, params): 9 copies saved. */
    assert_true(total_memory(shared) + 9 * sizeof(toy_params) <= total_memory(private));
    for (unsigned i = 0; i < N_PLAN; i++) {
        toy_params got;
        assert_int_equal(fs_engine_instance_setup(shared, ids[i], &got, sizeof got, NULL, 0),
                         FS_OK);
        assert_true(got.k == plan[i].k);
    }
    /* ids[0] is the first of the (a, k 100) sharers; the others step on. */
    assert_int_equal(fs_engine_destroy_instance(shared, ids[0]), FS_OK);
    assert_int_equal(fs_engine_start(shared), FS_OK);
    assert_int_equal(fs_engine_step(shared, ids[4], 10), FS_OK);
    toy_obs o = obs_at_step(shared, ids[4], 10, NULL);
    assert_int_equal(o.steps, 10);
    toy_params got;
    assert_int_equal(fs_engine_instance_setup(shared, ids[8], &got, sizeof got, NULL, 0), FS_OK);
    assert_true(got.k == 100);
    fs_engine_destroy(shared);
    fs_engine_destroy(private);
}

/* Pinning: worker i on the i-th CPU (wrapping) of the process's affinity
 * set, as the worker thread itself sees its affinity. */
typedef struct affinity_seen {
    pthread_mutex_t mu;
    fs_engine *e;
    int seen[2];
    cpu_set_t set[2];
} affinity_seen;

static void on_state_affinity(void *user, const fs_state_record *rec)
{
    affinity_seen *a = user;
    fs_instance_info info;
    if (fs_engine_instance_info(a->e, rec->id, &info) != FS_OK || info.worker > 1)
        return;
    cpu_set_t set;
    CPU_ZERO(&set);
    pthread_getaffinity_np(pthread_self(), sizeof set, &set);
    pthread_mutex_lock(&a->mu);
    a->set[info.worker] = set;
    a->seen[info.worker] = 1;
    pthread_mutex_unlock(&a->mu);
}

static void check_affinity(int pin)
{
    cpu_set_t process;
    assert_int_equal(sched_getaffinity(0, sizeof process, &process), 0);
    int cpus[CPU_SETSIZE], n_cpus = 0;
    for (int c = 0; c < CPU_SETSIZE; c++)
        if (CPU_ISSET(c, &process))
            cpus[n_cpus++] = c;
    fs_engine_config cfg;
    fs_engine_config_default(&cfg);
    cfg.n_workers = 2;
    cfg.pin_workers = pin;
    fs_engine *e = fs_engine_create(&cfg, NULL, 0);
    assert_non_null(e);
    affinity_seen a = {.mu = PTHREAD_MUTEX_INITIALIZER, .e = e};
    fs_listener l = {on_state_affinity, NULL, &a};
    assert_true(fs_engine_add_listener(e, &l) >= 0);
    const toy_params *p = params_of(0, 100);
    for (int i = 0; i < 4; i++) /* placement spreads them over both workers */
        assert_int_equal(fs_engine_create_instance(e, &toy_model, p, NULL, NULL), FS_OK);
    assert_int_equal(fs_engine_start(e), FS_OK);
    int ok;
    WAIT_UNTIL(
        (pthread_mutex_lock(&a.mu), ok = a.seen[0] && a.seen[1], pthread_mutex_unlock(&a.mu), ok),
        WAIT_S, ok);
    assert_true(ok);
    fs_engine_stop(e);
    for (unsigned w = 0; w < 2; w++) {
        fs_worker_info wi;
        assert_int_equal(fs_engine_worker_info(e, w, &wi), FS_OK);
        if (pin) {
            int want = cpus[w % (unsigned)n_cpus];
            assert_int_equal(wi.cpu, want);
            assert_int_equal(CPU_COUNT(&a.set[w]), 1);
            assert_true(CPU_ISSET(want, &a.set[w]));
        } else {
            assert_int_equal(wi.cpu, -1);
            assert_true(CPU_EQUAL(&a.set[w], &process));
        }
    }
    fs_engine_destroy(e);
}

static void test_pinned_workers(void **state)
{
    (void)state;
    check_affinity(1);
}

static void test_unpinned_workers_keep_the_process_set(void **state)
{
    (void)state;
    check_affinity(0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_grouped_order_each_once_per_round),
        cmocka_unit_test(test_ungrouped_is_arrival_order),
        cmocka_unit_test(test_results_identical_across_layouts),
        cmocka_unit_test(test_identical_params_shared),
        cmocka_unit_test(test_pinned_workers),
        cmocka_unit_test(test_unpinned_workers_keep_the_process_set),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
