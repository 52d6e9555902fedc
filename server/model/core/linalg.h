/* linalg.h — small fixed-size vector and matrix helpers.
 *
 * Plain double arrays, MuJoCo style: a 3-vector is double[3], a 3x3 matrix is
 * double[9] in row-major order (m[3*r + c]). Every function is pure, never
 * allocates, and may alias its output with an input only where noted.
 * Units are whatever the caller's are.
 */
#ifndef FS_LINALG_H
#define FS_LINALG_H

#include <math.h>
#include <stddef.h>

static inline void fs_v3_set(double r[3], double x, double y, double z)
{
    r[0] = x;
    r[1] = y;
    r[2] = z;
}

static inline void fs_v3_copy(double r[3], const double a[3])
{
    r[0] = a[0];
    r[1] = a[1];
    r[2] = a[2];
}

/* r = a + b (r may alias a or b). */
static inline void fs_v3_add(double r[3], const double a[3], const double b[3])
{
    r[0] = a[0] + b[0];
    r[1] = a[1] + b[1];
    r[2] = a[2] + b[2];
}

/* r = a - b (r may alias a or b). */
static inline void fs_v3_sub(double r[3], const double a[3], const double b[3])
{
    r[0] = a[0] - b[0];
    r[1] = a[1] - b[1];
    r[2] = a[2] - b[2];
}

/* r = s * a (r may alias a). */
static inline void fs_v3_scale(double r[3], const double a[3], double s)
{
    r[0] = s * a[0];
    r[1] = s * a[1];
    r[2] = s * a[2];
}

/* r += s * a. */
static inline void fs_v3_addscaled(double r[3], const double a[3], double s)
{
    r[0] += s * a[0];
    r[1] += s * a[1];
    r[2] += s * a[2];
}

static inline double fs_v3_dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static inline double fs_v3_norm(const double a[3]) { return sqrt(fs_v3_dot(a, a)); }

/* r = a x b. r must not alias a or b. */
static inline void fs_v3_cross(double r[3], const double a[3], const double b[3])
{
    r[0] = a[1] * b[2] - a[2] * b[1];
    r[1] = a[2] * b[0] - a[0] * b[2];
    r[2] = a[0] * b[1] - a[1] * b[0];
}

/* r = M a. r must not alias a. */
static inline void fs_m3_mulv(double r[3], const double m[9], const double a[3])
{
    r[0] = m[0] * a[0] + m[1] * a[1] + m[2] * a[2];
    r[1] = m[3] * a[0] + m[4] * a[1] + m[5] * a[2];
    r[2] = m[6] * a[0] + m[7] * a[1] + m[8] * a[2];
}

/* r = M^T a. r must not alias a. */
static inline void fs_m3_tmulv(double r[3], const double m[9], const double a[3])
{
    r[0] = m[0] * a[0] + m[3] * a[1] + m[6] * a[2];
    r[1] = m[1] * a[0] + m[4] * a[1] + m[7] * a[2];
    r[2] = m[2] * a[0] + m[5] * a[1] + m[8] * a[2];
}

/* r = A B. r must not alias A or B. */
static inline void fs_m3_mul(double r[9], const double a[9], const double b[9])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            r[3 * i + j] =
                a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
}

/* r = A^T B. r must not alias A or B. */
static inline void fs_m3_tmul(double r[9], const double a[9], const double b[9])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            r[3 * i + j] = a[i] * b[j] + a[3 + i] * b[3 + j] + a[6 + i] * b[6 + j];
}

static inline void fs_m3_identity(double r[9])
{
    for (int i = 0; i < 9; i++)
        r[i] = (i % 4 == 0) ? 1.0 : 0.0;
}

/* Elementary rotations (right-handed, angle in rad). */
void fs_rot_x(double r[9], double angle);
void fs_rot_y(double r[9], double angle);
void fs_rot_z(double r[9], double angle);

/* Inertia tensor about the centre of mass in Craig's convention: the products
 * of inertia are the integrals of x*y dm etc. and enter with a minus sign. */
void fs_inertia_tensor(double r[9], double ixx, double iyy, double izz, double ixy, double iyz,
                       double ixz);

/* Parallel-axis shift: the inertia about a point displaced by d from the COM,
 * r = ic + m (|d|^2 E - d d^T). r may alias ic. */
void fs_inertia_shift(double r[9], const double ic[9], double m, const double d[3]);

/* Cholesky solve of the n x n symmetric positive definite system M x = b,
 * M row-major (n*n), n <= FS_MAX_DOF. Only the lower triangle of M is read.
 * Returns 0 on success, -1 if M is not positive definite (x untouched).
 * x may alias b. */
#define FS_MAX_DOF 16
int fs_cholesky_solve(int n, const double *m, const double *b, double *x);

/* Cholesky factor L (lower, row-major n*n, upper part zeroed). Returns 0 or -1
 * when M is not positive definite. */
int fs_cholesky_factor(int n, const double *m, double *l);

/* Solve the small dense system A x = b by Gaussian elimination with partial
 * pivoting (A row-major n*n, n <= FS_MAX_DOF). Returns 0, or -1 if singular. */
int fs_lu_solve(int n, const double *a, const double *b, double *x);

#endif
