/* fw_stability.c — force–angle tip-over measure and the machine's mass
 * state (fw_stability.h). */
#include "fw_stability.h"

#include <string.h>

#include "core/linalg.h"

/* Depth of the wheel points below the base frame's origin. */
static double base_depth(const fs_fw_params *p)
{
    return p->compliant ? p->wheel_depth : p->wheel_depth + p->p01[2] - p->d1;
}

static void base_point(const fs_fw_params *p, const fs_fw_frames *f, int i, double P[3])
{
    const double r[3] = {p->wheel_xy[i][0], p->wheel_xy[i][1], -base_depth(p)};
    double d[3];
    fs_m3_mulv(d, f->R[0], r);
    fs_v3_add(P, f->o[0], d);
}

/* Add body (mass m at world point x moving with v, spinning w, inertia I_b
 * about its COM in rotation R's frame) to the sums. */
static void add_body(double m, const double x[3], const double v[3], const double w[3],
                     const double R[9], const double Ib[9], double *M, double mx[3], double mv[3],
                     double xmv[3], double Iw[3])
{
    double t[3], u[3], cr[3];
    *M += m;
    fs_v3_addscaled(mx, x, m);
    fs_v3_addscaled(mv, v, m);
    fs_v3_cross(cr, x, v);
    fs_v3_addscaled(xmv, cr, m);
    fs_m3_tmulv(t, R, w); /* ω in the body frame */
    fs_m3_mulv(u, Ib, t);
    fs_m3_mulv(t, R, u);
    fs_v3_add(Iw, Iw, t);
}

void fs_fw_mass_state_at(const fs_fw_params *p, const fs_fw_mech *m, const fs_fw_frames *f,
                         fs_fw_mass_state *ms)
{
    double M = 0.0, mx[3] = {0}, mv[3] = {0}, xmv[3] = {0}, Iw[3] = {0};
    {
        /* The base body: its COM is frame 0 on a compliant base; below the
         * fixed frame 0 by p01_z − d1 otherwise. */
        double b[3] = {0.0, 0.0, p->compliant ? 0.0 : p->d1 - p->p01[2]}, d[3], x[3], v[3], t[3];
        double i0[9];
        fs_inertia_tensor(i0, p->i0[0], p->i0[1], p->i0[2], 0, 0, 0);
        fs_m3_mulv(d, f->R[0], b);
        fs_v3_add(x, f->o[0], d);
        fs_v3_cross(t, f->w[0], d);
        fs_v3_add(v, f->v[0], t);
        add_body(p->m0, x, v, f->w[0], f->R[0], i0, &M, mx, mv, xmv, Iw);
    }
    for (int i = 0; i < m->n_arm; i++) {
        const fs_link *l = &m->chain.link[i];
        double d[3], x[3], v[3], t[3];
        fs_m3_mulv(d, f->R[i + 1], l->com);
        fs_v3_add(x, f->o[i + 1], d);
        fs_v3_cross(t, f->w[i + 1], d);
        fs_v3_add(v, f->v[i + 1], t);
        add_body(l->mass, x, v, f->w[i + 1], f->R[i + 1], l->inertia, &M, mx, mv, xmv, Iw);
    }
    ms->mass = M;
    fs_v3_scale(ms->c, mx, 1.0 / M);
    fs_v3_scale(ms->vc, mv, 1.0 / M);
    /* L about c = Σ (x − c) × m v + Σ I ω = Σ x × m v − c × M v_c + Σ I ω */
    double cmv[3];
    fs_v3_cross(cmv, ms->c, mv);
    for (int k = 0; k < 3; k++)
        ms->L[k] = xmv[k] - cmv[k] + Iw[k];
}

int fs_fw_force_angle(const double (*pts)[3], int npts, const double c[3], const double fr[3],
                      const double nr[3], double *theta, double *beta)
{
    *theta = *beta = -1.0;
    if (npts < 2)
        return -1;
    const int nedges = npts == 2 ? 2 : npts;
    const double frn = fs_v3_norm(fr);
    /* θ_i = σ_i acos(c_i) orders like σ_i (1 − c_i): find the smallest edge
     * without an acos per edge, then take that one's. */
    int best = -1;
    double best_key = 0.0, best_c = 1.0, best_s = 1.0, best_d = 0.0;
    for (int i = 0; i < nedges; i++) {
        const double *p0 = pts[i], *p1 = pts[(i + 1) % npts];
        double a[3], l[3], fi[3], ni[3], fs[3], t[3];
        fs_v3_sub(a, p1, p0);
        double an = fs_v3_norm(a);
        if (!(an > 1e-9))
            continue;
        fs_v3_scale(a, a, 1.0 / an);
        fs_v3_sub(l, p1, c);
        fs_v3_addscaled(l, a, -fs_v3_dot(a, l));
        const double ln = fs_v3_norm(l);
        if (!(ln > 1e-9))
            continue;
        fs_v3_copy(fi, fr);
        fs_v3_addscaled(fi, a, -fs_v3_dot(a, fr));
        fs_v3_scale(ni, a, fs_v3_dot(a, nr));
        double lh[3];
        fs_v3_scale(lh, l, 1.0 / ln);
        fs_v3_cross(t, lh, ni);
        for (int k = 0; k < 3; k++)
            fs[k] = fi[k] + t[k] / ln;
        const double fsn = fs_v3_norm(fs);
        double cs = 1.0, sg = 1.0, dn = 0.0;
        if (fsn > 0.0) {
            double fh[3], cr[3], d[3];
            fs_v3_scale(fh, fs, 1.0 / fsn);
            cs = fs_v3_dot(fh, lh);
            cs = cs > 1.0 ? 1.0 : (cs < -1.0 ? -1.0 : cs);
            fs_v3_cross(cr, lh, fh);
            sg = fs_v3_dot(cr, a) >= 0.0 ? 1.0 : -1.0;
            fs_v3_scale(d, l, -1.0);
            fs_v3_addscaled(d, fh, fs_v3_dot(l, fh));
            dn = fs_v3_norm(d);
        }
        const double key = sg * (1.0 - cs);
        if (best < 0 || key < best_key)
            best = i, best_key = key, best_c = cs, best_s = sg, best_d = dn;
    }
    if (best >= 0) {
        *theta = best_s * acos(best_c);
        *beta = *theta * best_d * frn;
    }
    return best;
}

int fs_fw_support_polygon(const fs_fw_params *p, const fs_fw_mech *m, const fs_fw_frames *f,
                          const fs_fw_contact *ct, double pts[4][3])
{
    const int wheels = m->nb && p->contact == FS_FW_CONTACT_WHEELS;
    int n = 0;
    if (wheels && p->bogies && !ct->bogie_stop && ct->wheel_load[0] > 0.0 &&
        ct->wheel_load[1] > 0.0 && ct->wheel_load[2] > 0.0 && ct->wheel_load[3] > 0.0) {
        /* Free counter-rotating bogies (fw_contact.h): the diagonals carry
         * equal loads, so with the loads of a rigid body's statics
         * F_i = W/4 (1 ± c_x/(l_pitch/2) ± c_y/(l_roll/2)) every wheel is
         * loaded only while the COM lies inside the rhombus through the
         * midpoints of the sides — the bogie pivots (left, right) and the
         * middles of the front and rear axles. That is the support polygon
         * until a wheel lifts and the bogies run to their stop. */
        for (int i = 0; i < 4; i++) {
            const double *a = ct->wheel_point[i], *b = ct->wheel_point[(i + 1) % 4];
            for (int r = 0; r < 3; r++)
                pts[i][r] = 0.5 * (a[r] + b[r]);
        }
        return 4;
    }
    for (int i = 0; i < 4; i++) {
        if (wheels) {
            if (ct->wheel_load[i] > 0.0)
                fs_v3_copy(pts[n++], ct->wheel_point[i]);
        } else {
            base_point(p, f, i, pts[n++]);
        }
    }
    return n;
}

int fs_fw_past_tipping(const fs_fw_params *p, const fs_fw_mech *m, const fs_fw_frames *f,
                       const double c[3])
{
    (void)m;
    double P[4][3];
    for (int i = 0; i < 4; i++)
        base_point(p, f, i, P[i]);
    for (int i = 0; i < 4; i++) {
        const double *a = P[i], *b = P[(i + 1) % 4];
        /* counter-clockwise: the inside is to the left of a → b */
        const double cr = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
        if (cr < 0.0)
            return 1;
    }
    return 0;
}
