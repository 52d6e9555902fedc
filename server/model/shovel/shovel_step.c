/* shovel_step.c — the shovel's fixed step (docs/models.md S9) and its continuous RHS. */
#include "shovel_step.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

#include "core/integrate.h"
#include "core/linalg.h"
#include "shovel_arm.h"
#include "shovel_autopilot.h"
#include "shovel_body.h"
#include "shovel_ctrl.h"
#include "shovel_dig.h"
#include "shovel_held_rk4.h"
#include "shovel_kin.h"
#include "shovel_signal.h"
#include "shovel_trans.h"

/* The RK4 vector is copied straight from q, wm, ia, z. */
_Static_assert(offsetof(fs_shovel_state, wm) == offsetof(fs_shovel_state, q) + 3 * sizeof(double) &&
                   offsetof(fs_shovel_state, ia) ==
                       offsetof(fs_shovel_state, q) + 6 * sizeof(double) &&
                   offsetof(fs_shovel_state, z) ==
                       offsetof(fs_shovel_state, q) + 9 * sizeof(double),
               "q, wm, ia, z must be contiguous");

static double clampd(double x, double lo, double hi)
{
    return x < lo ? lo : (x > hi ? hi : x);
}

static const double K45 = 0.70710678118654752440; /* cos π/4 = sin π/4 */

/* cos, sin of a + d from those of a (c, s) by the angle sum, with cos d, sin d by Taylor to d⁴,
 * d⁵ (error < 1e-19 for |d| ≤ 4e-3, below an ulp of the result). Returns -1 for a larger |d|. */
static int angle_step(double c, double s, double d, double out[2])
{
    if (!(fabs(d) <= 4e-3))
        return -1;
    double d2 = d * d;
    double cd = 1.0 - 0.5 * d2 * (1.0 - d2 / 12.0), sd = d * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0));
    out[0] = c * cd - s * sd;
    out[1] = s * cd + c * sd;
    return 0;
}

/* Generalized end-stop forces the actuators must overcome (added to h). */
static void stop_forces(const fs_shovel_params *p, const double q[3], const double qd[3],
                        double h[3])
{
    if (q[1] > p->th3_max)
        h[1] += p->k_stop_th3 * (q[1] - p->th3_max) + p->c_stop_th3 * qd[1];
    else if (q[1] < p->th3_min)
        h[1] += p->k_stop_th3 * (q[1] - p->th3_min) + p->c_stop_th3 * qd[1];
    if (q[2] > p->d4_max)
        h[2] += p->k_stop_d4 * (q[2] - p->d4_max) + p->c_stop_d4 * qd[2];
    else if (q[2] < p->d4_min)
        h[2] += p->k_stop_d4 * (q[2] - p->d4_min) + p->c_stop_d4 * qd[2];
}

/* cs3: cos, sin of θ3 = q[1] (NULL: libm's at each use). */
static void coupling_eval_trig(const fs_sh_rhs_in *c, const double q[3], const double *cs3,
                               const double wm[3], fs_sh_couple *k)
{
    const fs_shovel_params *p = c->p;
    double qd[3], MG[9], mg[3];
    if (cs3) {
        /* ψ = θ3 − π/4 (rope), β = θ3 + π/4 (the closed body's saddle angle) */
        const double psi_cs[2] = {K45 * (cs3[0] + cs3[1]), K45 * (cs3[1] - cs3[0])};
        fs_sh_trans_map_trig(p, q, psi_cs, wm, k->G, qd, k->gdw);
        if (p->body == FS_SH_BODY_CLOSED && p->arm.valid && p->arm.theta == M_PI / 4)
            fs_sh_arm_dynamics_trig(p, K45 * (cs3[0] - cs3[1]), K45 * (cs3[1] + cs3[0]), q, qd,
                                    c->F5, c->payload_inertial, k->h, k->M);
        else
            fs_sh_dynamics(p, q, qd, c->F5, c->payload_inertial, k->h, k->M);
    } else {
        fs_sh_trans_map(p, q, wm, k->G, qd, k->gdw);
        fs_sh_dynamics(p, q, qd, c->F5, c->payload_inertial, k->h, k->M);
    }
    stop_forces(p, q, qd, k->h);
    const double *G = k->G, *M = k->M, *h = k->h;
    double A[9];
    if (p->coupling == FS_SH_EXPLICIT) {
        /* Thesis-literal: Td = RNE(q, q̇, q̈_prev) fed back as a disturbance. */
        double tj[3];
        fs_m3_mulv(tj, M, c->qdd_explicit);
        fs_v3_add(tj, tj, h);
        for (int j = 0; j < 3; j++) {
            const fs_sh_motor *m = &p->motor[j];
            k->tl[j] = G[j] * h[0] + G[3 + j] * h[1] + G[6 + j] * h[2];
            k->tplant[j] = m->J * m->d * (G[j] * tj[0] + G[3 + j] * tj[1] + G[6 + j] * tj[2]);
        }
        for (int i = 0; i < 9; i++)
            k->Ainv[i] = 0.0;
        for (int j = 0; j < 3; j++)
            k->Ainv[4 * j] = 1.0 / p->motor[j].J;
        return;
    }
    /* docs/models.md S4 implicit: (J + s GᵀMG) ω̇ = kt i − b ω − s Gᵀ(h + M Ġω), s = J d
     * (1 unless the thesis's 1/Ia disturbance gain is chosen). */
    for (int r = 0; r < 3; r++)
        for (int j = 0; j < 3; j++)
            MG[3 * r + j] = M[3 * r] * G[j] + M[3 * r + 1] * G[3 + j] + M[3 * r + 2] * G[6 + j];
    fs_m3_mulv(mg, M, k->gdw);
    for (int j = 0; j < 3; j++) {
        const fs_sh_motor *m = &p->motor[j];
        double s = m->J * m->d;
        for (int i = 0; i < 3; i++)
            A[3 * j + i] = s * (G[j] * MG[i] + G[3 + j] * MG[3 + i] + G[6 + j] * MG[6 + i]);
        A[4 * j] += m->J;
        k->tl[j] = G[j] * h[0] + G[3 + j] * h[1] + G[6 + j] * h[2];
        k->tplant[j] = s * (k->tl[j] + G[j] * mg[0] + G[3 + j] * mg[1] + G[6 + j] * mg[2]);
    }
    /* A is symmetric positive definite: invert once (adjugate), apply per
     * stage. */
    double c00 = A[4] * A[8] - A[5] * A[7], c01 = A[5] * A[6] - A[3] * A[8],
           c02 = A[3] * A[7] - A[4] * A[6];
    double det = A[0] * c00 + A[1] * c01 + A[2] * c02, inv = 1.0 / det;
    k->Ainv[0] = c00 * inv;
    k->Ainv[1] = (A[2] * A[7] - A[1] * A[8]) * inv;
    k->Ainv[2] = (A[1] * A[5] - A[2] * A[4]) * inv;
    k->Ainv[3] = c01 * inv;
    k->Ainv[4] = (A[0] * A[8] - A[2] * A[6]) * inv;
    k->Ainv[5] = (A[2] * A[3] - A[0] * A[5]) * inv;
    k->Ainv[6] = c02 * inv;
    k->Ainv[7] = (A[1] * A[6] - A[0] * A[7]) * inv;
    k->Ainv[8] = (A[0] * A[4] - A[1] * A[3]) * inv;
}

void fs_sh_coupling_eval(const fs_sh_rhs_in *c, const double q[3], const double wm[3],
                         fs_sh_couple *k)
{
    coupling_eval_trig(c, q, NULL, wm, k);
}

void fs_sh_rhs(void *vctx, double t, const double *y, double *yd)
{
    (void)t;
    fs_sh_rhs_in *c = vctx;
    const fs_shovel_params *p = c->p;
    const double *q = y, *wm = y + 3, *ia = y + 6;
    /* Full mode re-evaluates the rigid body at every stage; held mode uses
     * the evaluation the step made at the predicted mid-step pose. */
    fs_sh_couple local;
    const fs_sh_couple *k = &c->held;
    if (!c->use_held) {
        fs_sh_coupling_eval(c, q, wm, &local);
        k = &local;
    }
    double f[3];
    for (int j = 0; j < 3; j++) {
        const fs_sh_motor *m = &p->motor[j];
        f[j] = m->kt * ia[j] - m->b * wm[j] - k->tplant[j];
    }
    double wdot[3];
    fs_m3_mulv(wdot, k->Ainv, f);
    for (int j = 0; j < 3; j++) {
        const fs_sh_motor *m = &p->motor[j];
        double e = c->wref[j] - wm[j], v, zd = 0.0;
        if (c->volt) {
            v = clampd(isfinite(c->volt[j]) ? c->volt[j] : 0.0, -m->v_max, m->v_max);
        } else {
            double vu = fs_sh_ctrl_law(m, c->wref[j], wm[j], ia[j], y[9 + j], k->tl[j]);
            v = clampd(vu, -m->v_max, m->v_max);
            zd = fs_sh_integrator_rate(m, vu, e, ia[j], c->i_max[j]);
        }
        yd[3 + j] = wdot[j];
        yd[6 + j] = fs_sh_current_rate(m, v, wm[j], ia[j], c->i_max[j]);
        yd[9 + j] = zd;
        if (c->n_eval == 0)
            c->v[j] = v;
    }
    /* q̇ = G ω (G held, or exact in full mode) */
    yd[0] = k->G[0] * wm[0];
    yd[1] = k->G[4] * wm[1] + k->G[5] * wm[2];
    yd[2] = k->G[8] * wm[2];
    if (c->n_eval == 0) {
        /* The first stage is the step's start: record its loads. */
        double qdd[3];
        fs_m3_mulv(qdd, k->G, wdot);
        for (int r = 0; r < 3; r++) {
            qdd[r] += k->gdw[r];
            c->tload[r] = k->tl[r];
        }
        for (int r = 0; r < 3; r++) {
            c->qdd[r] = qdd[r];
            c->tau[r] = k->h[r] + k->M[3 * r] * qdd[0] + k->M[3 * r + 1] * qdd[1] +
                        k->M[3 * r + 2] * qdd[2];
        }
    }
    c->n_eval++;
}

/* ---- initial state and neutral command ---- */

void fs_shovel_state_at_rest(const fs_shovel_params *p, fs_shovel_state *s, const double q[3])
{
    uint64_t rng = s->rng;
    uint32_t trip = s->last_trip;
    memset(s, 0, sizeof *s);
    s->rng = rng ? rng : fs_sh_rand_seed(p->seed);
    s->last_trip = trip;
    for (int k = 0; k < 3; k++)
        s->q[k] = q[k];
    /* Holding currents and the integrator values that keep the loop at rest:
     * v = Ra i (ω = 0), v = c_d T − k_i i + k_I z. */
    double G[9], qd[3], gdw[3], h[3], zero[3] = {0, 0, 0};
    fs_sh_trans_map(p, q, zero, G, qd, gdw);
    fs_sh_dynamics(p, q, zero, NULL, 0.0, h, NULL);
    for (int j = 0; j < 3; j++) {
        const fs_sh_motor *m = &p->motor[j];
        double T = G[j] * h[0] + G[3 + j] * h[1] + G[6 + j] * h[2];
        double i = m->kt > 0 ? m->J * m->d * T / m->kt : 0.0;
        i = clampd(i, -m->i_max, m->i_max);
        s->ia[j] = i;
        s->tload[j] = T;
        s->z[j] = m->k_I != 0 ? (m->Ra * i + m->k_i * i - m->c_d * T) / m->k_I : 0.0;
        s->v[j] = m->Ra * i;
        s->tau[j] = h[j];
        double vi[2] = {s->v[j], i};
        for (int k = 0; k < 2; k++) {
            /* Biquad at its DC steady state for input x: st0 = x(1 − b0),
             * st1 = x(b2 − a1). */
            double x = vi[k];
            s->bw[3 * k + j][0] = x * (1.0 - p->bw_b[0]);
            s->bw[3 * k + j][1] = x * (p->bw_b[2] - p->bw_a[1]);
        }
        s->v_rep[j] = s->v[j];
        s->i_rep[j] = i;
    }
}

void fs_shovel_state_init(const fs_shovel_params *p, fs_shovel_state *s)
{
    /* At rest in front of the face, bucket empty and clear of the pile [P]. */
    const double q0[3] = {0.0, 0.0, 4.0};
    s->rng = 0;
    s->last_trip = 0;
    fs_shovel_state_at_rest(p, s, q0);
}

/* Hold from where the machine is now (model.h, hold): joystick mode with
 * every axis centred, so the speed references ramp to zero at the drives'
 * own rate limit and the speed loops then hold the joints (the model has
 * no separate brakes; holding is the loops' integrators against the load).
 * A machine left in speed, voltage or autopilot mode drops back to that
 * joystick hold, since the controller that chose those references is gone.
 * The trip counter is the one the state last acted on, so the dipper does
 * not trip; the digging condition stays as it is. */
void fs_shovel_hold(const fs_shovel_params *p, const fs_shovel_state *s,
                    const fs_shovel_command *last, fs_shovel_command *c)
{
    (void)p;
    (void)last;
    memset(c, 0, sizeof *c);
    c->mode = FS_SH_CMD_JOYSTICK;
    c->trip = s->last_trip;
    c->digging = s->digging == FS_SH_HARD ? FS_SH_HARD : FS_SH_EASY;
}

void fs_shovel_command_neutral(const fs_shovel_params *p, fs_shovel_command *c)
{
    fs_shovel_state s;
    memset(&s, 0, sizeof s);
    fs_shovel_state_init(p, &s);
    fs_shovel_hold(p, &s, NULL, c);
}

/* ---- the step ---- */

/* A command value a transport let through as NaN or ±inf counts as neutral,
 * so one bad sample cannot poison the state. */
static double finite_or_zero(double x)
{
    return isfinite(x) ? x : 0.0;
}

static double deadband(double u, double db)
{
    u = clampd(finite_or_zero(u), -1.0, 1.0);
    double a = fabs(u);
    if (a <= db)
        return 0.0;
    return copysign((a - db) / (1.0 - db), u);
}

/* Slow the reference to zero near a joint limit (software limit, [P]). */
static double limit_ref(double w, double q, double lo, double hi, double zone)
{
    if (w > 0 && q > hi - zone)
        w *= clampd((hi - q) / zone, 0.0, 1.0);
    if (w < 0 && q < lo + zone)
        w *= clampd((q - lo) / zone, 0.0, 1.0);
    return w;
}

static void finish_dig(fs_shovel_state *s)
{
    s->hvdi = fs_sh_dig_acc_index(&s->acc[0]);
    s->hcdi = fs_sh_dig_acc_index(&s->acc[1]);
    s->cvdi = fs_sh_dig_acc_index(&s->acc[2]);
    s->ccdi = fs_sh_dig_acc_index(&s->acc[3]);
    s->hdi = s->hvdi * s->hcdi;
    s->cdi = s->cvdi * s->ccdi;
    s->n_digs++;
}

/* Engagement, fill and the force on the bucket, held over the step (thesis Ch. 6, Eq. 6.1–6.46,
 * docs/models.md S6). */
static void dig_update(const fs_shovel_params *p, fs_shovel_state *s, const double cs[4], double dt,
                       int trip)
{
    const fs_sh_soil *so = &p->soil;
    double p0[3], p6[3], j[9], v0[3], r05[9], v5[3];
    fs_sh_pose_trig(p, s->q, cs, p0, j, r05);
    fs_sh_to_site(p, p0, p6);
    fs_m3_mulv(v0, j, s->qd);
    fs_m3_tmulv(v5, r05, v0);
    int in = fs_sh_in_pile(so, p6);
    s->in_pile = (uint32_t)in;

    if (trip && s->phase != FS_SH_PHASE_DUMP && s->payload > 0.0) {
        if (s->phase == FS_SH_PHASE_DIG)
            finish_dig(s);
        s->phase = FS_SH_PHASE_DUMP;
    }
    if (s->phase == FS_SH_PHASE_DUMP) {
        double rate = so->dump_time > 0 ? so->Mp / so->dump_time : 1e300;
        s->payload -= rate * dt;
        if (s->payload <= 0.0) {
            s->payload = 0.0;
            s->lambda = 0.0;
            s->s_offset = 0.0;
            s->phase = FS_SH_PHASE_EMPTY;
        }
    } else if (s->phase == FS_SH_PHASE_DIG) {
        if (!in) {
            finish_dig(s);
            s->phase = FS_SH_PHASE_LOADED;
        }
    } else if (in && s->lambda < 1.0) {
        if (s->phase == FS_SH_PHASE_EMPTY)
            for (int k = 0; k < 4; k++)
                fs_sh_dig_acc_reset(&s->acc[k]);
        s->phase = FS_SH_PHASE_DIG;
        for (int k = 0; k < 3; k++)
            s->dig_start[k] = p6[k];
        s->s_offset = s->lambda * so->D;
    }

    double F[2] = {0, 0};
    memset(s->forces, 0, sizeof s->forces);
    int hard = s->digging == FS_SH_HARD;
    if (s->phase == FS_SH_PHASE_DIG) {
        double d[3];
        fs_v3_sub(d, p6, s->dig_start);
        double lam = (s->s_offset + fs_v3_norm(d)) / so->D;
        if (lam > s->lambda)
            s->lambda = lam > 1.0 ? 1.0 : lam;
        s->payload = so->Mp * s->lambda;
        /* Coloured soil-resistance noise [P] (first-order, correlation noise_tau). */
        double sig = hard ? so->noise_hard : so->noise_easy;
        if (sig > 0) {
            double tau = hard ? so->noise_tau_hard : so->noise_tau;
            double a = dt == p->dt_design ? p->soil_decay[hard] : exp(-dt / tau);
            s->soil_noise =
                a * s->soil_noise + sig * sqrt(1.0 - a * a) * fs_sh_rand_normal(&s->rng);
        }
        /* φ: 20° (thesis) or the cutting-direction elevation θ3 + 45°, whose
         * cos/sin are the x5 column of 0R5 in the boom plane. */
        double cphi, sphi;
        if (p->thesis_dig_angle) {
            cphi = cos(so->phi), sphi = sin(so->phi);
        } else {
            /* x5 = (k c1 (c3 − s3), k s1 (c3 − s3), k (c3 + s3)); y5 = (s1, −c1, 0) */
            sphi = r05[6];
            cphi = -r05[0] * r05[4] + r05[3] * r05[1];
        }
        fs_sh_dig_terms t;
        fs_sh_dig_terms_eval(so, p->g, s->lambda, cphi, sphi, &t);
        double resist = (t.f1 + t.f2 + t.f3 + t.f4 + t.T + t.L) * (hard ? so->hard_factor : 1.0) *
                        (1.0 + s->soil_noise);
        double dx = p->thesis_friction ? 1.0 : tanh(v5[0] / so->v_smooth);
        double dz = tanh(v5[2] / so->v_smooth);
        F[0] = -resist * dx;
        s->forces[0] = t.f1, s->forces[1] = t.f2, s->forces[2] = t.f3, s->forces[3] = t.f4;
        s->forces[4] = t.T, s->forces[5] = t.L;
        if (p->impact == FS_SH_IMPACT_ADD || p->impact == FS_SH_IMPACT_OPPOSE) {
            fs_sh_impact_const(so, p->impact, dx, dz, F);
        } else if (p->impact == FS_SH_IMPACT_HERTZ) {
            double rate = hard ? so->rate_hard : so->rate_easy;
            double V = sqrt(v5[0] * v5[0] + v5[2] * v5[2]);
            if (s->impact_t <= 0.0 && V > 0.05 && fs_sh_rand_uniform(&s->rng) < rate * dt) {
                fs_sh_hertz hz;
                fs_sh_hertz_eval(so->Mb + s->payload, so->M_frag,
                                 fs_sh_hertz_K2(so->E_star, so->R_frag), V, &hz);
                s->impact_T = hz.duration > dt ? hz.duration : dt;
                s->impact_t = s->impact_T;
                s->impact_F = hz.F_max;
            }
            if (s->impact_t > 0.0 && V > 1e-6) {
                /* Half-sine pulse sampled mid-step, opposing the motion. */
                double el = s->impact_T - s->impact_t + 0.5 * dt;
                double f = s->impact_F * sin(M_PI * clampd(el / s->impact_T, 0, 1));
                F[0] -= f * v5[0] / V;
                F[1] -= f * v5[2] / V;
                s->impact_t -= dt;
            }
        }
    }
    if (p->payload_as_force && s->payload > 0.0) {
        double phi = p->thesis_dig_angle ? so->phi : s->q[1] + M_PI / 4.0;
        double fpx = s->payload * p->g * sin(phi), fpz = s->payload * p->g * cos(phi);
        F[0] -= fpx;
        F[1] += fpz;
        s->forces[6] = fpx, s->forces[7] = fpz;
    }
    /* Pit floor at the toe level outside the pile [P]: a vertical penalty
     * force on the bucket point, expressed in {5} (x5, z5 lie in the boom
     * plane; the vertical has no y5 part). */
    double depth = p6[1]; /* y6 points down: > 0 below the toe level */
    if (!in && depth > 0.0 && so->floor_k > 0.0) {
        /* capped at ten times the loaded dipper's weight (well above what
         * the rope can push, see docs: the rope is bilateral), so a bucket
         * driven deep under the floor inside the pile and swung out is
         * pushed up, not catapulted */
        double cap = 10.0 * (p->m4 + p->m5 + s->payload) * p->g;
        double fz0 = fmin(so->floor_k * depth - so->floor_c * v0[2], cap);
        if (fz0 > 0.0) {
            F[0] += r05[6] * fz0;
            F[1] += r05[8] * fz0;
        }
    }
    s->F5_raw[0] = F[0], s->F5_raw[1] = F[1];
    if (p->structural) {
        double phi[4], gam[2];
        if (dt == p->dt_design) {
            memcpy(phi, p->mode_phi, sizeof phi);
            memcpy(gam, p->mode_gam, sizeof gam);
        } else {
            fs_sh_mode_zoh(p->mode_hz, p->mode_zeta, dt, phi, gam);
        }
        for (int k = 0; k < 2; k++) {
            double *x = s->mode_x[k], x0 = x[0];
            x[0] = phi[0] * x0 + phi[1] * x[1] + gam[0] * F[k];
            x[1] = phi[2] * x0 + phi[3] * x[1] + gam[1] * F[k];
            F[k] = x[0];
        }
    }
    s->F5[0] = F[0], s->F5[1] = F[1];
}

void fs_shovel_step(const fs_shovel_params *p, fs_shovel_state *s, const fs_shovel_command *c,
                    double dt)
{
    /* 1. events and references */
    int trip = c->trip != s->last_trip;
    s->last_trip = c->trip;
    s->digging = c->digging ? FS_SH_HARD : FS_SH_EASY;
    if (c->mode == FS_SH_CMD_AUTOPILOT && s->mode_used != FS_SH_CMD_AUTOPILOT)
        s->ap_t = -1.0; /* entering autopilot: restart its cycle from here */
    s->mode_used = c->mode;
    double target[3] = {0, 0, 0};
    int rate_limit = 1, volt = 0;
    switch (c->mode) {
    case FS_SH_CMD_SPEED:
        for (int j = 0; j < 3; j++)
            target[j] = clampd(finite_or_zero(c->direct[j]), -2.0 * p->motor[j].w_rated,
                               2.0 * p->motor[j].w_rated);
        rate_limit = 0;
        break;
    case FS_SH_CMD_VOLTAGE:
        volt = 1;
        rate_limit = 0;
        break;
    case FS_SH_CMD_AUTOPILOT: {
        int ap_trip = 0;
        fs_sh_autopilot(p, s, dt, target, &ap_trip);
        trip |= ap_trip;
        break;
    }
    case FS_SH_CMD_JOYSTICK:
    default:
        for (int j = 0; j < 3; j++)
            target[j] = deadband(c->axis[j], p->deadband) * p->motor[j].w_rated;
        break;
    }
    if (!volt) {
        target[1] = limit_ref(target[1], s->q[1], p->th3_min, p->th3_max, 5.0 * M_PI / 180.0);
        target[2] = limit_ref(target[2], s->q[2], p->d4_min, p->d4_max, 0.3);
    }
    for (int j = 0; j < 3; j++) {
        if (volt) {
            s->wref[j] = 0.0;
        } else if (rate_limit) {
            double step = p->ref_rate * p->motor[j].w_rated * dt;
            s->wref[j] += clampd(target[j] - s->wref[j], -step, step);
        } else {
            s->wref[j] = target[j];
        }
    }

    /* 2. engagement and bucket forces, held over the step */
    /* The step's trigonometry at its start pose (libm); with anchored_trig the mid-step and
     * end poses, within h·q̇ of it, take theirs by the angle sum (docs/models.md S9). */
    const double cs[4] = {cos(s->q[0]), sin(s->q[0]), cos(s->q[1]), sin(s->q[1])};
    const int anchored = p->anchored_trig && !p->reference_step;
    const double q1_start = s->q[1];
    dig_update(p, s, cs, dt, trip);

    /* 3. motors + controllers + rigid body, RK4 on y = (q, ω, i, z) */
    /* Set field by field: zeroing the whole context (the held coupling with it) would cost
     * more than a stage. `held` is written by fs_sh_coupling_eval when it is used; the
     * first-stage outputs by the first evaluation. */
    fs_sh_rhs_in in;
    in.p = p;
    in.volt = volt ? c->direct : NULL;
    in.use_held = 0;
    in.n_eval = 0;
    for (int j = 0; j < 3; j++) {
        in.wref[j] = s->wref[j];
        in.qdd_explicit[j] = s->qdd[j];
        in.i_max[j] = p->motor[j].i_max * fs_sh_faults_current_frac(&s->faults, j);
    }
    in.F5[0] = s->F5[0], in.F5[1] = s->F5[1];
    in.payload_inertial = p->payload_as_force ? 0.0 : s->payload;
    double y[12], qd0[3];
    memcpy(y, s->q, sizeof y); /* q, wm, ia, z are contiguous */
    memcpy(qd0, s->qd, sizeof qd0);
    if (p->integrator == FS_SH_INTEGRATOR_HELD) {
        /* Rigid-body terms once per step, at the mid-step pose predicted with
         * the current rates (second order in the slow configuration change). */
        double qm[3];
        for (int k = 0; k < 3; k++)
            qm[k] = s->q[k] + 0.5 * dt * s->qd[k];
        double cs_m[2];
        if (anchored && angle_step(cs[2], cs[3], qm[1] - q1_start, cs_m) == 0)
            coupling_eval_trig(&in, qm, cs_m, s->wm, &in.held);
        else
            fs_sh_coupling_eval(&in, qm, s->wm, &in.held);
        in.use_held = 1;
    }
    if (in.use_held && !p->reference_step)
        fs_sh_rk4_held(&in, dt, y);
    else
        fs_rk4_step(fs_sh_rhs, &in, 12, s->t, dt, y);
    for (int j = 0; j < 3; j++) {
        s->v[j] = in.v[j];
        s->tload[j] = in.tload[j];
        s->tau[j] = in.tau[j];
    }
    double qdd_start[3] = {in.qdd[0], in.qdd[1], in.qdd[2]};
    for (int j = 0; j < 3; j++)
        y[6 + j] = clampd(y[6 + j], -in.i_max[j], in.i_max[j]);
    memcpy(s->q, y, sizeof y);
    if (p->reference_step) {
        double G[9], gdw[3];
        fs_sh_trans_map(p, s->q, s->wm, G, s->qd, gdw);
    } else {
        double cs_e[2];
        if (anchored && angle_step(cs[2], cs[3], s->q[1] - q1_start, cs_e) == 0) {
            const double psi_cs[2] = {K45 * (cs_e[0] + cs_e[1]), K45 * (cs_e[1] - cs_e[0])};
            fs_sh_joint_rates(p, s->q, psi_cs, s->wm, s->qd);
        } else {
            fs_sh_joint_rates(p, s->q, NULL, s->wm, s->qd);
        }
    }
    for (int j = 0; j < 3; j++) {
        if (p->coupling == FS_SH_EXPLICIT) {
            double a = dt / (p->accel_filter_tau + dt);
            s->qdd[j] += a * ((s->qd[j] - qd0[j]) / dt - s->qdd[j]);
        } else {
            s->qdd[j] = qdd_start[j];
        }
    }

    /* 4. reported signals: 5 Hz Butterworth + optional measurement noise */
    for (int j = 0; j < 3; j++) {
        s->n_v[j] = s->n_i[j] = 0.0;
        if (p->noise) {
            s->n_v[j] = p->noise_v * fs_sh_rand_normal(&s->rng);
            s->n_i[j] = p->noise_i * fs_sh_rand_normal(&s->rng);
            if (fs_sh_rand_uniform(&s->rng) < p->spike_rate * dt) {
                s->n_v[j] += p->spike_amp * p->noise_v;
                s->n_i[j] += p->spike_amp * p->noise_i;
            }
        }
        double b[3], a[2];
        if (dt == p->dt_design) {
            memcpy(b, p->bw_b, sizeof b);
            memcpy(a, p->bw_a, sizeof a);
        } else {
            fs_sh_butter2(p->filter_hz, dt, b, a);
        }
        s->v_rep[j] = fs_sh_biquad(b, a, s->bw[j], s->v[j]) + s->n_v[j];
        s->i_rep[j] = fs_sh_biquad(b, a, s->bw[3 + j], s->ia[j]) + s->n_i[j];
    }

    /* 5. diggability samples at 100 Hz during the dig phase (thesis Sec. 9.9, Eq. 9.75–9.76,
     * docs/models.md S9) */
    if (s->phase == FS_SH_PHASE_DIG) {
        s->sample_t += dt;
        if (s->sample_t >= 0.01 - 1e-12) {
            s->sample_t -= 0.01;
            fs_sh_dig_acc_add(&s->acc[0], s->v[1] + s->n_v[1], 0.01);
            fs_sh_dig_acc_add(&s->acc[1], s->ia[1] + s->n_i[1], 0.01);
            fs_sh_dig_acc_add(&s->acc[2], s->v[2] + s->n_v[2], 0.01);
            fs_sh_dig_acc_add(&s->acc[3], s->ia[2] + s->n_i[2], 0.01);
        }
    } else {
        s->sample_t = 0.0;
    }
    s->steps++;
    s->t += dt;
}
