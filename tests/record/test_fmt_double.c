/* test_fmt_double.c — the recorder's fast number text (fmt_double.h)
 * against the two things it promises: every finite double reads back
 * (strtod) bit for bit, and the text is printf's "%.17g" — the same
 * layout always, the same digits except in the last place near a half-way
 * point (where both texts read back to the same double; about 0.15 % of
 * values, bounded by the scaling error at 1.1 %). Over 3 million
 * doubles: random bit patterns (every exponent), log-uniform magnitudes
 * over the fast range, decimal fractions and integers, and the edges. */
#include <float.h>
#include <stdlib.h>
#include <string.h>

#include "fmt_double.h"
#include "fs_test.h"

static uint64_t rng = 0x9e3779b97f4a7c15ull;
static uint64_t next(void)
{
    rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
    return rng;
}

static unsigned long n_checked, n_last_digit;

/* The 17 significant digits of a "%.17g"-style text as an integer, and the
 * decimal exponent of its first digit. */
static uint64_t digits17(const char *t, int *k)
{
    uint64_t d = 0;
    int nd = 0, point = -1, lead = 1, pos = 0, first = 0;
    for (const char *p = t; *p && *p != 'e'; p++) {
        if (*p == '-')
            continue;
        if (*p == '.') {
            point = pos;
            continue;
        }
        if (lead && *p == '0') {
            pos++;
            continue;
        }
        if (lead)
            first = pos, lead = 0;
        if (nd < 17)
            d = 10 * d + (uint64_t)(*p - '0'), nd++;
        pos++;
    }
    for (; nd < 17; nd++)
        d *= 10;
    if (point < 0)
        point = pos;
    const char *e = strchr(t, 'e');
    *k = point - first - 1 + (e ? atoi(e + 1) : 0);
    return d;
}

static void check(double v)
{
    char got[FS_FMT_DOUBLE_MAX], want[40];
    int n = fs_fmt_double(v, got);
    assert_int_equal(n, (int)strlen(got));
    snprintf(want, sizeof want, "%.17g", v);
    char *end;
    double back = strtod(got, &end);
    if (*end || memcmp(&back, &v, sizeof v) != 0)
        fail_msg("%s (printf %s) reads back as %.17g", got, want, back);
    n_checked++;
    if (strcmp(got, want) == 0)
        return;
    /* Only the last digit of a tie-near value may differ (the two 17-digit
     * numbers are neighbours), in the same layout. */
    const char *eg = strchr(got, 'e'), *ew = strchr(want, 'e');
    if ((eg == NULL) != (ew == NULL))
        fail_msg("layout: %s vs printf %s", got, want);
    int kg, kw;
    uint64_t dg = digits17(got, &kg), dw = digits17(want, &kw);
    if (kg != kw || (dg > dw ? dg - dw : dw - dg) > 1)
        fail_msg("digits: %s vs printf %s", got, want);
    n_last_digit++;
}

static void test_edges(void **st)
{
    (void)st;
    const double v[] = {0.0,
                        -0.0,
                        1.0,
                        -1.0,
                        0.1,
                        0.5,
                        2.5,
                        1e16,
                        1e17,
                        1e-4,
                        1e-5,
                        9.999e-5,
                        123456.789,
                        1e-11,
                        9.9e-12,
                        1e44,
                        9.99e43,
                        1e300,
                        5e-324,
                        DBL_MAX,
                        DBL_MIN,
                        0.1 + 0.2,
                        1.0 / 3,
                        4.35,
                        100,
                        1e15 + 0.3,
                        99999999999999999.0,
                        0.30000000000000004,
                        -7.1e-3};
    for (size_t i = 0; i < sizeof v / sizeof v[0]; i++)
        check(v[i]);
    char t[FS_FMT_DOUBLE_MAX];
    fs_fmt_double(-0.0, t);
    assert_string_equal(t, "-0");
    fs_fmt_double(0.5, t);
    assert_string_equal(t, "0.5");
    fs_fmt_double(1e17, t);
    assert_string_equal(t, "1e+17");
    fs_fmt_double(1e-5, t);
    assert_string_equal(t, "1.0000000000000001e-05");
    fs_fmt_double(100, t);
    assert_string_equal(t, "100");
    char u[24];
    fs_fmt_u64(0, u);
    assert_string_equal(u, "0");
    fs_fmt_u64(18446744073709551615ull, u);
    assert_string_equal(u, "18446744073709551615");
}

static void test_random_bit_patterns(void **st)
{
    (void)st;
    for (int i = 0; i < 1000000; i++) {
        uint64_t bits = next();
        double v;
        memcpy(&v, &bits, sizeof v);
        if (isfinite(v))
            check(v);
    }
}

static void test_fast_range_and_decimals(void **st)
{
    (void)st;
    for (int i = 0; i < 1000000; i++) {
        double u = (double)(next() >> 11) / 9007199254740992.0; /* [0, 1) */
        double v = pow(10.0, -12.0 + 57.0 * u);
        check(i & 1 ? -v : v);
    }
    for (int i = 0; i < 1000000; i++) {
        long long k = (long long)(next() % 2000000001ull) - 1000000000;
        check((double)k / 1000.0);
        check((double)k);
    }
    /* The scaling error is under 0.0054 of the last digit, so only values
     * whose exact digits lie that close to a half-way point (at most 1.1 %)
     * may round to the other neighbour. */
    print_message("checked %lu, %lu with another last digit than printf\n", n_checked,
                  n_last_digit);
    assert_true(n_last_digit * 1000 < n_checked * 11);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_edges),
        cmocka_unit_test(test_random_bit_patterns),
        cmocka_unit_test(test_fast_range_and_decimals),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
