/* Shovel system-level validation: docs/models.md S11 S2 (crowd current range in a dig
 * cycle), S3 (spectra with the structural option), S4 (diggability indices),
 * each over autopilot dig cycles of the default model. */
#include "shovel_test_util.h"

#include <string.h>

#include "shovel/shovel.h"
#include "shovel/shovel_step.h"

/* Blackman–Tukey spectral estimate (the thesis's SPA, Sec. 8.2): sample
 * autocovariance to lag M, Hamming lag window, cosine transform; PSD at
 * frequency f [Hz] for sampling interval T. Independent of the model code.
 * The dig records carry a strong trend (the hoist current ramps up with the
 * fill), whose leakage through the lag window's side lobes would bury the
 * upper band; so the estimate is taken of the first difference and divided
 * by the differencer's gain 4 sin²(π f T). */
static double spa_psd_raw(const double *x, int n, int M, double T, double f)
{
    double mean = 0;
    for (int i = 0; i < n; i++)
        mean += x[i];
    mean /= n;
    double s = 0;
    for (int k = 0; k <= M; k++) {
        double r = 0;
        for (int i = 0; i + k < n; i++)
            r += (x[i] - mean) * (x[i + k] - mean);
        r /= n;
        double w = 0.54 + 0.46 * cos(M_PI * k / M);
        s += (k == 0 ? 1.0 : 2.0) * w * r * cos(2 * M_PI * f * k * T);
    }
    return s * T;
}

static double spa_psd(const double *x, int n, int M, double T, double f)
{
    static double d[8192];
    int m = n - 1 < 8192 ? n - 1 : 8192;
    for (int i = 0; i < m; i++)
        d[i] = x[i + 1] - x[i];
    double g = 2.0 * sin(M_PI * f * T);
    return spa_psd_raw(d, m, M, T, f) / (g * g);
}

typedef struct {
    double *dig_i[2], *idle_i[2]; /* hoist, crowd current at 100 Hz */
    int n_dig, n_idle, cap;
    double crowd_min_dig, crowd_max_dig;
    double hdi, cdi;
} cycle_log;

/* Run the autopilot for T s, logging currents at 100 Hz in and out of the
 * dig phase. */
static void run_cycle(fs_shovel_params *p, int hard, double T, cycle_log *L)
{
    static fs_shovel_state s;
    fs_shovel_state_init(p, &s);
    fs_shovel_command c;
    fs_shovel_command_neutral(p, &c);
    c.mode = FS_SH_CMD_AUTOPILOT;
    c.digging = hard ? FS_SH_HARD : FS_SH_EASY;
    L->crowd_min_dig = 1e9, L->crowd_max_dig = -1e9;
    int n = (int)(T / 1e-3);
    double acc[2] = {0, 0}, dig_t = 0.0, idle_t = 0.0;
    for (int k = 0; k < n; k++) {
        fs_shovel_step(p, &s, &c, 1e-3);
        /* a data logger at 100 Hz averaging over its 10 ms sample (anti-alias) */
        acc[0] += s.ia[1] + s.n_i[1], acc[1] += s.ia[2] + s.n_i[2];
        if ((k + 1) % 10)
            continue;
        double avg[2] = {acc[0] / 10, acc[1] / 10};
        acc[0] = acc[1] = 0;
        int dig = s.phase == FS_SH_PHASE_DIG;
        dig_t = dig ? dig_t + 0.01 : 0.0;
        /* skip the first 0.5 s of a dig: the entry still carries the current
         * that held the handle in the approach */
        if (dig && dig_t > 0.5) {
            L->crowd_min_dig = fmin(L->crowd_min_dig, s.ia[2]);
            L->crowd_max_dig = fmax(L->crowd_max_dig, s.ia[2]);
        }
        /* the idle reference: the loaded swing, no bucket–pile contact, after
         * the first second (the hoist settling from the exit) */
        idle_t = s.ap_phase == FS_SH_AP_SWING_LOADED ? idle_t + 0.01 : 0.0;
        int idle = idle_t > 1.0;
        if (L->cap && dig && L->n_dig < L->cap) {
            L->dig_i[0][L->n_dig] = avg[0];
            L->dig_i[1][L->n_dig++] = avg[1];
        }
        if (L->cap && idle && L->n_idle < L->cap) {
            L->idle_i[0][L->n_idle] = avg[0];
            L->idle_i[1][L->n_idle++] = avg[1];
        }
    }
    L->hdi = s.hdi, L->cdi = s.cdi;
    assert_true(s.n_digs >= 1);
}

/* S2: crowd current during digging within the measured −400…+600 A ±30 %
 * (Fig. 9.9). Run with set C: the analytical set cannot drive a cycle at
 * realistic speed within its supply (thesis Table 7.1, docs/models.md S5 gap), see docs/models.md.
 */
static void test_s2_crowd_current(void **st)
{
    (void)st;
    fs_shovel_params p;
    sh_params(&p);
    cycle_log L = {0};
    run_cycle(&p, 0, 40.0, &L);
    assert_true(L.crowd_min_dig >= -400 * 1.3);
    assert_true(L.crowd_max_dig <= 600 * 1.3);
    assert_true(L.crowd_max_dig - L.crowd_min_dig > 100); /* the crowd does work */
}

/* S3: with the 33 Hz structural mode on the dig load, the hoist and crowd
 * current spectra (SPA, Hamming lag window M = 150, 100 Hz) peak in
 * 30–35 Hz during digging and exceed the non-digging spectra there. */
static void test_s3_spectra(void **st)
{
    (void)st;
    fs_shovel_params p;
    fs_shovel_params_default(&p);
    p.structural = 1;
    sh_finalize(&p);
    enum { CAP = 4000 };
    static double buf[4][CAP];
    cycle_log L = {.dig_i = {buf[0], buf[1]}, .idle_i = {buf[2], buf[3]}, .cap = CAP};
    run_cycle(&p, 0, 60.0, &L);
    assert_true(L.n_dig > 600 && L.n_idle > 600);
    for (int m = 0; m < 2; m++) {
        double best = 0, f_best = 0;
        for (double f = 20.0; f <= 48.0; f += 0.25) {
            double v = spa_psd(L.dig_i[m], L.n_dig, 150, 0.01, f);
            if (v > best)
                best = v, f_best = f;
        }
        assert_true(f_best >= 30.0 && f_best <= 35.0);
        double dig33 = spa_psd(L.dig_i[m], L.n_dig, 150, 0.01, f_best);
        double idle33 = spa_psd(L.idle_i[m], L.n_idle, 150, 0.01, f_best);
        assert_true(dig33 > 10.0 * idle33);
    }
}

/* S4: simulated HDI easy 0.2–0.4, hard 0.5–0.9, hard > easy, for three seeds. */
static void test_s4_diggability(void **st)
{
    (void)st;
    for (uint32_t seed = 1; seed <= 3; seed++) {
        fs_shovel_params p;
        fs_shovel_params_default(&p);
        p.seed = seed;
        sh_finalize(&p);
        cycle_log e = {0}, h = {0};
        run_cycle(&p, 0, 40.0, &e);
        run_cycle(&p, 1, 50.0, &h);
        assert_true(e.hdi >= 0.2 && e.hdi <= 0.4);
        assert_true(h.hdi >= 0.5 && h.hdi <= 0.9);
        assert_true(h.hdi > e.hdi);
        assert_true(h.cdi > e.cdi);
        /* The thesis's "CDI less sensitive than HDI" (its crowd V-belts absorb
         * shocks) is NOT reproduced: this model has no belt compliance and its
         * crowd current has a small mean, so CDI moves more (docs/models.md). */
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_s2_crowd_current),
        cmocka_unit_test(test_s3_spectra),
        cmocka_unit_test(test_s4_diggability),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
