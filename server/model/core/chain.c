/* chain.c — modified-DH transforms, recursive Newton–Euler, mass matrix. */
#include "chain.h"

#include "linalg.h"

static int finite3(const double v[3])
{
    return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]);
}

int fs_chain_finalize(fs_chain *chain)
{
    if (chain->n_links < 1 || chain->n_links > FS_CHAIN_MAX_LINKS)
        return -1;
    int n = 0;
    for (int i = 0; i < chain->n_links; i++) {
        const fs_link *l = &chain->link[i];
        if (l->type != FS_JOINT_REVOLUTE && l->type != FS_JOINT_PRISMATIC &&
            l->type != FS_JOINT_FIXED)
            return -1;
        if (!(l->mass >= 0.0) || !isfinite(l->mass) || !isfinite(l->alpha) ||
            !isfinite(l->a) || !isfinite(l->d) || !isfinite(l->theta) || !finite3(l->com) ||
            !finite3(l->origin))
            return -1;
        for (int k = 0; k < 9; k++)
            if (!isfinite(l->inertia[k]))
                return -1;
        if (l->type != FS_JOINT_FIXED)
            n++;
    }
    for (int i = 0; i < chain->n_links; i++) {
        fs_link *l = &chain->link[i];
        l->trig_alpha = l->alpha, l->trig_theta = l->theta;
        l->ca = cos(l->alpha), l->sa = sin(l->alpha);
        l->ct = cos(l->theta), l->st = sin(l->theta);
        l->trig_cached = 1;
    }
    chain->n_dof = n;
    return n;
}

void fs_chain_link_transform(const fs_link *l, double qi, double r[9], double p[3])
{
    double ca, sa, ct, st;
    double th = l->theta + (l->type == FS_JOINT_REVOLUTE ? qi : 0.0);
    double d = l->d + (l->type == FS_JOINT_PRISMATIC ? qi : 0.0);
    if (l->trig_cached && l->alpha == l->trig_alpha) {
        ca = l->ca, sa = l->sa;
    } else {
        ca = cos(l->alpha), sa = sin(l->alpha);
    }
    if (l->type != FS_JOINT_REVOLUTE && l->trig_cached && l->theta == l->trig_theta) {
        ct = l->ct, st = l->st;
    } else {
        ct = cos(th), st = sin(th);
    }
    /* Craig Eq. 2.49 (forwarder) / 2.1 (shovel): R = Rx(α) Rz(θ). */
    r[0] = ct, r[1] = -st, r[2] = 0.0;
    r[3] = st * ca, r[4] = ct * ca, r[5] = -sa;
    r[6] = st * sa, r[7] = ct * sa, r[8] = ca;
    if (l->use_origin) {
        /* The fixed part of the origin is given; a prismatic joint still
         * slides along z_i, which is (0, -sα, cα) in frame i-1. */
        double dq = (l->type == FS_JOINT_PRISMATIC ? qi : 0.0);
        p[0] = l->origin[0];
        p[1] = l->origin[1] - sa * dq;
        p[2] = l->origin[2] + ca * dq;
    } else {
        p[0] = l->a;
        p[1] = -sa * d;
        p[2] = ca * d;
    }
}

/* Joint value of link i given the packed generalized coordinates. */
static double joint_value(const fs_link *l, const double *q, int *j)
{
    if (l->type == FS_JOINT_FIXED)
        return 0.0;
    return q[(*j)++];
}

void fs_chain_forward(const fs_chain *c, const double *q, double r0[][9], double p0[][3])
{
    double r_prev[9], p_prev[3] = {0, 0, 0};
    fs_m3_identity(r_prev);
    int j = 0;
    for (int i = 0; i < c->n_links; i++) {
        double r[9], p[3], t[3];
        fs_chain_link_transform(&c->link[i], joint_value(&c->link[i], q, &j), r, p);
        fs_m3_mul(r0[i], r_prev, r);
        fs_m3_mulv(t, r_prev, p);
        fs_v3_add(p0[i], p_prev, t);
        for (int k = 0; k < 9; k++)
            r_prev[k] = r0[i][k];
        fs_v3_copy(p_prev, p0[i]);
    }
}

void fs_chain_rne(const fs_chain *c, const double *q, const double *qd, const double *qdd,
                  const fs_base_motion *base, const fs_wrench *ext, double *tau,
                  double base_wrench[6])
{
    const int nl = c->n_links;
    double R[FS_CHAIN_MAX_LINKS][9], P[FS_CHAIN_MAX_LINKS][3];
    double F[FS_CHAIN_MAX_LINKS][3], N[FS_CHAIN_MAX_LINKS][3];
    int dof_of[FS_CHAIN_MAX_LINKS];
    double w[3] = {0, 0, 0}, wd[3] = {0, 0, 0}, vd[3] = {0, 0, 0};
    if (base) {
        fs_v3_copy(w, base->w);
        fs_v3_copy(wd, base->wd);
        fs_v3_copy(vd, base->vd);
    }

    /* Outward pass: velocities and accelerations, then the inertial force and
     * moment of each body about its COM. */
    int j = 0;
    for (int i = 0; i < nl; i++) {
        const fs_link *l = &c->link[i];
        double qi = 0, qdi = 0, qddi = 0;
        dof_of[i] = -1;
        if (l->type != FS_JOINT_FIXED) {
            dof_of[i] = j;
            qi = q[j];
            qdi = qd ? qd[j] : 0.0;
            qddi = qdd ? qdd[j] : 0.0;
            j++;
        }
        fs_chain_link_transform(l, qi, R[i], P[i]);

        double t1[3], t2[3], t3[3], acc[3];
        /* v̇' = Rᵀ(ω̇ × P + ω × (ω × P) + v̇), computed with the parent's ω. */
        fs_v3_cross(t1, wd, P[i]);
        fs_v3_cross(t2, w, P[i]);
        fs_v3_cross(t3, w, t2);
        fs_v3_add(acc, t1, t3);
        fs_v3_add(acc, acc, vd);
        double vdn[3], wn[3], wdn[3];
        fs_m3_tmulv(vdn, R[i], acc);
        fs_m3_tmulv(wn, R[i], w);
        fs_m3_tmulv(wdn, R[i], wd);
        if (l->type == FS_JOINT_PRISMATIC) {
            /* + 2 ω' × (ḋ ẑ) + d̈ ẑ */
            double zd[3] = {0, 0, qdi}, cor[3];
            fs_v3_cross(cor, wn, zd);
            fs_v3_addscaled(vdn, cor, 2.0);
            vdn[2] += qddi;
        } else if (l->type == FS_JOINT_REVOLUTE) {
            /* ω̇' += (Rᵀω) × q̇ẑ + q̈ẑ, using Rᵀω before q̇ẑ is added. */
            double zq[3] = {0, 0, qdi}, cor[3];
            fs_v3_cross(cor, wn, zq);
            fs_v3_add(wdn, wdn, cor);
            wdn[2] += qddi;
            wn[2] += qdi;
        }
        fs_v3_copy(w, wn);
        fs_v3_copy(wd, wdn);
        fs_v3_copy(vd, vdn);

        double vdc[3];
        fs_v3_cross(t1, wd, l->com);
        fs_v3_cross(t2, w, l->com);
        fs_v3_cross(t3, w, t2);
        fs_v3_add(vdc, t1, t3);
        fs_v3_add(vdc, vdc, vd);
        fs_v3_scale(F[i], vdc, l->mass);
        double iw[3], iwd[3];
        fs_m3_mulv(iwd, l->inertia, wd);
        fs_m3_mulv(iw, l->inertia, w);
        fs_v3_cross(t1, w, iw);
        fs_v3_add(N[i], iwd, t1);
    }

    /* Inward pass: forces and moments transmitted through each joint. */
    double f[3] = {0, 0, 0}, n[3] = {0, 0, 0};
    for (int i = nl - 1; i >= 0; i--) {
        const fs_link *l = &c->link[i];
        double fo[3] = {0, 0, 0}, no[3] = {0, 0, 0}, t[3];
        if (i < nl - 1) {
            fs_m3_mulv(fo, R[i + 1], f);
            fs_m3_mulv(no, R[i + 1], n);
        }
        double nn[3], fn[3];
        fs_v3_add(nn, N[i], no);
        fs_v3_cross(t, l->com, F[i]);
        fs_v3_add(nn, nn, t);
        if (i < nl - 1) {
            fs_v3_cross(t, P[i + 1], fo);
            fs_v3_add(nn, nn, t);
        }
        fs_v3_add(fn, fo, F[i]);
        if (ext) {
            /* A load acting on the link reduces what the joint must supply. */
            const fs_wrench *e = &ext[i];
            fs_v3_sub(fn, fn, e->f);
            fs_v3_sub(nn, nn, e->n);
            fs_v3_cross(t, e->p, e->f);
            fs_v3_sub(nn, nn, t);
        }
        fs_v3_copy(f, fn);
        fs_v3_copy(n, nn);
        if (dof_of[i] >= 0)
            tau[dof_of[i]] = (l->type == FS_JOINT_PRISMATIC) ? f[2] : n[2];
    }

    if (base_wrench) {
        double f0[3], n0[3], t[3];
        fs_m3_mulv(f0, R[0], f);
        fs_m3_mulv(n0, R[0], n);
        fs_v3_cross(t, P[0], f0);
        fs_v3_add(n0, n0, t);
        for (int k = 0; k < 3; k++) {
            base_wrench[k] = f0[k];
            base_wrench[3 + k] = n0[k];
        }
    }
}

void fs_chain_mass_matrix(const fs_chain *c, const double *q, double *m)
{
    const int nd = c->n_dof;
    double r0[FS_CHAIN_MAX_LINKS][9], p0[FS_CHAIN_MAX_LINKS][3];
    double axis[FS_CHAIN_MAX_LINKS][3], org[FS_CHAIN_MAX_LINKS][3];
    int type[FS_CHAIN_MAX_LINKS];
    fs_chain_forward(c, q, r0, p0);
    for (int i = 0; i < nd * nd; i++)
        m[i] = 0.0;

    /* Joint axes (z of each moving link's frame) and origins in frame 0. */
    int j = 0;
    for (int i = 0; i < c->n_links; i++) {
        if (c->link[i].type == FS_JOINT_FIXED)
            continue;
        fs_v3_set(axis[j], r0[i][2], r0[i][5], r0[i][8]);
        fs_v3_copy(org[j], p0[i]);
        type[j] = c->link[i].type;
        j++;
    }

    /* M = Σ_k (J_v,kᵀ m_k J_v,k + J_ω,kᵀ I_k J_ω,k), body Jacobians at the COM;
     * symmetric by construction. */
    int moving_before = 0;
    for (int k = 0; k < c->n_links; k++) {
        const fs_link *l = &c->link[k];
        if (l->type != FS_JOINT_FIXED)
            moving_before++;
        if (moving_before == 0)
            continue;
        double com0[3], t[3], ik[9], tmp[9];
        fs_m3_mulv(t, r0[k], l->com);
        fs_v3_add(com0, p0[k], t);
        /* I in frame 0: R I Rᵀ */
        fs_m3_mul(tmp, r0[k], l->inertia);
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++)
                ik[3 * a + b] = tmp[3 * a] * r0[k][3 * b] + tmp[3 * a + 1] * r0[k][3 * b + 1] +
                                tmp[3 * a + 2] * r0[k][3 * b + 2];
        double jv[FS_CHAIN_MAX_LINKS][3], jw[FS_CHAIN_MAX_LINKS][3];
        for (int a = 0; a < moving_before; a++) {
            if (type[a] == FS_JOINT_REVOLUTE) {
                double d[3];
                fs_v3_sub(d, com0, org[a]);
                fs_v3_cross(jv[a], axis[a], d);
                fs_v3_copy(jw[a], axis[a]);
            } else {
                fs_v3_copy(jv[a], axis[a]);
                fs_v3_set(jw[a], 0, 0, 0);
            }
        }
        for (int a = 0; a < moving_before; a++) {
            double iwa[3];
            fs_m3_mulv(iwa, ik, jw[a]);
            for (int b = 0; b <= a; b++) {
                double v = l->mass * fs_v3_dot(jv[a], jv[b]) + fs_v3_dot(jw[b], iwa);
                m[a * nd + b] += v;
                if (a != b)
                    m[b * nd + a] += v;
            }
        }
    }
}

double fs_chain_kinetic_energy(const fs_chain *c, const double *q, const double *qd)
{
    double w[3] = {0, 0, 0}, v[3] = {0, 0, 0};
    double e = 0.0;
    int j = 0;
    for (int i = 0; i < c->n_links; i++) {
        const fs_link *l = &c->link[i];
        double qi = 0, qdi = 0, r[9], p[3], t[3], a[3];
        if (l->type != FS_JOINT_FIXED) {
            qi = q[j];
            qdi = qd[j];
            j++;
        }
        fs_chain_link_transform(l, qi, r, p);
        /* v' = Rᵀ(v + ω × P) (+ ḋẑ), ω' = Rᵀω (+ θ̇ẑ) */
        fs_v3_cross(t, w, p);
        fs_v3_add(a, v, t);
        fs_m3_tmulv(v, r, a);
        fs_m3_tmulv(a, r, w);
        fs_v3_copy(w, a);
        if (l->type == FS_JOINT_REVOLUTE)
            w[2] += qdi;
        else if (l->type == FS_JOINT_PRISMATIC)
            v[2] += qdi;
        double vc[3], iw[3];
        fs_v3_cross(t, w, l->com);
        fs_v3_add(vc, v, t);
        fs_m3_mulv(iw, l->inertia, w);
        e += 0.5 * l->mass * fs_v3_dot(vc, vc) + 0.5 * fs_v3_dot(w, iw);
    }
    return e;
}

void fs_chain_mass_matrix_rne(const fs_chain *c, const double *q, double *m)
{
    const int nd = c->n_dof;
    double zero[FS_CHAIN_MAX_LINKS] = {0}, e[FS_CHAIN_MAX_LINKS] = {0}, col[FS_CHAIN_MAX_LINKS];
    for (int j = 0; j < nd; j++) {
        e[j] = 1.0;
        fs_chain_rne(c, q, zero, e, NULL, NULL, col, NULL);
        for (int i = 0; i < nd; i++)
            m[i * nd + j] = col[i];
        e[j] = 0.0;
    }
}
