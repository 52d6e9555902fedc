/* Shovel kinematics: docs/models.md S11 K1–K6 (FK, work-site frame, Jacobian against
 * the table and finite differences, IK round trip, thesis IK error). */
#include "shovel_test_util.h"

#include "shovel/shovel_kin.h"

static void check_fk(const double q[3], const double w0[3], const double w6[3])
{
    fs_shovel_params p;
    sh_params(&p);
    double p0[3], p6[3];
    fs_sh_fk(&p, q, p0);
    fs_sh_to_site(&p, p0, p6);
    for (int k = 0; k < 3; k++) {
        if (w0)
            assert_close_abs(p0[k], w0[k], 1e-4);
        assert_close_abs(p6[k], w6[k], 1e-4);
    }
}

static void test_k1(void **st)
{
    (void)st;
    double q[3] = {0, 0, 0}, w0[3] = {7.8429, 0, 4.4901}, w6[3] = {-1.1571, -5.9901, 0};
    check_fk(q, w0, w6);
}

static void test_k2(void **st)
{
    (void)st;
    double q[3] = {30 * DEG, 20 * DEG, 7}, w0[3] = {12.2238, 7.0574, 1.5824},
           w6[3] = {3.2238, -3.0824, 7.0574};
    check_fk(q, w0, w6);
}

static void test_k3(void **st)
{
    (void)st;
    double q[3] = {0, -34.4864 * DEG, 5.95688}, w6[3] = {0, 0, 0};
    check_fk(q, NULL, w6);
}

/* The other table rows of docs/models.md S2 as well. */
static void test_fk_table(void **st)
{
    (void)st;
    double qa[3] = {0, 45 * DEG, 5}, a0[3] = {12.6633, 0, 4.5645}, a6[3] = {3.6633, -6.0645, 0};
    check_fk(qa, a0, a6);
    double qb[3] = {90 * DEG, -25 * DEG, 6}, b0[3] = {0, 9.9541, -1.2408},
           b6[3] = {-9, -0.2592, 9.9541};
    check_fk(qb, b0, b6);
}

/* Rotation 0R5 is orthonormal and its x5/z5 agree with the planar meaning. */
static void test_rotation(void **st)
{
    (void)st;
    double q[3] = {0.3, -0.2, 5}, r[9];
    fs_sh_rot05(q, r);
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++) {
            double d = r[a] * r[b] + r[3 + a] * r[3 + b] + r[6 + a] * r[6 + b];
            assert_close_abs(d, a == b ? 1.0 : 0.0, 1e-14);
        }
    /* z5 elevation ψ = θ3 − 45° */
    assert_close_abs(asin(r[8]), q[1] - M_PI / 4, 1e-14);
}

static void fd_jacobian(const fs_shovel_params *p, const double q[3], double j[9])
{
    const double h = 1e-6;
    for (int c = 0; c < 3; c++) {
        double qp[3] = {q[0], q[1], q[2]}, qm[3] = {q[0], q[1], q[2]}, a[3], b[3];
        qp[c] += h;
        qm[c] -= h;
        fs_sh_fk(p, qp, a);
        fs_sh_fk(p, qm, b);
        for (int r = 0; r < 3; r++)
            j[3 * r + c] = (a[r] - b[r]) / (2 * h);
    }
}

static void test_k4(void **st)
{
    (void)st;
    fs_shovel_params p;
    sh_params(&p);
    double q[3] = {0, -25 * DEG, 6}, j[9], f[9];
    const double want[9] = {0, 5.5513, 0.3420, 9.9541, 0, 0, 0, 2.2908, -0.9397};
    fs_sh_jacobian(&p, q, j);
    fd_jacobian(&p, q, f);
    for (int i = 0; i < 9; i++) {
        assert_close_abs(j[i], want[i], 1e-4);
        assert_close_abs(j[i], f[i], 1e-6);
    }
    /* and at random poses against finite differences */
    unsigned s = 7;
    for (int n = 0; n < 100; n++) {
        double qr[3] = {2 * M_PI * sh_urand(&s), (-60 + 120 * sh_urand(&s)) * DEG,
                        1 + 7.5 * sh_urand(&s)};
        fs_sh_jacobian(&p, qr, j);
        fd_jacobian(&p, qr, f);
        for (int i = 0; i < 9; i++)
            assert_close_abs(j[i], f[i], 1e-6);
    }
}

static void test_k4_table_rows(void **st)
{
    (void)st;
    fs_shovel_params p;
    sh_params(&p);
    double q[3] = {30 * DEG, 20 * DEG, 7}, j[9];
    const double want[9] = {-7.0574, 2.3626, 0.7849, 12.2238, 1.3641, 0.4532, 0, 6.4515, -0.4226};
    fs_sh_jacobian(&p, q, j);
    for (int i = 0; i < 9; i++)
        assert_close_abs(j[i], want[i], 1e-4);
}

static void test_k5(void **st)
{
    (void)st;
    fs_shovel_params p;
    sh_params(&p);
    unsigned s = 12345;
    for (int n = 0; n < 1000; n++) {
        /* θ1 in (−π, π] so atan2 returns the same branch */
        double q[3] = {M_PI * (2 * sh_urand(&s) - 1), (-60 + 120 * sh_urand(&s)) * DEG,
                       1 + 7.5 * sh_urand(&s)};
        double p0[3], qi[3];
        fs_sh_fk(&p, q, p0);
        assert_int_equal(fs_sh_ik(&p, p0, qi), 0);
        for (int k = 0; k < 3; k++)
            assert_close_abs(qi[k], q[k], 1e-9);
    }
    /* no solution inside the L3 circle around the shipper shaft */
    double rho3 = p.L1 + p.L2 * sqrt(0.5), z3 = p.L2 * sqrt(0.5), q[3];
    double inside[3] = {rho3 + 0.1, 0, z3};
    assert_int_equal(fs_sh_ik(&p, inside, q), -1);
}

static void test_k6(void **st)
{
    (void)st;
    fs_shovel_params p;
    sh_params(&p);
    double q[3] = {0, 20 * DEG, 7}, p0[3];
    fs_sh_fk(&p, q, p0);
    double s3 = fs_sh_ik_thesis_s3(&p, p0);
    assert_close_abs(s3, -25.56, 0.005);
    assert_true(fabs(s3) > 1.0); /* not a sine: the printed IK is wrong */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_k1),
        cmocka_unit_test(test_k2),
        cmocka_unit_test(test_k3),
        cmocka_unit_test(test_fk_table),
        cmocka_unit_test(test_rotation),
        cmocka_unit_test(test_k4),
        cmocka_unit_test(test_k4_table_rows),
        cmocka_unit_test(test_k5),
        cmocka_unit_test(test_k6),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
