/* Newton–Euler over modified-DH chains, against analytic results and against
 * independent computations (Jacobian-form mass matrix, finite-difference
 * Jacobians, conservation of energy, statics of the whole chain). */
#include "fs_test.h"
#include "core/chain.h"
#include "core/integrate.h"
#include "core/linalg.h"

#include <string.h>

static const double g = 9.81;

static double urand(unsigned *s)
{
    *s = *s * 1103515245u + 12345u;
    return ((*s >> 8) & 0xffffff) / (double)0xffffff * 2.0 - 1.0;
}

static void test_pendulum_analytic(void **st)
{
    (void)st;
    fs_chain c = {.n_links = 1};
    c.link[0] = (fs_link){.type = FS_JOINT_REVOLUTE, .alpha = M_PI / 2, .mass = 2.0,
                          .com = {1.5, 0, 0}};
    c.link[0].inertia[8] = 0.25;
    assert_int_equal(fs_chain_finalize(&c), 1);
    fs_base_motion b = {.vd = {0, 0, g}};
    double q = 0.4, qd = 0.7, qdd = -1.3, tau;
    fs_chain_rne(&c, &q, &qd, &qdd, &b, NULL, &tau, NULL);
    double want = (0.25 + 2.0 * 1.5 * 1.5) * qdd + 2.0 * g * 1.5 * cos(q);
    assert_close_rel(tau, want, 1e-14, 1);
}

static void test_prismatic_vertical(void **st)
{
    (void)st;
    fs_chain c = {.n_links = 1};
    c.link[0] = (fs_link){.type = FS_JOINT_PRISMATIC, .mass = 5.0, .com = {0.1, 0.2, 0}};
    assert_int_equal(fs_chain_finalize(&c), 1);
    fs_base_motion b = {.vd = {0, 0, g}};
    double q = 0.3, qd = 1.0, qdd = 2.0, tau;
    fs_chain_rne(&c, &q, &qd, &qdd, &b, NULL, &tau, NULL);
    assert_close_rel(tau, 5.0 * (qdd + g), 1e-14, 1);
}

/* A random 6-link chain mixing revolute, prismatic and fixed joints with
 * general inertias. */
static void random_chain(fs_chain *c, unsigned *s)
{
    memset(c, 0, sizeof *c);
    c->n_links = 6;
    const fs_joint_type types[6] = {FS_JOINT_REVOLUTE, FS_JOINT_FIXED,     FS_JOINT_REVOLUTE,
                                    FS_JOINT_PRISMATIC, FS_JOINT_REVOLUTE, FS_JOINT_REVOLUTE};
    for (int i = 0; i < 6; i++) {
        fs_link *l = &c->link[i];
        l->type = types[i];
        l->alpha = M_PI * urand(s);
        l->a = urand(s);
        l->d = urand(s);
        l->theta = urand(s);
        l->mass = 1.0 + 10.0 * (urand(s) + 1.0);
        for (int k = 0; k < 3; k++)
            l->com[k] = urand(s);
        /* principal moments satisfying the triangle inequality, rotated */
        double p[3] = {2 + urand(s), 2 + urand(s), 2 + urand(s)}, r[9], rx[9], tmp[9], d[9] = {0};
        d[0] = p[1] + p[2], d[4] = p[0] + p[2], d[8] = p[0] + p[1];
        fs_rot_z(r, urand(s));
        fs_rot_x(rx, urand(s));
        fs_m3_mul(tmp, r, rx);
        double t2[9];
        fs_m3_mul(t2, tmp, d);
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++)
                l->inertia[3 * a + b] = t2[3 * a] * tmp[3 * b] + t2[3 * a + 1] * tmp[3 * b + 1] +
                                        t2[3 * a + 2] * tmp[3 * b + 2];
    }
    c->link[2].use_origin = 1;
    fs_v3_set(c->link[2].origin, 0.3, -0.2, 0.5);
    assert_int_equal(fs_chain_finalize(c), 5);
}

static void test_mass_matrix_two_ways(void **st)
{
    (void)st;
    unsigned s = 11;
    for (int trial = 0; trial < 20; trial++) {
        fs_chain c;
        random_chain(&c, &s);
        double q[5], m1[25], m2[25], x[5], b[5];
        for (int i = 0; i < 5; i++)
            q[i] = 2 * urand(&s);
        fs_chain_mass_matrix(&c, q, m1);
        fs_chain_mass_matrix_rne(&c, q, m2);
        for (int i = 0; i < 25; i++)
            assert_close_rel(m1[i], m2[i], 1e-11, 1.0);
        for (int i = 0; i < 5; i++)
            for (int j = 0; j < 5; j++)
                assert_true(m1[i * 5 + j] == m1[j * 5 + i]);
        for (int i = 0; i < 5; i++)
            b[i] = 1.0;
        assert_int_equal(fs_cholesky_solve(5, m1, b, x), 0);
    }
}

static void test_rne_linear_in_acceleration(void **st)
{
    (void)st;
    unsigned s = 5;
    fs_chain c;
    random_chain(&c, &s);
    fs_base_motion b = {.w = {0.1, -0.2, 0.3}, .wd = {0.4, 0.1, -0.3}, .vd = {0.5, 1.0, g}};
    double q[5], qd[5], qdd[5], z[5] = {0}, t1[5], t0[5], m[25];
    for (int i = 0; i < 5; i++) {
        q[i] = urand(&s);
        qd[i] = urand(&s);
        qdd[i] = urand(&s);
    }
    fs_chain_rne(&c, q, qd, qdd, &b, NULL, t1, NULL);
    fs_chain_rne(&c, q, qd, z, &b, NULL, t0, NULL);
    fs_chain_mass_matrix(&c, q, m); /* base rotation does not change M */
    for (int i = 0; i < 5; i++) {
        double mq = 0;
        for (int j = 0; j < 5; j++)
            mq += m[i * 5 + j] * qdd[j];
        assert_close_rel(t1[i] - t0[i], mq, 1e-10, 1.0);
    }
}

/* Tip point of the last link in frame 0. */
static void tip_point(const fs_chain *c, const double *q, const double p_local[3], double out[3])
{
    double r0[FS_CHAIN_MAX_LINKS][9], p0[FS_CHAIN_MAX_LINKS][3], t[3];
    fs_chain_forward(c, q, r0, p0);
    int k = c->n_links - 1;
    fs_m3_mulv(t, r0[k], p_local);
    fs_v3_add(out, p0[k], t);
}

static void test_external_force_is_jacobian_transpose(void **st)
{
    (void)st;
    unsigned s = 23;
    fs_chain c;
    random_chain(&c, &s);
    double q[5], z[5] = {0}, t_ext[5], t0[5];
    for (int i = 0; i < 5; i++)
        q[i] = urand(&s);
    fs_wrench ext[6];
    memset(ext, 0, sizeof ext);
    fs_v3_set(ext[5].p, 0.4, -0.3, 0.2);
    fs_v3_set(ext[5].f, 100, -50, 30); /* in frame of link 6 */
    fs_chain_rne(&c, q, z, z, NULL, ext, t_ext, NULL);
    fs_chain_rne(&c, q, z, z, NULL, NULL, t0, NULL);
    /* The force in frame 0. */
    double r0[FS_CHAIN_MAX_LINKS][9], p0[FS_CHAIN_MAX_LINKS][3], f0[3];
    fs_chain_forward(&c, q, r0, p0);
    fs_m3_mulv(f0, r0[5], ext[5].f);
    for (int j = 0; j < 5; j++) {
        double qp[5], qm[5], pp[3], pm[3], dp[3];
        memcpy(qp, q, sizeof q);
        memcpy(qm, q, sizeof q);
        qp[j] += 1e-6;
        qm[j] -= 1e-6;
        tip_point(&c, qp, ext[5].p, pp);
        tip_point(&c, qm, ext[5].p, pm);
        fs_v3_sub(dp, pp, pm);
        double jt_f = fs_v3_dot(dp, f0) / 2e-6;
        /* The joints need τ = −Jᵀ f less to hold a load pushing on the link. */
        assert_close_rel(t_ext[j] - t0[j], -jt_f, 1e-6, 1.0);
    }
}

static void test_base_wrench_carries_the_weight(void **st)
{
    (void)st;
    unsigned s = 3;
    fs_chain c;
    random_chain(&c, &s);
    double q[5], z[5] = {0}, tau[5], w[6], mtot = 0;
    for (int i = 0; i < 5; i++)
        q[i] = urand(&s);
    for (int i = 0; i < 6; i++)
        mtot += c.link[i].mass;
    fs_base_motion b = {.vd = {0, 0, g}};
    fs_chain_rne(&c, q, z, z, &b, NULL, tau, w);
    assert_close_abs(w[0], 0.0, 1e-9);
    assert_close_abs(w[1], 0.0, 1e-9);
    assert_close_rel(w[2], mtot * g, 1e-13, 1);
    /* Moment about the origin = (Σ m c) × (0,0,g): horizontal. */
    assert_close_abs(w[5], 0.0, 1e-9);
}

typedef struct {
    const fs_chain *c;
} fd_ctx;

static void free_motion(void *ctx, double t, const double *q, const double *qd, double *qdd)
{
    (void)t;
    const fs_chain *c = ((fd_ctx *)ctx)->c;
    double m[25], h[5], z[5] = {0}, rhs[5];
    fs_chain_mass_matrix(c, q, m);
    fs_chain_rne(c, q, qd, z, NULL, NULL, h, NULL);
    for (int i = 0; i < 5; i++)
        rhs[i] = -h[i];
    fs_cholesky_solve(5, m, rhs, qdd);
}

static void test_energy_conserved_free_motion(void **st)
{
    (void)st;
    unsigned s = 99;
    fs_chain c;
    random_chain(&c, &s);
    double q[5], qd[5];
    for (int i = 0; i < 5; i++) {
        q[i] = urand(&s);
        qd[i] = urand(&s);
    }
    fd_ctx ctx = {&c};
    double e0 = fs_chain_kinetic_energy(&c, q, qd), m[25], e0m = 0;
    fs_chain_mass_matrix(&c, q, m);
    for (int i = 0; i < 5; i++)
        for (int j = 0; j < 5; j++)
            e0m += 0.5 * qd[i] * m[i * 5 + j] * qd[j];
    assert_close_rel(e0, e0m, 1e-12, 0);
    for (int k = 0; k < 1000; k++)
        fs_rkn4_step(free_motion, &ctx, 5, k * 1e-3, 1e-3, q, qd);
    assert_close_rel(fs_chain_kinetic_energy(&c, q, qd), e0, 1e-8, 0);
}

static void test_finalize_rejects_bad_chains(void **st)
{
    (void)st;
    fs_chain c = {.n_links = 0};
    assert_int_equal(fs_chain_finalize(&c), -1);
    c.n_links = 1;
    c.link[0].mass = -1;
    assert_int_equal(fs_chain_finalize(&c), -1);
    c.link[0].mass = NAN;
    assert_int_equal(fs_chain_finalize(&c), -1);
    c.n_links = FS_CHAIN_MAX_LINKS + 1;
    assert_int_equal(fs_chain_finalize(&c), -1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_pendulum_analytic),
        cmocka_unit_test(test_prismatic_vertical),
        cmocka_unit_test(test_mass_matrix_two_ways),
        cmocka_unit_test(test_rne_linear_in_acceleration),
        cmocka_unit_test(test_external_force_is_jacobian_transpose),
        cmocka_unit_test(test_base_wrench_carries_the_weight),
        cmocka_unit_test(test_energy_conserved_free_motion),
        cmocka_unit_test(test_finalize_rejects_bad_chains),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
