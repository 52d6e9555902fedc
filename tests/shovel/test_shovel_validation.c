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
    double hdi_by_hand, cdi_by_hand; /* Eq. 9.75–9.76 from the samples, last dig */
} cycle_log;

/* Eq. 9.75–9.76 written out: VDI = Σ|ΔV| / Σ|S V| and CDI = Σ|ΔI| / Σ|S I|
 * over a dig's 100 Hz samples (S = 0.01 s), HDI = HVDI·HCDI. */
typedef struct {
    double sad[4], sa[4], last[4];
    int n;
} dig_sums;

static void dig_sample(dig_sums *d, const double x[4])
{
    for (int j = 0; j < 4; j++) {
        if (d->n > 0)
            d->sad[j] += fabs(x[j] - d->last[j]);
        d->sa[j] += fabs(0.01 * x[j]);
        d->last[j] = x[j];
    }
    d->n++;
}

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
    double acc[2] = {0, 0}, dig_t = 0.0, idle_t = 0.0, sample_t = 0.0;
    dig_sums ds = {0};
    int was_dig = 0;
    L->hdi_by_hand = L->cdi_by_hand = -1;
    /* One cycle at most (up to the first dump): the logs are of the first
     * dig and its loaded swing, whatever the cycle's timing, never of the
     * next dig's entry. */
    for (int k = 0; k < n && s.ap_cycles < 1; k++) {
        fs_shovel_step(p, &s, &c, 1e-3);
        /* the thesis's diggability samples, taken here from the raw voltage
         * and current plus their measurement noise at 100 Hz in the dig */
        const int in_dig = s.phase == FS_SH_PHASE_DIG;
        if (in_dig && !was_dig)
            memset(&ds, 0, sizeof ds), sample_t = 0.0;
        if (!in_dig && was_dig && ds.n >= 2) {
            L->hdi_by_hand = (ds.sad[0] / ds.sa[0]) * (ds.sad[1] / ds.sa[1]);
            L->cdi_by_hand = (ds.sad[2] / ds.sa[2]) * (ds.sad[3] / ds.sa[3]);
        }
        was_dig = in_dig;
        if (in_dig) {
            sample_t += 1e-3;
            if (sample_t >= 0.01 - 1e-12) {
                sample_t -= 0.01;
                const double x[4] = {s.v[1] + s.n_v[1], s.ia[1] + s.n_i[1], s.v[2] + s.n_v[2],
                                     s.ia[2] + s.n_i[2]};
                dig_sample(&ds, x);
            }
        }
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

/* S3: with the structural mode on the dig load, the hoist and crowd current
 * spectra (SPA, Hamming lag window M = 150, 100 Hz, an estimator written in
 * this file) peak at the mode during digging and exceed the non-digging
 * spectra there. The 33 Hz is the thesis's measured peak put into the model
 * as the mode's frequency (mode_hz), so finding it there is not a
 * validation of the thesis's observation; what is independent is that the
 * drives carry the mode through to the currents at whatever frequency it
 * has: moved to 40 Hz, the peak moves with it. */
static void s3_peak(double mode_hz, double lo, double hi)
{
    fs_shovel_params p;
    fs_shovel_params_default(&p);
    p.structural = 1;
    p.mode_hz = mode_hz;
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
        if (!(f_best >= lo && f_best <= hi))
            fail_msg("mode %g Hz: current %d peaks at %g Hz", mode_hz, m, f_best);
        double dig = spa_psd(L.dig_i[m], L.n_dig, 150, 0.01, f_best);
        double idle = spa_psd(L.idle_i[m], L.n_idle, 150, 0.01, f_best);
        assert_true(dig > 10.0 * idle);
    }
}

static void test_s3_spectra(void **st)
{
    (void)st;
    s3_peak(33.0, 30.0, 35.0);
    s3_peak(40.0, 38.0, 42.0);
}

/* S4. Independent: the model's HDI and CDI of the last dig equal Eq. 9.75–9.76
 * computed here from the samples. Not independent (a regression check only):
 * the ranges easy 0.2–0.4, hard 0.5–0.9 are what the proposed soil
 * heterogeneity was calibrated to produce (shovel_params.c), for three
 * seeds; hard > easy follows from the harder soil's larger resistance. */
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
        assert_true(e.hdi_by_hand > 0 && h.hdi_by_hand > 0);
        assert_close_rel(e.hdi, e.hdi_by_hand, 1e-9, 0);
        assert_close_rel(h.hdi, h.hdi_by_hand, 1e-9, 0);
        assert_close_rel(e.cdi, e.cdi_by_hand, 1e-9, 0);
        assert_close_rel(h.cdi, h.cdi_by_hand, 1e-9, 0);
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
