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

/* Largest angle step taken from an anchor; beyond it libm is called. */
#define TRIG_STEP_MAX 0.0625

/* cos and sin of angle t. With an anchor (t0, c0 = cos t0, s0 = sin t0) and
 * d = t − t0 small, by the angle sums with 1 − cos d and sin d from their
 * Taylor series (the truncation below 3e-19 for |d| <= 1/16):
 *   cos t = c0 − (c0 (1 − cos d) + s0 sin d),  sin t = s0 − (s0 (1 − cos d) − c0 sin d),
 * a few multiplications instead of a libm sincos (~150 instructions), equal
 * to it within a few ulp. An RKN step's later stages move q by ~h q̇. */
static inline void trig_near(double t, double t0, double c0, double s0, double *c, double *s)
{
    const double d = t - t0;
    if (!(fabs(d) <= TRIG_STEP_MAX)) { /* far, or not finite */
        *c = cos(t), *s = sin(t);
        return;
    }
    const double d2 = d * d;
    const double omc = d2 * (1.0 / 2 - d2 * (1.0 / 24 - d2 * (1.0 / 720 - d2 * (1.0 / 40320))));
    const double sd =
        d * (1.0 - d2 * (1.0 / 6 - d2 * (1.0 / 120 - d2 * (1.0 / 5040 - d2 * (1.0 / 362880)))));
    *c = c0 - (c0 * omc + s0 * sd);
    *s = s0 - (s0 * omc - c0 * sd);
}

/* What a kinematics pass does with the cache's trig anchor. */
enum { ANCHOR_USE = 0, ANCHOR_SET = 1, ANCHOR_KEEP = 2 };

/* cos, sin of angle t: from the anchor slot i when there is one (a != NULL),
 * else libm; ANCHOR_SET sets the slot from libm, ANCHOR_KEEP only when t is
 * farther than TRIG_STEP_MAX from it. */
static inline void trig(fs_fw_eval_cache *a, int mode, int i, double t, double *c, double *s)
{
    if (a && (mode == ANCHOR_USE || (mode == ANCHOR_KEEP && fabs(t - a->ta[i]) <= TRIG_STEP_MAX))) {
        trig_near(t, a->ta[i], a->ca[i], a->sa[i], c, s);
        return;
    }
    const double cc = cos(t), ss = sin(t); /* one sincos */
    *c = cc, *s = ss;
    if (a)
        a->ta[i] = t, a->ca[i] = cc, a->sa[i] = ss;
}

void fs_fw_eval_arm_trig(const fs_fw_eval_cache *c, int i, double qi, double *cs, double *sn)
{
    trig_near(qi, c->ta[i], c->ca[i], c->sa[i], cs, sn);
}

/* Kinematics at q; anchor as in fs_fw_eval_cache (NULL: libm only). */
/* a × P and P × a for a link origin P, with the zero terms left out when P
 * lies on the x axis (px): the same numbers as the full cross products. */
static inline void cross_aP(double r[3], const double a[3], const double P[3], int px)
{
    if (px)
        r[0] = 0.0, r[1] = a[2] * P[0], r[2] = -(a[1] * P[0]);
    else
        fs_v3_cross(r, a, P);
}

static inline void cross_Pa(double r[3], const double P[3], const double a[3], int px)
{
    if (px)
        r[0] = 0.0, r[1] = -(P[0] * a[2]), r[2] = P[0] * a[1];
    else
        fs_v3_cross(r, P, a);
}

static inline __attribute__((always_inline)) void kin_fill(const fs_fw_mech *m, const double *q,
                                                           fs_fw_kin *k, fs_fw_eval_cache *anchor,
                                                           int anchor_mode)
{
    const double *qa = q + m->nb;
    const int na = m->n_arm;
    for (int i = 0; i < na; i++) {
        trig(anchor, anchor_mode, i, qa[i], &k->c[i], &k->s[i]);
    }
    if (m->nb) {
        double cx, sx, cy, sy;
        trig(anchor, anchor_mode, na, q[1], &cx, &sx);
        trig(anchor, anchor_mode, na + 1, q[2], &cy, &sy);
        fs_fw_base_rotation(cx, sx, cy, sy, k->rw0);
        k->cx = cx, k->sx = sx;
    } else {
        memcpy(k->rw0, m->rw0, sizeof k->rw0);
        k->cx = 1.0, k->sx = 0.0;
    }
}

/* V + G (+ friction) by one Newton–Euler pass with q̈ = 0 (thesis Sec. 3.1, Eq. 3.4–3.31; Sec. 3.3,
 * Eq. 3.53–3.72, App. B, docs/models.md F3); the same recursion as fs_chain_rne and fs_fw_ne. */
static inline __attribute__((always_inline)) void bias_n(const fs_fw_mech *m, const fs_fw_kin *k,
                                                         const double *qd, double *h, const int nb,
                                                         const int na, const int *tw, const int *px)
{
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
#pragma GCC unroll 8
    for (int i = 0; i < na; i++) {
        const double *P = m->p_link[i], c = k->c[i], sn = k->s[i];
        const int kind = tw[i];
        const fs_link *l = &m->chain.link[i];
        double t1[3], t2[3], acc[3], wn[3], wdn[3], vdn[3];
        cross_aP(t1, wd, P, px[i]);
        cross_aP(t2, w, P, px[i]);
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
#pragma GCC unroll 8
    for (int i = na - 1; i >= 0; i--) {
        const fs_link *l = &m->chain.link[i];
        double fo[3] = {0, 0, 0}, no[3] = {0, 0, 0}, t[3];
        if (i < na - 1) {
            rot(tw[i + 1], k->c[i + 1], k->s[i + 1], f, fo);
            rot(tw[i + 1], k->c[i + 1], k->s[i + 1], n, no);
            cross_Pa(t, m->p_link[i + 1], fo, px[i + 1]);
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
    rot(tw[0], k->c[0], k->s[0], f, f0);
    rot(tw[0], k->c[0], k->s[0], n, n0);
    fs_v3_cross(t, m->p_link[0], f0);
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

/* A spatial inertia about the origin of some frame, in that frame's axes:
 * mass, first moment h = m c and the rotational inertia about the origin as
 * its six entries (xx, yy, zz, xy, yz, xz). */
typedef struct {
    double m, h[3], io[6];
} sp_inertia;

/* The same body seen from the parent frame: v_parent = R v + P with
 * R = Rx(α) Rz(q) (kind, c, s as in rot()). Rotation first (Rz on the
 * symmetric tensor, then the ±π/2 twist as a signed permutation), then the
 * shift of the reference point: with g = R h and w = m P + 2 g,
 *   Io' = R Io Rᵀ + m(|P|² E − P Pᵀ) + 2(P·g) E − P gᵀ − g Pᵀ
 *       = R Io Rᵀ + (P·w) E − ½(P wᵀ + w Pᵀ),     h' = m P + g.
 * Out of line: GCC inlines it into some of crba's unrolled calls or none,
 * as the unit's size moves it, and inlined it costs ~120 instructions more
 * per mass matrix (callgrind). */
static __attribute__((noinline)) void sp_to_parent(int kind, double c, double s, const double P[3],
                                                   int px, const sp_inertia *a, sp_inertia *o)
{
    const double xx = a->io[0], yy = a->io[1], zz = a->io[2];
    const double xy = a->io[3], yz = a->io[4], xz = a->io[5];
    const double cc = c * c, ss = s * s, cs = c * s;
    const double rxx = cc * xx - 2.0 * cs * xy + ss * yy;
    const double ryy = ss * xx + 2.0 * cs * xy + cc * yy;
    const double rxy = cs * (xx - yy) + (cc - ss) * xy;
    const double rxz = c * xz - s * yz, ryz = s * xz + c * yz;
    double t[6];
    if (kind == 1) /* (x, y, z) -> (x, -z, y) */
        t[0] = rxx, t[1] = zz, t[2] = ryy, t[3] = -rxz, t[4] = -ryz, t[5] = rxy;
    else if (kind == 2) /* (x, y, z) -> (x, z, -y) */
        t[0] = rxx, t[1] = zz, t[2] = ryy, t[3] = rxz, t[4] = -ryz, t[5] = -rxy;
    else
        t[0] = rxx, t[1] = ryy, t[2] = zz, t[3] = rxy, t[4] = ryz, t[5] = rxz;
    double g[3], w[3];
    rot(kind, c, s, a->h, g);
    o->m = a->m;
    if (px) { /* P = (P0, 0, 0): the zero terms of the general case left out */
        w[0] = a->m * P[0] + 2.0 * g[0], w[1] = 2.0 * g[1], w[2] = 2.0 * g[2];
        const double pw = P[0] * w[0];
        o->h[0] = a->m * P[0] + g[0], o->h[1] = g[1], o->h[2] = g[2];
        o->io[0] = t[0];
        o->io[1] = t[1] + pw;
        o->io[2] = t[2] + pw;
        o->io[3] = t[3] - 0.5 * (P[0] * w[1]);
        o->io[4] = t[4];
        o->io[5] = t[5] - 0.5 * (P[0] * w[2]);
        return;
    }
    for (int k = 0; k < 3; k++)
        w[k] = a->m * P[k] + 2.0 * g[k];
    const double pw = fs_v3_dot(P, w);
    for (int k = 0; k < 3; k++)
        o->h[k] = a->m * P[k] + g[k];
    o->io[0] = t[0] + (pw - P[0] * w[0]);
    o->io[1] = t[1] + (pw - P[1] * w[1]);
    o->io[2] = t[2] + (pw - P[2] * w[2]);
    o->io[3] = t[3] - 0.5 * (P[0] * w[1] + P[1] * w[0]);
    o->io[4] = t[4] - 0.5 * (P[1] * w[2] + P[2] * w[1]);
    o->io[5] = t[5] - 0.5 * (P[0] * w[2] + P[2] * w[0]);
}

/* A spatial force (n about the child origin, f) in the parent frame. */
static inline void force_to_parent(int kind, double c, double s, const double P[3], int px,
                                   double n[3], double f[3])
{
    double fo[3], no[3], t[3];
    rot(kind, c, s, f, fo);
    rot(kind, c, s, n, no);
    cross_Pa(t, P, fo, px);
    fs_v3_add(n, no, t);
    fs_v3_copy(f, fo);
}

/* Motion (ω, v) of the origin -> wrench (n about the origin, f). */
static inline void sp_apply(const sp_inertia *I, const double w[3], const double v[3], double n[3],
                            double f[3])
{
    const double *io = I->io;
    double t[3];
    n[0] = io[0] * w[0] + io[3] * w[1] + io[5] * w[2];
    n[1] = io[3] * w[0] + io[1] * w[1] + io[4] * w[2];
    n[2] = io[5] * w[0] + io[4] * w[1] + io[2] * w[2];
    fs_v3_cross(t, I->h, v);
    fs_v3_add(n, n, t);
    fs_v3_cross(t, w, I->h);
    for (int k = 0; k < 3; k++)
        f[k] = I->m * v[k] + t[k];
}

/* Exact-mode base block: a_iᵀ I_all a_j for the directions a_0 = (0, e)
 * (bounce, e = world z in frame 0), a_1 = (x̂, 0) (roll), a_2 = (r, 0) with
 * r = (0, cos qx, −sin qx) (pitch), written out without the zero and unit
 * entries of the general sp_apply and dot products (the same numbers). */
static inline void base_block_exact(const sp_inertia *I, const double e[3], const double r[3],
                                    double *M, int n)
{
    const double *io = I->io, *h = I->h, a = r[1], b = r[2];
    const double me[3] = {I->m * e[0], I->m * e[1], I->m * e[2]};
    const double f2[3] = {a * h[2] - b * h[1], b * h[0], -(a * h[0])}; /* r × h */
    const double n21 = io[1] * a + io[4] * b, n22 = io[4] * a + io[2] * b;
    M[0] = fs_v3_dot(e, me);
    M[1] = M[n] = e[1] * -h[2] + e[2] * h[1]; /* e · (x̂ × h) */
    M[2] = M[2 * n] = fs_v3_dot(e, f2);
    M[n + 1] = io[0];
    M[n + 2] = M[2 * n + 1] = io[3] * a + io[5] * b;
    M[2 * n + 2] = a * n21 + b * n22;
}

/* ic[j] = bodies j..na-1 about the origin of frame j, in frame j. */
static inline __attribute__((always_inline)) void composites_n(const fs_fw_mech *m,
                                                               const fs_fw_kin *k, sp_inertia *ic,
                                                               const int na, const int *tw,
                                                               const int *px)
{
#pragma GCC unroll 8
    for (int j = na - 1; j >= 0; j--) {
        sp_inertia *d = &ic[j];
        if (j < na - 1)
            sp_to_parent(tw[j + 1], k->c[j + 1], k->s[j + 1], m->p_link[j + 1], px[j + 1],
                         &ic[j + 1], d);
        else
            memset(d, 0, sizeof *d);
        d->m += m->chain.link[j].mass;
        for (int e = 0; e < 3; e++)
            d->h[e] += m->lh[j][e];
        for (int e = 0; e < 6; e++)
            d->io[e] += m->lio[j][e];
    }
}

/* composites_n with the shape arguments of the other two (nb unused). */
#define composites_nb(m, k, ic, nb, na, tw, px) composites_n(m, k, ic, na, tw, px)

/* CRBA with the composite inertias in each link's own frame (Featherstone's
 * form): the link rotations stay sparse (rot()), a link's own inertia about
 * its origin is a constant of the mechanism (fs_fw_mech.lio), and the
 * column of joint j is its composite force I_j ẑ carried down the chain.
 * M[hi][lo] = s_loᵀ I_hi s_hi, the coefficient of q̈_lo in the equation of
 * the outer coordinate hi. */
static inline __attribute__((always_inline)) void crba_n(const fs_fw_mech *m, const fs_fw_kin *k,
                                                         int thesis_sym, double *M, const int nb,
                                                         const int na, const int *tw, const int *px)
{
    const int n = nb + na;
    sp_inertia ic[FS_CHAIN_MAX_LINKS];
    composites_n(m, k, ic, na, tw, px);

    /* Base columns (compliant): motion directions a and, for the thesis's
     * faithful base equations, row covectors r (thesis Sec. 3.3, Eq. 3.53–3.72, App. B,
     * docs/models.md F3), in frame 0. */
    double aw[3][3] = {{0}}, av[3][3] = {{0}}, rw[3][3] = {{0}}, rv[3][3] = {{0}};
    const int raw_rows = nb && !thesis_sym && !m->exact;
    if (nb) {
        const double *rw0 = k->rw0;
        const double ezw[3] = {rw0[6], rw0[7], rw0[8]}; /* world z in frame 0 */
        if (m->exact) {
            fs_v3_copy(av[0], ezw);
            fs_v3_set(aw[1], 1, 0, 0);
            fs_v3_set(aw[2], 0, k->cx, -k->sx);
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
    }

    /* Arm rows: the composite force of joint j, I_j ẑ = (io ẑ, ẑ × h), in
     * frame j, then in frames j-1 … 0 (arm columns: its z moment there) and
     * in the base frame (base columns). */
#pragma GCC unroll 8
    for (int j = 0; j < na; j++) {
        const int hi = nb + j;
        const sp_inertia *I = &ic[j];
        double nn[3] = {I->io[5], I->io[4], I->io[2]}, ff[3] = {-I->h[1], I->h[0], 0.0};
        M[hi * n + hi] = nn[2];
#pragma GCC unroll 8
        for (int l = j - 1; l >= 0; l--) {
            force_to_parent(tw[l + 1], k->c[l + 1], k->s[l + 1], m->p_link[l + 1], px[l + 1], nn,
                            ff);
            M[hi * n + nb + l] = M[(nb + l) * n + hi] = nn[2];
        }
        if (!nb)
            continue;
        force_to_parent(tw[0], k->c[0], k->s[0], m->p_link[0], px[0], nn, ff);
        /* a_loᵀ (nn, ff) with the zero and unit entries of a_lo left out
         * (the same numbers as the full dot products). */
        if (m->exact) {
            M[hi * n + 0] = fs_v3_dot(av[0], ff);
            M[hi * n + 1] = nn[0];
            M[hi * n + 2] = k->cx * nn[1] - k->sx * nn[2];
        } else {
            M[hi * n + 0] = ff[2], M[hi * n + 1] = nn[0], M[hi * n + 2] = nn[1];
        }
        for (int lo = 0; lo < 3; lo++)
            /* The raw faithful matrix has its own base rows: r_loᵀ I_hi s_hi. */
            M[lo * n + hi] =
                raw_rows ? fs_v3_dot(rw[lo], nn) + fs_v3_dot(rv[lo], ff) : M[hi * n + lo];
    }
    /* Base block: raw[i][j] = r_iᵀ I_all a_j; the thesis takes the lower-index
     * row (thesis Eq. 3.51–3.52, 3.72, App. B, docs/models.md F3), which in exact mode is the same
     * number. */
    if (nb) {
        sp_inertia all;
        sp_to_parent(tw[0], k->c[0], k->s[0], m->p_link[0], px[0], &ic[0], &all);
        all.m += m->m0;
        all.io[0] += m->i0[0], all.io[1] += m->i0[4], all.io[2] += m->i0[8];
        all.io[3] += m->i0[1], all.io[4] += m->i0[5], all.io[5] += m->i0[2];
        if (m->exact) {
            base_block_exact(&all, av[0], aw[2], M, n);
            return;
        }
        double an[3][3], af[3][3];
        for (int j = 0; j < 3; j++)
            sp_apply(&all, aw[j], av[j], an[j], af[j]);
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) {
                int r = raw_rows ? i : (i < j ? i : j);
                int c = raw_rows ? j : (i < j ? j : i);
                M[i * n + j] = fs_v3_dot(rw[r], an[c]) + fs_v3_dot(rv[r], af[c]);
            }
    }
}

/* bias, composites and CRBA compiled for each shape (fs_fw_mech.layout): the loop bounds are
 * constants and, for Table 3.1's links (table_links), so are the twists and origin kinds, so
 * their branches fold away. The operations and their order stay those of the loops above: the
 * results are bit-identical (test_fw_dynamics). */
static const int TW5[5] = {0, 1, 0, 0, 2}, PX5[5] = {0, 1, 1, 1, 1};

#define FS_FW_SHAPES(CALL, m, ...)                                                                 \
    switch ((m)->layout) {                                                                         \
    case FS_FW_LAYOUT_ARM5_BASE:                                                                   \
        if ((m)->table_links)                                                                      \
            CALL(__VA_ARGS__, 3, 5, TW5, PX5);                                                     \
        else                                                                                       \
            CALL(__VA_ARGS__, 3, 5, (m)->twist, (m)->p_on_x);                                      \
        break;                                                                                     \
    case FS_FW_LAYOUT_ARM5:                                                                        \
        if ((m)->table_links)                                                                      \
            CALL(__VA_ARGS__, 0, 5, TW5, PX5);                                                     \
        else                                                                                       \
            CALL(__VA_ARGS__, 0, 5, (m)->twist, (m)->p_on_x);                                      \
        break;                                                                                     \
    case FS_FW_LAYOUT_ARM3_BASE:                                                                   \
        if ((m)->table_links)                                                                      \
            CALL(__VA_ARGS__, 3, 3, TW5, PX5);                                                     \
        else                                                                                       \
            CALL(__VA_ARGS__, 3, 3, (m)->twist, (m)->p_on_x);                                      \
        break;                                                                                     \
    default:                                                                                       \
        if ((m)->table_links)                                                                      \
            CALL(__VA_ARGS__, 0, 3, TW5, PX5);                                                     \
        else                                                                                       \
            CALL(__VA_ARGS__, 0, 3, (m)->twist, (m)->p_on_x);                                      \
        break;                                                                                     \
    }

static void bias(const fs_fw_mech *m, const fs_fw_kin *k, const double *qd, double *h)
{
    FS_FW_SHAPES(bias_n, m, m, k, qd, h)
}

static void composites(const fs_fw_mech *m, const fs_fw_kin *k, sp_inertia *ic)
{
    FS_FW_SHAPES(composites_nb, m, m, k, ic)
}

static void crba(const fs_fw_mech *m, const fs_fw_kin *k, int thesis_sym, double *M)
{
    FS_FW_SHAPES(crba_n, m, m, k, thesis_sym, M)
}

void fs_fw_mass_matrix_crba(const fs_fw_mech *m, const double *q, int thesis_sym, double *M)
{
    fs_fw_kin k;
    kin_fill(m, q, &k, NULL, ANCHOR_USE);
    crba(m, &k, thesis_sym, M);
}

void fs_fw_bias_fast(const fs_fw_mech *m, const double *q, const double *qd, double *h)
{
    fs_fw_kin k;
    kin_fill(m, q, &k, NULL, ANCHOR_USE);
    bias(m, &k, qd, h);
}

void fs_fw_mass_diagonal_gravity(const fs_fw_mech *m, const double *q, double *mdiag, double *G)
{
    static const double zero[FS_FW_NMAX] = {0};
    fs_fw_kin k;
    kin_fill(m, q, &k, NULL, ANCHOR_USE);
    bias(m, &k, zero, G);
    if (m->nb) { /* base rows need the base block: the whole matrix */
        double M[FS_FW_NMAX * FS_FW_NMAX];
        crba(m, &k, 1, M);
        for (int i = 0; i < m->n; i++)
            mdiag[i] = M[i * m->n + i];
        return;
    }
    /* Fixed base: the diagonal is each composite's z-z inertia (crba's M_jj). Zeroed first: the
     * compiler cannot see that composites() fills the n_arm entries read below. */
    sp_inertia ic[FS_CHAIN_MAX_LINKS] = {0};
    composites(m, &k, ic);
    for (int j = 0; j < m->n_arm; j++)
        mdiag[j] = ic[j].io[2];
}

/* Cholesky factor with reciprocal pivots (no divisions in the solves).
 * Written for a compile-time n (see the dispatchers below); the unroll
 * pragmas make GCC flatten the short triangular loops completely (it stops
 * short of that on its own), which halves their cost. */
static inline int chol_factor_n(const int n, const double *M, double *L, double *inv)
{
#pragma GCC unroll 8
    for (int j = 0; j < n; j++) {
        double s = M[j * n + j];
#pragma GCC unroll 8
        for (int k = 0; k < j; k++)
            s -= L[j * n + k] * L[j * n + k];
        if (!(s > 0.0)) /* NaN fails too */
            return -1;
        double ljj = sqrt(s);
        L[j * n + j] = ljj;
        inv[j] = 1.0 / ljj;
#pragma GCC unroll 8
        for (int i = j + 1; i < n; i++) {
            double t = M[i * n + j];
#pragma GCC unroll 8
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
#pragma GCC unroll 8
    for (int i = 0; i < n; i++) { /* L y = b (Eq. 6.13–6.14) */
        double s = b[i];
#pragma GCC unroll 8
        for (int k = 0; k < i; k++)
            s -= L[i * n + k] * y[k];
        y[i] = s * inv[i];
    }
#pragma GCC unroll 8
    for (int i = n - 1; i >= 0; i--) { /* Lᵀ x = y (Eq. 6.15–6.16) */
        double s = y[i];
#pragma GCC unroll 8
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

static inline __attribute__((always_inline)) void
chol_solve(int n, const double *L, const double *inv, const double *b, double *x)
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

const fs_fw_kin *fs_fw_eval_at(const fs_fw_mech *m, fs_fw_eval_cache *c, const double *q)
{
    const int n = m->n;
    if (c->valid >= 2) {
        /* M held: the kinematics follow q, from the held pose's trig anchor. */
        if (memcmp(c->q, q, sizeof(double) * (size_t)n) != 0) {
            kin_fill(m, q, &c->kin, c, ANCHOR_USE);
            memcpy(c->q, q, sizeof(double) * (size_t)n);
        }
        return &c->kin;
    }
    if (!c->valid || memcmp(c->q, q, sizeof(double) * (size_t)n) != 0) {
        /* New configuration: kinematics, M and its factor. RKN's stages 2
         * and 3 share q, so they reuse all of this; the first configuration
         * since the cache was emptied anchors the trig of the others. */
        double M[FS_FW_NMAX * FS_FW_NMAX];
        kin_fill(m, q, &c->kin, c, c->valid ? ANCHOR_USE : ANCHOR_SET);
        crba(m, &c->kin, 1, M);
        memcpy(c->q, q, sizeof(double) * (size_t)n);
        c->valid = chol_factor(n, M, c->L, c->inv) == 0 ? 1 : -1;
    }
    if (c->valid < 0) {
        c->valid = 0;
        return NULL;
    }
    return &c->kin;
}

int fs_fw_eval_hold(const fs_fw_mech *m, fs_fw_eval_cache *c, const double *qm,
                    fs_fw_trig_anchor *a)
{
    c->valid = 0;
    if (!a || !a->valid) {
        if (!fs_fw_eval_at(m, c, qm))
            return -1;
    } else {
        /* fs_fw_eval_at's new-configuration branch, from a's anchor. */
        const int n = m->n;
        double M[FS_FW_NMAX * FS_FW_NMAX];
        memcpy(c->ta, a->t, sizeof c->ta);
        memcpy(c->ca, a->c, sizeof c->ca);
        memcpy(c->sa, a->s, sizeof c->sa);
        kin_fill(m, qm, &c->kin, c, ANCHOR_KEEP);
        crba(m, &c->kin, 1, M);
        memcpy(c->q, qm, sizeof(double) * (size_t)n);
        if (chol_factor(n, M, c->L, c->inv) != 0)
            return -1;
    }
    if (a) {
        /* The slots kin_fill uses (arm joints, roll, pitch); the others of
         * c are not set and stay as a has them. */
        const size_t used = sizeof(double) * (size_t)(m->n_arm + 2);
        memcpy(a->t, c->ta, used);
        memcpy(a->c, c->ca, used);
        memcpy(a->s, c->sa, used);
        a->valid = 1;
    }
    c->valid = 2;
    return 0;
}

int fs_fw_eval_hold_bias(const fs_fw_mech *m, fs_fw_eval_cache *c, const double *qm,
                         const double *qdm, fs_fw_trig_anchor *a)
{
    if (fs_fw_eval_hold(m, c, qm, a) != 0)
        return -1;
    bias(m, &c->kin, qdm, c->hb); /* c->kin is still the held pose's */
    c->valid = 3;
    return 0;
}

int fs_fw_forward_dynamics_cached(const fs_fw_mech *m, fs_fw_eval_cache *c, const double *q,
                                  const double *qd, const double *T, double *qdd)
{
    const int n = m->n;
    if (!fs_fw_eval_at(m, c, q))
        return -1;
    double h[FS_FW_NMAX], b[FS_FW_NMAX];
    const double *hq = c->hb;
    if (c->valid != 3) {
        bias(m, &c->kin, qd, h);
        hq = h;
    }
    for (int i = 0; i < n; i++)
        b[i] = T[i] - hq[i];
    chol_solve(n, c->L, c->inv, b, qdd);
    return 0;
}

void fs_fw_eval_bias(const fs_fw_mech *m, const fs_fw_eval_cache *c, const double *qd, double *h)
{
    bias(m, &c->kin, qd, h);
}

void fs_fw_forward_dynamics_bias(const fs_fw_mech *m, const fs_fw_eval_cache *c, const double *T,
                                 const double *h, double *qdd)
{
    const int n = m->n;
    double b[FS_FW_NMAX];
    for (int i = 0; i < n; i++)
        b[i] = T[i] - h[i];
    chol_solve(n, c->L, c->inv, b, qdd);
}

void fs_fw_forward_dynamics_held(const fs_fw_mech *m, const fs_fw_eval_cache *c, const double *T,
                                 double *qdd)
{
    fs_fw_forward_dynamics_bias(m, c, T, c->hb, qdd);
}

int fs_fw_forward_dynamics(const fs_fw_mech *m, const double *q, const double *qd, const double *T,
                           double *qdd)
{
    fs_fw_eval_cache c;
    c.valid = 0;
    return fs_fw_forward_dynamics_cached(m, &c, q, qd, T, qdd);
}
