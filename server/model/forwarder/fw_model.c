/* fw_model.c — the forwarder's fs_model: initial state, step, observe, and
 * the field tables the transports serialize. */
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "core/integrate.h"
#include "core/linalg.h"
#include "forwarder.h"
#include "fw_contact_lin.h"
#include "fw_frames.h"
#include "fw_hydraulics.h"
#include "fw_kinematics.h"
#include "fw_stability.h"
#include "profile.h"

#define HOLD_PRESSURE 20.0e5 /* [P] lower-chamber pressure of a held load */
#define TREE_MAX      1.0e4  /* [P] heaviest tree the head takes [kg] */
#define TORQUE_MAX    1.0e7  /* [P] torque-mode bound, ~50x the cylinders' reach [N m] */
#define REST_SPEED    0.01   /* [P] an actuated joint slower than this is at rest [rad/s] */

_Static_assert(sizeof(fs_fw_state) < 4096, "an instance state must stay under 4 KiB");

static int uses_controller(const fs_fw_params *p)
{
    return p->control == FS_FW_CTRL_SETPOINT || p->control == FS_FW_CTRL_JOYSTICK;
}

/* The start configuration q from arm angles qa: the base in static
 * equilibrium on the ground (thesis Sec. 6.3.2, docs/models.md F3) and, with rehang, the pendulums
 * hanging — Eq. 6.24/6.25 is exact only on a level base, so G4 = G5 = 0 is
 * solved together with the base. Returns 0, or -1 if a Newton failed. */
static int settle(const fs_fw_params *p, const fs_fw_mech *m, const double qa[5], int rehang,
                  int tools, double *q)
{
    int rc = 0;
    for (int i = 0; i < p->n_arm; i++)
        q[p->nb + i] = qa[i];
    if (p->compliant) {
        double X[3];
        rc |= fs_fw_base_equilibrium_ex(p, m, qa, tools, X);
        q[0] = X[0], q[1] = X[1], q[2] = X[2];
    }
    if (rehang && p->n_arm == 5)
        rc |= fs_fw_static_equilibrium_ex(p, m, 1, tools, q);
    return rc;
}

void fs_fw_state_init(const fs_fw_params *p, fs_fw_state *s)
{
    memset(s, 0, sizeof *s);
    s->tree_mass = p->tree_mass;
    double qa[5];
    for (int i = 0; i < 5; i++)
        qa[i] = p->q0[i];
    /* With limits on, the machine starts inside them; the thesis's own
     * set-point runs start outside (docs/models.md F11) and need limits = 0, which
     * keeps q0 as given (fs_fw_clamp_setpoint is then a no-op). */
    int rehang = p->q0_pin_hanging;
    if (fs_fw_clamp_setpoint(p, qa) && p->n_arm == 5) {
        /* Eq. 6.24/6.25 as the start of the equilibrium solve below. */
        qa[3] = -(M_PI / 2.0 + qa[1] + qa[2] - (p->compliant ? 0.0 : p->tilt_pitch));
        qa[4] = 0.0;
        rehang = 1;
    }
    fs_fw_mech m;
    fs_fw_mech_build(p, fs_fw_carried_load(p, s->tree_mass), &m);
    if (settle(p, &m, qa, rehang, 1, s->q) != 0 && p->tool_contact) {
        /* A start pose with the head in the ground has no equilibrium the
         * Newton finds: settle without the tool contact, which then pushes
         * the head out in the first steps. */
        settle(p, &m, qa, rehang, 0, s->q);
    }
    for (int i = 0; i < 3; i++)
        s->qs[i] = (p->control == FS_FW_CTRL_SETPOINT) ? p->qd[i] : qa[i];
    s->limit_flags = fs_fw_clamp_setpoint(p, s->qs);
    {
        /* Loads and the static force-angle measure at the start. */
        fs_fw_frames f;
        fs_fw_contact ct;
        fs_fw_mass_state ms;
        double T[FS_FW_NMAX], pts[4][3];
        fs_fw_frames_libm(&m, s->q, NULL, FS_FW_FRAMES_VELOCITIES, &f);
        fs_fw_ground_generalized(p, &m, s->q, NULL, T, &ct);
        for (int i = 0; i < p->nb; i++)
            s->tau[i] = T[i];
        memcpy(s->wheel_load, ct.wheel_load, sizeof s->wheel_load);
        s->bogie_warp = ct.bogie_warp, s->bogie_stop = ct.bogie_stop;
        memcpy(s->tool_force, ct.tool_force, sizeof s->tool_force);
        fs_fw_mass_state_at(p, &m, &f, &ms);
        double fr[3] = {ct.tool_force[0], ct.tool_force[1], ct.tool_force[2] - ms.mass * p->g};
        double nr[3] = {0, 0, 0};
        for (int t = 0; t < FS_FW_NTOOL; t++) {
            double r[3], mo[3];
            fs_v3_sub(r, ct.tool_point[t], ms.c);
            fs_v3_cross(mo, r, ct.tool_f[t]);
            fs_v3_add(nr, nr, mo);
        }
        const int np = fs_fw_support_polygon(p, &m, &f, &ct, pts);
        fs_fw_force_angle((const double(*)[3])pts, np, ms.c, fr, nr, &s->stability,
                          &s->stability_beta);
        /* below_warn stays 0: a start under the margin is reported by the
         * first step, as an event. */
        s->overturned = p->compliant && fs_fw_past_tipping(p, &m, &f, ms.c);
    }
    if (p->control == FS_FW_CTRL_HYDRAULIC) {
        double G[FS_FW_NMAX];
        fs_fw_hyd_kin k;
        fs_fw_gravity(&m, s->q, G);
        fs_fw_hyd_kinematics(p, s->q + p->nb, s->qd + p->nb, &k);
        fs_fw_hyd_hold_pressures(p, &k, G + p->nb, HOLD_PRESSURE, s->pr);
    }
}

/* The command that keeps state s where it is, with the set-point sp. */
static void hold_at(const fs_fw_params *p, const fs_fw_state *s, const fs_fw_command *last,
                    const double sp[3], fs_fw_command *c)
{
    memset(c, 0, sizeof *c);
    c->cartesian = last ? last->cartesian : 0;
    c->reset = s->last_reset;
    c->tree_mass = s->tree_mass;
    for (int i = 0; i < 3; i++)
        c->setpoint[i] = sp[i];
    fs_fw_mech tmp;
    double G[FS_FW_NMAX];
    fs_fw_gravity(fs_fw_mech_for(p, fs_fw_carried_load(p, s->tree_mass), &tmp), s->q, G);
    for (int i = 0; i < 3; i++)
        c->torque[i] = G[p->nb + i];
}

/* Set-point mode: whether the arm has come to rest under the set-point it
 * has — every actuated joint slower than REST_SPEED, and the set-point
 * unchanged for longer than the slowest joint loop's settling time, 4 /
 * (zeta w) with w = 2 pi nu (Eq. 6.17–6.21, docs/models.md F6: the loop is
 * e'' + 2 zeta w e' + w^2 e = 0; 4.2 s for the swing's 0.15 Hz at zeta = 1).
 * The time rules out an arm that is slow only because its new set-point
 * has not yet set it moving (or because friction holds it back): a
 * set-point that changed within the settling time is a command the arm has
 * not answered yet. */
static int at_rest_under_setpoint(const fs_fw_params *p, const fs_fw_state *s)
{
    if (s->fault || s->overturned)
        return 0;
    double settle = 0.0;
    for (int i = 0; i < 3; i++) {
        if (!(fabs(s->qd[p->nb + i]) < REST_SPEED))
            return 0;
        settle = fmax(settle, 4.0 / (p->zeta[i] * 2.0 * M_PI * p->nu[i]));
    }
    return s->t - s->qs_since > settle;
}

/* Hold from where the machine is now (model.h, hold):
 *   joystick / Cartesian: axes 0, so the set-point stops where it is (its
 *     rate is the axes'); the arm settles on it as after a released stick;
 *   set-point: an arm AT REST under its set-point (at_rest_under_setpoint)
 *     keeps that set-point: it is the one the arm is still under, and with
 *     it the arm does what it would with the operator's hands still. That
 *     set-point may lie away from the pose — the PD pressing the head on
 *     the ground, holding a static tracking error against a load or the
 *     ground friction — and putting it on the pose would let go of that
 *     press and let the ground push the arm.
 *     Otherwise (an arm in motion, or one just sent somewhere) the POSE
 *     REACHED (swing, boom, stick now, clamped to the set-point limits):
 *     such a set-point may be far from the arm (a controller may send the
 *     end of a long move at once); keeping it would let a machine whose
 *     controller is gone finish that move by itself. With the reached pose
 *     it stops like an arm whose operator said "stop here": the PD
 *     decelerates it and the gravity feed-forward and gains are recomputed
 *     for the new set-point, as for any set-point change (docs/models.md F6);
 *   hydraulic: spools to centre (axes 0); the check valves hold the load;
 *   torque: the gravity torques G(q) at the current pose and load.
 * The reset counter is the one the state last acted on, so no reset fires;
 * tree_mass is the one in effect (a parameter override stays in effect). */
void fs_fw_hold(const fs_fw_params *p, const fs_fw_state *s, const fs_fw_command *last,
                fs_fw_command *c)
{
    double sp[3];
    const int keep = p->control != FS_FW_CTRL_SETPOINT || at_rest_under_setpoint(p, s);
    for (int i = 0; i < 3; i++)
        sp[i] = keep ? s->qs[i] : s->q[p->nb + i];
    if (!keep)
        (void)fs_fw_clamp_setpoint(p, sp);
    hold_at(p, s, last, sp, c);
}

/* A new instance starts under the hold of its initial state, except that in
 * set-point mode the set-point is the parameters' pose (qd, in the initial
 * state's qs): the arm is created to go there. */
void fs_fw_command_neutral(const fs_fw_params *p, fs_fw_command *c)
{
    fs_fw_state s;
    fs_fw_state_init(p, &s);
    hold_at(p, &s, NULL, s.qs, c);
}

/* ------------------------------------------------------------------ step */

typedef struct step_ctx {
    const fs_fw_params *p;
    const fs_fw_mech *m;
    const fs_fw_state *s;
    double torque[3]; /* torque mode, sanitized */
    double spool_cmd[3];
    int fault;
    int faulted;            /* an injected fault is active (fw_faults.h) */
    int tools;              /* evaluate the tool contacts in this step's stages */
    int linear;             /* the stages take the contacts from lin (integrator = linear) */
    double qdd[FS_FW_NMAX]; /* q̈ of the latest stage (the last one's is kept: fs_fw_state.qdd) */
    fs_fw_eval_cache cache;
    fs_fw_contact_lin lin; /* linear: the contacts about the mid-step pose */
    /* Hydraulic mode, midstep and linear: the bias V + G of the first three
     * RK4 stages (hb), the fourth's extrapolated from them (hyd_stage_bias);
     * stage counts the stages of the current RK4 step. */
    int stage_bias;
    int stage;
    double hb[3][FS_FW_NMAX];
    fs_fw_trig_anchor anchor; /* the state's, updated by the held integrators */
    double load;              /* the load m carries [kg] */
    /* The first stage's ground forces from the last step's end (the
     * state's ground_T), or NULL: taken, and cleared, by the step's first
     * ground_forces. */
    const double *ground0;
} step_ctx;

/* Ground generalized forces at (q, q̇) into T (n rows, overwritten): lumped
 * tires or wheels, and the tool contacts, with the trigonometry of kin. */
static void ground_forces(step_ctx *c, const double *q, const double *qd, const fs_fw_kin *kin,
                          double *T, fs_fw_contact *out)
{
    const fs_fw_params *p = c->p;
    if (c->ground0) {
        /* The step's first stage, at the state the last step's end left
         * and with its trigonometry: the same numbers (fs_fw_state). */
        memcpy(T, c->ground0, sizeof(double) * (size_t)p->n);
        c->ground0 = NULL;
        return;
    }
    for (int i = 0; i < p->n; i++)
        T[i] = 0.0;
    if (p->nb && p->contact == FS_FW_CONTACT_LUMPED)
        fs_fw_tire_forces(p, q, qd, T);
    if (c->linear) {
        /* The wheels from their linearisation, the tools from the stage's
         * own frames (fw_contact_lin.h). */
        fs_fw_contact_lin_forces(p, &c->lin, q, qd, T, NULL);
        if (!c->tools)
            return;
        fs_fw_frames f;
        if (kin)
            fs_fw_frames_at(c->m, kin->c, kin->s, kin->rw0, q, qd, FS_FW_FRAMES_POSES, &f);
        else
            fs_fw_frames_libm(c->m, q, qd, FS_FW_FRAMES_POSES, &f);
        fs_fw_tool_forces(p, c->m, &f, qd, T, NULL);
        return;
    }
    if (!(p->compliant && p->contact == FS_FW_CONTACT_WHEELS) && !c->tools) {
        if (out)
            memset(out, 0, sizeof *out);
        return;
    }
    fs_fw_frames f;
    const int level = c->tools ? FS_FW_FRAMES_POSES : FS_FW_FRAMES_BASE;
    if (kin)
        fs_fw_frames_at(c->m, kin->c, kin->s, kin->rw0, q, qd, level, &f);
    else
        fs_fw_frames_libm(c->m, q, qd, level, &f);
    fs_fw_contact_forces(p, c->m, &f, qd, c->tools, T, out);
}

/* Generalized forces T at (q, q̇) except in hydraulic mode. */
static void applied_forces(step_ctx *c, const double *q, const double *qd, const fs_fw_kin *kin,
                           double *T)
{
    const fs_fw_params *p = c->p;
    const int nb = p->nb;
    ground_forces(c, q, qd, kin, T, NULL);
    double u[3] = {0, 0, 0};
    if (uses_controller(p))
        fs_fw_control_torque(&c->s->gains, c->s->qs, c->s->qs_rate, q + nb, qd + nb, u);
    else if (p->control == FS_FW_CTRL_TORQUE)
        for (int i = 0; i < 3; i++)
            u[i] = c->torque[i];
    if (c->faulted && uses_controller(p))
        fs_fw_faults_limit_torque(p, &c->s->faults, q + nb, u);
    for (int i = 0; i < 3; i++)
        T[nb + i] += u[i];
}

static void accel(void *vctx, double t, const double *q, const double *qd, double *qdd)
{
    (void)t;
    step_ctx *c = vctx;
    double T[FS_FW_NMAX];
    if (c->linear) {
        /* M, V + G held and the wheels linear in (q, q̇): a stage needs
         * kinematics only for the tool contacts, when they can reach the
         * ground (the held factor cannot fail: hold_rigid_terms checked it). */
        const fs_fw_kin *kin = c->tools ? fs_fw_eval_at(c->m, &c->cache, q) : NULL;
        applied_forces(c, q, qd, kin, T);
        fs_fw_forward_dynamics_held(c->m, &c->cache, T, qdd);
        memcpy(c->qdd, qdd, sizeof(double) * (size_t)c->p->n);
        return;
    }
    /* Kinematics (and M's factor) first, so the contacts reuse its trig. */
    const fs_fw_kin *kin = fs_fw_eval_at(c->m, &c->cache, q);
    if (kin)
        applied_forces(c, q, qd, kin, T);
    if (!kin || fs_fw_forward_dynamics_cached(c->m, &c->cache, q, qd, T, qdd) != 0) {
        c->fault = 1;
        for (int i = 0; i < c->p->n; i++)
            qdd[i] = 0.0;
    }
    memcpy(c->qdd, qdd, sizeof(double) * (size_t)c->p->n);
}

/* Hydraulic mode: y = [q (n), q̇ (n), pressures (6), spools (3)]. kin: the
 * arm trig at y (the dynamics' own), or NULL for libm. */
static void hyd_forces(step_ctx *c, const double *y, const fs_fw_kin *kin, fs_fw_hyd_kin *k,
                       double *T)
{
    const fs_fw_params *p = c->p;
    const int n = p->n, nb = p->nb;
    ground_forces(c, y, y + n, kin, T, NULL);
    if (kin)
        fs_fw_hyd_kinematics_cs(p, y + nb, kin->c, kin->s, y + n + nb, k);
    else
        fs_fw_hyd_kinematics(p, y + nb, y + n + nb, k);
    double u[3];
    fs_fw_hyd_torques(p, k, y + 2 * n, u);
    for (int i = 0; i < 3; i++)
        T[nb + i] += u[i]; /* on top of the tool contact's share */
}

/* Hydraulic mode's bias V + G over one RK4 step (midstep and linear), from
 * three evaluations at the stages' own states instead of four: stage 1 at
 * the step's start y, stages 2 and 3 at their mid-step estimates y + (h/2)
 * k1 and y + (h/2) k2; stage 4, at the step's end, takes the linear
 * extrapolation h2 + h3 − h1 (twice the mean mid-step bias less the
 * start's), within O(h²) of its own bias, which keeps the method second
 * order like the held M. The velocities are the stages' own: a prediction
 * from the step before cannot follow the oil columns (docs/models.md F8).
 * M is held (hold_rigid_terms); qd: the stage's q̇. */
static void hyd_stage_bias(step_ctx *c, const double *qd, const double *T, double *qdd)
{
    const int n = c->p->n;
    double h4[FS_FW_NMAX];
    const double *h = h4;
    if (c->stage < 3) {
        double *hs = c->hb[c->stage];
        fs_fw_eval_bias(c->m, &c->cache, qd, hs);
        h = hs;
    } else {
        for (int i = 0; i < n; i++)
            h4[i] = (c->hb[1][i] + c->hb[2][i]) - c->hb[0][i];
    }
    c->stage++;
    fs_fw_forward_dynamics_bias(c->m, &c->cache, T, h, qdd);
}

static void hyd_deriv(void *vctx, double t, const double *y, double *yd)
{
    (void)t;
    step_ctx *c = vctx;
    const fs_fw_params *p = c->p;
    const int n = p->n;
    double T[FS_FW_NMAX];
    fs_fw_hyd_kin k;
    /* Kinematics (and M's factor) first, so the cylinders reuse its trig. */
    const fs_fw_kin *kin = fs_fw_eval_at(c->m, &c->cache, y);
    for (int i = 0; i < n; i++)
        yd[i] = y[n + i];
    hyd_forces(c, y, kin, &k, T);
    if (kin && c->stage_bias) {
        hyd_stage_bias(c, y + n, T, yd + n);
    } else if (!kin || fs_fw_forward_dynamics_cached(c->m, &c->cache, y, y + n, T, yd + n) != 0) {
        c->fault = 1;
        for (int i = 0; i < n; i++)
            yd[n + i] = 0.0;
    }
    memcpy(c->qdd, yd + n, sizeof(double) * (size_t)n);
    if (c->faulted) {
        const fs_fw_faults *f = &c->s->faults;
        double ps[3];
        for (int i = 0; i < 3; i++)
            ps[i] = p->p_supply * fs_fw_faults_pressure_frac(f, i);
        fs_fw_hyd_pressure_rates_at(p, &k, y + 2 * n, y + 2 * n + 6, ps, yd + 2 * n);
        for (int i = 0; i < 3; i++)
            yd[2 * n + 6 + i] = (f->stuck_mask & (1u << i))
                                    ? 0.0 /* the spool stays where it stuck */
                                    : (c->spool_cmd[i] - y[2 * n + 6 + i]) / p->spool_tau;
        return;
    }
    fs_fw_hyd_pressure_rates(p, &k, y + 2 * n, y + 2 * n + 6, yd + 2 * n);
    for (int i = 0; i < 3; i++)
        yd[2 * n + 6 + i] = (c->spool_cmd[i] - y[2 * n + 6 + i]) / p->spool_tau;
}

/* The new state's kinematics from the step's trig anchor (a few
 * multiplications, no libm), as fs_fw_eval_at would build it. */
static void end_kin(const step_ctx *c, const double *q, fs_fw_kin *k)
{
    const fs_fw_params *p = c->p;
    const int na = p->n_arm;
    for (int i = 0; i < na; i++)
        fs_fw_eval_arm_trig(&c->cache, i, q[p->nb + i], &k->c[i], &k->s[i]);
    if (p->nb) {
        double cx, sx, cy, sy;
        fs_fw_eval_arm_trig(&c->cache, na, q[1], &cx, &sx);
        fs_fw_eval_arm_trig(&c->cache, na + 1, q[2], &cy, &sy);
        fs_fw_base_rotation(cx, sx, cy, sy, k->rw0);
        k->cx = cx, k->sx = sx;
    } else {
        memcpy(k->rw0, c->m->rw0, sizeof k->rw0);
        k->cx = 1.0, k->sx = 0.0;
    }
}

/* After a good step: the forces applied at the new state (τ), the contact
 * loads, the force-angle measure and its events, and the tip-over check. */
static void end_of_step(step_ctx *c, fs_fw_state *s, double dt)
{
    const fs_fw_params *p = c->p;
    const int n = p->n, nb = p->nb;
    fs_fw_kin kin;
    end_kin(c, s->q, &kin);
    fs_fw_frames f;
    fs_fw_frames_at(c->m, kin.c, kin.s, kin.rw0, s->q, s->qd, FS_FW_FRAMES_VELOCITIES, &f);
    /* τ: the base rows carry the ground forces, the arm rows the actuators
     * (the tool contact's share of the arm rows is in tool_force). */
    double Tg[FS_FW_NMAX];
    fs_fw_contact ct;
    for (int i = 0; i < n; i++)
        Tg[i] = 0.0;
    if (nb && p->contact == FS_FW_CONTACT_LUMPED)
        fs_fw_tire_forces(p, s->q, s->qd, Tg);
    fs_fw_contact_forces(p, c->m, &f, s->qd, p->tool_contact, Tg, &ct);
    /* For the next step's first stage (held and midstep: their stages take
     * the contacts at the stage's own frames, as here). A tool contact
     * this adds and the next step leaves out (fs_fw_step: tools) is +0:
     * it leaves it out only while no tool point is in the ground. */
    s->ground_valid =
        p->integrator == FS_FW_INTEGRATOR_HELD || p->integrator == FS_FW_INTEGRATOR_MIDSTEP;
    if (s->ground_valid) {
        memcpy(s->ground_T, Tg, sizeof(double) * (size_t)n);
        s->ground_load = c->load;
    }
    if (p->control == FS_FW_CTRL_HYDRAULIC) {
        fs_fw_hyd_kin k;
        double T[FS_FW_NMAX];
        fs_fw_hyd_kinematics_cs(p, s->q + nb, kin.c, kin.s, s->qd + nb, &k);
        for (int i = 0; i < n; i++)
            T[i] = 0.0;
        fs_fw_hyd_torques(p, &k, s->pr, T + nb);
        for (int i = 0; i < p->n_arm; i++)
            s->tau[nb + i] = T[nb + i];
    } else {
        double u[3] = {0, 0, 0};
        if (uses_controller(p))
            fs_fw_control_torque(&s->gains, s->qs, s->qs_rate, s->q + nb, s->qd + nb, u);
        else if (p->control == FS_FW_CTRL_TORQUE)
            for (int i = 0; i < 3; i++)
                u[i] = c->torque[i];
        if (c->faulted && uses_controller(p))
            fs_fw_faults_limit_torque(p, &s->faults, s->q + nb, u);
        for (int i = 0; i < p->n_arm; i++)
            s->tau[nb + i] = i < 3 ? u[i] : 0.0;
    }
    for (int i = 0; i < nb; i++)
        s->tau[i] = Tg[i];
    memcpy(s->wheel_load, ct.wheel_load, sizeof s->wheel_load);
    s->bogie_warp = ct.bogie_warp, s->bogie_stop = ct.bogie_stop;
    memcpy(s->tool_force, ct.tool_force, sizeof s->tool_force);
    s->tool_pen = fmax(ct.tool_pen[0], p->n_arm == 5 ? ct.tool_pen[1] : -1e300);
    /* How fast a tool point can close on the ground (the next step skips
     * the tool contacts while they cannot reach it: fs_fw_step). */
    s->tool_speed = 0.0;
    if (p->tool_contact)
        for (int k = 0; k < (p->n_arm == 5 ? 2 : 1); k++)
            s->tool_speed =
                fmax(s->tool_speed, fs_v3_norm(f.v[p->n_arm == 5 && k == 0 ? 5 : p->n_arm + 1]));

    if (nb && (fabs(s->q[1]) > p->overturn_angle || fabs(s->q[2]) > p->overturn_angle))
        s->overturned = 1;
    /* The force-angle measure costs about a sixth of a step: far from the
     * margin (θ above 3× the warning margin, every wheel loaded, the tool off
     * the ground) it is refreshed every stability_every steps, near it every
     * step (docs/models.md F15). */
    s->stab_dt += dt;
    int lifted = 0;
    if (nb && p->contact == FS_FW_CONTACT_WHEELS)
        for (int i = 0; i < FS_FW_NWHEELS; i++)
            lifted |= !(ct.wheel_load[i] > 0.0);
    const int near = !(s->stability > 3.0 * p->stability_warn) || lifted ||
                     ct.tool_force[2] != 0.0 || !s->mom_valid;
    if (!near && ++s->stab_age < p->stability_every)
        return;
    s->stab_age = 0;
    /* Force-angle measure: f_r = gravity − M a_c + tool contact, n_r about
     * the COM = −dL/dt + moments of the tool contact (fw_stability.h), the
     * inertial terms over the time since the last evaluation. */
    const double h = s->stab_dt;
    s->stab_dt = 0.0;
    fs_fw_mass_state ms;
    fs_fw_mass_state_at(p, c->m, &f, &ms);
    double fr[3] = {0.0, 0.0, -ms.mass * p->g}, nr[3] = {0, 0, 0};
    if (s->mom_valid)
        for (int k = 0; k < 3; k++) {
            fr[k] -= ms.mass * (ms.vc[k] - s->vc_prev[k]) / h;
            nr[k] -= (ms.L[k] - s->L_prev[k]) / h;
        }
    for (int t = 0; t < FS_FW_NTOOL; t++) {
        double r[3], mo[3];
        fs_v3_add(fr, fr, ct.tool_f[t]);
        fs_v3_sub(r, ct.tool_point[t], ms.c);
        fs_v3_cross(mo, r, ct.tool_f[t]);
        fs_v3_add(nr, nr, mo);
    }
    memcpy(s->vc_prev, ms.vc, sizeof s->vc_prev);
    memcpy(s->L_prev, ms.L, sizeof s->L_prev);
    s->mom_valid = 1;
    double pts[4][3];
    const int np = fs_fw_support_polygon(p, c->m, &f, &ct, pts);
    fs_fw_force_angle((const double(*)[3])pts, np, ms.c, fr, nr, &s->stability, &s->stability_beta);
    const int below = s->stability < p->stability_warn;
    if (below && !s->below_warn)
        s->stability_warnings++;
    s->below_warn = below;
    if (nb && fs_fw_past_tipping(p, c->m, &f, ms.c))
        s->overturned = 1;
}

/* The held integrators (fs_fw_integrator, docs/models.md F8), before a step
 * (or hydraulic sub-step) of length h from (q, q̇) with qdd the last stage's
 * q̈ of the step before:
 *   held: M and its factor at the predicted mid-step pose q + (h/2) q̇;
 *   midstep: M, its factor and the bias V + G at the predicted mid-step
 *     state q + (h/2) q̇ + (h²/8) q̈, q̇ + (h/2) q̈ — in set-point, joystick
 *     and torque mode; in hydraulic mode M as held and the bias from three
 *     of the four stages (below, hyd_stage_bias).
 * Holding a smooth term at the mid-step is the midpoint rule for it: RK4's
 * and RKN's stage weights are symmetric about the mid-step, so its linear
 * drift within the step cancels and the error is second order in h, not
 * fourth. The prediction must itself be within O(h²) of the mid-step
 * state: q + (h/2) q̇ is; for the velocities in V, q̇ alone is not (it is
 * O(h) off, which would make the method first order), q̇ + (h/2) q̈ is,
 * with q̈ of the last stage of the step before (within O(h) of q̈ now; 0
 * after an init, which costs one step's O(h²) once).
 * Hydraulic mode holds M only: there the oil columns and the pistons' end
 * stops change the joint velocities within a step faster than any
 * prediction from the step's start follows, and a held V missed the budget
 * by more than ten times (docs/models.md F8); midstep and linear take the
 * bias at the stages' own velocities instead, three times a step
 * (hyd_stage_bias). A failed factor marks the step's fault, as a failed
 * stage does. */
static void hold_rigid_terms(step_ctx *c, const double *q, const double *qd, const double *qdd,
                             double h)
{
    const fs_fw_params *p = c->p;
    if (p->integrator == FS_FW_INTEGRATOR_FULL)
        return;
    double qm[FS_FW_NMAX], qdm[FS_FW_NMAX];
    int rc;
    if (p->integrator == FS_FW_INTEGRATOR_HELD || p->control == FS_FW_CTRL_HYDRAULIC) {
        for (int i = 0; i < p->n; i++)
            qm[i] = q[i] + 0.5 * h * qd[i];
        rc = fs_fw_eval_hold(c->m, &c->cache, qm, &c->anchor);
        c->stage_bias =
            p->control == FS_FW_CTRL_HYDRAULIC && p->integrator != FS_FW_INTEGRATOR_HELD;
    } else {
        for (int i = 0; i < p->n; i++) {
            qm[i] = q[i] + 0.5 * h * qd[i] + 0.125 * h * h * qdd[i];
            qdm[i] = qd[i] + 0.5 * h * qdd[i];
        }
        rc = fs_fw_eval_hold_bias(c->m, &c->cache, qm, qdm, &c->anchor);
    }
    if (rc != 0) {
        c->fault = 1;
        return;
    }
    /* The last step's end took its trigonometry from the anchor it had: if
     * this hold re-anchored a joint, its ground forces are not this step's
     * first stage's to the bit. */
    if (c->ground0 &&
        memcmp(c->anchor.t, c->s->trig_anchor.t, sizeof(double) * (size_t)(p->n_arm + 2)) != 0)
        c->ground0 = NULL;
    if (p->integrator == FS_FW_INTEGRATOR_LINEAR) {
        /* The wheels about the same mid-step pose, from its base frame
         * (fw_contact_lin.h). The stages then need no kinematics of their
         * own outside hydraulic mode (whose cylinders and bias follow the
         * stage: hyd_deriv) while the tools are off the ground (accel). */
        fs_fw_frames f;
        const fs_fw_kin *k = &c->cache.kin;
        fs_fw_frames_at(c->m, k->c, k->s, k->rw0, qm, NULL, FS_FW_FRAMES_BASE, &f);
        fs_fw_contact_linearise(p, c->m, &f, qm, &c->lin);
        c->linear = 1;
    }
}

static double clamp_unit(double a)
{
    if (!isfinite(a))
        return 0.0;
    return a > 1.0 ? 1.0 : (a < -1.0 ? -1.0 : a);
}

void fs_fw_step(const fs_fw_params *p, fs_fw_state *s, const fs_fw_command *cmd, double dt)
{
    if (cmd->reset != s->last_reset) {
        uint32_t r = cmd->reset;
        fs_fw_state_init(p, s);
        s->last_reset = r;
    }
    if (!(dt > 0.0) || !isfinite(dt))
        return;
    if (s->fault || s->overturned) {
        /* Frozen: a fault or a tip-over is visible in the observation, time
         * still runs; only a reset brings the machine back. */
        s->t += dt, s->steps++;
        return;
    }
    if (isfinite(cmd->tree_mass) && cmd->tree_mass >= 0.0)
        s->tree_mass = fmin(cmd->tree_mass, TREE_MAX);
    const double load = fs_fw_carried_load(p, s->tree_mass);
    fs_fw_mech tmp;
    const fs_fw_mech *m = fs_fw_mech_for(p, load, &tmp);

    /* Field by field: a designated initializer would zero the whole cache
     * (kinematics and factor), of which only `valid` needs a value. */
    step_ctx c;
    c.p = p, c.m = m, c.s = s, c.fault = 0, c.cache.valid = 0, c.linear = 0;
    c.stage_bias = 0, c.stage = 0;
    c.anchor = s->trig_anchor;
    c.load = load;
    const int held =
        p->integrator == FS_FW_INTEGRATOR_HELD || p->integrator == FS_FW_INTEGRATOR_MIDSTEP;
    c.ground0 = held && s->ground_valid && s->ground_load == load && s->trig_anchor.valid
                    ? s->ground_T
                    : NULL;
    c.faulted = fs_fw_faults_any(&s->faults);
    memcpy(c.qdd, s->qdd, sizeof c.qdd);
    double qs_before[3] = {s->qs[0], s->qs[1], s->qs[2]};
    /* The tool contacts are exactly zero while no tool point is in the
     * ground; skip them when none can get there within this step: from
     * its clearance at the step's start, at its speed then plus a bound of
     * 100 m/s² on its acceleration, with 5 cm to spare. */
    c.tools = p->tool_contact && !(-s->tool_pen > 0.05 + 2.0 * s->tool_speed * dt + 50.0 * dt * dt);
    for (int i = 0; i < 3; i++)
        c.torque[i] = c.spool_cmd[i] = 0.0;
    switch (p->control) {
    case FS_FW_CTRL_SETPOINT: {
        double was[3];
        memcpy(was, s->qs, sizeof was);
        for (int i = 0; i < 3; i++) {
            if (isfinite(cmd->setpoint[i]))
                s->qs[i] = cmd->setpoint[i];
            s->qs_rate[i] = 0.0;
        }
        s->limit_flags = fs_fw_clamp_setpoint(p, s->qs);
        if (memcmp(was, s->qs, sizeof was))
            s->qs_since = s->t;
        break;
    }
    case FS_FW_CTRL_JOYSTICK:
        s->limit_flags =
            fs_fw_joystick_advance(p, cmd->axis, cmd->cartesian != 0, dt, s->qs, s->qs_rate);
        break;
    case FS_FW_CTRL_HYDRAULIC:
        for (int i = 0; i < 3; i++)
            c.spool_cmd[i] = clamp_unit(cmd->axis[i]);
        break;
    case FS_FW_CTRL_TORQUE:
        for (int i = 0; i < 3; i++)
            c.torque[i] = isfinite(cmd->torque[i])
                              ? fmax(-TORQUE_MAX, fmin(TORQUE_MAX, cmd->torque[i]))
                              : 0.0;
        break;
    }
    if (c.faulted && uses_controller(p))
        s->limit_flags = fs_fw_faults_setpoint(p, &s->faults, p->control == FS_FW_CTRL_JOYSTICK, dt,
                                               qs_before, s->qs, s->qs_rate, s->limit_flags);
    if (uses_controller(p) &&
        (!s->gains_valid || s->gains_load != load || memcmp(s->gains_q, s->qs, sizeof s->qs))) {
        /* "recomputing τ_ff = G(q_d) and the gains when q_d changes" (docs/models.md F9) */
        fs_fw_control_gains(p, load, s->qs, &s->gains);
        memcpy(s->gains_q, s->qs, sizeof s->qs);
        s->gains_load = load;
        s->gains_valid = 1;
    }

    const int n = p->n;
    fs_fw_state before;
    memcpy(&before, s, sizeof before);
    if (p->control == FS_FW_CTRL_HYDRAULIC) {
        double y[FS_INT_MAX];
        memcpy(y, s->q, sizeof(double) * (size_t)n);
        memcpy(y + n, s->qd, sizeof(double) * (size_t)n);
        memcpy(y + 2 * n, s->pr, sizeof s->pr);
        memcpy(y + 2 * n + 6, s->spool, sizeof s->spool);
        int nsub = (int)ceil(dt / p->hyd_substep - 1e-9);
        if (nsub < 1)
            nsub = 1;
        const double h = dt / nsub;
        for (int k = 0; k < nsub; k++) {
            hold_rigid_terms(&c, y, y + n, c.qdd, h);
            c.stage = 0;
            fs_rk4_step(hyd_deriv, &c, 2 * n + 9, s->t + k * h, h, y);
        }
        memcpy(s->q, y, sizeof(double) * (size_t)n);
        memcpy(s->qd, y + n, sizeof(double) * (size_t)n);
        memcpy(s->pr, y + 2 * n, sizeof s->pr);
        memcpy(s->spool, y + 2 * n + 6, sizeof s->spool);
    } else {
        /* RKN4 (Eq. 6.1–6.7); the control law is re-evaluated at every stage. */
        hold_rigid_terms(&c, s->q, s->qd, c.qdd, dt);
        fs_rkn4_step(accel, &c, n, s->t, dt, s->q, s->qd);
    }
    memcpy(s->qdd, c.qdd, sizeof(double) * (size_t)n);
    /* A step that fails (M not positive definite) or leaves the numbers
     * finite no more is undone: the state keeps its last good values and
     * says so in `fault` until a reset. */
    int finite = 1;
    for (int i = 0; i < n; i++)
        finite &= isfinite(s->q[i]) && isfinite(s->qd[i]);
    for (int i = 0; i < 6; i++)
        finite &= isfinite(s->pr[i]);
    if (c.fault || !finite) {
        memcpy(s, &before, sizeof *s);
        s->fault = 1;
    } else {
        s->trig_anchor = c.anchor;
        end_of_step(&c, s, dt);
    }
    s->t += dt;
    s->steps++;
}

/* --------------------------------------------------------------- observe */

void fs_fw_observe(const fs_fw_params *p, const fs_fw_state *s, fs_fw_obs *o)
{
    memset(o, 0, sizeof *o);
    const int nb = p->nb, na = p->n_arm;
    for (int i = 0; i < nb; i++) {
        o->base[i] = s->q[i];
        o->base_rate[i] = s->qd[i];
        o->tire_force[i] = s->tau[i];
    }
    for (int i = 0; i < na; i++) {
        o->q[i] = s->q[nb + i];
        o->qd[i] = s->qd[nb + i];
        o->tau[i] = s->tau[nb + i];
    }
    for (int i = 0; i < 3; i++) {
        o->setpoint[i] = s->qs[i];
        o->spool[i] = s->spool[i];
    }

    fs_fw_mech tmp;
    const fs_fw_mech *m = fs_fw_mech_for(p, fs_fw_carried_load(p, s->tree_mass), &tmp);
    double r[FS_CHAIN_MAX_LINKS + 2][9], pos[FS_CHAIN_MAX_LINKS + 2][3];
    fs_fw_body_poses(m, s->q, r, pos);
    for (int f = 0; f < FS_FW_NFRAMES; f++) {
        /* base, links 1..5, end point; a 3-link arm repeats its stick tip */
        int src = f == 0 ? 0 : (f <= na ? f : na + 1);
        if (f == FS_FW_NFRAMES - 1)
            src = na + 1;
        for (int k = 0; k < 3; k++)
            o->frames[3 * f + k] = pos[src][k];
    }
    /* Stick tip = origin of frame 4 = frame 3 + R03 (l3, 0, 0). */
    const double l3x[3] = {p->l3, 0.0, 0.0};
    double t3[3];
    fs_m3_mulv(t3, r[3], l3x);
    fs_v3_add(o->tip, pos[3], t3);
    for (int k = 0; k < 3; k++)
        o->grapple[k] = pos[na + 1][k];
    {
        double j[9], v[3];
        fs_fw_tip_jacobian(p, o->q, j);
        fs_m3_mulv(v, j, o->qd);
        o->tip_speed = fs_v3_norm(v); /* relative to the base */
    }

    fs_fw_hyd_kin k;
    fs_fw_hyd_kinematics(p, o->q, o->qd, &k);
    o->piston[0] = k.x[1], o->piston[1] = k.x[2];
    o->piston_rate[0] = k.xd[1], o->piston_rate[1] = k.xd[2];
    const double dsw = fs_fw_swing_displacement(p);
    const fs_valve_spec valve = fs_profile_valve_spec(p);
    const double area[3] = {dsw, p->area_b, p->area_s}; /* average areas (Eq. 5.49–5.51) */
    for (int i = 0; i < 3; i++) {
        double f = o->tau[i] / k.dxdq[i];
        o->actuator_force[i] = i == 0 ? o->tau[0] / p->gear_ratio : f;
        o->dp[i] = f / area[i];
        o->flow[i] = area[i] * k.xd[i];
        fs_valve_spec vi = valve; /* with the supply a fault leaves (fw_faults.h) */
        vi.p_supply *= fs_fw_faults_pressure_frac(&s->faults, i);
        o->valve_dp[i] = fs_valve_dp(&vi, o->dp[i], o->flow[i]); /* Eq. 5.83–5.87 */
        o->power[i] = o->tau[i] * o->qd[i];
        if (p->control == FS_FW_CTRL_HYDRAULIC) {
            o->p_a[i] = s->pr[2 * i];
            o->p_b[i] = s->pr[2 * i + 1];
        }
    }
    o->energy = fs_fw_energy(p, m, s->q, s->qd);
    o->tree_mass = s->tree_mass;
    if (p->nb && p->contact == FS_FW_CONTACT_LUMPED) {
        /* The lumped rows as four corner loads (statics of the rectangle). */
        for (int i = 0; i < FS_FW_NWHEELS; i++) {
            const double x = p->wheel_xy[i][0], y = p->wheel_xy[i][1];
            o->wheel_load[i] =
                s->tau[0] / 4.0 + s->tau[1] * y / (4.0 * y * y) - s->tau[2] * x / (4.0 * x * x);
        }
    } else {
        memcpy(o->wheel_load, s->wheel_load, sizeof o->wheel_load);
    }
    for (int i = 0; i < FS_FW_NWHEELS; i++)
        o->wheel_contact |= (o->wheel_load[i] > 0.0 ? 1u : 0u) << i;
    memcpy(o->tool_force, s->tool_force, sizeof o->tool_force);
    o->stability = s->stability;
    o->stability_beta = s->stability_beta;
    {
        fs_fw_frames f;
        fs_fw_mass_state ms;
        fs_fw_frames_libm(m, s->q, NULL, FS_FW_FRAMES_VELOCITIES, &f);
        fs_fw_mass_state_at(p, m, &f, &ms);
        memcpy(o->com, ms.c, sizeof o->com);
    }
    o->stability_warnings = s->stability_warnings;
    o->overturned = s->overturned;
    o->variant = (uint32_t)p->variant;
    o->control = (uint32_t)p->control;
    o->limit_flags = s->limit_flags;
    o->fault = (uint32_t)s->fault;
}

/* ------------------------------------------------------ model descriptor */

static void v_params_default(void *p)
{
    fs_fw_params_default(p);
}
static int v_params_set(void *p, const char *key, double number, const char *text, char *err,
                        size_t errlen)
{
    return fs_fw_params_set(p, key, number, text, err, errlen);
}
static int v_params_finalize(void *p, char *err, size_t errlen)
{
    return fs_fw_params_finalize(p, err, errlen);
}
static void v_state_init(const void *p, void *s)
{
    fs_fw_state_init(p, s);
}
static void v_command_neutral(const void *p, void *c)
{
    fs_fw_command_neutral(p, c);
}
static void v_hold(const void *p, const void *s, const void *last, void *c)
{
    fs_fw_hold(p, s, last, c);
}
static void v_step(const void *p, void *s, const void *c, double dt)
{
    fs_fw_step(p, s, c, dt);
}
static void v_observe(const void *p, const void *s, void *o)
{
    fs_fw_observe(p, s, o);
}
static unsigned v_link_frames(const void *p, const void *o, fs_link_frame *out)
{
    return fs_fw_link_frames(p, o, out);
}
static void v_fault(const void *p, void *vs, const fs_fault *f)
{
    (void)p;
    fs_fw_state *s = vs;
    fs_fw_faults_apply(&s->faults, f, s->spool, s->qs_rate);
}

#define CF(m, n, unit, doc)                                                                        \
    {                                                                                              \
#m, FS_FIELD_F64, offsetof(fs_fw_command, m), n, unit, doc                                 \
    }
#define CU(m, unit, doc)                                                                           \
    {                                                                                              \
#m, FS_FIELD_U32, offsetof(fs_fw_command, m), 1, unit, doc                                 \
    }
static const fs_field command_fields[] = {
    CF(axis, 3, "1", "joystick axes or spools in [-1,1]: swing, boom, stick (or tip vx, vy, vz)"),
    CF(setpoint, 3, "rad", "set-point mode: swing, boom, stick targets"),
    CF(torque, 3, "N m", "torque mode: swing, boom, stick joint torques"),
    CF(tree_mass, 1, "kg", "tree held by the head"),
    CU(cartesian, "1", "joystick mode: 1 = axes command the tip velocity"),
    CU(reset, "", "event counter: a change restarts the instance from its initial state"),
};

#define OF(m, n, unit, doc)                                                                        \
    {                                                                                              \
#m, FS_FIELD_F64, offsetof(fs_fw_obs, m), n, unit, doc                                     \
    }
#define OU(m, unit, doc)                                                                           \
    {                                                                                              \
#m, FS_FIELD_U32, offsetof(fs_fw_obs, m), 1, unit, doc                                     \
    }
static const fs_field obs_fields[] = {
    OF(base, 3, "m, rad", "base bounce z, roll, pitch (0 on a fixed base)"),
    OF(base_rate, 3, "m/s, rad/s", "base rates"),
    OF(q, 5, "rad", "arm joints: swing, boom, stick, pin, head"),
    OF(qd, 5, "rad/s", "arm joint rates"),
    OF(setpoint, 3, "rad", "controller set-point: swing, boom, stick"),
    OF(tau, 5, "N m", "applied joint torques"),
    OF(tire_force, 3, "N, N m", "tire generalized forces on z, roll, pitch"),
    OF(tip, 3, "m", "stick tip position, world frame"),
    OF(tip_speed, 1, "m/s", "stick tip speed relative to the base"),
    OF(grapple, 3, "m", "grapple point (frame 6), world frame"),
    OF(piston, 2, "m", "boom, stick cylinder pin-to-pin lengths"),
    OF(piston_rate, 2, "m/s", "boom, stick piston speeds"),
    OF(actuator_force, 3, "N m, N", "swing motor shaft torque; boom, stick piston forces"),
    OF(dp, 3, "Pa", "actuator pressure difference: swing, boom, stick"),
    OF(p_a, 3, "Pa", "chamber A pressures (hydraulic mode)"),
    OF(p_b, 3, "Pa", "chamber B pressures (hydraulic mode)"),
    OF(flow, 3, "m3/s", "actuator flows: swing motor, boom, stick"),
    OF(valve_dp, 3, "Pa", "valve pressure drops P_op - |dp| (- check valves)"),
    OF(power, 3, "W", "actuator power tau*qd: swing, boom, stick"),
    OF(spool, 3, "1", "valve spool positions (hydraulic mode)"),
    OF(frames, 3 * FS_FW_NFRAMES, "m", "frame origins: base, links 1-5, grapple"),
    OF(energy, 1, "J", "kinetic + gravity + tire and contact spring energy"),
    OF(tree_mass, 1, "kg", "tree held by the head"),
    OF(wheel_load, FS_FW_NWHEELS, "N",
       "wheel loads: front left, rear left, rear right, front right"),
    OF(tool_force, 3, "N", "head and grapple ground contact force, world frame"),
    OF(stability, 1, "rad", "force-angle tip-over margin (smallest angle over the support edges)"),
    OF(stability_beta, 1, "N m",
       "force-angle measure beta = theta |d| |f_r| of the edge with the smallest theta"),
    OF(com, 3, "m", "centre of mass of machine plus load, world frame"),
    OU(variant, "", "model variant: 3, 5, 6 or 8 (dof)"),
    OU(control, "", "0 setpoint, 1 joystick, 2 hydraulic, 3 torque"),
    OU(limit_flags, "", "bit i: joint i's set-point held at a limit"),
    OU(fault, "", "1: a step failed and was undone; the state is frozen until a reset"),
    OU(wheel_contact, "", "bit i: wheel i (FL, RL, RR, FR) carries load"),
    OU(stability_warnings, "", "event counter: the stability margin fell below stability_warn"),
    OU(overturned, "", "1: the machine tipped over; frozen until a reset"),
};

const fs_model fs_forwarder_model = {
    .name = "forwarder",
    .params_size = sizeof(fs_fw_params),
    .state_size = sizeof(fs_fw_state),
    .command_size = sizeof(fs_fw_command),
    .obs_size = sizeof(fs_fw_obs),
    .params_default = v_params_default,
    .params_set = v_params_set,
    .params_finalize = v_params_finalize,
    .state_init = v_state_init,
    .command_neutral = v_command_neutral,
    .hold = v_hold,
    .step = v_step,
    .observe = v_observe,
    .link_frames = v_link_frames,
    .command_fields = command_fields,
    .n_command_fields = sizeof command_fields / sizeof command_fields[0],
    .obs_fields = obs_fields,
    .n_obs_fields = sizeof obs_fields / sizeof obs_fields[0],
    .fault_kinds = fs_fw_fault_kinds,
    .n_fault_kinds = FS_FW_N_FAULTS,
    .fault = v_fault,
};
