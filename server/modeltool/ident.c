/* ident.c — ARX least squares (GSL), SPA and ETFE spectra (FFTW),
 * diggability indices (ident.h). */
#include "ident.h"

#include <fftw3.h>
#include <gsl/gsl_multifit.h>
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
