/* test_engine_time.c — time control changes what the model's own state
 * shows: pause holds it, step N advances exactly N, reset returns to the
 * initial state, rtf 0 outruns wall-clock pacing, lock-step advances only on
 * request and falls back after its timeout or when its controller goes. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "engine_test_util.h"
#include "fs_test.h"

static fs_instance_id make(fs_engine *e, const fs_instance_options *o)
{
    toy_params p = toy_default_params();
    fs_instance_id id = 0;
    assert_int_equal(fs_engine_create_instance(e, &toy_model, &p, o, &id), FS_OK);
    assert_true(id > 0);
    return id;
}

static void test_pause_step_resume(void **st)
{
    (void)st;
    fs_engine *e = engine_with_workers(2);
    assert_non_null(e);
    fs_instance_options o;
    fs_instance_options_default(&o);
    o.publish_hz = 0; /* every step */
    fs_instance_id id = make(e, &o);
    assert_int_equal(fs_engine_start(e), FS_OK);
    int ok;
    WAIT_UNTIL(info_of(e, id).step >= 20, WAIT_S, ok);
    assert_true(ok);

    assert_int_equal(fs_engine_pause(e, id), FS_OK);
    WAIT_UNTIL(info_of(e, id).status == FS_STATUS_PAUSED, WAIT_S, ok);
    assert_true(ok);
    uint64_t s1 = info_of(e, id).step;
    sleep_ms(30);
    assert_int_equal(info_of(e, id).step, s1); /* paused: no step */
    fs_state_record rec;
    toy_obs ob = obs_at_step(e, id, s1, &rec);
    assert_int_equal(rec.step, s1);
    assert_int_equal((uint64_t)ob.steps, s1); /* the model's own count agrees */
    assert_close_rel(ob.t, (double)s1 * o.dt, 1e-9, 1e-300);

    assert_int_equal(fs_engine_step(e, id, 5), FS_OK);
    WAIT_UNTIL(info_of(e, id).step == s1 + 5 && info_of(e, id).status == FS_STATUS_PAUSED, WAIT_S,
               ok);
    assert_true(ok);
    sleep_ms(20);
    assert_int_equal(info_of(e, id).step, s1 + 5); /* exactly 5, then held */
    ob = obs_at_step(e, id, s1 + 5, &rec);
    assert_int_equal((uint64_t)ob.steps, s1 + 5);
    assert_int_equal(rec.step, s1 + 5);
    assert_close_rel(rec.sim_time, (double)(s1 + 5) * o.dt, 1e-12, 1e-300);

    assert_int_equal(fs_engine_resume(e, id), FS_OK);
    assert_int_equal(fs_engine_step(e, id, 1), FS_ESTATE); /* running: step N refused */
    WAIT_UNTIL(info_of(e, id).step > s1 + 5 + 20, WAIT_S, ok);
    assert_true(ok);
    assert_int_equal(fs_engine_step(e, 9999, 1), FS_ENOINST);
    assert_int_equal(fs_engine_pause(e, 9999), FS_ENOINST);
    fs_engine_destroy(e);
}

static void test_reset_returns_to_initial_state(void **st)
{
    (void)st;
    fs_engine *e = engine_with_workers(1);
    fs_instance_options o;
    fs_instance_options_default(&o);
    o.rtf = 0;
    fs_instance_id id = make(e, &o);
    toy_params p = toy_default_params();
    assert_int_equal(fs_engine_start(e), FS_OK);
    int ok;
    WAIT_UNTIL(info_of(e, id).step > 1000, WAIT_S, ok);
    assert_true(ok);
    assert_int_equal(fs_engine_pause(e, id), FS_OK);
    WAIT_UNTIL(info_of(e, id).status == FS_STATUS_PAUSED, WAIT_S, ok);
    assert_true(ok);
    assert_int_equal(fs_engine_reset(e, id), FS_OK);
    WAIT_UNTIL(info_of(e, id).step == 0, WAIT_S, ok);
    assert_true(ok);
    fs_state_record rec;
    WAIT_UNTIL(obs_of(e, id, &rec).steps == 0 && rec.step == 0, WAIT_S, ok);
    assert_true(ok);
    toy_obs ob = obs_of(e, id, &rec);
    assert_true(ob.t == 0.0);
    assert_true(ob.x == p.x0); /* the state as created, bit for bit */
    assert_true(ob.v == 0.0);
    /* The same 3 steps from the initial state give the same bits as a fresh
     * instance stepped 3 times. */
    assert_int_equal(fs_engine_step(e, id, 3), FS_OK);
    fs_instance_options o2;
    fs_instance_options_default(&o2);
    o2.start_paused = 1;
    o2.publish_hz = 0;
    fs_instance_id fresh = make(e, &o2);
    assert_int_equal(fs_engine_step(e, fresh, 3), FS_OK);
    WAIT_UNTIL(obs_of(e, id, NULL).steps == 3 && obs_of(e, fresh, NULL).steps == 3, WAIT_S, ok);
    assert_true(ok);
    toy_obs a = obs_of(e, id, NULL), b = obs_of(e, fresh, NULL);
    assert_true(a.x == b.x && a.v == b.v && a.t == b.t);
    fs_engine_destroy(e);
}

static void test_rtf_zero_outruns_wall_clock(void **st)
{
    (void)st;
    fs_engine *e = engine_with_workers(2);
    fs_instance_options paced, fast;
    fs_instance_options_default(&paced);
    fs_instance_options_default(&fast);
    fast.rtf = 0;
    fs_instance_id a = make(e, &paced), b = make(e, &fast);
    assert_int_equal(fs_engine_start(e), FS_OK);
    int ok;
    /* Wait on counts (not on wall time): by the time the fast one has done
     * 200 000 steps and the paced one 50, the paced one has done one per
     * elapsed millisecond. A brief starvation of either thread on a loaded
     * host cannot flip the comparison. */
    WAIT_UNTIL(info_of(e, b).step >= 200000 && info_of(e, a).step >= 50, WAIT_S, ok);
    assert_true(ok);
    fs_instance_info ib = info_of(e, b), ia = info_of(e, a);
    /* rtf 0 does far more steps in the same wall time than 1 kHz pacing. */
    assert_true(ib.step > 5 * ia.step);
    assert_close_rel(ib.sim_time, (double)ib.step * fast.dt, 1e-12, 1e-300);
    assert_close_rel(ia.rtf, 1.0, 0, 1e-300);
    /* Switch the paced one to as-fast-as-possible: it reaches a step count
     * that wall-clock pacing would need minutes for. */
    assert_int_equal(fs_engine_set_rtf(e, a, 0), FS_OK);
    WAIT_UNTIL(info_of(e, a).step > 200000, 60.0, ok);
    assert_true(ok);
    assert_int_equal(fs_engine_set_rtf(e, a, -1), FS_EINVAL);
    /* Factors whose pacing period would overflow or vanish are refused. */
    assert_int_equal(fs_engine_set_rtf(e, a, 1e-320), FS_EINVAL);
    assert_int_equal(fs_engine_set_rtf(e, a, FS_RTF_MIN / 2), FS_EINVAL);
    assert_int_equal(fs_engine_set_rtf(e, a, FS_RTF_MAX * 2), FS_EINVAL);
    assert_int_equal(fs_engine_set_rtf(e, a, NAN), FS_EINVAL);
    assert_int_equal(fs_engine_set_rtf(e, a, 2.5), FS_OK);
    assert_close_rel(info_of(e, a).rtf, 2.5, 0, 1e-300);
    fs_engine_destroy(e);
}

/* rtf 0 next to a paced instance on the same (single) worker: both advance —
 * the as-fast-as-possible one far faster, the paced one is not starved. */
static void test_rtf_zero_shares_a_worker(void **st)
{
    (void)st;
    fs_engine *e = engine_with_workers(1);
    fs_instance_options paced, fast;
    fs_instance_options_default(&paced);
    fs_instance_options_default(&fast);
    fast.rtf = 0;
    fs_instance_id b = make(e, &fast), a = make(e, &paced), c = make(e, &fast);
    assert_int_equal(fs_engine_start(e), FS_OK);
    int ok;
    WAIT_UNTIL(info_of(e, a).step >= 200, WAIT_S, ok);
    assert_true(ok); /* the paced one keeps its pace beside two greedy ones */
    fs_instance_info ia = info_of(e, a), ib = info_of(e, b), ic = info_of(e, c);
    assert_int_equal(ia.worker, ib.worker);
    assert_true(ib.step > 5 * ia.step);
    assert_true(ic.step > 5 * ia.step); /* the two greedy ones share */
    fs_engine_destroy(e);
}

static void test_lockstep_exact_steps_then_fallback_run(void **st)
{
    (void)st;
    fs_engine *e = engine_with_workers(2);
    fs_instance_options o;
    fs_instance_options_default(&o);
    o.lockstep = 1;
    o.lockstep_timeout_s = 3.0;
    o.lockstep_fallback = FS_LOCKSTEP_FALLBACK_RUN;
    fs_instance_id id = make(e, &o);
    assert_int_equal(fs_engine_start(e), FS_OK);
    sleep_ms(20);
    assert_int_equal(info_of(e, id).step, 0); /* no request, no step */
    assert_int_equal(info_of(e, id).status, FS_STATUS_LOCKSTEP);

    int ok;
    assert_int_equal(fs_engine_step(e, id, 3), FS_OK);
    WAIT_UNTIL(info_of(e, id).step == 3 && info_of(e, id).status == FS_STATUS_LOCKSTEP, WAIT_S, ok);
    assert_true(ok);
    assert_int_equal(fs_engine_step(e, id, 2), FS_OK);
    assert_int_equal(fs_engine_step(e, id, 2), FS_OK); /* requests accumulate */
    WAIT_UNTIL(info_of(e, id).step == 7 && info_of(e, id).status == FS_STATUS_LOCKSTEP, WAIT_S, ok);
    assert_true(ok);
    sleep_ms(20);
    fs_instance_info info = info_of(e, id);
    assert_int_equal(info.step, 7);
    assert_int_equal(info.lockstep_timeouts, 0);
    assert_true(info.lockstep);

    /* The controller goes silent: after the timeout the instance runs. */
    WAIT_UNTIL(info_of(e, id).status == FS_STATUS_RUNNING, WAIT_S, ok);
    assert_true(ok);
    info = info_of(e, id);
    assert_int_equal(info.lockstep_timeouts, 1);
    assert_false(info.lockstep);
    WAIT_UNTIL(info_of(e, id).step > 7 + 20, WAIT_S, ok);
    assert_true(ok);
    fs_engine_destroy(e);
}

static void test_lockstep_fallback_pause_and_controller_gone(void **st)
{
    (void)st;
    fs_engine *e = engine_with_workers(2);
    fs_instance_options o;
    fs_instance_options_default(&o);
    o.lockstep = 1;
    o.lockstep_timeout_s = 0.2;
    o.lockstep_fallback = FS_LOCKSTEP_FALLBACK_PAUSE;
    fs_instance_id quiet = make(e, &o);
    o.lockstep_timeout_s = 1000.0; /* only the controller's departure can end it */
    o.lockstep_fallback = FS_LOCKSTEP_FALLBACK_RUN;
    fs_instance_id held = make(e, &o);
    fs_client_id ctl = FS_CLIENT_ID(FS_TRANSPORT_LOCAL, 77);
    assert_int_equal(fs_engine_take_control(e, held, ctl, 0), FS_OK);
    assert_int_equal(fs_engine_start(e), FS_OK);

    int ok;
    WAIT_UNTIL(info_of(e, quiet).status == FS_STATUS_PAUSED, WAIT_S, ok);
    assert_true(ok);
    fs_instance_info info = info_of(e, quiet);
    assert_int_equal(info.lockstep_timeouts, 1);
    assert_int_equal(info.step, 0);
    assert_false(info.lockstep);
    assert_int_equal(fs_engine_step(e, quiet, 4), FS_OK); /* paused: step N still works */
    WAIT_UNTIL(info_of(e, quiet).step == 4, WAIT_S, ok);
    assert_true(ok);

    assert_int_equal(fs_engine_step(e, held, 2), FS_OK);
    WAIT_UNTIL(info_of(e, held).step == 2, WAIT_S, ok);
    assert_true(ok);
    assert_int_equal(fs_engine_client_gone(e, ctl, FS_HOLD_CLIENT_GONE), 1);
    WAIT_UNTIL(info_of(e, held).status == FS_STATUS_RUNNING, WAIT_S, ok);
    assert_true(ok);
    info = info_of(e, held);
    assert_int_equal(info.lease_holder, 0);
    assert_int_equal(info.lockstep_timeouts, 1);
    WAIT_UNTIL(info_of(e, held).step > 20, WAIT_S, ok);
    assert_true(ok);

    /* Lock-step switched on at run time, then off again. */
    assert_int_equal(fs_engine_set_lockstep(e, held, 1, 1000.0, FS_LOCKSTEP_FALLBACK_RUN), FS_OK);
    WAIT_UNTIL(info_of(e, held).status == FS_STATUS_LOCKSTEP, WAIT_S, ok);
    assert_true(ok);
    uint64_t s = info_of(e, held).step;
    sleep_ms(20);
    assert_int_equal(info_of(e, held).step, s);
    assert_int_equal(fs_engine_step(e, held, 10), FS_OK);
    WAIT_UNTIL(info_of(e, held).step == s + 10, WAIT_S, ok);
    assert_true(ok);
    assert_int_equal(fs_engine_set_lockstep(e, held, 0, 0, FS_LOCKSTEP_FALLBACK_RUN), FS_OK);
    WAIT_UNTIL(info_of(e, held).step > s + 30, WAIT_S, ok);
    assert_true(ok);
    fs_engine_destroy(e);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_pause_step_resume),
        cmocka_unit_test(test_reset_returns_to_initial_state),
        cmocka_unit_test(test_rtf_zero_outruns_wall_clock),
        cmocka_unit_test(test_rtf_zero_shares_a_worker),
        cmocka_unit_test(test_lockstep_exact_steps_then_fallback_run),
        cmocka_unit_test(test_lockstep_fallback_pause_and_controller_gone),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
