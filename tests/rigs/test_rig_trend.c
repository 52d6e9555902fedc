/* test_rig_trend.c — the soak's memory-trend verdict (clients/rigkit/
 * rig_trend.h) against a hand computation and against series whose trend is
 * known by construction, and the /metrics sample parser (rig_metrics.h). */
#include "fs_test.h"

#include <math.h>
#include <stdlib.h>

#include "rig_metrics.h"
#include "rig_trend.h"

/* Three windows with medians (1, 1), (11, 3), (21, 4) by hand: the line
 * through them has slope sxy/sxx = 30/200 = 0.15, residuals -1/6, 1/3,
 * -1/6, so se = sqrt((1/6) / 1 / 200) = 0.0288675. The outliers (9, 100)
 * must not move the medians. */
static void test_hand_computed_three_windows(void **st)
{
    (void)st;
    const double t[] = {0, 1, 2, 10, 11, 12, 20, 21, 22};
    const double y[] = {5, 0, 1, 2, 9, 3, 4, 4, 100};
    rig_trend_fit f;
    assert_int_equal(rig_trend(t, y, 9, 3, &f), 0);
    assert_int_equal(f.windows, 3);
    assert_true(fabs(f.slope - 0.15) < 1e-12);
    assert_true(fabs(f.slope_se - sqrt(1.0 / 6.0 / 200.0)) < 1e-12);
}

/* A straight line is recovered exactly, with no scatter. */
static void test_line_is_exact(void **st)
{
    (void)st;
    enum { N = 1000 };
    static double t[N], y[N];
    for (int i = 0; i < N; i++) {
        t[i] = i;
        y[i] = 2.0 + 1e-3 * i;
    }
    rig_trend_fit f;
    assert_int_equal(rig_trend(t, y, N, rig_trend_windows(N), &f), 0);
    assert_int_equal(f.windows, 24);
    assert_true(fabs(f.slope - 1e-3) < 1e-12);
    assert_true(f.slope_se < 1e-12);
}

/* Two hours of one-second samples of a heap that steps up 1 MB while a
 * client is connected (37 s on, 23 s off) plus a small deterministic
 * jitter: flat, it must pass a 0.5 MB/h limit; with a 2 MB/h leak added it
 * must fail it. */
static void stepped_heap(double leak_mb_h, double *t, double *y, size_t n)
{
    unsigned s = 12345;
    for (size_t i = 0; i < n; i++) {
        s = s * 1103515245u + 12345u;
        t[i] = (double)i;
        y[i] = 8.0 + ((i % 60) < 37 ? 1.0 : 0.0) + 0.05 * ((double)((s >> 8) & 1023) / 1023.0) +
               leak_mb_h * (double)i / 3600.0;
    }
}

static void test_leak_detected_and_flat_passes(void **st)
{
    (void)st;
    enum { N = 7200 };
    static double t[N], y[N];
    const double limit = 0.5 / 3600.0; /* MB per second */
    rig_trend_fit f;
    stepped_heap(0, t, y, N);
    assert_int_equal(rig_trend(t, y, N, rig_trend_windows(N), &f), 0);
    assert_false(rig_trend_exceeds(&f, limit, 3));
    stepped_heap(2.0, t, y, N);
    assert_int_equal(rig_trend(t, y, N, rig_trend_windows(N), &f), 0);
    assert_true(rig_trend_exceeds(&f, limit, 3));
    assert_true(fabs(f.slope * 3600.0 - 2.0) < 0.5);
}

static void test_too_short_is_refused(void **st)
{
    (void)st;
    const double t[] = {0, 0, 0}, y[] = {1, 2, 3};
    rig_trend_fit f;
    assert_int_equal(rig_trend(t, y, 3, 4, &f), -1);
    assert_int_equal(rig_trend(t, y, 1, 4, &f), -1);
    assert_false(rig_trend_exceeds(&f, 0, 3)); /* no fit says nothing */
}

static void test_metric_parse(void **st)
{
    (void)st;
    const char *page = "# HELP fieldsim_heap_allocated_bytes Bytes.\n"
                       "# TYPE fieldsim_heap_allocated_bytes gauge\n"
                       "fieldsim_heap_allocated_bytes_total 1\n"
                       "fieldsim_heap_allocated_bytes{arena=\"0\"} 2\n"
                       "fieldsim_heap_allocated_bytes 7518768\n"
                       "process_open_fds 12\n";
    double v = 0;
    assert_int_equal(rig_metric_parse(page, "fieldsim_heap_allocated_bytes", &v), 0);
    assert_true(v == 7518768.0);
    assert_int_equal(rig_metric_parse(page, "process_open_fds", &v), 0);
    assert_true(v == 12.0);
    assert_int_equal(rig_metric_parse(page, "fieldsim_heap_free_bytes", &v), -1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hand_computed_three_windows),
        cmocka_unit_test(test_line_is_exact),
        cmocka_unit_test(test_leak_detected_and_flat_passes),
        cmocka_unit_test(test_too_short_is_refused),
        cmocka_unit_test(test_metric_parse),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
