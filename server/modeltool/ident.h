/* ident.h — system identification and spectra from recorded signals, the
 * shovel thesis's procedures (Ch. 7: least-squares ARX models of the drives,
 * Eq. 7.1–7.19; Ch. 8: spectral analysis, Sec. 8.2; Sec. 9.9, Eq. 9.75–9.76:
 * diggability indices), for `fieldsim-model shovel identify | spectrum`.
 *
 * ARX (Eq. 7.1): A(q) y(k) = B(q) u(k − nk) + e(k) with
 *   A = 1 + a1 q⁻¹ + … + a_na q⁻ⁿᵃ,  B = b1 + b2 q⁻¹ + … + b_nb q⁻⁽ⁿᵇ⁻¹⁾,
 * fitted by linear least squares (GSL gsl_multifit_linear); the parameter
 * covariance is σ̂² (ΦᵀΦ)⁻¹ with σ̂² the residual variance, so the 95 %
 * intervals are ±1.96 standard errors (white equation error). The thesis's
 * drive models (7.14), (7.16), (7.18) are na = 3, nb = 3, nk = 1 in this
 * notation (z³ + a2 z² + a1 z + a0 = 1 + a2 q⁻¹ + a1 q⁻² + a0 q⁻³).
 *
 * Spectra: SPA — Blackman–Tukey, the sample autocovariance to lag M under a
 * Hamming lag window, transformed with FFTW (Debian libfftw3-dev); ETFE —
 * the empirical transfer function Y(ω)/U(ω) (or the periodogram of y alone)
 * from FFTW's real DFT.
 *
 * Ownership: results are plain structs; spectra fill caller arrays. Pure
 * functions (FFTW plans are made and freed per call). Units: whatever the
 * signals carry; T in s, frequencies in Hz.
 */
#ifndef FS_IDENT_H
#define FS_IDENT_H

#define FS_ARX_MAX 8 /* largest na, nb */

typedef struct fs_arx_fit {
    int na, nb, nk;
    double a[FS_ARX_MAX], b[FS_ARX_MAX];       /* a1..a_na, b1..b_nb */
    double a_se[FS_ARX_MAX], b_se[FS_ARX_MAX]; /* standard errors */
    double sigma;                              /* residual standard deviation */
    int n_used;                                /* equations in the fit */
} fs_arx_fit;

/* Fit the ARX model to n samples of input u and output y. Returns 0, or -1
 * (orders out of range, too few samples, or a singular regression). */
int fs_arx_identify(const double *u, const double *y, int n, int na, int nb, int nk,
                    fs_arx_fit *out);

/* Simulate the ARX model (equation error e may be NULL): y[k] for k >= the
 * largest delay, earlier y[k] = e[k] (or 0). */
void fs_arx_simulate(const double *a, int na, const double *b, int nb, int nk, const double *u,
                     const double *e, int n, double *y);

/* SPA power spectral density of x (n samples, interval T) with lag window M:
 * nf = nfft/2 + 1 values at f_j = j / (nfft T), into psd (units²/Hz,
 * two-sided density). nfft >= 2M. Returns 0 or -1. */
int fs_spa_psd(const double *x, int n, double T, int M, int nfft, double *psd);

/* ETFE magnitude |Y(f_j)/U(f_j)| at f_j = j / (n T), j = 0..n/2 (u = NULL:
 * the periodogram |Y|² T / n instead). Returns 0 or -1. */
int fs_etfe(const double *u, const double *y, int n, double T, double *out);

/* Output-error (maximum-likelihood under white Gaussian measurement noise)
 * fit of a DC drive's linear model, shovel thesis Sec. 7.3, Eq. 7.20–7.53:
 *   ω̇ = −a22 ω + a23 i,   i̇ = −a32 ω − a33 i + b3 v
 * (no load torque: a record of the drive moving freely) to sampled speed ω
 * and current i under voltage v (held over each sample interval T, the
 * model integrated by RK4 with `substeps` steps per sample). GSL's
 * gsl_multifit_nlinear (Levenberg–Marquardt, finite-difference Jacobian)
 * minimises the residuals of both channels, each scaled by its own residual
 * standard deviation (re-estimated once after a first fit); the covariance is
 * (JᵀJ)⁻¹ of the scaled problem, so se are the parameters' standard errors
 * for that noise. theta = (a22, a23, a32, a33, b3). */
typedef struct fs_motor_oe_fit {
    double theta[5], se[5];
    double sigma_w, sigma_i; /* residual standard deviations of ω and i */
    int iterations;
} fs_motor_oe_fit;

int fs_motor_oe_identify(const double *v, const double *w, const double *i, int n, double T,
                         int substeps, const double theta0[5], fs_motor_oe_fit *out);

/* Simulate that model from rest (ω = i = 0 at k = 0) into w, i. */
void fs_motor_oe_simulate(const double theta[5], const double *v, int n, double T, int substeps,
                          double *w, double *i);

/* Diggability index of one signal over a dig (Eq. 9.75–9.76): Σ|Δx| / Σ|S x|
 * with S the sampling interval; 0 for fewer than two samples. */
double fs_dig_index(const double *x, int n, double S);

#endif
