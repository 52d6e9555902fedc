/* profile.c — trajectory → torques → forces, pressures, flows, valve margins,
 * power and tip speed. See profile.h. */
#include "profile.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "core/integrate.h"
#include "core/linalg.h"
#include "fw_kinematics.h"

void fs_profile_actuators(const fs_fw_params *p, fs_cylinder *boom, fs_cylinder *stick,
                          fs_swing_motor *swing, fs_valve_spec *valve)
{
    *boom = (fs_cylinder){.l1 = p->l1b,
                          .l2 = p->l2b,
                          .offset = p->delta + p->psi_b,
                          .x_min = p->xb_min,
                          .x_max = p->xb_max,
                          .area = p->area_b};
    *stick = (fs_cylinder){.l1 = p->l1s,
                           .l2 = p->l2s,
                           .offset = M_PI + p->psi_s,
                           .x_min = p->xs_min,
                           .x_max = p->xs_max,
                           .area = p->area_s};
    *swing = (fs_swing_motor){.displacement = p->motor_disp,
                              .ratio = p->gear_ratio,
                              .q_min = p->q1_min,
                              .q_max = p->q1_max};
    *valve = fs_profile_valve_spec(p);
}

fs_valve_spec fs_profile_valve_spec(const fs_fw_params *p)
{
    return (fs_valve_spec){.c = p->c_valve,
                           .k_check = p->k_check,
                           .check_valves = p->check_valves,
                           .p_supply = p->p_supply,
                           .line_derate = p->line_derate};
}

int fs_profile_setup_init(fs_profile_setup *s, const fs_fw_params *p, double load, double roll,
                          double pitch, char *err, size_t errlen)
{
    memset(s, 0, sizeof *s);
    if (!isfinite(load) || load < 0 || !isfinite(roll) || !isfinite(pitch)) {
        snprintf(err, errlen, "profile load must be a finite mass >= 0 and the tilt finite");
        return -1;
    }
    s->params = *p;
    s->params.variant = FS_FW_3DOF; /* the Ch.5 model: 3 links, lumped tip load */
    s->params.tilt_roll = roll, s->params.tilt_pitch = pitch;
    if (fs_fw_params_finalize(&s->params, err, errlen) != 0)
        return -1;
    fs_profile_actuators(&s->params, &s->boom, &s->stick, &s->swing, &s->valve);
    if (fs_cylinder_check(&s->boom) || fs_cylinder_check(&s->stick)) {
        snprintf(err, errlen, "cylinder geometry is not usable");
        return -1;
    }
    if (fs_valve_spec_check(&s->valve)) {
        snprintf(err, errlen, "valve parameters are not usable");
        return -1;
    }
    s->load = load, s->roll = roll, s->pitch = pitch;
    fs_fw_mech_build(&s->params, load, &s->mech);
    return 0;
}

static const char *const case_names[] = {"no-load", "loaded", "tilted"};

const char *fs_profile_case_name(fs_profile_case c)
{
    return (unsigned)c < 3 ? case_names[c] : "?";
}

int fs_profile_case_parse(const char *name, fs_profile_case *c)
{
    for (int i = 0; i < 3; i++)
        if (!strcmp(name, case_names[i])) {
            *c = (fs_profile_case)i;
            return 0;
        }
    return -1;
}

int fs_profile_setup_case(fs_profile_setup *s, const fs_fw_params *p, fs_profile_case c, char *err,
                          size_t errlen)
{
    double load = c == FS_PROFILE_NO_LOAD ? 0.0 : FS_PROFILE_LOAD_EXTREME;
    double roll = c == FS_PROFILE_TILTED ? FS_PROFILE_TILT_DEG * M_PI / 180.0 : 0.0;
    return fs_profile_setup_init(s, p, load, roll, 0.0, err, errlen);
}

int fs_profile_eval(const fs_profile_setup *s, const fs_arm_traj *tr, double t, fs_profile_row *row)
{
    memset(row, 0, sizeof *row);
    row->t = t;
    if (fs_arm_traj_eval(tr, t, &row->m) != 0)
        return -1;
    const double *q = row->m.q, *qd = row->m.qd;
    fs_fw_ne(&s->mech, q, qd, row->m.qdd, s->mech.g, row->tau);

    row->motor_torque = fs_swing_motor_shaft_torque(&s->swing, row->tau[0]);
    row->dp[0] = fs_swing_motor_pressure(&s->swing, row->tau[0]);
    row->flow[0] = fs_swing_motor_flow(&s->swing, qd[0]);
    for (int k = 0; k < 2; k++) {
        const fs_cylinder *c = k == 0 ? &s->boom : &s->stick;
        row->force[k] = fs_cylinder_force(c, q[k + 1], row->tau[k + 1]);
        row->dp[k + 1] = fs_cylinder_pressure(c, row->force[k]);
        /* The piston speed follows the geometry, whatever level planned it. */
        row->flow[k + 1] = fs_cylinder_flow(c, fs_cylinder_speed(c, q[k + 1], qd[k + 1]));
    }
    for (int i = 0; i < 3; i++) {
        row->dp_valve[i] = fs_valve_dp(&s->valve, row->dp[i], row->flow[i]);
        row->margin[i] = fs_valve_capacity(&s->valve, row->dp_valve[i]) - fabs(row->flow[i]);
        row->power[i] = row->tau[i] * qd[i];
        row->power_total += row->power[i];
    }
    double j[9], v[3];
    fs_fw_tip_jacobian(&s->params, q, j);
    fs_m3_mulv(v, j, qd);
    row->tip_speed = fs_v3_norm(v);
    return 0;
}

void fs_profile_summary_init(fs_profile_summary *sum)
{
    memset(sum, 0, sizeof *sum);
    for (int i = 0; i < 3; i++) {
        sum->tau_min[i] = INFINITY, sum->tau_max[i] = -INFINITY;
        fs_valve_verdict_init(&sum->valve[i]);
    }
    for (int k = 0; k < 2; k++)
        sum->force_min[k] = INFINITY, sum->force_max[k] = -INFINITY;
    sum->power_total_max = -INFINITY;
}

static void upd_max(double *m, double v)
{
    if (v > *m)
        *m = v;
}

void fs_profile_summary_add(fs_profile_summary *sum, const fs_profile_setup *s,
                            const fs_profile_row *r)
{
    if (sum->n == 0)
        sum->first = *r;
    sum->last = *r;
    sum->n++;
    double ftot = 0.0;
    for (int i = 0; i < 3; i++) {
        if (r->tau[i] < sum->tau_min[i])
            sum->tau_min[i] = r->tau[i], sum->t_tau_min[i] = r->t;
        if (r->tau[i] > sum->tau_max[i])
            sum->tau_max[i] = r->tau[i], sum->t_tau_max[i] = r->t;
        upd_max(&sum->dp_abs_max[i], fabs(r->dp[i]));
        upd_max(&sum->flow_abs_max[i], fabs(r->flow[i]));
        upd_max(&sum->qd_abs_max[i], fabs(r->m.qd[i]));
        ftot += fabs(r->flow[i]);
        fs_valve_verdict_add(&sum->valve[i], &s->valve, r->t, r->dp[i], r->flow[i]);
    }
    for (int k = 0; k < 2; k++) {
        if (r->force[k] < sum->force_min[k])
            sum->force_min[k] = r->force[k];
        if (r->force[k] > sum->force_max[k])
            sum->force_max[k] = r->force[k], sum->t_force_max[k] = r->t;
        upd_max(&sum->xd_abs_max[k], fabs(r->m.xd[k]));
    }
    upd_max(&sum->flow_total_max, ftot);
    upd_max(&sum->power_total_max, r->power_total);
    if (r->tip_speed > sum->tip_speed_max)
        sum->tip_speed_max = r->tip_speed, sum->t_tip_speed_max = r->t;
}

int fs_profile_run(const fs_profile_setup *s, const fs_arm_traj *tr, int n, fs_profile_row *rows,
                   fs_profile_summary *sum)
{
    if (n < 2)
        return -1;
    if (sum)
        fs_profile_summary_init(sum);
    for (int k = 0; k < n; k++) {
        fs_profile_row r;
        /* t_k = k·tf/(n−1), like numpy.linspace, so the ends are exact */
        double t = tr->tf * k / (double)(n - 1);
        if (fs_profile_eval(s, tr, t, &r) != 0)
            return -1;
        if (rows)
            rows[k] = r;
        if (sum)
            fs_profile_summary_add(sum, s, &r);
    }
    return 0;
}

typedef struct replay_ctx {
    const fs_profile_setup *s;
    const fs_arm_traj *tr;
    int failed;
} replay_ctx;

/* q̈ of the arm under the open-loop torques of the desired motion at t. */
static void replay_accel(void *vctx, double t, const double *q, const double *qd, double *qdd)
{
    replay_ctx *c = vctx;
    fs_arm_sample d;
    double tau[3];
    if (fs_arm_traj_eval(c->tr, t, &d) != 0)
        c->failed = 1;
    fs_fw_ne(&c->s->mech, d.q, d.qd, d.qdd, c->s->mech.g, tau);
    if (fs_fw_forward_dynamics(&c->s->mech, q, qd, tau, qdd) != 0) {
        c->failed = 1;
        qdd[0] = qdd[1] = qdd[2] = 0.0;
    }
}

int fs_profile_replay(const fs_profile_setup *s, const fs_arm_traj *tr, double h, double *max_err)
{
    replay_ctx c = {.s = s, .tr = tr};
    fs_arm_sample d;
    if (!(h > 0) || fs_arm_traj_eval(tr, 0.0, &d) != 0)
        return -1;
    double q[3], qd[3], worst = 0.0;
    for (int i = 0; i < 3; i++)
        q[i] = d.q[i], qd[i] = d.qd[i];
    long steps = lround(tr->tf / h);
    for (long k = 0; k < steps; k++) {
        double t = k * h;
        fs_rkn4_step(replay_accel, &c, 3, t, h, q, qd);
        if (c.failed || fs_arm_traj_eval(tr, (k + 1) * h, &d) != 0)
            return -1;
        for (int i = 0; i < 3; i++)
            worst = fmax(worst, fabs(q[i] - d.q[i]));
    }
    *max_err = worst;
    return 0;
}
