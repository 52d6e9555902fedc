/* fw_contact.c — wheel and tool contacts with the terrain (fw_contact.h). */
#include "fw_contact.h"

#include <string.h>

#include "core/linalg.h"
#include "fw_terrain.h"

void fs_fw_frames_at(const fs_fw_mech *m, const double *c, const double *s, const double rw0[9],
                     const double *q, const double *qd, int level, fs_fw_frames *f)
{
    static const double zeros[FS_FW_NMAX] = {0};
    if (!qd)
        qd = zeros;
    const int nb = m->nb, na = m->n_arm;
    memcpy(f->R[0], rw0, sizeof f->R[0]);
    fs_v3_set(f->o[0], 0.0, 0.0, nb ? q[0] : 0.0);
    fs_v3_set(f->v[0], 0.0, 0.0, nb ? qd[0] : 0.0);
    if (nb && m->exact) {
        /* ω = q̇x (Ry e_x) + q̇y e_y for wR0 = Ry(qy) Rx(qx) (Eq. 3.54) */
        fs_v3_set(f->base_axis_x, rw0[0], rw0[3], rw0[6]);
        fs_v3_set(f->w[0], qd[1] * rw0[0], qd[2], qd[1] * rw0[6]);
    } else {
        /* faithful (small-angle, world-frame rows, App. B) or fixed */
        fs_v3_set(f->base_axis_x, 1.0, 0.0, 0.0);
        fs_v3_set(f->w[0], nb ? qd[1] : 0.0, nb ? qd[2] : 0.0, 0.0);
    }
    if (level == FS_FW_FRAMES_BASE)
        return;
    for (int i = 0; i < na; i++) {
        /* Modified DH: R_i+1 = R_i Rx(α_i) Rz(q_i) with α_i ∈ {0, ±π/2}
         * (Table 3.1), column by column: x' = c x + s u, y' = −s x + c u,
         * z' = −sa y + ca z, where u = ca y + sa z. */
        const double *R = f->R[i];
        double *Rn = f->R[i + 1];
        const double ca = m->ca[i], sa = m->sa[i], ci = c[i], si = s[i];
        for (int r = 0; r < 3; r++) {
            const double x = R[3 * r], y = R[3 * r + 1], z = R[3 * r + 2];
            const double u = ca * y + sa * z;
            Rn[3 * r] = ci * x + si * u;
            Rn[3 * r + 1] = ci * u - si * x;
            Rn[3 * r + 2] = ca * z - sa * y;
        }
        const double *pl = m->p_link[i];
        for (int r = 0; r < 3; r++)
            f->o[i + 1][r] =
                f->o[i][r] + R[3 * r] * pl[0] + R[3 * r + 1] * pl[1] + R[3 * r + 2] * pl[2];
    }
    /* End point: (end_offset, 0, 0) of the last link. */
    const double *R = f->R[na];
    for (int r = 0; r < 3; r++)
        f->o[na + 1][r] = f->o[na][r] + m->end_offset * R[3 * r];
    memcpy(f->R[na + 1], R, sizeof f->R[0]);
    if (level != FS_FW_FRAMES_VELOCITIES)
        return;
    for (int i = 0; i <= na; i++) {
        double d[3], t[3];
        fs_v3_sub(d, f->o[i + 1], f->o[i]);
        fs_v3_cross(t, f->w[i], d);
        fs_v3_add(f->v[i + 1], f->v[i], t);
        if (i < na) {
            const double *Rn = f->R[i + 1], qdi = qd[nb + i];
            fs_v3_set(f->w[i + 1], f->w[i][0] + qdi * Rn[2], f->w[i][1] + qdi * Rn[5],
                      f->w[i][2] + qdi * Rn[8]);
        } else {
            fs_v3_copy(f->w[i + 1], f->w[i]);
        }
    }
}

/* fs_fw_ground_at's body, inlined into the per-stage wheel and tool loops
 * (the call itself was a tenth of a wheel's cost on level ground). */
static inline void ground_at(const fs_fw_params *p, double x, double y, double *h, double *hx,
                             double *hy)
{
    if (p->terrain.kind == FS_FW_GROUND_LEVEL) {
        *h = -p->ground_depth, *hx = *hy = 0.0;
        return;
    }
    fs_fw_terrain_height(&p->terrain, x, y, h, hx, hy);
    *h -= p->ground_depth;
}

void fs_fw_ground_at(const fs_fw_params *p, double x, double y, double *h, double *hx, double *hy)
{
    ground_at(p, x, y, h, hx, hy);
}

/* The Jacobian of point P fixed in frame `body`: J_j = z_j × (P − o_j) for
 * the arm joints it hangs from (others zero), and the base's motion at P.
 * v_P = v_base(P) + Σ J_j q̇_j; a force F at P does Q_j = J_j · F. */
typedef struct point_jac {
    double J[5][3];
    double r0[3]; /* P − o_0 */
    int nj;
} point_jac;

static void point_jacobian(const fs_fw_mech *m, const fs_fw_frames *f, int body, const double P[3],
                           point_jac *pj)
{
    pj->nj = body < m->n_arm ? body : m->n_arm;
    fs_v3_sub(pj->r0, P, f->o[0]);
    for (int j = 1; j <= pj->nj; j++) {
        const double *R = f->R[j], z[3] = {R[2], R[5], R[8]};
        double r[3];
        fs_v3_sub(r, P, f->o[j]);
        fs_v3_cross(pj->J[j - 1], z, r);
    }
}

static void point_velocity(const fs_fw_mech *m, const fs_fw_frames *f, const point_jac *pj,
                           const double *qd, double V[3])
{
    double t[3];
    fs_v3_cross(t, f->w[0], pj->r0);
    fs_v3_add(V, f->v[0], t);
    for (int j = 0; j < pj->nj; j++)
        fs_v3_addscaled(V, pj->J[j], qd[m->nb + j]);
}

/* Add force F (world) at the point of pj to the generalized forces T. */
static void apply_point_force(const fs_fw_mech *m, const fs_fw_frames *f, const point_jac *pj,
                              const double F[3], double *T)
{
    const int nb = m->nb;
    for (int j = 0; j < pj->nj; j++)
        T[nb + j] += fs_v3_dot(pj->J[j], F);
    if (nb) {
        double mo[3];
        fs_v3_cross(mo, pj->r0, F);
        T[0] += F[2];
        T[1] += fs_v3_dot(mo, f->base_axis_x);
        T[2] += mo[1];
    }
}

/* The wheels' body points (±hx, ±hy, −d) in the world, from the base
 * frame's columns: P_i = o + sx_i a + sy_i b + e, V_i likewise with ω ×. */
typedef struct wheel_geom {
    double a[3], b[3], e[3], wa[3], wb[3], we[3];
} wheel_geom;

static inline __attribute__((always_inline)) void
wheel_geometry(const fs_fw_params *p, const fs_fw_frames *f, wheel_geom *g)
{
    const double *R = f->R[0], hx = p->wheel_xy[0][0], hy = p->wheel_xy[0][1];
    const double d = p->wheel_depth;
    for (int r = 0; r < 3; r++) {
        g->a[r] = hx * R[3 * r];
        g->b[r] = hy * R[3 * r + 1];
        g->e[r] = -d * R[3 * r + 2];
    }
    fs_v3_cross(g->wa, f->w[0], g->a);
    fs_v3_cross(g->wb, f->w[0], g->b);
    fs_v3_cross(g->we, f->w[0], g->e);
}

static const double WHEEL_SX[4] = {1, -1, -1, 1}, WHEEL_SY[4] = {1, 1, -1, -1};

static void wheel_point(const wheel_geom *g, const fs_fw_frames *f, int i, double P[3], double V[3])
{
    const double sx = WHEEL_SX[i], sy = WHEEL_SY[i];
    for (int r = 0; r < 3; r++) {
        P[r] = f->o[0][r] + sx * g->a[r] + sy * g->b[r] + g->e[r];
        V[r] = f->v[0][r] + sx * g->wa[r] + sy * g->wb[r] + g->we[r];
    }
}

/* Σ s_i c_i δ_i(w) over the wheels in contact, δ_i(w) = δ_i0 + s_i c_i w:
 * the pivot moment the linkage must balance, over k (∂E/∂w). Nondecreasing
 * in w (each term is). */
static double warp_balance(const double pen0[4], const double c[4], double w)
{
    double g = 0.0;
    for (int i = 0; i < 4; i++) {
        const double d = pen0[i] + fs_fw_wheel_warp_sign(i) * c[i] * w;
        if (d > 0.0)
            g += fs_fw_wheel_warp_sign(i) * c[i] * d;
    }
    return g;
}

/* The warp w at which the bogies' pivot moments balance (warp_balance = 0),
 * exactly: the balance is piecewise linear with breakpoints where a wheel
 * touches or lifts, so it is evaluated at the four breakpoints and
 * interpolated in the interval that brackets its root. Where it is zero
 * over an interval (the bogies carry nothing), the w nearest 0 is taken:
 * the bogies hang level. */
static inline double warp_root(const double pen0[4], const double c[4])
{
    /* The usual case first: every wheel on the ground at the root of the
     * four-wheel (linear) balance — then that is the root. */
    double num = 0.0, den = 0.0;
    for (int i = 0; i < 4; i++)
        num += fs_fw_wheel_warp_sign(i) * c[i] * pen0[i], den += c[i] * c[i];
    const double w4 = -num / den;
    int all = 1;
    for (int i = 0; i < 4; i++)
        all &= pen0[i] + fs_fw_wheel_warp_sign(i) * c[i] * w4 > 0.0;
    if (all)
        return w4;
    double bp[4];
    for (int i = 0; i < 4; i++) {
        double v = -fs_fw_wheel_warp_sign(i) * pen0[i] / c[i];
        int j = i;
        for (; j > 0 && bp[j - 1] > v; j--)
            bp[j] = bp[j - 1];
        bp[j] = v;
    }
    double g[4];
    for (int k = 0; k < 4; k++)
        g[k] = warp_balance(pen0, c, bp[k]);
    int k = 0;
    while (k < 4 && g[k] < 0.0)
        k++;
    if (k == 4 || k == 0) {
        /* Beyond the outermost breakpoint only one diagonal is in contact:
         * the balance is linear there with slope Σ c_i² over it. */
        const double sign = k == 0 ? -1.0 : 1.0;
        const int e = k == 0 ? 0 : 3;
        double slope = 0.0;
        for (int i = 0; i < 4; i++)
            if (fs_fw_wheel_warp_sign(i) == sign)
                slope += c[i] * c[i];
        if (!(g[e] == 0.0))
            return bp[e] - g[e] / slope;
    }
    if (g[k] == 0.0) {
        int m = k;
        while (m + 1 < 4 && g[m + 1] == 0.0)
            m++;
        return fmin(fmax(0.0, bp[k]), bp[m]);
    }
    return bp[k - 1] + (bp[k] - bp[k - 1]) * (-g[k - 1]) / (g[k] - g[k - 1]);
}

double fs_fw_bogie_warp_root(const double pen0[FS_FW_NWHEELS], const double c[FS_FW_NWHEELS])
{
    return warp_root(pen0, c);
}

void fs_fw_wheel_points(const fs_fw_params *p, const fs_fw_frames *f, double P[FS_FW_NWHEELS][3])
{
    wheel_geom g;
    wheel_geometry(p, f, &g);
    for (int i = 0; i < FS_FW_NWHEELS; i++) {
        double V[3];
        wheel_point(&g, f, i, P[i], V);
    }
}

/* The four wheels at frames f: ground points, deflections and their rates,
 * with the bogies' warp solved (fw_contact.h). */
typedef struct wheel_set {
    double P[4][3], pen[4], rate[4];
    double warp, warp_rate;
    int at_stop;
} wheel_set;

double fs_fw_bogie_warp_max(const fs_fw_params *p)
{
    return fabs(p->wheel_xy[0][0]) * sin(p->bogie_phi_max);
}

static void wheels_at(const fs_fw_params *p, const fs_fw_frames *f, wheel_set *ws)
{
    wheel_geom g;
    wheel_geometry(p, f, &g);
    const double *R = f->R[0], ch[3] = {R[2], R[5], R[8]}; /* base z axis */
    double c[4], gx[4] = {0}, gy[4] = {0}, wc[3];
    const int level = p->terrain.kind == FS_FW_GROUND_LEVEL;
    if (level) {
        /* Level ground, ∇h = 0: the general lines below give δ̇ = −V_z
         * and c = max(ĉ_z, 1e-6), to the sign of a zero (0 · x is ±0) in
         * δ̇. No result sees that sign: a rate reaches the force only as
         * kδ + bδ̇ clamped at +0 (a zero rate adds ±0 to kδ, or the sum is a
         * zero that the clamp makes +0) and the warp rate and the ω × ĉ term
         * below only through the rates again. So this is the general path's
         * bits for every finite frame (a non-finite one fails the step,
         * which is undone either way); test_fw_exact compares the two. */
        const double h = -p->ground_depth, cz = fs_fw_at_least(ch[2], 1e-6);
        for (int i = 0; i < FS_FW_NWHEELS; i++) {
            double V[3];
            wheel_point(&g, f, i, ws->P[i], V);
            ws->pen[i] = h - ws->P[i][2];
            ws->rate[i] = -V[2];
            c[i] = cz;
        }
    } else {
        for (int i = 0; i < FS_FW_NWHEELS; i++) {
            double V[3], h;
            wheel_point(&g, f, i, ws->P[i], V);
            ground_at(p, ws->P[i][0], ws->P[i][1], &h, &gx[i], &gy[i]);
            ws->pen[i] = h - ws->P[i][2];
            ws->rate[i] = gx[i] * V[0] + gy[i] * V[1] - V[2];
            /* ∂δ_i/∂w / s_i: moving the point by −s_i w ĉ (the ground taken
             * as its tangent plane there: exact on planes and flat patches) */
            c[i] = fs_fw_at_least(ch[2] - gx[i] * ch[0] - gy[i] * ch[1], 1e-6);
        }
    }
    ws->warp = ws->warp_rate = 0.0;
    ws->at_stop = 0;
    if (!p->bogies)
        return;
    const double wmax = p->finalized ? p->bogie_warp_max : fs_fw_bogie_warp_max(p);
    const double w = fs_fw_bogie_warp_stop(warp_root(ws->pen, c), wmax, &ws->at_stop);
    /* The warp's rate: the damper forces balanced like the springs' over
     * the wheels in contact (zero at a stop). */
    double num = 0.0, den = 0.0;
    fs_v3_cross(wc, f->w[0], ch);
    for (int i = 0; i < FS_FW_NWHEELS; i++) {
        const double s = fs_fw_wheel_warp_sign(i);
        for (int r = 0; r < 3; r++)
            ws->P[i][r] -= s * w * ch[r];
        /* the moved point's velocity adds −s w (ω × ĉ) */
        ws->rate[i] -= s * w * (level ? -wc[2] : gx[i] * wc[0] + gy[i] * wc[1] - wc[2]);
        ws->pen[i] += s * c[i] * w;
        if (ws->pen[i] > 0.0)
            num += s * c[i] * ws->rate[i], den += c[i] * c[i];
    }
    const double wd = ws->at_stop || !(den > 0.0) ? 0.0 : -num / den;
    for (int i = 0; i < FS_FW_NWHEELS; i++)
        ws->rate[i] += fs_fw_wheel_warp_sign(i) * c[i] * wd;
    ws->warp = w, ws->warp_rate = wd;
}

/* Tool contact points: head pivot (frame 5) and the end point on a 5-link
 * arm; the stick tip (the end point) on a 3-link arm. Returns how many and
 * their frame indices (position) and bodies (what they are fixed to). */
static int tool_points(const fs_fw_mech *m, int frame[FS_FW_NTOOL], int body[FS_FW_NTOOL])
{
    const int na = m->n_arm;
    if (na == 5) {
        frame[0] = 5, body[0] = 5;
        frame[1] = na + 1, body[1] = na;
        return 2;
    }
    frame[0] = na + 1, body[0] = na;
    return 1;
}

void fs_fw_tool_forces(const fs_fw_params *p, const fs_fw_mech *m, const fs_fw_frames *f,
                       const double *qd, double *T, fs_fw_contact *out)
{
    int frame[FS_FW_NTOOL], body[FS_FW_NTOOL];
    const int nt = tool_points(m, frame, body);
    for (int k = 0; k < nt; k++) {
        const double *P = f->o[frame[k]];
        double h, hx, hy, V[3];
        ground_at(p, P[0], P[1], &h, &hx, &hy);
        const double inv = 1.0 / sqrt(1.0 + hx * hx + hy * hy);
        const double n[3] = {-hx * inv, -hy * inv, inv};
        const double pen = (h - P[2]) * inv; /* along the normal (exact on a plane) */
        if (out) {
            out->tool_pen[k] = pen;
            fs_v3_copy(out->tool_point[k], P);
        }
        if (!(pen > 0.0))
            continue;
        point_jac pj;
        point_jacobian(m, f, body[k], P, &pj);
        point_velocity(m, f, &pj, qd, V);
        const double vn = fs_v3_dot(V, n);
        double Fn = p->tool_k * pen - p->tool_b * vn;
        if (!(Fn > 0.0))
            continue;
        double vt[3], F[3];
        for (int a = 0; a < 3; a++)
            vt[a] = V[a] - vn * n[a];
        const double vts = sqrt(fs_v3_dot(vt, vt) + p->tool_v_slip * p->tool_v_slip);
        for (int a = 0; a < 3; a++)
            F[a] = Fn * n[a] - p->tool_mu * Fn * vt[a] / vts;
        apply_point_force(m, f, &pj, F, T);
        if (out) {
            fs_v3_add(out->tool_force, out->tool_force, F);
            fs_v3_copy(out->tool_f[k], F);
        }
    }
}

void fs_fw_contact_forces(const fs_fw_params *p, const fs_fw_mech *m, const fs_fw_frames *f,
                          const double *qd, int tools, double *T, fs_fw_contact *out)
{
    static const double zeros[FS_FW_NMAX] = {0};
    if (!qd)
        qd = zeros;
    if (out)
        memset(out, 0, sizeof *out);
    if (m->nb && p->contact == FS_FW_CONTACT_WHEELS) {
        wheel_set ws;
        wheels_at(p, f, &ws);
        for (int i = 0; i < FS_FW_NWHEELS; i++) {
            const double *P = ws.P[i];
            const double F = fs_fw_wheel_force(p, ws.pen[i], ws.rate[i]);
            if (F > 0.0) {
                /* Vertical force at P: T_z += F, moment (P − o0) × F ẑ. */
                const double rx = P[0] - f->o[0][0], ry = P[1] - f->o[0][1];
                T[0] += F;
                T[1] += F * (ry * f->base_axis_x[0] - rx * f->base_axis_x[1]);
                T[2] += -F * rx;
            }
            if (out) {
                out->wheel_load[i] = F;
                out->wheel_pen[i] = ws.pen[i];
                fs_v3_copy(out->wheel_point[i], P);
            }
        }
        if (out) {
            out->bogie_warp = ws.warp;
            out->bogie_stop = ws.at_stop;
        }
    }
    if (!p->tool_contact || !tools)
        return;
    fs_fw_tool_forces(p, m, f, qd, T, out);
}

double fs_fw_contact_energy(const fs_fw_params *p, const fs_fw_mech *m, const fs_fw_frames *f)
{
    double e = 0.0;
    if (m->nb && p->contact == FS_FW_CONTACT_WHEELS) {
        wheel_set ws;
        wheels_at(p, f, &ws);
        for (int i = 0; i < FS_FW_NWHEELS; i++)
            if (ws.pen[i] > 0.0)
                e += 0.5 * p->wheel_k * ws.pen[i] * ws.pen[i];
    }
    if (p->tool_contact) {
        int frame[FS_FW_NTOOL], body[FS_FW_NTOOL];
        const int nt = tool_points(m, frame, body);
        for (int k = 0; k < nt; k++) {
            const double *P = f->o[frame[k]];
            double h, hx, hy;
            ground_at(p, P[0], P[1], &h, &hx, &hy);
            const double pen = (h - P[2]) / sqrt(1.0 + hx * hx + hy * hy);
            if (pen > 0.0)
                e += 0.5 * p->tool_k * pen * pen;
        }
    }
    return e;
}

void fs_fw_ground_generalized_tools(const fs_fw_params *p, const fs_fw_mech *m, const double *q,
                                    const double *qd, int tools, double *T, fs_fw_contact *out)
{
    for (int i = 0; i < m->n; i++)
        T[i] = 0.0;
    if (m->nb && p->contact == FS_FW_CONTACT_LUMPED)
        fs_fw_tire_forces(p, q, qd ? qd : (const double[3]){0, 0, 0}, T);
    if (out)
        memset(out, 0, sizeof *out);
    if (!(m->nb && p->contact == FS_FW_CONTACT_WHEELS) && !(p->tool_contact && tools))
        return;
    fs_fw_frames f;
    fs_fw_frames_libm(m, q, qd, FS_FW_FRAMES_POSES, &f);
    fs_fw_contact_forces(p, m, &f, qd, tools, T, out);
}

void fs_fw_ground_generalized(const fs_fw_params *p, const fs_fw_mech *m, const double *q,
                              const double *qd, double *T, fs_fw_contact *out)
{
    fs_fw_ground_generalized_tools(p, m, q, qd, 1, T, out);
}

void fs_fw_frames_libm(const fs_fw_mech *m, const double *q, const double *qd, int level,
                       fs_fw_frames *f)
{
    double c[5], s[5], rw0[9];
    for (int i = 0; i < m->n_arm; i++)
        c[i] = cos(q[m->nb + i]), s[i] = sin(q[m->nb + i]);
    if (m->nb) {
        const double cx = cos(q[1]), sx = sin(q[1]), cy = cos(q[2]), sy = sin(q[2]);
        const double r[9] = {cy, sy * sx, sy * cx, 0.0, cx, -sx, -sy, cy * sx, cy * cx};
        memcpy(rw0, r, sizeof rw0);
    } else {
        memcpy(rw0, m->rw0, sizeof rw0);
    }
    fs_fw_frames_at(m, c, s, rw0, q, qd, level, f);
}
