/* fw_eval.c — the fast path of the equations of motion: one evaluation of
 * M(q) and V + G at (q, q̇) with the joint trigonometry done once, the bias by
 * a single Newton–Euler pass over cached link transforms, and M by the
 * composite-rigid-body method. fw_dynamics.c's fs_fw_ne / fs_fw_mass_matrix
 * (through the core chain) are the reference it is tested against. */
#include <string.h>

#include "core/linalg.h"
#include "fw_dynamics.h"

/* The link rotations are R_i = Rx(α_i) Rz(q_i) with α_i ∈ {0, +π/2, −π/2}
 * (Table 3.1), so R_i v and R_iᵀ v need four multiplications, not nine.
 * kind: 0 (α = 0), 1 (+π/2), 2 (−π/2); c, s = cos q_i, sin q_i.
 * r must not alias v. */
static inline void rot(int kind, double c, double s, const double v[3], double r[3])
{
    const double t = s * v[0] + c * v[1];
    r[0] = c * v[0] - s * v[1];
    if (kind == 1)
        r[1] = -v[2], r[2] = t;
    else if (kind == 2)
        r[1] = v[2], r[2] = -t;
    else
        r[1] = t, r[2] = v[2];
}

static inline void rot_t(int kind, double c, double s, const double v[3], double r[3])
{
    double u, w;
    if (kind == 1)
        u = v[2], w = -v[1];
    else if (kind == 2)
        u = -v[2], w = v[1];
    else
        u = v[1], w = v[2];
    r[0] = c * v[0] + s * u;
    r[1] = -s * v[0] + c * u;
    r[2] = w;
}

static void kin_fill(const fs_fw_mech *m, const double *q, fs_fw_kin *k)
{
    const double *qa = q + m->nb;
    for (int i = 0; i < m->n_arm; i++) {
        const double c = cos(qa[i]), s = sin(qa[i]);
        const int kind = m->twist[i];
        k->c[i] = c, k->s[i] = s;
        fs_v3_copy(k->P[i], m->p_link[i]);
        if (i == 0) {
            /* r0[0] = R_0: its rows are R_0ᵀ applied to the rows of I. */
            const double e[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
            for (int j = 0; j < 3; j++)
                rot_t(kind, c, s, e[j], &k->r0[0][3 * j]);
            fs_v3_copy(k->p0[0], k->P[0]);
        } else {
            /* Row j of r0[i-1] R_i is R_iᵀ (row j of r0[i-1]). */
            double t[3];
            for (int j = 0; j < 3; j++)
                rot_t(kind, c, s, &k->r0[i - 1][3 * j], &k->r0[i][3 * j]);
            fs_m3_mulv(t, k->r0[i - 1], k->P[i]);
            fs_v3_add(k->p0[i], k->p0[i - 1], t);
        }
    }
    if (m->nb) {
        const double cx = cos(q[1]), sx = sin(q[1]), cy = cos(q[2]), sy = sin(q[2]);
        /* Eq. 3.54: Ry(qy) Rx(qx) */
        double *r = k->rw0;
        r[0] = cy, r[1] = sy * sx, r[2] = sy * cx;
        r[3] = 0.0, r[4] = cx, r[5] = -sx;
        r[6] = -sy, r[7] = cy * sx, r[8] = cy * cx;
        k->cx = cx, k->sx = sx;
    } else {
        memcpy(k->rw0, m->rw0, sizeof k->rw0);
        k->cx = 1.0, k->sx = 0.0;
    }
}

/* V + G (+ friction) by one Newton–Euler pass with q̈ = 0 (spec §3.1–3.3);
 * the same recursion as fs_chain_rne and fs_fw_ne. */
static void bias(const fs_fw_mech *m, const fs_fw_kin *k, const double *qd, double *h)
{
    const int nb = m->nb, na = m->n_arm;
    const double g = m->g;
    double w[3], wd[3], vd[3];
    const double *qad = qd + nb;
    if (nb) {
        const double qxd = qd[1], qyd = qd[2];
        if (m->exact) {
            fs_v3_set(w, qxd, qyd * k->cx, -qyd * k->sx);
            fs_v3_set(wd, 0.0, -qyd * qxd * k->sx, -qyd * qxd * k->cx);
        } else {
            fs_v3_set(w, qxd, qyd, 0.0);
            fs_v3_set(wd, 0.0, 0.0, 0.0);
        }
    } else {
        fs_v3_set(w, 0, 0, 0);
        fs_v3_set(wd, 0, 0, 0);
    }
    /* Upward g (Craig's trick) in frame 0: Rw0ᵀ (0, 0, g). */
    fs_v3_set(vd, g * k->rw0[6], g * k->rw0[7], g * k->rw0[8]);
    const double w0[3] = {w[0], w[1], w[2]}, wd0[3] = {wd[0], wd[1], wd[2]};
    const double vd0[3] = {vd[0], vd[1], vd[2]};

    double F[FS_CHAIN_MAX_LINKS][3], N[FS_CHAIN_MAX_LINKS][3];
    for (int i = 0; i < na; i++) {
        const double *P = k->P[i], c = k->c[i], sn = k->s[i];
        const int kind = m->twist[i];
        const fs_link *l = &m->chain.link[i];
        double t1[3], t2[3], acc[3], wn[3], wdn[3], vdn[3];
        fs_v3_cross(t1, wd, P);
        fs_v3_cross(t2, w, P);
        fs_v3_cross(acc, w, t2);
        fs_v3_add(acc, acc, t1);
        fs_v3_add(acc, acc, vd);
        rot_t(kind, c, sn, acc, vdn);
        rot_t(kind, c, sn, w, wn);
        rot_t(kind, c, sn, wd, wdn);
        /* ω̇' += (Rᵀω) × q̇ẑ = (wn_y q̇, −wn_x q̇, 0) */
        wdn[0] += wn[1] * qad[i];
        wdn[1] -= wn[0] * qad[i];
        wn[2] += qad[i];
        fs_v3_copy(w, wn);
        fs_v3_copy(wd, wdn);
        fs_v3_copy(vd, vdn);
        double vdc[3], iw[3];
        fs_v3_cross(t1, wd, l->com);
        fs_v3_cross(t2, w, l->com);
        fs_v3_cross(vdc, w, t2);
        fs_v3_add(vdc, vdc, t1);
        fs_v3_add(vdc, vdc, vd);
        fs_v3_scale(F[i], vdc, l->mass);
        fs_m3_mulv(iw, l->inertia, w);
        fs_m3_mulv(N[i], l->inertia, wd);
        fs_v3_cross(t1, w, iw);
        fs_v3_add(N[i], N[i], t1);
    }
    double f[3] = {0, 0, 0}, n[3] = {0, 0, 0};
    for (int i = na - 1; i >= 0; i--) {
        const fs_link *l = &m->chain.link[i];
        double fo[3] = {0, 0, 0}, no[3] = {0, 0, 0}, t[3];
        if (i < na - 1) {
            rot(m->twist[i + 1], k->c[i + 1], k->s[i + 1], f, fo);
            rot(m->twist[i + 1], k->c[i + 1], k->s[i + 1], n, no);
            fs_v3_cross(t, k->P[i + 1], fo);
            fs_v3_add(no, no, t);
        }
        fs_v3_cross(t, l->com, F[i]);
        fs_v3_add(n, N[i], no);
        fs_v3_add(n, n, t);
        fs_v3_add(f, fo, F[i]);
        h[nb + i] = n[2] + m->bj[i] * qad[i];
    }
    if (!nb)
        return;
    /* Body 0 and the base rows (Eq. 3.61–3.66), as in fs_fw_ne. */
    double f0[3], n0[3], t[3], iw[3], iwd[3];
    rot(m->twist[0], k->c[0], k->s[0], f, f0);
    rot(m->twist[0], k->c[0], k->s[0], n, n0);
    fs_v3_cross(t, k->P[0], f0);
    fs_v3_add(n0, n0, t);
    fs_m3_mulv(iwd, m->i0, wd0);
    fs_m3_mulv(iw, m->i0, w0);
    fs_v3_cross(t, w0, iw);
    for (int i = 0; i < 3; i++) {
        f0[i] += m->m0 * vd0[i];
        n0[i] += iwd[i] + t[i];
    }
    const double *r = k->rw0;
    h[0] = r[6] * f0[0] + r[7] * f0[1] + r[8] * f0[2];
    h[1] = m->exact ? n0[0] : r[0] * n0[0] + r[1] * n0[1] + r[2] * n0[2];
    h[2] = r[3] * n0[0] + r[4] * n0[1] + r[5] * n0[2];
}

/* ------------------------------------------------ composite rigid bodies */

/* A spatial inertia about the origin of frame 0: mass, first moment m c and
 * the rotational inertia about the origin. */
typedef struct {
    double m, h[3], io[9];
} sp_inertia;

/* Motion (ω, v) of frame 0's origin -> wrench (n about the origin, f). */
static void sp_apply(const sp_inertia *I, const double w[3], const double v[3], double n[3],
                     double f[3])
{
    double t[3];
    fs_m3_mulv(n, I->io, w);
    fs_v3_cross(t, I->h, v);
    fs_v3_add(n, n, t);
    fs_v3_cross(t, w, I->h);
    for (int k = 0; k < 3; k++)
        f[k] = I->m * v[k] + t[k];
}

static void sp_add(sp_inertia *a, const sp_inertia *b)
{
    a->m += b->m;
    for (int k = 0; k < 3; k++)
        a->h[k] += b->h[k];
    for (int k = 0; k < 9; k++)
        a->io[k] += b->io[k];
}

/* CRBA given the link poses in frame 0 and the base rotation (compliant). */
static void crba(const fs_fw_mech *m, const double r0[][9], const double p0[][3],
                 const double rw0[9], double cx, double sx, int thesis_sym, double *M)
{
    const int nb = m->nb, na = m->n_arm, n = m->n;

    /* Composite inertias: ic[k] = bodies k..na-1 (arm), ic_all = + base. */
    sp_inertia ic[FS_CHAIN_MAX_LINKS + 1];
    memset(&ic[na], 0, sizeof ic[na]);
    for (int k = na - 1; k >= 0; k--) {
        const fs_link *l = &m->chain.link[k];
        const double *R = r0[k], mk = l->mass;
        double c[3], t[3], T[9];
        fs_m3_mulv(t, R, l->com);
        fs_v3_add(c, p0[k], t);
        /* R I Rᵀ (symmetric: six entries) plus the shift to the origin,
         * m (|c|² E − c cᵀ), accumulated onto the outer subtree. */
        fs_m3_mul(T, R, l->inertia);
        const double a00 = T[0] * R[0] + T[1] * R[1] + T[2] * R[2];
        const double a01 = T[0] * R[3] + T[1] * R[4] + T[2] * R[5];
        const double a02 = T[0] * R[6] + T[1] * R[7] + T[2] * R[8];
        const double a11 = T[3] * R[3] + T[4] * R[4] + T[5] * R[5];
        const double a12 = T[3] * R[6] + T[4] * R[7] + T[5] * R[8];
        const double a22 = T[6] * R[6] + T[7] * R[7] + T[8] * R[8];
        const double cc = fs_v3_dot(c, c);
        sp_inertia *d = &ic[k];
        *d = ic[k + 1];
        d->m += mk;
        fs_v3_addscaled(d->h, c, mk);
        d->io[0] += a00 + mk * (cc - c[0] * c[0]);
        d->io[4] += a11 + mk * (cc - c[1] * c[1]);
        d->io[8] += a22 + mk * (cc - c[2] * c[2]);
        const double o01 = a01 - mk * c[0] * c[1], o02 = a02 - mk * c[0] * c[2],
                     o12 = a12 - mk * c[1] * c[2];
        d->io[1] += o01, d->io[3] += o01;
        d->io[2] += o02, d->io[6] += o02;
        d->io[5] += o12, d->io[7] += o12;
    }

    /* Motion subspaces s (the velocity map) and, for faithful base columns,
     * the acceleration directions a and row covectors r of the thesis's
     * base equations (spec §3.3). Index order = generalized coordinates. */
    double sw[FS_FW_NMAX][3], sv[FS_FW_NMAX][3]; /* s = a for arm joints and exact base */
    double aw[3][3], av[3][3], rw[3][3], rv[3][3];
    for (int j = 0; j < na; j++) {
        double z[3] = {r0[j][2], r0[j][5], r0[j][8]};
        fs_v3_copy(sw[nb + j], z);
        fs_v3_cross(sv[nb + j], p0[j], z); /* v of the origin = p × z */
    }
    sp_inertia all;
    if (nb) {
        all = ic[0];
        sp_inertia base = {.m = m->m0};
        memcpy(base.io, m->i0, sizeof base.io);
        sp_add(&all, &base);
        const double ezw[3] = {rw0[6], rw0[7], rw0[8]}; /* world z in frame 0 */
        for (int i = 0; i < 3; i++)
            for (int k = 0; k < 3; k++)
                aw[i][k] = av[i][k] = rw[i][k] = rv[i][k] = 0.0;
        if (m->exact) {
            fs_v3_copy(av[0], ezw);
            fs_v3_set(aw[1], 1, 0, 0);
            fs_v3_set(aw[2], 0, cx, -sx);
            for (int i = 0; i < 3; i++)
                fs_v3_copy(rw[i], aw[i]), fs_v3_copy(rv[i], av[i]);
        } else {
            fs_v3_set(av[0], 0, 0, 1); /* bounce along the base z axis */
            fs_v3_set(aw[1], 1, 0, 0);
            fs_v3_set(aw[2], 0, 1, 0);
            fs_v3_copy(rv[0], ezw); /* world-frame components of f0, n0 */
            fs_v3_set(rw[1], rw0[0], rw0[1], rw0[2]);
            fs_v3_set(rw[2], rw0[3], rw0[4], rw0[5]);
        }
        for (int i = 0; i < 3; i++)
            fs_v3_copy(sw[i], aw[i]), fs_v3_copy(sv[i], av[i]);
    }

    /* Arm rows: M[hi][lo] = s_hiᵀ I_hi a_lo = a_loᵀ (I_hi s_hi) (the spatial
     * inertia is symmetric), the coefficient of q̈_lo in the equation of the
     * outer coordinate hi; one inertia product per row. */
    for (int hi = nb; hi < n; hi++) {
        double nn[3], ff[3];
        sp_apply(&ic[hi - nb], sw[hi], sv[hi], nn, ff);
        for (int lo = 0; lo <= hi; lo++) {
            double v = fs_v3_dot(sw[lo], nn) + fs_v3_dot(sv[lo], ff);
            M[hi * n + lo] = v;
            /* The raw faithful matrix has its own base rows: r_loᵀ I_hi s_hi. */
            M[lo * n + hi] = (lo < nb && !thesis_sym && !m->exact)
                                 ? fs_v3_dot(rw[lo], nn) + fs_v3_dot(rv[lo], ff)
                                 : v;
        }
    }
    /* Base block: raw[i][j] = r_iᵀ I_all a_j; the thesis takes the lower-index
     * row (spec §3.4), which in exact mode is the same number. */
    if (nb) {
        double an[3][3], af[3][3];
        for (int j = 0; j < nb; j++)
            sp_apply(&all, sw[j], sv[j], an[j], af[j]);
        for (int i = 0; i < nb; i++)
            for (int j = 0; j < nb; j++) {
                int r = (thesis_sym || m->exact) ? (i < j ? i : j) : i;
                int c = (thesis_sym || m->exact) ? (i < j ? j : i) : j;
                M[i * n + j] = fs_v3_dot(rw[r], an[c]) + fs_v3_dot(rv[r], af[c]);
            }
    }
}

void fs_fw_mass_matrix_crba(const fs_fw_mech *m, const double *q, int thesis_sym, double *M)
{
    fs_fw_kin k;
    kin_fill(m, q, &k);
    crba(m, (const double(*)[9])k.r0, (const double(*)[3])k.p0, k.rw0, k.cx, k.sx, thesis_sym, M);
}

void fs_fw_bias_fast(const fs_fw_mech *m, const double *q, const double *qd, double *h)
{
    fs_fw_kin k;
    kin_fill(m, q, &k);
    bias(m, &k, qd, h);
}

/* Cholesky factor with reciprocal pivots (no divisions in the solves).
 * Written for a compile-time n (see the dispatchers below) so the compiler
 * unrolls the short loops. */
static inline int chol_factor_n(const int n, const double *M, double *L, double *inv)
{
    for (int j = 0; j < n; j++) {
        double s = M[j * n + j];
        for (int k = 0; k < j; k++)
            s -= L[j * n + k] * L[j * n + k];
        if (!(s > 0.0)) /* NaN fails too */
            return -1;
        double ljj = sqrt(s);
        L[j * n + j] = ljj;
        inv[j] = 1.0 / ljj;
        for (int i = j + 1; i < n; i++) {
            double t = M[i * n + j];
            for (int k = 0; k < j; k++)
                t -= L[i * n + k] * L[j * n + k];
            L[i * n + j] = t * inv[j];
        }
    }
    return 0;
}

static inline void chol_solve_n(const int n, const double *L, const double *inv, const double *b,
                                double *x)
{
    double y[FS_FW_NMAX];
    for (int i = 0; i < n; i++) { /* L y = b (Eq. 6.13–6.14) */
        double s = b[i];
        for (int k = 0; k < i; k++)
            s -= L[i * n + k] * y[k];
        y[i] = s * inv[i];
    }
    for (int i = n - 1; i >= 0; i--) { /* Lᵀ x = y (Eq. 6.15–6.16) */
        double s = y[i];
        for (int k = i + 1; k < n; k++)
            s -= L[k * n + i] * x[k];
        x[i] = s * inv[i];
    }
}

static int chol_factor(int n, const double *M, double *L, double *inv)
{
    switch (n) {
    case 3:
        return chol_factor_n(3, M, L, inv);
    case 5:
        return chol_factor_n(5, M, L, inv);
    case 6:
        return chol_factor_n(6, M, L, inv);
    case 8:
        return chol_factor_n(8, M, L, inv);
    default:
        return chol_factor_n(n, M, L, inv);
    }
}

static void chol_solve(int n, const double *L, const double *inv, const double *b, double *x)
{
    switch (n) {
    case 3:
        chol_solve_n(3, L, inv, b, x);
        break;
    case 5:
        chol_solve_n(5, L, inv, b, x);
        break;
    case 6:
        chol_solve_n(6, L, inv, b, x);
        break;
    case 8:
        chol_solve_n(8, L, inv, b, x);
        break;
    default:
        chol_solve_n(n, L, inv, b, x);
        break;
    }
}

int fs_fw_forward_dynamics_cached(const fs_fw_mech *m, fs_fw_eval_cache *c, const double *q,
                                  const double *qd, const double *T, double *qdd)
{
    const int n = m->n;
    if (!c->valid || memcmp(c->q, q, sizeof(double) * (size_t)n) != 0) {
        /* New configuration: kinematics, M and its factor. RKN's stages 2
         * and 3 share q, so they reuse all of this. */
        double M[FS_FW_NMAX * FS_FW_NMAX];
        kin_fill(m, q, &c->kin);
        crba(m, (const double(*)[9])c->kin.r0, (const double(*)[3])c->kin.p0, c->kin.rw0, c->kin.cx,
             c->kin.sx, 1, M);
        memcpy(c->q, q, sizeof(double) * (size_t)n);
        c->valid = chol_factor(n, M, c->L, c->inv) == 0 ? 1 : -1;
    }
    if (c->valid < 0) {
        c->valid = 0;
        return -1;
    }
    double h[FS_FW_NMAX], b[FS_FW_NMAX];
    bias(m, &c->kin, qd, h);
    for (int i = 0; i < n; i++)
        b[i] = T[i] - h[i];
    chol_solve(n, c->L, c->inv, b, qdd);
    return 0;
}

int fs_fw_forward_dynamics(const fs_fw_mech *m, const double *q, const double *qd, const double *T,
                           double *qdd)
{
    fs_fw_eval_cache c;
    c.valid = 0;
    return fs_fw_forward_dynamics_cached(m, &c, q, qd, T, qdd);
}
