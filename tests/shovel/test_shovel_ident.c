/* test_shovel_ident.c — the identification toolchain (server/modeltool/ident.h)
 * against data with known answers.
 *
 * ARX: data generated from the shovel thesis's crowd-drive ARX model (7.18)
 * with a known input and white equation noise of known σ; the least-squares
 * estimate must recover every coefficient within 4 standard errors, the
 * standard errors must be what σ and the regressors imply, and σ̂ must match
 * σ. Spectra: a sinusoid in noise peaks at its frequency (SPA within its lag
 * window's resolution, the periodogram within one bin) and the SPA density
 * integrates to the variance; the ETFE of a known filter under a periodic
 * input equals the filter's frequency response computed here by complex
 * arithmetic. Diggability: Eq. 9.75–9.76 by hand. */
#include "fs_test.h"

#include <complex.h>
#include <stdlib.h>
#include <string.h>

#include "ident.h"
#include "shovel/shovel_arx.h"
#include "shovel/shovel_motor.h"

/* Deterministic normal numbers (xorshift + Box–Muller). */
static uint64_t rng = 0x9e3779b97f4a7c15ull;
static double urand(void)
{
    rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
    return ((rng >> 11) + 0.5) / 9007199254740992.0;
}
static double nrand(void)
{
    return sqrt(-2 * log(urand())) * cos(2 * M_PI * urand());
}

static void arx_recovers_thesis_crowd_model(void **st)
{
    (void)st;
    /* (7.18): z³ + a2 z² + a1 z + a0 over b2 z² + b1 z + b0, i.e.
     * A = 1 + a2 q⁻¹ + a1 q⁻² + a0 q⁻³, B q⁻¹ = b2 q⁻¹ + b1 q⁻² + b0 q⁻³. */
    const fs_sh_arx *m = &fs_sh_arx_models[2];
    const double a[3] = {m->den[1], m->den[2], m->den[3]};
    const double b[3] = {m->num[0], m->num[1], m->num[2]};
    enum { N = 20000 };
    static double u[N], y[N], e[N];
    const double sigma = 0.002; /* [m], ~ the thesis's position resolution */
    for (int k = 0; k < N; k++) {
        u[k] = urand() < 0.5 ? -100.0 : 100.0; /* ±100 V random binary input */
        e[k] = sigma * nrand();
    }
    fs_arx_simulate(a, 3, b, 3, 1, u, e, N, y);
    fs_arx_fit fit;
    assert_int_equal(fs_arx_identify(u, y, N, 3, 3, 1, &fit), 0);
    for (int i = 0; i < 3; i++) {
        if (!(fabs(fit.a[i] - a[i]) < 4 * fit.a_se[i]))
            fail_msg("a%d = %.6g ± %.2g, true %.6g", i + 1, fit.a[i], fit.a_se[i], a[i]);
        if (!(fabs(fit.b[i] - b[i]) < 4 * fit.b_se[i]))
            fail_msg("b%d = %.6g ± %.2g, true %.6g", i + 1, fit.b[i], fit.b_se[i], b[i]);
    }
    /* σ̂ within 3 % (its relative spread is 1/√(2N) = 0.5 %) */
    assert_close_rel(fit.sigma, sigma, 0.03, 0);
    /* The standard errors from the noise: refit with twice the noise and the
     * same input: they double (the regressors' u part is the same, y scales). */
    for (int k = 0; k < N; k++)
        e[k] *= 2.0;
    fs_arx_simulate(a, 3, b, 3, 1, u, e, N, y);
    fs_arx_fit fit2;
    assert_int_equal(fs_arx_identify(u, y, N, 3, 3, 1, &fit2), 0);
    assert_close_rel(fit2.sigma, 2 * sigma, 0.03, 0);
    for (int i = 0; i < 3; i++)
        assert_close_rel(fit2.b_se[i], 2 * fit.b_se[i], 0.1, 0);
    /* Bad orders and too little data are refused. */
    assert_int_equal(fs_arx_identify(u, y, 10, 3, 3, 1, &fit), -1);
    assert_int_equal(fs_arx_identify(u, y, N, 9, 3, 1, &fit), -1);
}

static void spectrum_of_sinusoid(void **st)
{
    (void)st;
    enum { N = 4000, NFFT = 8192 };
    static double x[N], spa[NFFT / 2 + 1], per[N / 2 + 1];
    const double T = 0.01, f0 = 7.0, A = 1.0, sn = 0.5;
    for (int k = 0; k < N; k++)
        x[k] = A * sin(2 * M_PI * f0 * k * T) + sn * nrand();
    assert_int_equal(fs_spa_psd(x, N, T, 150, NFFT, spa), 0);
    int jmax = 1;
    for (int j = 1; j <= NFFT / 2; j++)
        if (spa[j] > spa[jmax])
            jmax = j;
    /* Hamming lag window M = 150: main lobe ~ 2/(M T) = 1.3 Hz wide */
    assert_close_abs(jmax / (NFFT * T), f0, 0.3);
    /* away from the line the density is the noise's, σ² T (two-sided) */
    assert_close_rel(spa[(int)(30.0 * NFFT * T)], sn * sn * T, 0.35, 0);
    /* Σ over both sides of the density × Δf = the variance A²/2 + σ² */
    double var = spa[0];
    for (int j = 1; j < NFFT / 2; j++)
        var += 2 * spa[j];
    var += spa[NFFT / 2];
    var /= NFFT * T;
    assert_close_rel(var, A * A / 2 + sn * sn, 0.05, 0);
    /* the periodogram: within one bin, 1/(N T) = 0.025 Hz */
    assert_int_equal(fs_etfe(NULL, x, N, T, per), 0);
    int pmax = 1;
    for (int j = 1; j <= N / 2; j++)
        if (per[j] > per[pmax])
            pmax = j;
    assert_close_abs(pmax / (N * T), f0, 1.0 / (N * T));
}

static void etfe_of_known_filter(void **st)
{
    (void)st;
    enum { P = 1024, R = 4 };
    static double u[P * R], y[P * R];
    const double a[2] = {-1.5, 0.7}, b[2] = {1.0, 0.5}; /* poles |0.84| */
    for (int k = 0; k < P; k++)
        u[k] = nrand();
    for (int r = 1; r < R; r++)
        memcpy(u + r * P, u, sizeof(double) * P); /* periodic input */
    fs_arx_simulate(a, 2, b, 2, 1, u, NULL, P * R, y);
    static double g[P / 2 + 1];
    /* the last period is in periodic steady state (0.84^3000 ~ 1e-227) */
    assert_int_equal(fs_etfe(u + (R - 1) * P, y + (R - 1) * P, P, 0.01, g), 0);
    for (int j = 1; j < P / 2; j += 7) {
        const double complex z1 = cexp(-I * 2 * M_PI * j / P); /* q⁻¹ on bin j */
        const double complex G = (b[0] * z1 + b[1] * z1 * z1) / (1 + a[0] * z1 + a[1] * z1 * z1);
        assert_close_rel(g[j], cabs(G), 1e-8, 0);
    }
}

/* MLE / output error: records generated by the shovel model's own hoist
 * drive (set C, fs_sh_motor_deriv, integrated here by RK4 at 1 ms, no load)
 * under a voltage of random steps, sampled at 100 Hz with white noise of
 * known σ on speed and current; the fit from a start 30 % off must return
 * a22, a23, a32, a33, b3 within 4 standard errors, and the residuals' σ. */
static void mle_recovers_hoist_drive(void **st)
{
    (void)st;
    fs_sh_motor m[3];
    fs_sh_motor_load_set(m, FS_SH_MOTORS_CONSISTENT);
    fs_sh_motor_derive(&m[1], 0);
    const double truth[5] = {m[1].a22, m[1].a23, m[1].a32, m[1].a33, m[1].b3};
    enum { N = 3000 };
    static double v[N], w[N], i[N];
    const double sw = 0.2, si = 5.0; /* [rad/s], [A] */
    double x0 = 0.0, x1 = 0.0, level = 0.0;
    for (int k = 0; k < N; k++) {
        if (k % 50 == 0)
            level = 200.0 * (2 * urand() - 1); /* a new step every 0.5 s, |v| <= 200 V */
        v[k] = level;
        w[k] = x0 + sw * nrand();
        i[k] = x1 + si * nrand();
        for (int s = 0; s < 10; s++) { /* RK4, 1 ms, the model's own derivative */
            const double h = 1e-3;
            double a0, a1, b0, b1, c0, c1, d0, d1;
            fs_sh_motor_deriv(&m[1], x0, x1, level, 0.0, &a0, &a1);
            fs_sh_motor_deriv(&m[1], x0 + h / 2 * a0, x1 + h / 2 * a1, level, 0.0, &b0, &b1);
            fs_sh_motor_deriv(&m[1], x0 + h / 2 * b0, x1 + h / 2 * b1, level, 0.0, &c0, &c1);
            fs_sh_motor_deriv(&m[1], x0 + h * c0, x1 + h * c1, level, 0.0, &d0, &d1);
            x0 += h / 6 * (a0 + 2 * b0 + 2 * c0 + d0);
            x1 += h / 6 * (a1 + 2 * b1 + 2 * c1 + d1);
        }
    }
    double th0[5];
    for (int k = 0; k < 5; k++)
        th0[k] = truth[k] * (k % 2 ? 0.7 : 1.3);
    fs_motor_oe_fit fit;
    assert_int_equal(fs_motor_oe_identify(v, w, i, N, 0.01, 10, th0, &fit), 0);
    for (int k = 0; k < 5; k++)
        if (!(fabs(fit.theta[k] - truth[k]) < 4 * fit.se[k] && fit.se[k] < 0.05 * fabs(truth[k])))
            fail_msg("theta[%d] = %.6g ± %.3g, true %.6g", k, fit.theta[k], fit.se[k], truth[k]);
    assert_close_rel(fit.sigma_w, sw, 0.05, 0);
    assert_close_rel(fit.sigma_i, si, 0.05, 0);
}

static void diggability_by_hand(void **st)
{
    (void)st;
    const double x[3] = {1.0, 2.0, 4.0};
    /* Σ|Δx| = 1 + 2 = 3; Σ|S x| = 0.01 · 7 = 0.07 */
    assert_close_rel(fs_dig_index(x, 3, 0.01), 3.0 / 0.07, 1e-14, 0);
    assert_close_abs(fs_dig_index(x, 1, 0.01), 0.0, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(arx_recovers_thesis_crowd_model),
        cmocka_unit_test(spectrum_of_sinusoid),
        cmocka_unit_test(etfe_of_known_filter),
        cmocka_unit_test(mle_recovers_hoist_drive),
        cmocka_unit_test(diggability_by_hand),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
