/* test_late_counter.c — fieldsim_late_steps_total never decreases.
 *
 * A gateway-only fieldsimd sums the late steps of the servers alive now;
 * when one leaves the sum drops. gw_metrics_late_steps keeps what dropped.
 * Expected values computed by hand: servers A (10 late) and B (5) give 15;
 * both grow to 12 + 6 = 18; B leaves: the sum is 12 but the counter stays
 * 18; A grows to 20: 18 + 8 = 26; a new server C joins with 3: 29. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "gw_metrics.h"

static void late_steps_counter_is_monotonic(void **state)
{
    (void)state;
    gw_metrics m = {0};
    assert_int_equal(gw_metrics_late_steps(&m, 10 + 5), 15);
    assert_int_equal(gw_metrics_late_steps(&m, 12 + 6), 18);
    assert_int_equal(gw_metrics_late_steps(&m, 12), 18);
    assert_int_equal(gw_metrics_late_steps(&m, 20), 26);
    assert_int_equal(gw_metrics_late_steps(&m, 20 + 3), 29);
    assert_int_equal(gw_metrics_late_steps(&m, 0), 29); /* everyone left */
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(late_steps_counter_is_monotonic)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}
