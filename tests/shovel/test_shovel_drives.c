/* Shovel drives: docs/models.md S11 P1, A1–A4, C1–C5 (motor constants, state
 * matrices, MLE back-calculation, open-loop steps, ARX poles, controller
 * design and closed-loop responses), plus the default-set choice. */
#include "shovel_test_util.h"

#include "shovel/shovel_arx.h"
#include "shovel/shovel_ctrl.h"
#include "shovel/shovel_motor.h"

/* A printed value matches when within 0.5 % or half a unit of its last digit. */
#define assert_printed(got, want, decimals)                                                        \
    assert_close_abs(got, want, fmax(0.005 * fabs(want), 0.5 * pow(10.0, -(decimals))) * (1 + 1e-9))

/* The printed coefficient tables (a22, a23, a32, a33, b3) and Td gains d:
 * analytical (9.13), (9.25), (9.33) and empirical (7.30)–(7.53); the
 * empirical d is 1/Ia (thesis Table 7.1, docs/models.md S5, erratum 12). */
static const double COEF_A[3][5] = {{9.35, 0.098, 27.44, 41.67, 101.63},
                                    {1.49, 0.025, 341.27, 27.78, 99.2},
                                    {12.99, 0.22, 68.55, 32.26, 100.81}};
static const double D_A[3] = {0.0413, 0.0041, 0.038};
static const double D_E[3] = {0.237, 0.0256, 0.0804};

static void test_p1_phdata(void **st)
{
    (void)st;
    const double Ra[3] = {0.41, 0.28, 0.32}, kt[3] = {2.383, 6.103, 5.726},
                 k2[3] = {0.27, 3.44, 0.68}, Im[3] = {24.22, 241.34, 26.0},
                 be[3] = {1.57, 74.98, 12.17}, b[3] = {226.31, 363.17, 337.12},
                 t1[3] = {0.024, 0.036, 0.031}, t2[3] = {0.107, 0.665, 0.077},
                 r[3] = {0.002615, 0.020892, 0.023724};
    for (int j = 0; j < 3; j++) {
        fs_sh_phdata_result o;
        fs_sh_motor_from_phdata(j, &o);
        assert_printed(o.Ra, Ra[j], 2);
        assert_printed(o.kt, kt[j], 3);
        assert_printed(o.k2, k2[j], 2);
        assert_printed(o.Im, Im[j], 2);
        assert_printed(o.be, be[j], 2);
        assert_printed(o.b, b[j], 2);
        assert_printed(o.tau1, t1[j], 3);
        assert_printed(o.tau2, t2[j], 3);
        assert_printed(o.r, r[j], 6);
    }
}

static void test_a1_state_matrices(void **st)
{
    (void)st;
    fs_sh_motor m[3];
    fs_sh_motor_load_set(m, FS_SH_MOTORS_ANALYTICAL);
    const int dec[5] = {2, 3, 2, 2, 2};
    for (int j = 0; j < 3; j++) {
        fs_sh_motor_derive(&m[j], 0);
        double c[5];
        fs_sh_motor_coef(&m[j], c);
        for (int k = 0; k < 5; k++)
            assert_printed(c[k], COEF_A[j][k], dec[k]);
        /* d = 1/J with J = b τ2 (rounded τ2): within 1 % of the [D] 1/Im */
        const double im[3] = {24.22, 241.34, 26.0};
        assert_close_rel(m[j].d, 1.0 / im[j], 1e-2, 1e-9);
    }
}

static void test_a2_mle(void **st)
{
    (void)st;
    const double J[3] = {24.22, 241.34, 26.0};
    const double want[3][6] = {{0.07, 0.0319, 2.6242, 2.725, 346, 160.73},
                               {0.2773, 0.2454, 0.36, 4.6997, 870.32, 75.829},
                               {0.083, 0.025, 1.2925, 0.984, 313.25, 70.577}};
    for (int j = 0; j < 3; j++) {
        fs_sh_mle_result o;
        fs_sh_motor_from_mle(fs_sh_mle_coef[j], J[j], &o);
        double got[6] = {o.tau2, o.tau1, o.Ra, o.k2, o.b, o.kt};
        /* decimals printed in Table 7.1 */
        const int dec[3][6] = {{2, 4, 4, 3, 0, 2}, {4, 4, 2, 4, 2, 3}, {3, 3, 4, 3, 2, 3}};
        for (int k = 0; k < 6; k++) {
            if (k == 2) {
                /* The thesis computes Ra from its rounded τ1 (crowd: 0.025). */
                assert_printed(1.0 / (want[j][1] * fs_sh_mle_coef[j][4]), want[j][2], dec[j][2]);
                assert_close_rel(got[2], want[j][2], 2e-2, 1e-9);
                continue;
            }
            assert_printed(got[k], want[j][k], dec[j][k]);
        }
    }
    /* erratum 7: the printed swing kt 106.73 is not what the numbers give */
    fs_sh_mle_result o;
    fs_sh_motor_from_mle(fs_sh_mle_coef[0], J[0], &o);
    assert_true(fabs(o.kt - 106.73) > 50.0);
}

/* Open-loop 100 V step from rest, integrated with the model's motor RHS. */
static void test_a3_open_loop(void **st)
{
    (void)st;
    const double w_ss[2][3] = {{2.551, 4.975, 5.123}, {11.96, 11.31, 14.73}};
    const double i_ss[2][3] = {{242.2, 296.0, 301.6}, {25.69, 129.8, 65.07}};
    const double eig[2][3][2] = {{{-9.43, -41.58}, {-1.822, -27.45}, {-13.81, -31.44}},
                                 {{-22.80, 11.96}, {-3.84, 4.08}, {-15.24, -37.42}}};
    const fs_sh_motor_set sets[2] = {FS_SH_MOTORS_ANALYTICAL, FS_SH_MOTORS_EMPIRICAL};
    for (int s = 0; s < 2; s++) {
        fs_sh_motor m[3];
        fs_sh_motor_load_set(m, sets[s]);
        for (int j = 0; j < 3; j++) {
            fs_sh_motor_derive(&m[j], 0);
            double w = 0, i = 0;
            const double h = 1e-4;
            for (int n = 0; n < 100000; n++) { /* 10 s, RK2 (Heun) */
                double wd1, id1, wd2, id2;
                fs_sh_motor_deriv(&m[j], w, i, 100.0, 0.0, &wd1, &id1);
                fs_sh_motor_deriv(&m[j], w + h * wd1, i + h * id1, 100.0, 0.0, &wd2, &id2);
                w += 0.5 * h * (wd1 + wd2);
                i += 0.5 * h * (id1 + id2);
            }
            assert_close_rel(w, w_ss[s][j], 5e-3, 1e-9);
            assert_close_rel(i, i_ss[s][j], 5e-3, 1e-9);
            /* eigenvalues of [[−a22, a23], [−a32, −a33]] */
            double tr = -m[j].a22 - m[j].a33, det = m[j].a22 * m[j].a33 + m[j].a23 * m[j].a32;
            double disc = tr * tr / 4 - det;
            if (disc >= 0) {
                assert_close_rel(tr / 2 + sqrt(disc), eig[s][j][0], 5e-3, 1e-9);
                assert_close_rel(tr / 2 - sqrt(disc), eig[s][j][1], 5e-3, 1e-9);
            } else {
                assert_close_rel(tr / 2, eig[s][j][0], 5e-3, 1e-9);
                assert_close_rel(sqrt(-disc), eig[s][j][1], 5e-3, 1e-9);
            }
        }
    }
}

static void test_a4_arx(void **st)
{
    (void)st;
    const double p_real[3] = {0.99982, 0.99989, 0.99969}, p_mag[3] = {0.9276, 0.9338, 0.9827},
                 p_ang[3] = {2.0962, 2.0957, 2.0945}, gain[3] = {-0.00125, -0.00192, -0.00227};
    /* (7.15), (7.17), (7.19): s² and s coefficients and the constant */
    const double cont[3][3] = {
        {0.1506, 4.3997, 0.0008}, {0.1372, 4.3968, 0.0005}, {0.0352, 4.3873, 0.0013}};
    for (int j = 0; j < 3; j++) {
        const fs_sh_arx *m = &fs_sh_arx_models[j];
        double re[3], im[3];
        assert_int_equal(fs_sh_cubic_roots(m->den, re, im), 0);
        assert_close_rel(re[0], p_real[j], 2e-2, 1e-9);
        assert_close_rel(hypot(re[1], im[1]), p_mag[j], 2e-2, 1e-9);
        assert_close_rel(fabs(atan2(im[1], re[1])), p_ang[j], 2e-2, 1e-9);
        /* integrator gain per sample: B(1) / (remaining quadratic at z = 1) */
        double B1 = m->num[0] + m->num[1] + m->num[2];
        double quad1 = (1 - re[1]) * (1 - re[1]) + im[1] * im[1];
        assert_close_rel(B1 / quad1, gain[j], 2e-2, 1e-9);
        /* log(z) with T = 1 gives the printed continuous denominators */
        double s0 = log(re[0]), sr = log(hypot(re[1], im[1])), si = atan2(im[1], re[1]);
        double c2 = -(s0 + 2 * sr), c1 = 2 * s0 * sr + sr * sr + si * si,
               c0 = -s0 * (sr * sr + si * si);
        assert_close_rel(c2, cont[j][0], 2e-2, 1e-9);
        assert_close_rel(c1, cont[j][1], 2e-2, 1e-9);
        assert_close_abs(c0, cont[j][2], 2e-4 + 0.02 * cont[j][2]);
        /* 2.096 rad/sample at 100 Hz is the 33 Hz structural band */
        assert_close_rel(si / (2 * M_PI * 0.01), 33.3, 2e-2, 1);
    }
}

static void test_c1_controllability(void **st)
{
    (void)st;
    const double QA[3][9] = {{0, 9.9597, -508.1456, 101.63, -4234.9221, 176195.91, 0, 0, 9.9597},
                             {0, 2.48, -72.5896, 99.2, -2755.776, 75709.108, 0, 0, 2.48},
                             {0, 22.1782, -1003.56, 100.81, -3252.13, 103393.4, 0, 0, 22.1782}};
    const double QE[3][9] = {{0, 79.2429, -3612.6775, 11.941, -374.18, 9146.6419, 0, 0, 79.2429},
                             {0, 3.5488, -27.2562, 11.2947, -46.018, -0.884, 0, 0, 3.5488},
                             {0, 84.007, -4423.72, 30.9475, -1258.55, 48623.24, 0, 0, 84.007}};
    for (int j = 0; j < 3; j++) {
        double q[9];
        fs_sh_ctrb(COEF_A[j], q);
        for (int k = 0; k < 9; k++)
            assert_close_abs(q[k], QA[j][k], 1e-3 * fabs(QA[j][k]) + 1e-9);
        fs_sh_ctrb(fs_sh_mle_coef[j], q);
        for (int k = 0; k < 9; k++)
            /* −0.884 is a small difference of large terms: absolute slack */
            assert_close_abs(q[k], QE[j][k], 1e-3 * fabs(QE[j][k]) + (k == 8 ? 0 : 0.05));
        /* full rank */
        double det = q[0] * (q[4] * q[8] - q[5] * q[7]) - q[1] * (q[3] * q[8] - q[5] * q[6]) +
                     q[2] * (q[3] * q[7] - q[4] * q[6]);
        assert_true(fabs(det) > 1e-6);
    }
}

static void test_c2_char_poly(void **st)
{
    (void)st;
    const double want[3] = {124969, 5374.5, 87.5};
    double g[5], c[3];
    /* hoist A, crowd A */
    for (int j = 1; j < 3; j++) {
        fs_sh_thesis_gains(FS_SH_MOTORS_ANALYTICAL, j, g);
        fs_sh_char_poly(COEF_A[j], g[0], g[1], g[2], c);
        for (int k = 0; k < 3; k++)
            assert_close_rel(c[k], want[k], 1e-3, 1);
    }
    /* swing E, crowd E */
    for (int j = 0; j < 3; j += 2) {
        fs_sh_thesis_gains(FS_SH_MOTORS_EMPIRICAL, j, g);
        fs_sh_char_poly(fs_sh_mle_coef[j], g[0], g[1], g[2], c);
        for (int k = 0; k < 3; k++)
            assert_close_rel(c[k], want[k], 1e-3, 1);
    }
    /* swing A: erratum 10, the s² coefficient is 86.885 */
    fs_sh_thesis_gains(FS_SH_MOTORS_ANALYTICAL, 0, g);
    fs_sh_char_poly(COEF_A[0], g[0], g[1], g[2], c);
    assert_close_rel(c[2], 86.885, 1e-3, 1);
    /* hoist E: erratum 11, 1416.9 gives 5347.5, 1424.5 gives 5374.5 */
    fs_sh_thesis_gains(FS_SH_MOTORS_EMPIRICAL, 1, g);
    fs_sh_char_poly(fs_sh_mle_coef[1], g[0], g[1], g[2], c);
    assert_close_rel(c[1], 5347.5, 1e-3, 1);
    fs_sh_char_poly(fs_sh_mle_coef[1], 1424.5, g[1], g[2], c);
    assert_close_rel(c[1], 5374.5, 1e-3, 1);
    /* the desired poles */
    double poly[4] = {1, 87.5, 5374.5, 124969}, re[3], im[3];
    fs_sh_cubic_roots(poly, re, im);
    assert_close_rel(re[0], -35.4, 1e-3, 1);
    assert_close_rel(re[1], -26.05, 1e-3, 1);
    assert_close_rel(fabs(im[1]), 53.4, 1e-3, 1);
    /* pole placement reproduces the printed gains (where the thesis's
     * arithmetic is right) */
    for (int j = 1; j < 3; j++) {
        double kw, ki, kI;
        fs_sh_thesis_gains(FS_SH_MOTORS_ANALYTICAL, j, g);
        fs_sh_place_poles(COEF_A[j], 87.5, 5374.5, 124969, &kw, &ki, &kI);
        assert_close_rel(kw, g[0], 2e-3, 1e-9);
        assert_close_rel(ki, g[1], 2e-3, 1e-9);
        assert_close_rel(kI, g[2], 2e-3, 1e-9);
    }
    double kw, ki, kI;
    fs_sh_place_poles(fs_sh_mle_coef[1], 87.5, 5374.5, 124969, &kw, &ki, &kI);
    assert_close_rel(kw, 1424.5, 1e-3, 1e-9);
    /* swing A with the thesis's wrong a22 + a33 = 51.6297 gives its k_i */
    assert_close_rel((87.5 - 51.6297) / 101.63, 0.3529, 1e-3, 1e-9);
    fs_sh_place_poles(COEF_A[0], 87.5, 5374.5, 124969, &kw, &ki, &kI);
    assert_true(fabs(ki - 0.3529) > 0.005);
}

static void test_c3_feedforward(void **st)
{
    (void)st;
    const double cwA[3] = {39.41, 20.19, 19.57}, cdA[3] = {0.1729, 0.046, 0.0553},
                 cwE[3] = {8.363, 8.84, 6.789}, cdE[3] = {0.0937, 0.0294, 0.039};
    for (int j = 0; j < 3; j++) {
        double cw, cd;
        fs_sh_feedforward(COEF_A[j], D_A[j], &cw, &cd);
        assert_close_rel(cw, cwA[j], 5e-3, 1e-9);
        assert_close_rel(cd, cdA[j], 5e-3, 1e-9);
        fs_sh_feedforward(fs_sh_mle_coef[j], D_E[j], &cw, &cd);
        assert_close_rel(cw, cwE[j], 5e-3, 1e-9);
        assert_close_rel(cd, cdE[j], j == 2 ? 1e-2 : 5e-3, 1e-9); /* crowd E is "≈ 0.039" */
    }
}

/* Closed loop of one drive (printed coefficients and gains), linear, no
 * saturation, fine RK2; returns the speed trace extrema. */
typedef struct {
    double peak, t_peak, t_r, t_s, i_end, w_min, t_min;
} cl_result;

static void closed_loop(const double coef[5], const double g[5], double d, double wref, double T,
                        int ff, cl_result *r)
{
    fs_sh_motor m = {0};
    m.a22 = coef[0], m.a23 = coef[1], m.a32 = coef[2], m.a33 = coef[3], m.b3 = coef[4], m.d = d;
    m.k_w = g[0], m.k_i = g[1], m.k_I = g[2], m.c_w = g[3], m.c_d = ff ? g[4] : 0.0;
    double w = 0, i = 0, z = 0, t = 0;
    const double h = 2e-5;
    r->peak = -1e9, r->w_min = 1e9, r->t_r = -1, r->t_s = 0;
    double t10 = -1;
    for (int n = 0; n < 50000; n++) { /* 1 s */
        double v = fs_sh_ctrl_law(&m, wref, w, i, z, T), wd, id;
        fs_sh_motor_deriv(&m, w, i, v, T, &wd, &id);
        double w1 = w + h * wd, i1 = i + h * id, z1 = z + h * (wref - w);
        double v1 = fs_sh_ctrl_law(&m, wref, w1, i1, z1, T), wd1, id1;
        fs_sh_motor_deriv(&m, w1, i1, v1, T, &wd1, &id1);
        w += 0.5 * h * (wd + wd1);
        i += 0.5 * h * (id + id1);
        z += 0.5 * h * ((wref - (w - 0.5 * h * (wd + wd1))) + (wref - w1));
        t += h;
        if (w > r->peak)
            r->peak = w, r->t_peak = t;
        if (w < r->w_min)
            r->w_min = w, r->t_min = t;
        if (wref != 0) {
            if (t10 < 0 && w >= 0.1 * wref)
                t10 = t;
            if (r->t_r < 0 && w >= 0.9 * wref)
                r->t_r = t - t10;
            if (fabs(w - wref) > 0.02 * fabs(wref))
                r->t_s = t;
        }
    }
    r->i_end = i;
}

static void test_c4_step_response(void **st)
{
    (void)st;
    const double peak[2][3] = {{1.4125, 1.4449, 1.3809}, {1.3743, 1.4180, 1.3988}};
    const double ia[2][3] = {{95.41, 59.60, 59.05}, {2.148, 11.48, 4.418}};
    const double tp[2][3] = {{0.053, 0.052, 0.054}, {0.054, 0.053, 0.053}};
    const double tr[2][3] = {{0.020, 0.019, 0.021}, {0.021, 0.020, 0.020}};
    const double ts[2][3] = {{0.140, 0.140, 0.140}, {0.140, 0.141, 0.140}};
    for (int s = 0; s < 2; s++)
        for (int j = 0; j < 3; j++) {
            double g[5];
            fs_sh_thesis_gains(s ? FS_SH_MOTORS_EMPIRICAL : FS_SH_MOTORS_ANALYTICAL, j, g);
            const double *coef = s ? fs_sh_mle_coef[j] : COEF_A[j];
            cl_result r;
            closed_loop(coef, g, s ? D_E[j] : D_A[j], 1.0, 0.0, 1, &r);
            assert_close_rel(r.peak, peak[s][j], 2e-2, 1e-9);
            assert_true(r.peak > 1.37 && r.peak < 1.45); /* overshoot 37–45 % */
            /* docs/models.md S7 per-case times, ±5 % */
            assert_close_rel(r.t_peak, tp[s][j], 5e-2, 1e-9);
            assert_close_rel(r.t_r, tr[s][j], 5e-2, 1e-9);
            assert_close_rel(r.t_s, ts[s][j], 5e-2, 1e-9);
            assert_close_rel(r.i_end, ia[s][j], 5e-3, 1e-9);
        }
}

static void test_c5_disturbance(void **st)
{
    (void)st;
    const double iss[2][3] = {{421.4, 164.0, 172.7}, {35.71, 81.48, 29.62}};
    const double dip[2][3][2] = {{{-0.623, -0.407}, {-0.0665, -0.0510}, {-0.555, -0.400}},
                                 {{-3.42, -2.48}, {-0.408, -0.394}, {-1.185, -0.780}}};
    for (int s = 0; s < 2; s++)
        for (int j = 0; j < 3; j++) {
            double g[5];
            fs_sh_thesis_gains(s ? FS_SH_MOTORS_EMPIRICAL : FS_SH_MOTORS_ANALYTICAL, j, g);
            const double *coef = s ? fs_sh_mle_coef[j] : COEF_A[j];
            double d = s ? D_E[j] : D_A[j];
            for (int ff = 0; ff < 2; ff++) {
                cl_result r;
                closed_loop(coef, g, d, 0.0, 1000.0, ff, &r);
                assert_close_rel(r.w_min, dip[s][j][ff], 3e-2, 1e-9);
                assert_true(r.t_min > 0.019 && r.t_min < 0.030);
                assert_close_rel(r.i_end, iss[s][j], 3e-2, 1e-9);
            }
        }
}

/* The default set is the one whose rated speeds fit in the supply (thesis Table 7.1, docs/models.md
 * S5). */
static void test_default_set_reaches_rated_speed(void **st)
{
    (void)st;
    const fs_sh_motor_set sets[3] = {FS_SH_MOTORS_CONSISTENT, FS_SH_MOTORS_ANALYTICAL,
                                     FS_SH_MOTORS_EMPIRICAL};
    for (int s = 0; s < 3; s++) {
        fs_sh_motor m[3];
        fs_sh_motor_load_set(m, sets[s]);
        int all = 1;
        for (int j = 0; j < 3; j++) {
            fs_sh_motor_derive(&m[j], 0);
            /* no-load steady voltage at rated speed: v = (a32 + a33 a22/a23) ω / b3 */
            double v = (m[j].a32 + m[j].a33 * m[j].a22 / m[j].a23) / m[j].b3 * m[j].w_rated;
            all &= v <= m[j].v_max;
        }
        assert_int_equal(all, sets[s] == FS_SH_MOTORS_CONSISTENT);
    }
    fs_shovel_params p;
    sh_params(&p);
    assert_int_equal(p.motor_set, FS_SH_MOTORS_CONSISTENT);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_p1_phdata),
        cmocka_unit_test(test_a1_state_matrices),
        cmocka_unit_test(test_a2_mle),
        cmocka_unit_test(test_a3_open_loop),
        cmocka_unit_test(test_a4_arx),
        cmocka_unit_test(test_c1_controllability),
        cmocka_unit_test(test_c2_char_poly),
        cmocka_unit_test(test_c3_feedforward),
        cmocka_unit_test(test_c4_step_response),
        cmocka_unit_test(test_c5_disturbance),
        cmocka_unit_test(test_default_set_reaches_rated_speed),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
