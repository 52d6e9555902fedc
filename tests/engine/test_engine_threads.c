/* test_engine_threads.c — what the engine does to its worker threads and
 * their bookkeeping: each worker thread sleeps with a timer slack of 1 ns (a
 * normal thread's default of 50 us would end every sleep up to that late)
 * while the caller's threads keep theirs — seen from the workers themselves:
 * a listener runs on the worker thread that published, so it can ask the
 * kernel about that thread; no two workers share a cache line, and control
 * threads' writes (kick, inbox) do not share one with a worker's per-step
 * counters; the fields of an instance that a paced step touches (listed by
 * hand from worker.c) lie on 5 cache lines, and the control words the worker
 * polls on none that the worker writes. */
#define _GNU_SOURCE
#include <setjmp.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>
#include <sys/prctl.h>

#include <cmocka.h>

#include "engine_internal.h"
#include "engine_test_util.h"

#define N_INST 8

/* Per instance (id % N_INST): the timer slack of the thread that published
 * its state, + 1 (0 = not seen yet). */
static atomic_long slack_seen[N_INST];

static void on_state_slack(void *user, const fs_state_record *rec)
{
    (void)user;
    long slack = prctl(PR_GET_TIMERSLACK, 0, 0, 0, 0);
    atomic_store(&slack_seen[rec->id % N_INST], slack + 1);
}

static void test_workers_sleep_with_1ns_timer_slack(void **st)
{
    (void)st;
    long caller_slack = prctl(PR_GET_TIMERSLACK, 0, 0, 0, 0);
    assert_true(caller_slack > 1); /* the kernel's default (50 us) here */
    fs_engine *e = engine_with_workers(2);
    assert_non_null(e);
    fs_listener l = {on_state_slack, NULL, NULL};
    assert_true(fs_engine_add_listener(e, &l) >= 0);
    fs_instance_options o;
    fs_instance_options_default(&o);
    o.publish_hz = 0; /* every step */
    toy_params p = toy_default_params();
    fs_instance_id ids[N_INST];
    for (unsigned i = 0; i < N_INST; i++)
        assert_int_equal(fs_engine_create_instance(e, &toy_model, &p, &o, &ids[i]), FS_OK);
    for (unsigned i = 0; i < N_INST; i++)
        atomic_store(&slack_seen[ids[i] % N_INST], 0);
    assert_int_equal(fs_engine_start(e), FS_OK);
    int ok;
    unsigned on_worker[2] = {0, 0};
    for (unsigned i = 0; i < N_INST; i++) {
        WAIT_UNTIL(atomic_load(&slack_seen[ids[i] % N_INST]) != 0, WAIT_S, ok);
        assert_true(ok);
        assert_int_equal(atomic_load(&slack_seen[ids[i] % N_INST]) - 1, 1);
        unsigned w = info_of(e, ids[i]).worker;
        assert_true(w < 2);
        on_worker[w]++;
    }
    /* Both workers were asked (placement spreads equal instances). */
    assert_true(on_worker[0] > 0);
    assert_true(on_worker[1] > 0);
    /* The caller's thread keeps its own slack. */
    assert_int_equal(prctl(PR_GET_TIMERSLACK, 0, 0, 0, 0), caller_slack);
    fs_engine_destroy(e);
}

static size_t line_of(size_t offset)
{
    return offset / FS_CACHE_LINE;
}

static void test_workers_do_not_share_cache_lines(void **st)
{
    (void)st;
    fs_engine *e = engine_with_workers(3);
    assert_non_null(e);
    for (unsigned i = 0; i < 3; i++)
        assert_int_equal((uintptr_t)&e->workers[i] % FS_CACHE_LINE, 0);
    assert_int_equal(sizeof(fs_worker) % FS_CACHE_LINE, 0);
    /* Read-mostly, written by control threads, written by the worker. */
    size_t setup = line_of(offsetof(fs_worker, stop));
    size_t control = line_of(offsetof(fs_worker, kick));
    size_t counters = line_of(offsetof(fs_worker, steps));
    assert_int_not_equal(setup, control);
    assert_int_not_equal(setup, counters);
    assert_int_not_equal(control, counters);
    assert_int_equal(line_of(offsetof(fs_worker, inbox_dirty)), control);
    assert_int_equal(line_of(offsetof(fs_worker, late)), counters);
    assert_int_equal(line_of(offsetof(fs_worker, epoch)), counters);
    fs_engine_destroy(e);
}

typedef struct field {
    size_t offset, size;
    int worker_writes; /* the worker writes it on a paced step */
} field;
#define FIELD(f, w)                                                                                \
    {                                                                                              \
        offsetof(fs_instance, f), sizeof(((fs_instance *)0)->f), w                                 \
    }

static void test_a_paced_step_touches_five_lines_of_its_instance(void **st)
{
    (void)st;
    /* What serve(), serve_mode(), serve_paced(), step_once(), note_cost()
     * and maybe_publish() read or write for a running instance stepped on
     * its deadline with no new request, command, tap or publication. */
    const field touched[] = {
        FIELD(model, 0),
        FIELD(params, 0),
        FIELD(state, 0),
        FIELD(dt, 0),
        FIELD(tap, 0),
        FIELD(mbox, 0),
        FIELD(st.step, 1),
        FIELD(st.cost_ns, 1),
        FIELD(st.status, 1),
        FIELD(run.ctl_seen, 0),
        FIELD(run.paused, 0),
        FIELD(run.lockstep, 0),
        FIELD(run.fresh, 0),
        FIELD(run.snap_pending, 0),
        FIELD(run.hold_pending, 0),
        FIELD(run.period_ns, 0),
        FIELD(run.pub_period_ns, 0),
        FIELD(run.pace_base_ns, 0),
        FIELD(run.pace_steps, 1),
        FIELD(run.next_pub_ns, 0),
        FIELD(run.step, 1),
        FIELD(run.cost_ns, 1),
        FIELD(run.served_pass, 0),
        FIELD(run.hold_done, 0),
        FIELD(run.rtf, 0),
        FIELD(run.tap, 0),
        FIELD(ctl.gen, 0),
        FIELD(ctl.hold_req, 0),
        FIELD(ctl.fault_req, 0),
        FIELD(ctl.fault_seen, 0),
    };
    const size_t n = sizeof touched / sizeof touched[0];
    size_t lines[64];
    size_t n_lines = 0;
    for (size_t i = 0; i < n; i++) {
        for (size_t l = line_of(touched[i].offset);
             l <= line_of(touched[i].offset + touched[i].size - 1); l++) {
            size_t k = 0;
            while (k < n_lines && lines[k] != l)
                k++;
            if (k == n_lines && n_lines < 64)
                lines[n_lines++] = l;
        }
    }
    assert_true(n_lines <= 5);
    /* Control threads write ctl; none of its polled words shares a line
     * with what the worker writes on every step. */
    size_t ctl_line = line_of(offsetof(fs_instance, ctl.gen));
    assert_int_equal(line_of(offsetof(fs_instance, ctl.fault_seen)), ctl_line);
    for (size_t i = 0; i < n; i++)
        if (touched[i].worker_writes)
            assert_int_not_equal(line_of(touched[i].offset), ctl_line);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_workers_sleep_with_1ns_timer_slack),
        cmocka_unit_test(test_workers_do_not_share_cache_lines),
        cmocka_unit_test(test_a_paced_step_touches_five_lines_of_its_instance),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
