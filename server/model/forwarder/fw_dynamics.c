/* fw_dynamics.c — Newton–Euler generalized forces, mass matrix, forward
 * dynamics, base equilibrium and energy for every variant (thesis Ch. 3, Sec. 6.1, docs/models.md
 * F3). */
#include "fw_dynamics.h"

#include <string.h>

#include "core/linalg.h"
#include "fw_contact.h"

/* Body i of the mechanism gets `load` kg as a point mass at `at` (own frame):
 * general parallel-axis merge, thesis Sec. 5.2.2, Eq. 5.52–5.64, docs/models.md F3. */
static void merge_point_mass(fs_link *l, double load, const double at[3])
{
    if (!(load > 0.0))
        return;
    double m = l->mass + load, c[3], d1[3], d2[3], inert[9];
    for (int k = 0; k < 3; k++)
        c[k] = (l->mass * l->com[k] + load * at[k]) / m;
    fs_v3_sub(d1, l->com, c);
    fs_v3_sub(d2, at, c);
    double zero[9] = {0};
    fs_inertia_shift(inert, l->inertia, l->mass, d1);
    double pt[9];
    fs_inertia_shift(pt, zero, load, d2);
    for (int k = 0; k < 9; k++)
        l->inertia[k] = inert[k] + pt[k];
    l->mass = m;
    fs_v3_copy(l->com, c);
}

static void build_arm(const fs_fw_params *p, int n_arm, double load, int compliant, fs_fw_mech *m)
{
    memset(m, 0, sizeof *m);
    const double alpha[5] = {0.0, M_PI / 2.0, 0.0, 0.0, -M_PI / 2.0};
    const double a[5] = {0.0, p->l1, p->l2, p->l3, p->l4};
    const double d[5] = {p->d1, 0.0, 0.0, 0.0, 0.0};
    m->n_arm = n_arm;
    m->chain.n_links = n_arm;
    for (int i = 0; i < n_arm; i++) {
        fs_link *l = &m->chain.link[i];
        l->type = FS_JOINT_REVOLUTE;
        l->alpha = alpha[i];
        l->a = a[i];
        l->d = d[i];
        l->mass = p->m[i];
        fs_v3_copy(l->com, p->com[i]);
        const double *in = p->inertia[i];
        fs_inertia_tensor(l->inertia, in[0], in[1], in[2], in[3], in[4], in[5]);
        m->bj[i] = p->bj[i];
    }
    if (compliant) {
        /* Frame 0 is the base COM; the swing frame sits at p01 (Eq. 3.55). */
        m->chain.link[0].use_origin = 1;
        fs_v3_copy(m->chain.link[0].origin, p->p01);
    }
    if (n_arm == 3) {
        const double tip[3] = {p->l3, 0.0, 0.0};
        merge_point_mass(&m->chain.link[2], load, tip);
    } else {
        const double f6[3] = {p->l5, 0.0, 0.0};
        merge_point_mass(&m->chain.link[4], load, f6);
    }
    /* Every link is revolute and every number came through a finalized
     * fs_fw_params, so fs_chain_finalize's checks would only cost time here
     * (a step with another load than the params' own builds one). */
    m->chain.n_dof = n_arm;
    /* Twists are 0 or ±π/2 (Table 3.1): exact cosines and sines, no trig per
     * build. */
    const double ca[5] = {1.0, 0.0, 1.0, 1.0, 0.0}, sa[5] = {0.0, 1.0, 0.0, 0.0, -1.0};
    for (int i = 0; i < n_arm; i++) {
        const fs_link *l = &m->chain.link[i];
        m->ca[i] = ca[i], m->sa[i] = sa[i];
        m->twist[i] = sa[i] > 0.0 ? 1 : (sa[i] < 0.0 ? 2 : 0);
        if (l->use_origin)
            fs_v3_copy(m->p_link[i], l->origin);
        else
            fs_v3_set(m->p_link[i], l->a, -sa[i] * l->d, ca[i] * l->d);
        m->p_on_x[i] = m->p_link[i][1] == 0.0 && m->p_link[i][2] == 0.0;
        /* About the link origin: I_c + m (|c|² E − c cᵀ) (parallel axes). */
        const double *c = l->com, *in = l->inertia, mk = l->mass;
        fs_v3_scale(m->lh[i], c, mk);
        m->lio[i][0] = in[0] + mk * (c[1] * c[1] + c[2] * c[2]);
        m->lio[i][1] = in[4] + mk * (c[0] * c[0] + c[2] * c[2]);
        m->lio[i][2] = in[8] + mk * (c[0] * c[0] + c[1] * c[1]);
        m->lio[i][3] = in[1] - mk * c[0] * c[1];
        m->lio[i][4] = in[5] - mk * c[1] * c[2];
        m->lio[i][5] = in[2] - mk * c[0] * c[2];
    }
    m->g = p->g;
    m->end_offset = (n_arm == 5) ? p->l5 : p->l3;
    fs_m3_identity(m->rw0);
}

/* Which compiled shape of fw_eval.c the mechanism is (fs_fw_mech.layout, table_links). */
static void set_layout(fs_fw_mech *m)
{
    static const int tw[5] = {0, 1, 0, 0, 2}, px[5] = {0, 1, 1, 1, 1};
    int table = 1;
    for (int i = 0; i < m->n_arm; i++)
        table &= m->twist[i] == tw[i] && m->p_on_x[i] == px[i];
    m->table_links = table;
    if (m->n_arm == 5)
        m->layout = m->nb ? FS_FW_LAYOUT_ARM5_BASE : FS_FW_LAYOUT_ARM5;
    else
        m->layout = m->nb ? FS_FW_LAYOUT_ARM3_BASE : FS_FW_LAYOUT_ARM3;
}

void fs_fw_mech_build(const fs_fw_params *p, double load, fs_fw_mech *m)
{
    build_arm(p, p->n_arm, load, p->compliant, m);
    if (p->compliant) {
        m->nb = 3;
        m->exact = (p->base_mode == FS_FW_BASE_EXACT);
        m->m0 = p->m0;
        fs_inertia_tensor(m->i0, p->i0[0], p->i0[1], p->i0[2], 0, 0, 0);
    } else {
        double rx[9], ry[9];
        fs_rot_x(rx, p->tilt_roll);
        fs_rot_y(ry, p->tilt_pitch);
        fs_m3_mul(m->rw0, ry, rx);
    }
    m->n = m->nb + m->n_arm;
    set_layout(m);
}

double fs_fw_carried_load(const fs_fw_params *p, double tree)
{
    return p->n_arm == 3 ? p->tip_load + tree : tree;
}

const fs_fw_mech *fs_fw_mech_for(const fs_fw_params *p, double load, fs_fw_mech *tmp)
{
    if (p->finalized && load == p->mech_load)
        return &p->mech;
    fs_fw_mech_build(p, load, tmp);
    return tmp;
}

void fs_fw_mech_fixed(const fs_fw_params *p, double load, double roll, double pitch, fs_fw_mech *m)
{
    build_arm(p, p->n_arm, load, 0, m);
    double rx[9], ry[9];
    fs_rot_x(rx, roll);
    fs_rot_y(ry, pitch);
    fs_m3_mul(m->rw0, ry, rx);
    m->n = m->n_arm;
    set_layout(m);
}

/* Rw0 = Ry(qy) Rx(qx) (Eq. 3.54). */
static void base_rotation(double qx, double qy, double r[9])
{
    double rx[9], ry[9];
    fs_rot_x(rx, qx);
    fs_rot_y(ry, qy);
    fs_m3_mul(r, ry, rx);
}

void fs_fw_ne(const fs_fw_mech *m, const double *q, const double *qd, const double *qdd, double g,
              double *Q)
{
    static const double zeros[FS_FW_NMAX] = {0};
    if (!qd)
        qd = zeros;
    if (!qdd)
        qdd = zeros;
    fs_base_motion bm;
    const double up[3] = {0.0, 0.0, g};
    if (m->nb == 0) {
        fs_v3_set(bm.w, 0, 0, 0);
        fs_v3_set(bm.wd, 0, 0, 0);
        fs_m3_tmulv(bm.vd, m->rw0, up);
        fs_chain_rne(&m->chain, q, qd, qdd, &bm, NULL, Q, NULL);
        return;
    }
    /* Compliant base, thesis Sec. 3.3, Eq. 3.53–3.72, App. B, docs/models.md F3. */
    const double qx = q[1], qy = q[2];
    const double zdd = qdd[0], qxd = qd[1], qyd = qd[2], qxdd = qdd[1], qydd = qdd[2];
    double rw0[9];
    base_rotation(qx, qy, rw0);
    if (m->exact) {
        double cx = cos(qx), sx = sin(qx);
        fs_v3_set(bm.w, qxd, qyd * cx, -qyd * sx);
        fs_v3_set(bm.wd, qxdd, qydd * cx - qyd * qxd * sx, -qydd * sx - qyd * qxd * cx);
        const double upz[3] = {0.0, 0.0, g + zdd};
        fs_m3_tmulv(bm.vd, rw0, upz);
    } else {
        fs_v3_set(bm.w, qxd, qyd, 0.0);
        fs_v3_set(bm.wd, qxdd, qydd, 0.0);
        fs_m3_tmulv(bm.vd, rw0, up);
        bm.vd[2] += zdd;
    }
    double bw[6];
    fs_chain_rne(&m->chain, q + 3, qd + 3, qdd + 3, &bm, NULL, Q + 3, bw);
    /* Body 0 (Eq. 3.61–3.64): COM at the origin of frame 0. */
    double f0[3], n0[3], iw[3], iwd[3], t[3];
    for (int k = 0; k < 3; k++)
        f0[k] = bw[k] + m->m0 * bm.vd[k];
    fs_m3_mulv(iwd, m->i0, bm.wd);
    fs_m3_mulv(iw, m->i0, bm.w);
    fs_v3_cross(t, bm.w, iw);
    for (int k = 0; k < 3; k++)
        n0[k] = bw[3 + k] + iwd[k] + t[k];
    double wf0[3], wn0[3];
    fs_m3_mulv(wf0, rw0, f0);
    fs_m3_mulv(wn0, rw0, n0);
    /* World-frame components (App. B); exact mode takes the roll row in the
     * base frame, which is the true generalized force of qx. */
    Q[0] = wf0[2];
    Q[1] = m->exact ? n0[0] : wn0[0];
    Q[2] = wn0[1];
}

void fs_fw_mass_matrix(const fs_fw_mech *m, const double *q, int thesis_sym, double *M)
{
    const int n = m->n;
    if (m->nb == 0) {
        /* Fixed base: body-Jacobian form, exactly symmetric (the thesis rule
         * is moot here, thesis Eq. 3.51–3.52, 3.72, App. B, docs/models.md F3). */
        fs_chain_mass_matrix(&m->chain, q, M);
        return;
    }
    double raw[FS_FW_NMAX * FS_FW_NMAX], e[FS_FW_NMAX] = {0}, col[FS_FW_NMAX];
    for (int j = 0; j < n; j++) {
        e[j] = 1.0;
        fs_fw_ne(m, q, NULL, e, 0.0, col);
        for (int i = 0; i < n; i++)
            raw[i * n + j] = col[i];
        e[j] = 0.0;
    }
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            int lo = i < j ? i : j, hi = i < j ? j : i;
            if (!thesis_sym || m->exact)
                M[i * n + j] = raw[hi * n + lo]; /* lower triangle, mirrored */
            else if (hi < 3)
                M[i * n + j] = raw[lo * n + hi]; /* base block: lower-index row */
            else
                M[i * n + j] = raw[hi * n + lo]; /* arm involved: outer row */
        }
    if (!thesis_sym && !m->exact)
        memcpy(M, raw, sizeof(double) * (size_t)(n * n));
}

void fs_fw_gravity(const fs_fw_mech *m, const double *q, double *G)
{
    fs_fw_ne(m, q, NULL, NULL, m->g, G);
}

void fs_fw_bias(const fs_fw_mech *m, const double *q, const double *qd, double *h)
{
    fs_fw_ne(m, q, qd, NULL, m->g, h);
    for (int i = 0; i < m->n_arm; i++)
        h[m->nb + i] += m->bj[i] * qd[m->nb + i];
}

void fs_fw_tire_forces(const fs_fw_params *p, const double *q, const double *qd, double out[3])
{
    out[0] = -p->k_z * q[0] - p->b_z * qd[0];
    out[1] = -p->k_roll * q[1] - p->b_roll * qd[1];
    out[2] = -p->k_pitch * q[2] - p->b_pitch * qd[2];
}

/* Residual of the base equilibrium: G_base − T_ground (= G + K X with the
 * lumped tires). */
static void eq_residual(const fs_fw_params *p, const fs_fw_mech *m, const double *qa, int tools,
                        const double X[3], double r[3])
{
    double q[FS_FW_NMAX], G[FS_FW_NMAX], T[FS_FW_NMAX];
    q[0] = X[0], q[1] = X[1], q[2] = X[2];
    for (int i = 0; i < m->n_arm; i++)
        q[3 + i] = qa[i];
    fs_fw_gravity(m, q, G);
    fs_fw_ground_generalized_tools(p, m, q, NULL, tools, T, NULL);
    for (int i = 0; i < 3; i++)
        r[i] = G[i] - T[i];
}

/* Where the base Newton starts: undeflected and level (the lumped model's
 * linear equations converge from anywhere); on wheels, aligned with the
 * ground under the machine and sunk by the static deflection of the weight,
 * so every wheel starts in contact. */
static void eq_start(const fs_fw_params *p, const fs_fw_mech *m, double x[3])
{
    x[0] = x[1] = x[2] = 0.0;
    if (p->contact != FS_FW_CONTACT_WHEELS)
        return;
    double h, gx, gy, mass = m->m0;
    fs_fw_terrain_height(&p->terrain, 0.0, 0.0, &h, &gx, &gy);
    for (int i = 0; i < m->n_arm; i++)
        mass += m->chain.link[i].mass;
    const double nz = 1.0 / sqrt(1.0 + gx * gx + gy * gy);
    x[1] = asin(gy * nz), x[2] = atan(-gx);
    /* The base COM sits wheel_depth above the ground along the normal, so
     * wheel_depth / n_z above it vertically; the tires sink by the weight. */
    x[0] = p->wheel_depth * (1.0 / nz - 1.0) - mass * p->g / (4.0 * p->wheel_k);
}

/* Newton with a backtracking line search on |r|: the wheel contacts are
 * piecewise linear (a wheel that lifts stops pushing), and a full step can
 * lift one near the tipping point; halving until |r| falls keeps the
 * iteration on the supported branch. The lumped tires are linear and take
 * full steps, as before. */
int fs_fw_base_equilibrium(const fs_fw_params *p, const fs_fw_mech *m, const double *qa,
                           double X[3])
{
    return fs_fw_base_equilibrium_ex(p, m, qa, 1, X);
}

int fs_fw_base_equilibrium_ex(const fs_fw_params *p, const fs_fw_mech *m, const double *qa,
                              int tools, double X[3])
{
    double x[3], r0[3];
    eq_start(p, m, x);
    eq_residual(p, m, qa, tools, x, r0);
    for (int it = 0; it < 80; it++) {
        double J[9], dx[3], nr[3];
        /* Forward-difference Jacobian: the residual is smooth and nearly
         * linear (stiffness dominates), so 1e-7 steps are ample. */
        for (int j = 0; j < 3; j++) {
            double xp[3] = {x[0], x[1], x[2]}, r1[3];
            xp[j] += 1e-7;
            eq_residual(p, m, qa, tools, xp, r1);
            for (int i = 0; i < 3; i++)
                J[3 * i + j] = (r1[i] - r0[i]) / 1e-7;
        }
        for (int i = 0; i < 3; i++)
            nr[i] = -r0[i];
        if (fs_lu_solve(3, J, nr, dx) != 0)
            break;
        const double n0 = fs_v3_dot(r0, r0);
        double a = 1.0, xt[3], rt[3];
        for (int ls = 0; ls < 30; ls++, a *= 0.5) {
            for (int i = 0; i < 3; i++)
                xt[i] = x[i] + a * dx[i];
            eq_residual(p, m, qa, tools, xt, rt);
            if (fs_v3_dot(rt, rt) <= n0)
                break;
        }
        fs_v3_copy(x, xt);
        fs_v3_copy(r0, rt);
        if (fabs(a * dx[0]) < 1e-13 && fabs(a * dx[1]) < 1e-13 && fabs(a * dx[2]) < 1e-13) {
            fs_v3_copy(X, x);
            return 0;
        }
    }
    fs_v3_copy(X, x);
    return -1;
}

/* Residual of the passive rows listed in idx: G + K X on base rows, G on
 * pendulum rows. */
static void static_residual(const fs_fw_params *p, const fs_fw_mech *m, const double *q,
                            const int *idx, int k, int tools, double *r)
{
    double G[FS_FW_NMAX], T[FS_FW_NMAX];
    fs_fw_gravity(m, q, G);
    fs_fw_ground_generalized_tools(p, m, q, NULL, tools, T, NULL);
    for (int i = 0; i < k; i++)
        r[i] = G[idx[i]] - T[idx[i]];
}

int fs_fw_static_equilibrium(const fs_fw_params *p, const fs_fw_mech *m, int pendulum, double *q)
{
    return fs_fw_static_equilibrium_ex(p, m, pendulum, 1, q);
}

int fs_fw_static_equilibrium_ex(const fs_fw_params *p, const fs_fw_mech *m, int pendulum, int tools,
                                double *q)
{
    int idx[5], k = 0;
    for (int i = 0; i < m->nb; i++)
        idx[k++] = i;
    if (pendulum && m->n_arm == 5)
        idx[k++] = m->nb + 3, idx[k++] = m->nb + 4;
    if (k == 0)
        return 0;
    for (int it = 0; it < 40; it++) {
        double r0[5], J[25], dx[5], nr[5], step = 0.0;
        static_residual(p, m, q, idx, k, tools, r0);
        for (int j = 0; j < k; j++) {
            double qq[FS_FW_NMAX], r1[5];
            memcpy(qq, q, sizeof(double) * (size_t)m->n);
            qq[idx[j]] += 1e-7;
            static_residual(p, m, qq, idx, k, tools, r1);
            for (int i = 0; i < k; i++)
                J[k * i + j] = (r1[i] - r0[i]) / 1e-7;
        }
        for (int i = 0; i < k; i++)
            nr[i] = -r0[i];
        if (fs_lu_solve(k, J, nr, dx) != 0)
            return -1;
        for (int i = 0; i < k; i++) {
            q[idx[i]] += dx[i];
            step = fmax(step, fabs(dx[i]));
        }
        if (step < 1e-13)
            return 0;
    }
    return -1;
}

void fs_fw_body_poses(const fs_fw_mech *m, const double *q, double r[][9], double pos[][3])
{
    double r0[FS_CHAIN_MAX_LINKS][9], p0[FS_CHAIN_MAX_LINKS][3];
    double rb[9], pb[3] = {0, 0, 0};
    const double *qa = q + m->nb;
    if (m->nb) {
        base_rotation(q[1], q[2], rb);
        pb[2] = q[0]; /* bounce along world z (exact kinematics) */
    } else {
        for (int k = 0; k < 9; k++)
            rb[k] = m->rw0[k];
    }
    fs_chain_forward(&m->chain, qa, r0, p0);
    for (int k = 0; k < 9; k++)
        r[0][k] = rb[k];
    fs_v3_copy(pos[0], pb);
    for (int i = 0; i < m->n_arm; i++) {
        double t[3];
        fs_m3_mul(r[i + 1], rb, r0[i]);
        fs_m3_mulv(t, rb, p0[i]);
        fs_v3_add(pos[i + 1], pb, t);
    }
    /* End point: frame 6 = (l5,0,0) of frame 5, or the stick tip (l3,0,0) of frame 3. */
    const int last = m->n_arm;
    const double local[3] = {m->end_offset, 0.0, 0.0};
    double t[3];
    for (int k = 0; k < 9; k++)
        r[last + 1][k] = r[last][k];
    fs_m3_mulv(t, r[last], local);
    fs_v3_add(pos[last + 1], pos[last], t);
}

double fs_fw_energy(const fs_fw_params *p, const fs_fw_mech *m, const double *q, const double *qd)
{
    const int n = m->n;
    double M[FS_FW_NMAX * FS_FW_NMAX], ke = 0.0;
    fs_fw_mass_matrix_crba(m, q, 0,
                           M); /* raw ∂Q/∂q̈: the true kinetic-energy matrix in exact mode */
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++)
            ke += 0.5 * qd[i] * M[i * n + j] * qd[j];
    double r[FS_CHAIN_MAX_LINKS + 2][9], pos[FS_CHAIN_MAX_LINKS + 2][3];
    fs_fw_body_poses(m, q, r, pos);
    double pe = m->nb ? m->m0 * m->g * pos[0][2] : 0.0;
    for (int i = 0; i < m->n_arm; i++) {
        const fs_link *l = &m->chain.link[i];
        double c[3];
        fs_m3_mulv(c, r[i + 1], l->com);
        pe += l->mass * m->g * (pos[i + 1][2] + c[2]);
    }
    if (m->nb && p->contact == FS_FW_CONTACT_LUMPED)
        pe += 0.5 * (p->k_z * q[0] * q[0] + p->k_roll * q[1] * q[1] + p->k_pitch * q[2] * q[2]);
    if ((m->nb && p->contact == FS_FW_CONTACT_WHEELS) || p->tool_contact) {
        fs_fw_frames f;
        fs_fw_frames_libm(m, q, NULL, FS_FW_FRAMES_POSES, &f);
        pe += fs_fw_contact_energy(p, m, &f);
    }
    return ke + pe;
}
