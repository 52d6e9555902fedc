/* Core linear algebra: rotations are orthonormal, Cholesky agrees with an
 * independent LU solve on random SPD systems, and rejects indefinite ones. */
#include "fs_test.h"
#include "core/linalg.h"

#include <stdlib.h>

static double urand(unsigned *s)
{
    *s = *s * 1103515245u + 12345u;
    return ((*s >> 8) & 0xffffff) / (double)0xffffff * 2.0 - 1.0;
}

static void test_rotations_orthonormal(void **st)
{
    (void)st;
    double r[9], rt[9];
    void (*fn[3])(double *, double) = {fs_rot_x, fs_rot_y, fs_rot_z};
    for (int k = 0; k < 3; k++) {
        fn[k](r, 0.7);
        fs_m3_tmul(rt, r, r);
        for (int i = 0; i < 9; i++)
            assert_close_abs(rt[i], (i % 4 == 0) ? 1.0 : 0.0, 1e-15);
    }
    /* Rz(a) rotates x toward y. */
    fs_rot_z(r, M_PI / 2);
    double x[3] = {1, 0, 0}, y[3];
    fs_m3_mulv(y, r, x);
    assert_close_abs(y[1], 1.0, 1e-15);
}

static void test_cholesky_matches_lu(void **st)
{
    (void)st;
    unsigned seed = 7;
    for (int n = 1; n <= 8; n++) {
        double a[64], m[64], b[8], x1[8], x2[8];
        for (int i = 0; i < n * n; i++)
            a[i] = urand(&seed);
        /* M = A Aᵀ + n I is SPD. */
        for (int i = 0; i < n; i++)
            for (int j = 0; j < n; j++) {
                double s = (i == j) ? n : 0.0;
                for (int k = 0; k < n; k++)
                    s += a[i * n + k] * a[j * n + k];
                m[i * n + j] = s;
            }
        for (int i = 0; i < n; i++)
            b[i] = urand(&seed);
        assert_int_equal(fs_cholesky_solve(n, m, b, x1), 0);
        assert_int_equal(fs_lu_solve(n, m, b, x2), 0);
        for (int i = 0; i < n; i++)
            assert_close_rel(x1[i], x2[i], 1e-12, 1e-12);
    }
}

static void test_cholesky_rejects_indefinite(void **st)
{
    (void)st;
    double m[4] = {1, 2, 2, 1}, b[2] = {1, 1}, x[2] = {42, 42};
    assert_int_equal(fs_cholesky_solve(2, m, b, x), -1);
    assert_true(x[0] == 42);
    double nan_m[1] = {NAN};
    assert_int_equal(fs_cholesky_solve(1, nan_m, b, x), -1);
}

static void test_parallel_axis(void **st)
{
    (void)st;
    /* A point mass m at distance d has I = m d^2 about the perpendicular axes. */
    double ic[9] = {0}, r[9], d[3] = {2, 0, 0};
    fs_inertia_shift(r, ic, 3.0, d);
    assert_close_abs(r[0], 0.0, 1e-15);
    assert_close_abs(r[4], 12.0, 1e-15);
    assert_close_abs(r[8], 12.0, 1e-15);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rotations_orthonormal),
        cmocka_unit_test(test_cholesky_matches_lu),
        cmocka_unit_test(test_cholesky_rejects_indefinite),
        cmocka_unit_test(test_parallel_axis),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
