/* test_engine_overload.c — more work than the CPU can do: the worker slips
 * and counts late steps instead of blocking; every instance still advances;
 * control requests, destroy and shutdown still work. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "engine_test_util.h"
#include "fs_test.h"

static void test_overload_slips_and_counts(void **st)
{
    (void)st;
    enum { N = 40 };
    fs_engine_config c;
    fs_engine_config_default(&c);
    c.n_workers = 1;
    c.max_instances = 64;
    c.max_backlog = 5;
    fs_engine *e = fs_engine_create(&c, NULL, 0);
    assert_non_null(e);
    toy_params p = toy_default_params();
    p.work = 50000; /* tens of µs per step: 40 instances at 1 kHz need several cores */
    fs_instance_id ids[N];
    for (unsigned i = 0; i < N; i++)
        assert_int_equal(fs_engine_create_instance(e, &toy_model, &p, NULL, &ids[i]), FS_OK);
    assert_int_equal(fs_engine_start(e), FS_OK);
    int ok;
    fs_worker_info wi;
    WAIT_UNTIL(fs_engine_worker_info(e, 0, &wi) == FS_OK && wi.slips > 0 && wi.late_steps > 0,
               WAIT_S, ok);
    assert_true(ok);
    /* Every instance advances (nobody is starved) and reports its lateness. */
    for (unsigned i = 0; i < N; i++) {
        WAIT_UNTIL(info_of(e, ids[i]).step > 0, WAIT_S, ok);
        assert_true(ok);
    }
    uint64_t late = 0, slips = 0;
    for (unsigned i = 0; i < N; i++) {
        fs_instance_info info = info_of(e, ids[i]);
        late += info.late_steps;
        slips += info.slips;
        assert_close_rel(info.sim_time, (double)info.step * info.dt, 1e-12, 1e-300);
    }
    assert_true(late > 0);
    assert_true(slips > 0);
    /* Control still gets through. */
    assert_int_equal(fs_engine_pause(e, ids[0]), FS_OK);
    WAIT_UNTIL(info_of(e, ids[0]).status == FS_STATUS_PAUSED, WAIT_S, ok);
    assert_true(ok);
    for (unsigned i = 0; i < N; i += 4)
        assert_int_equal(fs_engine_destroy_instance(e, ids[i]), FS_OK);
    fs_engine_stop(e); /* returns: the worker never blocks */
    fs_engine_destroy(e);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_overload_slips_and_counts),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
