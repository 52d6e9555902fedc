/* test_engine_threads.c — what the engine does to its worker threads and
 * their bookkeeping, seen from the workers themselves: each worker thread
 * sleeps with a timer slack of 1 ns (a normal thread's default of 50 us
 * would end every sleep up to that late) while the caller's threads keep
 * theirs. A listener runs on the worker thread that published, so it can
 * ask the kernel about that thread. */
#define _GNU_SOURCE
#include <setjmp.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>
#include <sys/prctl.h>

#include <cmocka.h>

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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_workers_sleep_with_1ns_timer_slack),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
