/* ident.c — ARX least squares (GSL), SPA and ETFE spectra (FFTW),
 * diggability indices (ident.h). */
#include "ident.h"

#include <fftw3.h>
#include <gsl/gsl_blas.h>
#include <gsl/gsl_multifit.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

int fs_arx_identify(const double *u, const double *y, int n, int na, int nb, int nk,
                    fs_arx_fit *out)
{
    memset(out, 0, sizeof *out);
    if (na < 0 || na > FS_ARX_MAX || nb < 1 || nb > FS_ARX_MAX || nk < 0 || nk > 100)
        return -1;
    const int p = na + nb, k0 = na > nb + nk - 1 ? na : nb + nk - 1, rows = n - k0;
    if (rows < 2 * p + 2)
        return -1;
    gsl_matrix *X = gsl_matrix_alloc((size_t)rows, (size_t)p);
    gsl_vector *Y = gsl_vector_alloc((size_t)rows), *c = gsl_vector_alloc((size_t)p);
    gsl_matrix *cov = gsl_matrix_alloc((size_t)p, (size_t)p);
    gsl_multifit_linear_workspace *w = gsl_multifit_linear_alloc((size_t)rows, (size_t)p);
    int rc = -1;
    if (X && Y && c && cov && w) {
        for (int r = 0; r < rows; r++) {
            const int k = k0 + r;
            for (int i = 0; i < na; i++)
                gsl_matrix_set(X, (size_t)r, (size_t)i, -y[k - 1 - i]);
            for (int j = 0; j < nb; j++)
                gsl_matrix_set(X, (size_t)r, (size_t)(na + j), u[k - nk - j]);
            gsl_vector_set(Y, (size_t)r, y[k]);
        }
        double chisq;
        if (gsl_multifit_linear(X, Y, c, cov, &chisq, w) == 0) {
            out->na = na, out->nb = nb, out->nk = nk, out->n_used = rows;
            out->sigma = sqrt(chisq / (rows - p));
            for (int i = 0; i < p; i++) {
                const double v = gsl_vector_get(c, (size_t)i);
                const double se = sqrt(gsl_matrix_get(cov, (size_t)i, (size_t)i));
                if (i < na)
                    out->a[i] = v, out->a_se[i] = se;
                else
                    out->b[i - na] = v, out->b_se[i - na] = se;
            }
            rc = isfinite(out->sigma) ? 0 : -1;
        }
    }
    gsl_multifit_linear_free(w);
    gsl_matrix_free(cov);
    gsl_vector_free(c);
    gsl_vector_free(Y);
    gsl_matrix_free(X);
    return rc;
}

void fs_arx_simulate(const double *a, int na, const double *b, int nb, int nk, const double *u,
                     const double *e, int n, double *y)
{
    const int k0 = na > nb + nk - 1 ? na : nb + nk - 1;
    for (int k = 0; k < n; k++) {
        double v = e ? e[k] : 0.0;
        if (k >= k0) {
            for (int i = 0; i < na; i++)
                v -= a[i] * y[k - 1 - i];
            for (int j = 0; j < nb; j++)
                v += b[j] * u[k - nk - j];
        }
        y[k] = v;
    }
}

int fs_spa_psd(const double *x, int n, double T, int M, int nfft, double *psd)
{
    if (n < 2 || M < 1 || M >= n || nfft < 2 * M || !(T > 0.0))
        return -1;
    double mean = 0.0;
    for (int i = 0; i < n; i++)
        mean += x[i];
    mean /= n;
    double *c = fftw_alloc_real((size_t)nfft);
    fftw_complex *C = fftw_alloc_complex((size_t)(nfft / 2 + 1));
    if (!c || !C) {
        fftw_free(c);
        fftw_free(C);
        return -1;
    }
    /* windowed autocovariance, laid out even: c[k] = c[nfft − k] */
    memset(c, 0, sizeof(double) * (size_t)nfft);
    for (int k = 0; k <= M; k++) {
        double r = 0.0;
        for (int i = 0; i + k < n; i++)
            r += (x[i] - mean) * (x[i + k] - mean);
        r /= n;
        const double wk = 0.54 + 0.46 * cos(M_PI * k / M);
        c[k] = wk * r;
        if (k > 0)
            c[nfft - k] = wk * r;
    }
    fftw_plan pl = fftw_plan_dft_r2c_1d(nfft, c, C, FFTW_ESTIMATE);
    fftw_execute(pl);
    for (int j = 0; j <= nfft / 2; j++)
        psd[j] = T * C[j][0]; /* the imaginary part is zero by symmetry */
    fftw_destroy_plan(pl);
    fftw_free(c);
    fftw_free(C);
    return 0;
}

int fs_etfe(const double *u, const double *y, int n, double T, double *out)
{
    if (n < 2 || !(T > 0.0))
        return -1;
    const int nf = n / 2 + 1;
    double *buf = fftw_alloc_real((size_t)n);
    fftw_complex *Yf = fftw_alloc_complex((size_t)nf), *Uf = fftw_alloc_complex((size_t)nf);
    int rc = -1;
    if (buf && Yf && Uf) {
        fftw_plan py = fftw_plan_dft_r2c_1d(n, buf, Yf, FFTW_ESTIMATE);
        memcpy(buf, y, sizeof(double) * (size_t)n);
        fftw_execute(py);
        if (u) {
            fftw_plan pu = fftw_plan_dft_r2c_1d(n, buf, Uf, FFTW_ESTIMATE);
            memcpy(buf, u, sizeof(double) * (size_t)n);
            fftw_execute(pu);
            fftw_destroy_plan(pu);
            for (int j = 0; j < nf; j++) {
                const double uu = Uf[j][0] * Uf[j][0] + Uf[j][1] * Uf[j][1];
                const double yy = Yf[j][0] * Yf[j][0] + Yf[j][1] * Yf[j][1];
                out[j] = uu > 0.0 ? sqrt(yy / uu) : 0.0;
            }
        } else {
            for (int j = 0; j < nf; j++)
                out[j] = (Yf[j][0] * Yf[j][0] + Yf[j][1] * Yf[j][1]) * T / n;
        }
        fftw_destroy_plan(py);
        rc = 0;
    }
    fftw_free(buf);
    fftw_free(Yf);
    fftw_free(Uf);
    return rc;
}

double fs_dig_index(const double *x, int n, double S)
{
    if (n < 2)
        return 0.0;
    double sad = 0.0, sa = 0.0;
    for (int i = 0; i < n; i++) {
        if (i > 0)
            sad += fabs(x[i] - x[i - 1]);
        sa += fabs(S * x[i]);
    }
    return sa > 0.0 ? sad / sa : 0.0;
}

void fs_motor_oe_simulate(const double th[5], const double *v, int n, double T, int substeps,
                          double *w, double *i)
{
    const double h = T / substeps;
    double x0 = 0.0, x1 = 0.0; /* ω, i */
    for (int k = 0; k < n; k++) {
        w[k] = x0, i[k] = x1;
        const double u = v[k];
        for (int s = 0; s < substeps; s++) {
#define F0(a, b) (-th[0] * (a) + th[1] * (b))
#define F1(a, b) (-th[2] * (a)-th[3] * (b) + th[4] * u)
            const double k10 = F0(x0, x1), k11 = F1(x0, x1);
            const double k20 = F0(x0 + 0.5 * h * k10, x1 + 0.5 * h * k11);
            const double k21 = F1(x0 + 0.5 * h * k10, x1 + 0.5 * h * k11);
            const double k30 = F0(x0 + 0.5 * h * k20, x1 + 0.5 * h * k21);
            const double k31 = F1(x0 + 0.5 * h * k20, x1 + 0.5 * h * k21);
            const double k40 = F0(x0 + h * k30, x1 + h * k31), k41 = F1(x0 + h * k30, x1 + h * k31);
#undef F0
#undef F1
            x0 += h / 6 * (k10 + 2 * k20 + 2 * k30 + k40);
            x1 += h / 6 * (k11 + 2 * k21 + 2 * k31 + k41);
        }
    }
}

typedef struct oe_data {
    const double *v, *w, *i;
    int n, substeps;
    double T, sw, si; /* channel scales: 1/σ */
    double *ws, *is;  /* simulation buffers */
} oe_data;

static int oe_residual(const gsl_vector *x, void *vd, gsl_vector *f)
{
    oe_data *d = vd;
    double th[5];
    for (int k = 0; k < 5; k++)
        th[k] = gsl_vector_get(x, (size_t)k);
    fs_motor_oe_simulate(th, d->v, d->n, d->T, d->substeps, d->ws, d->is);
    for (int k = 0; k < d->n; k++) {
        double rw = (d->ws[k] - d->w[k]) * d->sw, ri = (d->is[k] - d->i[k]) * d->si;
        if (!isfinite(rw) || !isfinite(ri))
            return GSL_EDOM;
        gsl_vector_set(f, (size_t)k, rw);
        gsl_vector_set(f, (size_t)(d->n + k), ri);
    }
    return GSL_SUCCESS;
}

/* One Levenberg–Marquardt solve from th (updated in place); the covariance
 * of the scaled problem into cov (5x5) when not NULL. */
static int oe_solve(oe_data *d, double th[5], double *cov, int *iters)
{
    const size_t N = (size_t)(2 * d->n), P = 5;
    gsl_multifit_nlinear_parameters fp = gsl_multifit_nlinear_default_parameters();
    gsl_multifit_nlinear_workspace *ws =
        gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &fp, N, P);
    if (!ws)
        return -1;
    gsl_multifit_nlinear_fdf fdf = {.f = oe_residual, .df = NULL, .n = N, .p = P, .params = d};
    gsl_vector_view x0 = gsl_vector_view_array(th, P);
    int rc = -1, info;
    if (gsl_multifit_nlinear_init(&x0.vector, &fdf, ws) == GSL_SUCCESS &&
        gsl_multifit_nlinear_driver(200, 1e-10, 1e-10, 1e-12, NULL, NULL, &info, ws) ==
            GSL_SUCCESS) {
        gsl_vector *x = gsl_multifit_nlinear_position(ws);
        for (size_t k = 0; k < P; k++)
            th[k] = gsl_vector_get(x, k);
        *iters = (int)gsl_multifit_nlinear_niter(ws);
        rc = 0;
        if (cov) {
            gsl_matrix *C = gsl_matrix_alloc(P, P);
            gsl_matrix *J = gsl_multifit_nlinear_jac(ws);
            if (C && gsl_multifit_nlinear_covar(J, 0.0, C) == GSL_SUCCESS)
                for (size_t r = 0; r < P; r++)
                    for (size_t c = 0; c < P; c++)
                        cov[r * P + c] = gsl_matrix_get(C, r, c);
            else
                rc = -1;
            gsl_matrix_free(C);
        }
    }
    gsl_multifit_nlinear_free(ws);
    return rc;
}

static double rms_diff(const double *a, const double *b, int n)
{
    double s = 0.0;
    for (int k = 0; k < n; k++)
        s += (a[k] - b[k]) * (a[k] - b[k]);
    return sqrt(s / n);
}

int fs_motor_oe_identify(const double *v, const double *w, const double *i, int n, double T,
                         int substeps, const double theta0[5], fs_motor_oe_fit *out)
{
    memset(out, 0, sizeof *out);
    if (n < 20 || !(T > 0.0) || substeps < 1 || substeps > 1000)
        return -1;
    oe_data d = {v,
                 w,
                 i,
                 n,
                 substeps,
                 T,
                 1.0,
                 1.0,
                 malloc(sizeof(double) * (size_t)n),
                 malloc(sizeof(double) * (size_t)n)};
    if (!d.ws || !d.is) {
        free(d.ws);
        free(d.is);
        return -1;
    }
    /* first pass: each channel scaled by its signal's RMS */
    double rw = 0.0, ri = 0.0;
    for (int k = 0; k < n; k++)
        rw += w[k] * w[k], ri += i[k] * i[k];
    d.sw = rw > 0 ? 1.0 / sqrt(rw / n) : 1.0, d.si = ri > 0 ? 1.0 / sqrt(ri / n) : 1.0;
    double th[5], cov[25];
    memcpy(th, theta0, sizeof th);
    int it1 = 0, it2 = 0, rc = oe_solve(&d, th, NULL, &it1);
    if (rc == 0) {
        /* second pass: scaled by the residual noise, so the covariance is right */
        fs_motor_oe_simulate(th, v, n, T, substeps, d.ws, d.is);
        out->sigma_w = rms_diff(d.ws, w, n), out->sigma_i = rms_diff(d.is, i, n);
        if (out->sigma_w > 0 && out->sigma_i > 0) {
            d.sw = 1.0 / out->sigma_w, d.si = 1.0 / out->sigma_i;
            rc = oe_solve(&d, th, cov, &it2);
        }
    }
    if (rc == 0) {
        fs_motor_oe_simulate(th, v, n, T, substeps, d.ws, d.is);
        out->sigma_w = rms_diff(d.ws, w, n), out->sigma_i = rms_diff(d.is, i, n);
        for (int k = 0; k < 5; k++)
            out->theta[k] = th[k], out->se[k] = sqrt(cov[6 * k]);
        out->iterations = it1 + it2;
    }
    free(d.ws);
    free(d.is);
    return rc;
}
