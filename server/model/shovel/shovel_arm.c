/* shovel_arm.c — M(q) and h(q, q̇) of the shovel's swing-hoist-crowd chain in closed form
 * (docs/models.md S4, "closed-form body"): Lagrange's equations for the structure shovel_arm.h
 * names, about a fifth of the generic Newton–Euler's instructions (no transforms, no swing
 * trigonometry: nothing depends on θ1). */
#include "shovel_arm.h"

#include <math.h>

/* The link is a revolute or prismatic joint with twist exactly α (0 or π/2). */
static int link_is(const fs_link *l, fs_joint_type type, double alpha)
{
    return l->type == type && l->alpha == alpha;
}

/* Inertia about the CM with the principal axes along the link frame's. */
static int diagonal(const double I[9])
{
    return I[1] == 0.0 && I[2] == 0.0 && I[3] == 0.0 && I[5] == 0.0 && I[6] == 0.0 && I[7] == 0.0;
}

int fs_sh_arm_build(fs_shovel_params *p)
{
    fs_sh_arm *a = &p->arm;
    const fs_chain *c = &p->chain_fold;
    a->valid = 0;
    if (c->n_links != 3)
        return -1;
    const fs_link *sw = &c->link[0], *sa = &c->link[1], *hd = &c->link[2];
    /* Swing about the vertical z0 through the origin; the boom plane is x1–z1. */
    if (!link_is(sw, FS_JOINT_REVOLUTE, 0.0) || sw->a != 0.0 || sw->use_origin)
        return -1;
    /* Saddle: pivot normal to the boom plane (z3 = −y1), origin in the plane, CM in the plane. */
    if (!link_is(sa, FS_JOINT_REVOLUTE, M_PI / 2) || !diagonal(sa->inertia) || sa->com[2] != 0.0)
        return -1;
    double r[9], o[3];
    fs_chain_link_transform(sa, 0.0, r, o);
    if (o[1] != 0.0)
        return -1;
    /* Handle: slides along z4 = −y3 (in the plane), x4 = x3, y4 the normal; CM in the plane. */
    if (!link_is(hd, FS_JOINT_PRISMATIC, M_PI / 2) || hd->theta != 0.0 || hd->use_origin ||
        !diagonal(hd->inertia) || hd->com[1] != 0.0)
        return -1;

    /* House + boom turn about z0 only: their zz moment about it (parallel axes in the plane). */
    a->A0 = sw->inertia[8] + sw->mass * (sw->com[0] * sw->com[0] + sw->com[1] * sw->com[1]);
    a->O[0] = o[0], a->O[1] = o[2];
    a->theta = sa->theta;
    /* Frame {5}'s origin: a along x3, −(d + d4) along y3. */
    a->X_tip = hd->a;
    a->Y0_tip = -hd->d;
    a->body[0] = (fs_sh_arm_body){.m = sa->mass,
                                  .X = sa->com[0],
                                  .Y0 = sa->com[1],
                                  .Yq = 0.0,
                                  .Y1 = 0.0,
                                  .Ia = sa->inertia[0],
                                  .Ib = sa->inertia[4],
                                  .In = sa->inertia[8]};
    /* The handle's CM c = (cx, 0, cz) in {5}: X = a + cx, Y = −(d + d4) − cz; the thesis's
     * moving CM (cz = −d4/2 at each instant, shovel_body.c) halves the slope of the position
     * only: the generic chain moves it as a point of the link. */
    const int moving = p->handle_cm == FS_SH_CM_MOVING;
    a->body[1] = (fs_sh_arm_body){.m = hd->mass,
                                  .X = hd->a + hd->com[0],
                                  .Y0 = moving ? -hd->d : -hd->d - hd->com[2],
                                  .Yq = moving ? -0.5 : -1.0,
                                  .Y1 = -1.0,
                                  .Ia = hd->inertia[0],
                                  .Ib = hd->inertia[8],
                                  .In = hd->inertia[4]};
    a->valid = 1;
    return 0;
}

/* What one body adds to A, its partials, B and the gravity terms. */
typedef struct {
    double A, A_t, A_d;          /* swing inertia and ∂/∂θ3, ∂/∂d4 */
    double Btt, Btd, Bdd, Btt_d; /* planar inertia and ∂Bθθ/∂d4 (the only non-constant entry) */
    double V_t, V_d;             /* ∂V/∂θ3, ∂V/∂d4 */
} arm_sums;

static void add_body(arm_sums *s, const double O[2], double cb, double sb, double d, double g,
                     const fs_sh_arm_body *b)
{
    const double m = b->m, X = b->X, Y1 = b->Y1, Y = b->Y0 + b->Yq * d;
    const double rho = O[0] + X * cb - Y * sb;
    const double rho_t = -X * sb - Y * cb, rho_d = -Y1 * sb;
    const double z_t = X * cb - Y * sb, z_d = Y1 * cb;
    s->A += m * rho * rho + b->Ia * sb * sb + b->Ib * cb * cb;
    s->A_t += 2.0 * m * rho * rho_t + 2.0 * (b->Ia - b->Ib) * sb * cb;
    s->A_d += 2.0 * m * rho * rho_d;
    s->Btt += m * (X * X + Y * Y) + b->In;
    s->Btd += m * X * Y1;
    s->Bdd += m * Y1 * Y1;
    s->Btt_d += 2.0 * m * Y * Y1;
    s->V_t += m * g * z_t;
    s->V_d += m * g * z_d;
}

void fs_sh_arm_dynamics(const fs_shovel_params *p, const double q[3], const double qd[3],
                        const double F5[2], double payload, double h[3], double M[9])
{
    /* The same angle, hence the same cos/sin, as the chain's link transform. */
    const double beta = p->arm.theta + q[1];
    fs_sh_arm_dynamics_trig(p, cos(beta), sin(beta), q, qd, F5, payload, h, M);
}

void fs_sh_arm_dynamics_trig(const fs_shovel_params *p, double cb, double sb, const double q[3],
                             const double qd[3], const double F5[2], double payload, double h[3],
                             double M[9])
{
    const fs_sh_arm *a = &p->arm;
    const double d = q[2];
    arm_sums s = {.A = a->A0};
    add_body(&s, a->O, cb, sb, d, p->g, &a->body[0]);
    add_body(&s, a->O, cb, sb, d, p->g, &a->body[1]);
    if (payload > 0.0) {
        /* The payload: a point mass at the origin of {5}. */
        const fs_sh_arm_body pm = {
            .m = payload, .X = a->X_tip, .Y0 = a->Y0_tip, .Yq = -1.0, .Y1 = -1.0};
        add_body(&s, a->O, cb, sb, d, p->g, &pm);
    }
    /* Lagrange with T = ½ A θ̇1² + ½ q̇pᵀ B q̇p: the Coriolis and centrifugal terms. */
    const double w1 = qd[0], wt = qd[1], wd = qd[2];
    h[0] = (s.A_t * wt + s.A_d * wd) * w1;
    h[1] = s.Btt_d * wd * wt - 0.5 * s.A_t * w1 * w1 + s.V_t;
    h[2] = -0.5 * s.A_d * w1 * w1 - 0.5 * s.Btt_d * wt * wt + s.V_d;
    if (F5) {
        /* The bucket load f = Fx5 x5 + Fz5 z5 (x5 = x3, z5 = −y3) ON {5}'s origin: the actuators
         * supply h − Jᵀf, with J's columns X y3 − Y x3 (θ3) and −y3 (d4). */
        const double Y = a->Y0_tip - d;
        h[1] -= -a->X_tip * F5[1] - Y * F5[0];
        h[2] -= F5[1];
    }
    if (M) {
        M[0] = s.A, M[1] = 0.0, M[2] = 0.0;
        M[3] = 0.0, M[4] = s.Btt, M[5] = s.Btd;
        M[6] = 0.0, M[7] = s.Btd, M[8] = s.Bdd;
    }
}
