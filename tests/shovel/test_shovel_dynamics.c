/* Shovel rigid body: docs/models.md S11 P2, D1–D5, inverse ∘ forward dynamics,
 * energy conservation, mass matrix by two methods, payload point mass. */
#include "shovel_test_util.h"

#include <string.h>

#include "core/chain.h"
#include "shovel/shovel_arm.h"
#include "core/integrate.h"
#include "core/linalg.h"
#include "shovel/shovel_body.h"
#include "shovel/shovel_kin.h"

static void test_p2_inertias(void **st)
{
    (void)st;
    double h[3], d[3], g[3], c[3];
    /* gantry (5.71): the thesis's edges a = 7.62 m and "c" = 5.08 m both lie
     * in the horizontal plane, so they are the x and y edges here */
    fs_sh_prism_inertia(154814, 7.62, 5.08, 1.0, g);
    assert_close_rel(g[2], 1082021, 1e-3, 1);
    fs_sh_prism_inertia(19976, 1.037, 0.4, 8.96, h);
    assert_close_rel(h[0], 133905.79, 1e-3, 1);
    assert_close_rel(h[1], 135429.57, 1e-3, 1);
    assert_close_rel(h[2], 2056.48, 1e-3, 1);
    fs_sh_prism_inertia(39498, 2.96, 3.72, 3.72, d);
    assert_close_rel(d[0], 91098.19, 1e-3, 1);
    assert_close_rel(d[1], 74393.17, 1e-3, 1);
    assert_close_rel(d[2], 74393.17, 1e-3, 1);
    fs_sh_handle_dipper_inertia(1, c);
    assert_close_rel(c[0], 216455.16, 1e-3, 1);
    assert_close_rel(c[1], 201273.92, 1e-3, 1);
    assert_close_rel(c[2], 76449.65, 1e-3, 1);
    fs_sh_handle_dipper_inertia(0, c); /* parallel axis added (recommended) */
    assert_close_rel(c[0], 233552.8, 1e-3, 1);
    assert_close_rel(c[1], 218371.6, 1e-3, 1);
}

static void test_d1_static(void **st)
{
    (void)st;
    fs_shovel_params p;
    sh_params_thesis_body(&p);
    double q[3] = {0, -25 * DEG, 6}, z[3] = {0, 0, 0}, tau[3];
    fs_sh_inverse_dynamics(&p, q, z, z, NULL, 0, tau);
    assert_close_abs(tau[0], 0.0, 1e-6);
    assert_close_rel(tau[1], 737202, 1e-3, 1);
    assert_close_rel(tau[2], -547695, 1e-3, 1);
    /* other poses of thesis Ch. 4, docs/models.md S4 */
    double q2[3] = {0, -34.486 * DEG, 5.9569}, q3[3] = {0, 20 * DEG, 7}, M[9], h[3];
    fs_sh_inverse_dynamics(&p, q2, z, z, NULL, 0, tau);
    assert_close_rel(tau[1], 462372, 1e-3, 1);
    assert_close_rel(tau[2], -573060, 1e-3, 1);
    fs_sh_dynamics(&p, q2, z, NULL, 0, h, M);
    assert_close_rel(M[0], 7.8793e6, 1e-3, 1);
    fs_sh_inverse_dynamics(&p, q3, z, z, NULL, 0, tau);
    assert_close_rel(tau[1], 1911419, 1e-3, 1);
    assert_close_rel(tau[2], -246321, 1e-3, 1);
    fs_sh_dynamics(&p, q3, z, NULL, 0, h, M);
    assert_close_rel(M[0], 1.08581e7, 1e-3, 1);
    assert_close_rel(M[4], 933690, 1e-3, 1);
}

static void test_d2_mass_matrix(void **st)
{
    (void)st;
    fs_shovel_params p;
    sh_params_thesis_body(&p);
    double q[3] = {0, -25 * DEG, 6}, z[3] = {0, 0, 0}, h[3], M[9], Mr[9];
    const double want[9] = {8.3786e6, 0, 0, 0, 740399, -15106.4, 0, -15106.4, 59474};
    fs_sh_dynamics(&p, q, z, NULL, 0, h, M);
    for (int i = 0; i < 9; i++)
        assert_close_abs(M[i], want[i], 1e-3 * fabs(want[i]) + 1e-6 * 8.3786e6);
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++)
            assert_close_abs(M[3 * a + b], M[3 * b + a], 1e-9 * M[0]);
    double L[9];
    assert_int_equal(fs_cholesky_factor(3, M, L), 0); /* positive definite */
    /* The moving CM is a per-call copy, so compare the two core methods on
     * the recommended (fixed-CM) chain, where params->chain is the truth. */
    fs_shovel_params r;
    sh_params(&r);
    fs_chain_mass_matrix(&r.chain, q, M);
    fs_chain_mass_matrix_rne(&r.chain, q, Mr);
    for (int i = 0; i < 9; i++)
        assert_close_abs(M[i], Mr[i], 1e-9 * M[0]);
}

static void test_d3_moving(void **st)
{
    (void)st;
    fs_shovel_params p;
    sh_params_thesis_body(&p);
    double q[3] = {0, -25 * DEG, 6}, qd[3] = {0.2, 0.1, 0.5}, qdd[3] = {0.1, 0.2, 0.3}, tau[3];
    fs_sh_inverse_dynamics(&p, q, qd, qdd, NULL, 0, tau);
    assert_close_rel(tau[0], 934008, 1e-3, 1);
    assert_close_rel(tau[1], 838762, 1e-3, 1);
    assert_close_rel(tau[2], -541923, 1e-3, 1);
}

static void test_d4_dig_load(void **st)
{
    (void)st;
    fs_shovel_params p;
    sh_params_thesis_body(&p);
    double q[3] = {0, -25 * DEG, 6}, z[3] = {0, 0, 0}, tau[3], tau0[3];
    double F5[2] = {-713775.16, 92089.9};
    fs_sh_inverse_dynamics(&p, q, z, z, F5, 0, tau);
    assert_close_abs(tau[0], 0.0, 1e-6);
    assert_close_rel(tau[1], 5043244, 1e-3, 1);
    assert_close_rel(tau[2], -639785, 1e-3, 1);
    fs_sh_inverse_dynamics(&p, q, z, z, NULL, 0, tau0);
    assert_close_rel(tau[1] - tau0[1], 4306042, 1e-3, 1);
    assert_close_rel(tau[2] - tau0[2], -92090, 1e-3, 1);
    /* independent check: the load part is −Jᵀ(0R5 F5) */
    double r[9], f0[3], f5[3] = {F5[0], 0, F5[1]}, j[9];
    fs_sh_rot05(q, r);
    fs_m3_mulv(f0, r, f5);
    fs_sh_jacobian(&p, q, j);
    for (int k = 0; k < 3; k++) {
        double want = -(j[k] * f0[0] + j[3 + k] * f0[1] + j[6 + k] * f0[2]);
        assert_close_abs(tau[k] - tau0[k], want, 1e-6 * 5e6);
    }
}

/* Forward dynamics q̈ = M⁻¹(τ − h) for RK4, gravity and load optional. */
typedef struct {
    const fs_shovel_params *p;
    double payload;
} fd_ctx;

static void fd_rhs(void *vc, double t, const double *y, double *yd)
{
    (void)t;
    fd_ctx *c = vc;
    double h[3], M[9], rhs[3];
    fs_sh_dynamics(c->p, y, y + 3, NULL, c->payload, h, M);
    for (int k = 0; k < 3; k++)
        rhs[k] = -h[k];
    assert_int_equal(fs_cholesky_solve(3, M, rhs, yd + 3), 0);
    for (int k = 0; k < 3; k++)
        yd[k] = y[3 + k];
}

static double energy_drift(fs_shovel_params *p, double T, double payload)
{
    fd_ctx c = {p, payload};
    double y[6] = {0.2, -0.3, 5.0, 0.05, 0.08, -0.3};
    double e0 = fs_sh_kinetic_energy(p, y, y + 3, payload), emax = 0;
    const double h = 1e-3;
    for (int n = 0; n < (int)(T / h + 0.5); n++) {
        fs_rk4_step(fd_rhs, &c, 6, n * h, h, y);
        double e = fs_sh_kinetic_energy(p, y, y + 3, payload);
        if (fabs(e - e0) / e0 > emax)
            emax = fabs(e - e0) / e0;
    }
    return emax;
}

static void test_d5_energy_fixed_cm(void **st)
{
    (void)st;
    fs_shovel_params p;
    fs_shovel_params_default(&p);
    p.g = 0.0;
    sh_finalize(&p);
    double drift = energy_drift(&p, 10.0, 0.0);
    assert_true(drift < 1e-6);
    /* with the payload point mass as well */
    drift = energy_drift(&p, 10.0, 10000.0);
    assert_true(drift < 1e-6);
}

/* Documents thesis Ch. 4, docs/models.md S4: the thesis-literal c4 = d4/2 does not conserve energy.
 */
static void test_d5_moving_cm_drifts(void **st)
{
    (void)st;
    fs_shovel_params p;
    fs_shovel_params_default(&p);
    p.g = 0.0;
    p.handle_cm = FS_SH_CM_MOVING;
    sh_finalize(&p);
    double drift = energy_drift(&p, 3.0, 0.0);
    assert_true(drift > 1e-3);
}

/* inverse(forward(τ)) = τ at random states, payload and dig load included;
 * forward uses the Jacobian-form mass matrix, inverse one RNE pass. */
static void test_inverse_forward_identity(void **st)
{
    (void)st;
    unsigned s = 99;
    for (int variant = 0; variant < 2; variant++) {
        fs_shovel_params p;
        if (variant)
            sh_params_thesis_body(&p);
        else
            sh_params(&p);
        for (int n = 0; n < 200; n++) {
            double q[3] = {2 * M_PI * sh_urand(&s), (-60 + 120 * sh_urand(&s)) * DEG,
                           1 + 7.5 * sh_urand(&s)};
            double qd[3] = {sh_urand(&s) - 0.5, sh_urand(&s) - 0.5, 2 * sh_urand(&s) - 1};
            double tau[3] = {2e6 * (sh_urand(&s) - 0.5), 4e6 * (sh_urand(&s) - 0.5),
                             1e6 * (sh_urand(&s) - 0.5)};
            double F5[2] = {-7e5 * sh_urand(&s), 1e5 * sh_urand(&s)}, pay = 1e4 * sh_urand(&s);
            double h[3], M[9], rhs[3], qdd[3], back[3];
            fs_sh_dynamics(&p, q, qd, F5, pay, h, M);
            for (int k = 0; k < 3; k++)
                rhs[k] = tau[k] - h[k];
            assert_int_equal(fs_cholesky_solve(3, M, rhs, qdd), 0);
            fs_sh_inverse_dynamics(&p, q, qd, qdd, F5, pay, back);
            for (int k = 0; k < 3; k++)
                assert_close_rel(back[k], tau[k], 1e-9, 1e5);
        }
    }
}

/* J̇q̇ of the bucket point against a finite difference of J along the motion. */
static void test_bucket_accel(void **st)
{
    (void)st;
    fs_shovel_params p;
    sh_params(&p);
    double q[3] = {0.4, -0.2, 6}, qd[3] = {0.3, 0.2, -0.5}, a[3], j1[9], j2[9];
    fs_sh_bucket_accel_vp(&p, q, qd, a);
    const double h = 1e-6;
    double qp[3], qm[3];
    for (int k = 0; k < 3; k++)
        qp[k] = q[k] + h * qd[k], qm[k] = q[k] - h * qd[k];
    fs_sh_jacobian(&p, qp, j1);
    fs_sh_jacobian(&p, qm, j2);
    for (int r = 0; r < 3; r++) {
        double w = 0;
        for (int c = 0; c < 3; c++)
            w += (j1[3 * r + c] - j2[3 * r + c]) / (2 * h) * qd[c];
        assert_close_abs(a[r], w, 1e-6);
    }
}

/* The folded 3-link chain the step uses equals the Table 2.1 chain (R,
 * fixed 45°, R, fixed, P): RNE with gravity and the bucket load, and M. */
static void test_folded_chain_equals_dh_chain(void **st)
{
    (void)st;
    fs_shovel_params p;
    sh_params(&p);
    assert_int_equal(p.chain.n_links, 5);
    assert_int_equal(p.chain_fold.n_links, 3);
    unsigned s = 5;
    fs_base_motion base = {.vd = {0, 0, 9.8}};
    for (int n = 0; n < 100; n++) {
        double q[3] = {2 * M_PI * sh_urand(&s), (-60 + 120 * sh_urand(&s)) * DEG,
                       1 + 7.5 * sh_urand(&s)};
        double qd[3] = {sh_urand(&s) - 0.5, sh_urand(&s) - 0.5, sh_urand(&s) - 0.5};
        double qdd[3] = {sh_urand(&s) - 0.5, sh_urand(&s) - 0.5, sh_urand(&s) - 0.5};
        fs_wrench e5[5], e3[3];
        memset(e5, 0, sizeof e5);
        memset(e3, 0, sizeof e3);
        e5[4].f[0] = e3[2].f[0] = -7e5 * sh_urand(&s);
        e5[4].f[2] = e3[2].f[2] = 1e5 * sh_urand(&s);
        double t5[3], t3[3], M5[9], M3[9];
        fs_chain_rne(&p.chain, q, qd, qdd, &base, e5, t5, NULL);
        fs_chain_rne(&p.chain_fold, q, qd, qdd, &base, e3, t3, NULL);
        fs_chain_mass_matrix(&p.chain, q, M5);
        fs_chain_mass_matrix(&p.chain_fold, q, M3);
        for (int k = 0; k < 3; k++)
            assert_close_rel(t3[k], t5[k], 1e-11, 1e3);
        for (int k = 0; k < 9; k++)
            assert_close_abs(M3[k], M5[k], 1e-11 * M5[0]);
        /* and the bucket frame sits where the closed-form FK puts it */
        double r5[5][9], p5[5][3], r3[3][9], p3[3][3], pk[3];
        fs_chain_forward(&p.chain, q, r5, p5);
        fs_chain_forward(&p.chain_fold, q, r3, p3);
        fs_sh_fk(&p, q, pk);
        for (int k = 0; k < 3; k++) {
            assert_close_abs(p5[4][k], pk[k], 1e-12);
            assert_close_abs(p3[2][k], pk[k], 1e-12);
        }
        for (int k = 0; k < 9; k++)
            assert_close_abs(r3[2][k], r5[4][k], 1e-14);
    }
}

/* The core's trigonometry cache (added for this model's step cost) must
 * never serve stale values: a link edited after finalize transforms as if
 * never cached. */
static void test_core_trig_cache(void **st)
{
    (void)st;
    fs_shovel_params p;
    sh_params(&p);
    fs_chain c = p.chain;
    double r1[9], p1[3], r2[9], p2[3];
    c.link[1].alpha = 0.3, c.link[1].theta = 0.2;
    fs_chain_link_transform(&c.link[1], 0.0, r1, p1);
    fs_link fresh = c.link[1];
    fresh.trig_cached = 0;
    fs_chain_link_transform(&fresh, 0.0, r2, p2);
    for (int k = 0; k < 9; k++)
        assert_true(r1[k] == r2[k]);
    for (int k = 0; k < 3; k++)
        assert_true(p1[k] == p2[k]);
    /* and the cached path equals the computed one bit for bit */
    fs_chain_link_transform(&p.chain.link[1], 0.0, r1, p1);
    fresh = p.chain.link[1];
    fresh.trig_cached = 0;
    fs_chain_link_transform(&fresh, 0.0, r2, p2);
    for (int k = 0; k < 9; k++)
        assert_true(r1[k] == r2[k]);
}

/* The closed-form body the step uses (shovel_arm.c) equals the generic
 * Newton–Euler on the folded chain, the reference: h and M over random
 * states, rates, bucket loads and payloads, for the recommended and the
 * thesis-literal (moving CM) bodies, to 1e-12 of each quantity's scale. */
static void test_closed_body_equals_chain(void **st)
{
    (void)st;
    unsigned s = 17;
    for (int variant = 0; variant < 2; variant++) {
        fs_shovel_params fast, ref;
        if (variant) {
            sh_params_thesis_body(&fast);
            sh_params_thesis_body(&ref);
        } else {
            sh_params(&fast);
            sh_params(&ref);
        }
        ref.body = FS_SH_BODY_CHAIN;
        assert_int_equal(fast.body, FS_SH_BODY_CLOSED);
        assert_true(fast.arm.valid);
        for (int n = 0; n < 1000; n++) {
            double q[3] = {2 * M_PI * sh_urand(&s), (-80 + 160 * sh_urand(&s)) * DEG,
                           0.5 + 8 * sh_urand(&s)};
            double qd[3] = {2 * sh_urand(&s) - 1, 2 * sh_urand(&s) - 1, 4 * sh_urand(&s) - 2};
            double F5[2] = {-7e5 * sh_urand(&s), 2e5 * (sh_urand(&s) - 0.5)};
            double pay = n % 3 == 0 ? 0.0 : 1e5 * sh_urand(&s);
            const double *f5 = n % 4 == 0 ? NULL : F5;
            double h1[3], M1[9], h2[3], M2[9];
            fs_sh_dynamics(&fast, q, qd, f5, pay, h1, M1);
            fs_sh_dynamics(&ref, q, qd, f5, pay, h2, M2);
            /* scales: the largest generalized force and inertia at this state */
            double hs = fmax(fmax(fabs(h2[0]), fabs(h2[1])), fabs(h2[2]));
            double ms = fmax(fmax(M2[0], M2[4]), M2[8]);
            for (int k = 0; k < 3; k++)
                assert_close_abs(h1[k], h2[k], 1e-12 * hs);
            for (int k = 0; k < 9; k++)
                assert_close_abs(M1[k], M2[k], 1e-12 * ms);
            /* and the gravity-only call the rest state uses */
            fs_sh_dynamics(&fast, q, (double[3]){0, 0, 0}, NULL, 0.0, h1, NULL);
            fs_sh_dynamics(&ref, q, (double[3]){0, 0, 0}, NULL, 0.0, h2, NULL);
            hs = fmax(fmax(fabs(h2[0]), fabs(h2[1])), fabs(h2[2]));
            for (int k = 0; k < 3; k++)
                assert_close_abs(h1[k], h2[k], 1e-12 * hs);
        }
    }
}

/* A chain without the planar structure (an off-diagonal inertia on the
 * saddle) is not taken by the closed form: it falls back to the chain. */
static void test_closed_body_falls_back(void **st)
{
    (void)st;
    fs_shovel_params p;
    sh_params(&p);
    p.chain_fold.link[1].inertia[1] = p.chain_fold.link[1].inertia[3] = 10.0;
    assert_int_equal(fs_sh_arm_build(&p), -1);
    assert_false(p.arm.valid);
    fs_shovel_params ref = p;
    ref.body = FS_SH_BODY_CHAIN;
    double q[3] = {0.3, 0.2, 5.0}, qd[3] = {0.1, -0.2, 0.3}, h1[3], h2[3], M1[9], M2[9];
    fs_sh_dynamics(&p, q, qd, NULL, 0.0, h1, M1);
    fs_sh_dynamics(&ref, q, qd, NULL, 0.0, h2, M2);
    for (int k = 0; k < 3; k++)
        assert_true(h1[k] == h2[k]);
    for (int k = 0; k < 9; k++)
        assert_true(M1[k] == M2[k]);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_p2_inertias),
        cmocka_unit_test(test_d1_static),
        cmocka_unit_test(test_d2_mass_matrix),
        cmocka_unit_test(test_d3_moving),
        cmocka_unit_test(test_d4_dig_load),
        cmocka_unit_test(test_d5_energy_fixed_cm),
        cmocka_unit_test(test_d5_moving_cm_drifts),
        cmocka_unit_test(test_inverse_forward_identity),
        cmocka_unit_test(test_bucket_accel),
        cmocka_unit_test(test_core_trig_cache),
        cmocka_unit_test(test_folded_chain_equals_dh_chain),
        cmocka_unit_test(test_closed_body_equals_chain),
        cmocka_unit_test(test_closed_body_falls_back),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
