/* shovel_body.c — the shovel chain and its Newton–Euler dynamics (thesis Ch. 4, Eq. 4.1–4.62,
 * docs/models.md S4). */
#include "shovel_body.h"

#include <string.h>

#include "core/chain.h"
#include "core/linalg.h"
#include "shovel_arm.h"
#include "shovel_kin.h"

static const double K = 0.70710678118654752440;

int fs_sh_build_chain(fs_shovel_params *p)
{
    fs_chain *c = &p->chain;
    memset(c, 0, sizeof *c);
    c->n_links = 5;
    /* Table 2.1 (modified DH): α(i−1), a(i−1), d_i, θ_i. */
    c->link[0] = (fs_link){.type = FS_JOINT_REVOLUTE, .mass = p->m1};
    c->link[1] = (fs_link){
        .type = FS_JOINT_FIXED, .alpha = M_PI / 2, .a = p->L1, .theta = M_PI / 4, .mass = p->m2};
    c->link[2] = (fs_link){.type = FS_JOINT_REVOLUTE, .a = p->L2, .mass = p->m3};
    c->link[3] = (fs_link){.type = FS_JOINT_FIXED, .alpha = M_PI / 2, .a = p->L3};
    c->link[4] = (fs_link){.type = FS_JOINT_PRISMATIC, .mass = p->m4 + p->m5};
    /* CMs (thesis Ch. 4, docs/models.md S4): boom along x2, saddle at L3/2 along x3, handle+dipper
     * on the handle axis behind the bucket (moving case set per call). */
    c->link[1].com[0] = p->boom_cm;
    c->link[2].com[0] = p->L3 / 2.0;
    c->link[4].com[2] = -p->c4_fixed;
    const double *I[4] = {p->I1, p->I2, p->I3, p->I4};
    const int body_link[4] = {0, 1, 2, 4};
    for (int b = 0; b < 4; b++)
        fs_inertia_tensor(c->link[body_link[b]].inertia, I[b][0], I[b][1], I[b][2], 0, 0, 0);
    if (fs_chain_finalize(c) != 3)
        return -1;

    /* The folded chain the step uses: the boom is rigid on the house, so its
     * body joins link 1's (parallel-axis combination in frame {1}); 1T2·2T3
     * is one modified-DH revolute link (α = 90°, θ offset 45°, origin
     * (L1 + k L2, 0, k L2)); 3T4·4T5 is one prismatic link (α = 90°, a = L3).
     * Identical dynamics (tested) at 3/5 of the Newton–Euler cost. */
    fs_chain *f = &p->chain_fold;
    memset(f, 0, sizeof *f);
    f->n_links = 3;
    const double k = 0.70710678118654752440;
    double r12[9], p12[3], com2[3], t[3];
    fs_chain_link_transform(&c->link[1], 0.0, r12, p12);
    fs_m3_mulv(t, r12, c->link[1].com);
    fs_v3_add(com2, p12, t);
    double m1 = c->link[0].mass, m2 = c->link[1].mass, mt = m1 + m2;
    double com[3], i2[9], tmp[9], d1[3], d2[3], I0[9], I1[9];
    for (int a = 0; a < 3; a++)
        com[a] = (m1 * c->link[0].com[a] + m2 * com2[a]) / mt;
    fs_m3_mul(tmp, r12, c->link[1].inertia);
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++)
            i2[3 * a + b] = tmp[3 * a] * r12[3 * b] + tmp[3 * a + 1] * r12[3 * b + 1] +
                            tmp[3 * a + 2] * r12[3 * b + 2];
    fs_v3_sub(d1, c->link[0].com, com);
    fs_v3_sub(d2, com2, com);
    fs_inertia_shift(I0, c->link[0].inertia, m1, d1);
    fs_inertia_shift(I1, i2, m2, d2);
    f->link[0] = (fs_link){.type = FS_JOINT_REVOLUTE, .mass = mt};
    fs_v3_copy(f->link[0].com, com);
    for (int a = 0; a < 9; a++)
        f->link[0].inertia[a] = I0[a] + I1[a];
    f->link[1] = c->link[2];
    f->link[1].alpha = M_PI / 2, f->link[1].theta = M_PI / 4, f->link[1].use_origin = 1;
    fs_v3_set(f->link[1].origin, p->L1 + k * p->L2, 0.0, k * p->L2);
    f->link[2] = c->link[4];
    f->link[2].alpha = M_PI / 2, f->link[2].a = p->L3;
    return fs_chain_finalize(f) == 3 ? 0 : -1;
}

/* The chain to use at q: the shared one, or a copy with the moving CM. */
static const fs_chain *chain_at(const fs_shovel_params *p, const double q[3], fs_chain *tmp)
{
    if (p->handle_cm != FS_SH_CM_MOVING)
        return &p->chain_fold;
    memcpy(tmp, &p->chain_fold, sizeof *tmp);
    tmp->link[2].com[2] = -q[2] / 2.0; /* (d4/2) ẑ4 from {4} = −(d4/2) ẑ5 */
    return tmp;
}

/* J̇q̇ from precomputed cos/sin of θ1 and θ3. */
static void accel_vp(const fs_shovel_params *p, double c1, double s1, double c3, double s3,
                     const double q[3], const double qd[3], double a[3])
{
    double d = q[2];
    double L3 = p->L3, w1 = qd[0], w3 = qd[1], dd = qd[2];
    double rho = K * (d * (s3 + c3) + L3 * (c3 - s3)) + K * p->L2 + p->L1;
    double r_t = K * (d * (c3 - s3) - L3 * (s3 + c3));
    double r_tt = K * (-d * (s3 + c3) - L3 * (c3 - s3));
    double r_td = K * (c3 - s3), r_d = K * (s3 + c3);
    double z_tt = K * (d * (c3 - s3) - L3 * (s3 + c3));
    double z_td = K * (c3 + s3);
    double rhod = r_t * w3 + r_d * dd;
    double rhodd = r_tt * w3 * w3 + 2.0 * r_td * w3 * dd;
    a[0] = -c1 * rho * w1 * w1 - 2.0 * s1 * rhod * w1 + c1 * rhodd;
    a[1] = -s1 * rho * w1 * w1 + 2.0 * c1 * rhod * w1 + s1 * rhodd;
    a[2] = z_tt * w3 * w3 + 2.0 * z_td * w3 * dd;
}

void fs_sh_bucket_accel_vp(const fs_shovel_params *p, const double q[3], const double qd[3],
                           double a[3])
{
    accel_vp(p, cos(q[0]), sin(q[0]), cos(q[1]), sin(q[1]), q, qd, a);
}

/* 0J and J̇q̇ of the bucket point with one evaluation of the trigonometry. */
static void jac_accel(const fs_shovel_params *p, const double q[3], const double qd[3], double j[9],
                      double a[3])
{
    double c1 = cos(q[0]), s1 = sin(q[0]), c3 = cos(q[1]), s3 = sin(q[1]), d4 = q[2];
    double L3 = p->L3;
    double rho = K * (d4 * (s3 + c3) + L3 * (c3 - s3)) + K * p->L2 + p->L1;
    double rho3 = K * (d4 * (c3 - s3) - L3 * (s3 + c3));
    double z3 = K * (d4 * (c3 + s3) + L3 * (c3 - s3));
    double rhod = K * (s3 + c3), zd = K * (s3 - c3);
    j[0] = -s1 * rho, j[1] = c1 * rho3, j[2] = c1 * rhod;
    j[3] = c1 * rho, j[4] = s1 * rho3, j[5] = s1 * rhod;
    j[6] = 0.0, j[7] = z3, j[8] = zd;
    accel_vp(p, c1, s1, c3, s3, q, qd, a);
}

void fs_sh_dynamics(const fs_shovel_params *p, const double q[3], const double qd[3],
                    const double F5[2], double payload, double h[3], double M[9])
{
    if (p->body == FS_SH_BODY_CLOSED && p->arm.valid) {
        fs_sh_arm_dynamics(p, q, qd, F5, payload, h, M);
        return;
    }
    fs_chain tmp;
    const fs_chain *c = chain_at(p, q, &tmp);
    fs_base_motion base = {.vd = {0, 0, p->g}};
    fs_wrench ext[3]; /* the bucket load acts ON the last link (frame {5}) */
    memset(ext, 0, sizeof ext);
    if (F5) {
        ext[2].f[0] = F5[0];
        ext[2].f[2] = F5[1];
    }
    double zero[3] = {0, 0, 0};
    fs_chain_rne(c, q, qd, zero, &base, F5 ? ext : NULL, h, NULL);
    if (M)
        fs_chain_mass_matrix(c, q, M);
    if (payload > 0.0) {
        /* Point mass at the {5} origin: M += m JᵀJ, h += m Jᵀ(J̇q̇ + g ẑ0). */
        double j[9], a[3];
        jac_accel(p, q, qd, j, a);
        a[2] += p->g;
        for (int r = 0; r < 3; r++) {
            h[r] += payload * (j[r] * a[0] + j[3 + r] * a[1] + j[6 + r] * a[2]);
            if (M)
                for (int s = 0; s < 3; s++)
                    M[3 * r + s] +=
                        payload * (j[r] * j[s] + j[3 + r] * j[3 + s] + j[6 + r] * j[6 + s]);
        }
    }
}

void fs_sh_inverse_dynamics(const fs_shovel_params *p, const double q[3], const double qd[3],
                            const double qdd[3], const double F5[2], double payload, double tau[3])
{
    /* One RNE pass with q̈ (independent of the Jacobian-form mass matrix that
     * forward dynamics uses), plus the payload point mass m Jᵀ(J q̈ + J̇ q̇ + g). */
    fs_chain tmp;
    const fs_chain *c = chain_at(p, q, &tmp);
    fs_base_motion base = {.vd = {0, 0, p->g}};
    fs_wrench ext[3]; /* the bucket load acts ON the last link (frame {5}) */
    memset(ext, 0, sizeof ext);
    if (F5) {
        ext[2].f[0] = F5[0];
        ext[2].f[2] = F5[1];
    }
    fs_chain_rne(c, q, qd, qdd, &base, F5 ? ext : NULL, tau, NULL);
    if (payload > 0.0) {
        double j[9], a[3], jq[3];
        jac_accel(p, q, qd, j, a);
        fs_m3_mulv(jq, j, qdd);
        fs_v3_add(a, a, jq);
        a[2] += p->g;
        for (int r = 0; r < 3; r++)
            tau[r] += payload * (j[r] * a[0] + j[3 + r] * a[1] + j[6 + r] * a[2]);
    }
}

double fs_sh_kinetic_energy(const fs_shovel_params *p, const double q[3], const double qd[3],
                            double payload)
{
    fs_chain tmp;
    const fs_chain *c = chain_at(p, q, &tmp);
    double e = fs_chain_kinetic_energy(c, q, qd);
    if (payload > 0.0) {
        double j[9], v[3];
        fs_sh_jacobian(p, q, j);
        fs_m3_mulv(v, j, qd);
        e += 0.5 * payload * fs_v3_dot(v, v);
    }
    return e;
}
