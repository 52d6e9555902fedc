/* linalg.c — rotations, inertia helpers and small dense solvers. */
#include "linalg.h"

void fs_rot_x(double r[9], double angle)
{
    double c = cos(angle), s = sin(angle);
    r[0] = 1, r[1] = 0, r[2] = 0;
    r[3] = 0, r[4] = c, r[5] = -s;
    r[6] = 0, r[7] = s, r[8] = c;
}

void fs_rot_y(double r[9], double angle)
{
    double c = cos(angle), s = sin(angle);
    r[0] = c, r[1] = 0, r[2] = s;
    r[3] = 0, r[4] = 1, r[5] = 0;
    r[6] = -s, r[7] = 0, r[8] = c;
}

void fs_rot_z(double r[9], double angle)
{
    double c = cos(angle), s = sin(angle);
    r[0] = c, r[1] = -s, r[2] = 0;
    r[3] = s, r[4] = c, r[5] = 0;
    r[6] = 0, r[7] = 0, r[8] = 1;
}

void fs_inertia_tensor(double r[9], double ixx, double iyy, double izz, double ixy, double iyz,
                       double ixz)
{
    r[0] = ixx, r[1] = -ixy, r[2] = -ixz;
    r[3] = -ixy, r[4] = iyy, r[5] = -iyz;
    r[6] = -ixz, r[7] = -iyz, r[8] = izz;
}

void fs_inertia_shift(double r[9], const double ic[9], double m, const double d[3])
{
    double dd = fs_v3_dot(d, d);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            r[3 * i + j] = ic[3 * i + j] + m * ((i == j ? dd : 0.0) - d[i] * d[j]);
}

int fs_cholesky_factor(int n, const double *m, double *l)
{
    if (n < 1 || n > FS_MAX_DOF)
        return -1;
    for (int i = 0; i < n * n; i++)
        l[i] = 0.0;
    for (int j = 0; j < n; j++) {
        double s = m[j * n + j];
        for (int k = 0; k < j; k++)
            s -= l[j * n + k] * l[j * n + k];
        /* Written as !(s > 0) so that NaN also fails. */
        if (!(s > 0.0))
            return -1;
        double ljj = sqrt(s);
        l[j * n + j] = ljj;
        for (int i = j + 1; i < n; i++) {
            double t = m[i * n + j];
            for (int k = 0; k < j; k++)
                t -= l[i * n + k] * l[j * n + k];
            l[i * n + j] = t / ljj;
        }
    }
    return 0;
}

int fs_cholesky_solve(int n, const double *m, const double *b, double *x)
{
    double l[FS_MAX_DOF * FS_MAX_DOF];
    double y[FS_MAX_DOF];
    if (fs_cholesky_factor(n, m, l) != 0)
        return -1;
    /* Forward substitution L y = b (thesis Eq. 6.13-6.14). */
    for (int i = 0; i < n; i++) {
        double s = b[i];
        for (int k = 0; k < i; k++)
            s -= l[i * n + k] * y[k];
        y[i] = s / l[i * n + i];
    }
    /* Back substitution L^T x = y (Eq. 6.15-6.16). */
    for (int i = n - 1; i >= 0; i--) {
        double s = y[i];
        for (int k = i + 1; k < n; k++)
            s -= l[k * n + i] * x[k];
        x[i] = s / l[i * n + i];
    }
    return 0;
}

int fs_lu_solve(int n, const double *a, const double *b, double *x)
{
    double w[FS_MAX_DOF * FS_MAX_DOF];
    double r[FS_MAX_DOF];
    if (n < 1 || n > FS_MAX_DOF)
        return -1;
    for (int i = 0; i < n * n; i++)
        w[i] = a[i];
    for (int i = 0; i < n; i++)
        r[i] = b[i];
    for (int c = 0; c < n; c++) {
        int p = c;
        for (int i = c + 1; i < n; i++)
            if (fabs(w[i * n + c]) > fabs(w[p * n + c]))
                p = i;
        if (!(fabs(w[p * n + c]) > 0.0))
            return -1;
        if (p != c) {
            for (int k = 0; k < n; k++) {
                double t = w[c * n + k];
                w[c * n + k] = w[p * n + k];
                w[p * n + k] = t;
            }
            double t = r[c];
            r[c] = r[p];
            r[p] = t;
        }
        for (int i = c + 1; i < n; i++) {
            double f = w[i * n + c] / w[c * n + c];
            for (int k = c; k < n; k++)
                w[i * n + k] -= f * w[c * n + k];
            r[i] -= f * r[c];
        }
    }
    for (int i = n - 1; i >= 0; i--) {
        double s = r[i];
        for (int k = i + 1; k < n; k++)
            s -= w[i * n + k] * x[k];
        x[i] = s / w[i * n + i];
    }
    return 0;
}
