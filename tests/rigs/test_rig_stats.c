/* test_rig_stats.c — nearest-rank percentiles (clients/rigkit/rig_stats.h)
 * against a second, independent computation (counting, no sorting), and the
 * /proc sampler against getrusage() and a known allocation. */
#include "fs_test.h"

#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <unistd.h>

#include "rig_proc.h"
#include "rig_stats.h"

/* The definition itself: the smallest sample x with #{v <= x} >= p/100 * n. */
static double by_counting(const double *v, size_t n, double p)
{
    double best = INFINITY;
    for (size_t i = 0; i < n; i++) {
        size_t le = 0;
        for (size_t j = 0; j < n; j++)
            le += v[j] <= v[i];
        if ((double)le * 100.0 >= p * (double)n - 1e-9 && v[i] < best)
            best = v[i];
    }
    return best;
}

static void test_percentiles_match_definition(void **st)
{
    (void)st;
    srand(12345);
    static const size_t sizes[] = {1, 2, 3, 10, 101, 1000};
    static const double ps[] = {0, 1, 50, 90, 99, 99.9, 100};
    for (size_t k = 0; k < sizeof sizes / sizeof sizes[0]; k++) {
        size_t n = sizes[k];
        double *raw = malloc(n * sizeof *raw);
        rig_samples s = {0};
        for (size_t i = 0; i < n; i++) {
            raw[i] = (double)(rand() % 500) * 1e-4; /* ties on purpose */
            assert_int_equal(rig_samples_add(&s, raw[i]), 0);
        }
        for (size_t j = 0; j < sizeof ps / sizeof ps[0]; j++) {
            double want = ps[j] == 0 ? by_counting(raw, n, 1e-12) : by_counting(raw, n, ps[j]);
            assert_close_abs(rig_percentile(&s, ps[j]), want, 0);
        }
        rig_summary sum;
        rig_summarize(&s, &sum);
        double mean = 0;
        for (size_t i = 0; i < n; i++)
            mean += raw[i] / (double)n;
        assert_close_rel(sum.mean, mean, 1e-12, 1e-12);
        assert_close_abs(sum.max, by_counting(raw, n, 100), 0);
        rig_samples_free(&s);
        free(raw);
    }
    rig_samples empty = {0};
    assert_true(isnan(rig_percentile(&empty, 50)));
}

/* CPU time from /proc agrees with getrusage() to a few clock ticks, and RSS
 * grows by about what we touch. */
static void test_proc_sampler(void **st)
{
    (void)st;
    rig_proc_sample a, b;
    assert_int_equal(rig_proc_read(getpid(), &a), 0);
    volatile double x = 0;
    for (long i = 0; i < 30000000; i++)
        x += (double)i * 1e-9;
    const size_t mb = 64;
    char *big = malloc(mb << 20);
    memset(big, 1, mb << 20);
    assert_int_equal(rig_proc_read(getpid(), &b), 0);
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    double cpu = (double)ru.ru_utime.tv_sec + 1e-6 * (double)ru.ru_utime.tv_usec +
                 (double)ru.ru_stime.tv_sec + 1e-6 * (double)ru.ru_stime.tv_usec;
    double tick = 1.0 / (double)sysconf(_SC_CLK_TCK);
    assert_close_abs(b.cpu, cpu, 3 * tick + 0.01);
    assert_true(b.rss >= a.rss + (uint64_t)(mb - 8) * (1u << 20));
    assert_true(b.threads >= 1);
    free(big);
    (void)x;
    /* A pid that does not exist reads as gone. */
    assert_int_equal(rig_proc_read(0x3ffffff0, &a), -1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_percentiles_match_definition),
        cmocka_unit_test(test_proc_sampler),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
