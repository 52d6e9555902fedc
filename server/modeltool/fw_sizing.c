/* fw_sizing.c — see fw_sizing.h. */
#include "fw_sizing.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catalog.h"
#include "forwarder/forwarder.h"
#include "forwarder/profile.h"
#include "rec_columns.h"
#include "replay.h"

void fs_fw_sizing_init(fs_fw_sizing *s, const fs_valve_spec *valve)
{
    memset(s, 0, sizeof *s);
    s->valve = *valve;
    for (int i = 0; i < 3; i++)
        fs_valve_verdict_init(&s->v[i]);
    s->t_begin = NAN;
}

void fs_fw_sizing_add(fs_fw_sizing *s, double t, const double dp[3], const double q[3])
{
    double total = 0;
    for (int i = 0; i < 3; i++) {
        fs_valve_verdict_add(&s->v[i], &s->valve, t, dp[i], q[i]);
        total += fabs(q[i]);
    }
    if (total > s->flow_total_max)
        s->flow_total_max = total;
    if (isnan(s->t_begin))
        s->t_begin = t;
    s->t_end = t;
    s->samples++;
}

int fs_fw_sizing_adequate(const fs_fw_sizing *s)
{
    return s->samples > 0 && s->v[0].adequate && s->v[1].adequate && s->v[2].adequate;
}

int fs_fw_size_simulated(const fs_fw_params *p0, const fs_arm_traj *tr, double tree_mass, double dt,
                         int every, double settle, fs_fw_sizing *out, char *err, size_t errlen)
{
    if (!(dt > 0) || every < 1 || !(settle >= 0) || !(tree_mass >= 0)) {
        snprintf(err, errlen, "bad step, sampling, settling time or tree mass");
        return -1;
    }
    fs_fw_params *p = malloc(sizeof *p);
    fs_fw_state *s = malloc(sizeof *s);
    fs_fw_obs *o = malloc(sizeof *o);
    int rc = -1;
    if (!p || !s || !o) {
        snprintf(err, errlen, "out of memory");
        goto out;
    }
    *p = *p0;
    fs_arm_sample a;
    if (fs_arm_traj_eval(tr, 0.0, &a)) {
        snprintf(err, errlen, "the trajectory leaves the cylinder geometry at t = 0");
        goto out;
    }
    /* Joystick mode: its set-point carries a rate, which the PD law's
     * velocity term follows (Eq. 6.23 with q̇_d); the set-point mode's
     * fixed targets would leave the arm lagging the moving trajectory. */
    p->control = FS_FW_CTRL_JOYSTICK;
    /* The joystick's rate limits are the operator's (F9), not the
     * machine's: a planned trajectory sets its own rates. */
    for (int i = 0; i < 3; i++)
        p->rate_max[i] = 10.0;
    for (int i = 0; i < 3; i++)
        p->q0[i] = a.q[i], p->qd[i] = a.q[i];
    p->q0_pin_hanging = 1;
    p->tree_mass = tree_mass;
    /* The thesis's sizing trajectory is planned in free space: at its start
     * (boom −13°, stick fully retracted) the stick tip is below the ground
     * the wheels stand on, where the tool contact would throw the arm out.
     * Sizing is about the actuators, so the tool contact is off here. */
    p->tool_contact = 0;
    if (fs_fw_params_finalize(p, err, errlen))
        goto out;
    fs_cylinder boom, stick;
    fs_swing_motor swing;
    fs_valve_spec valve;
    fs_profile_actuators(p, &boom, &stick, &swing, &valve);
    fs_fw_sizing_init(out, &valve);
    fs_fw_state_init(p, s);
    fs_fw_command cmd;
    fs_fw_command_neutral(p, &cmd);
    cmd.tree_mass = tree_mass;
    const long n = lround((tr->tf + settle) / dt);
    for (long k = 1; k <= n; k++) {
        const double t = k * dt;
        if (fs_arm_traj_eval(tr, t, &a)) {
            snprintf(err, errlen, "the trajectory leaves the cylinder geometry at t = %g s", t);
            goto out;
        }
        /* the axes that bring the set-point onto the trajectory in this step */
        for (int i = 0; i < 3; i++)
            cmd.axis[i] = (a.q[i] - s->qs[i]) / (dt * p->rate_max[i]);
        fs_fw_step(p, s, &cmd, dt);
        if (s->fault || s->overturned) {
            snprintf(err, errlen, "the machine %s at t = %g s",
                     s->overturned ? "tipped over" : "faulted (the step failed)", t);
            goto out;
        }
        if (k % every)
            continue;
        fs_fw_observe(p, s, o);
        fs_fw_sizing_add(out, t, o->dp, o->flow);
        for (int i = 0; i < 3; i++)
            if (fabs(o->q[i] - a.q[i]) > out->track_err_max)
                out->track_err_max = fabs(o->q[i] - a.q[i]);
    }
    rc = 0;
out:
    free(p);
    free(s);
    free(o);
    return rc;
}

int fs_fw_size_recording(const char *path, uint32_t instance, const fs_valve_spec *valve_override,
                         fs_fw_sizing *out, char *err, size_t errlen)
{
    fs_replay *rp = fs_replay_load(path, instance, fs_catalog_find, err, errlen);
    if (!rp)
        return -1;
    const fs_model *m = fs_replay_model(rp);
    if (strcmp(m->name, fs_forwarder_model.name) != 0) {
        snprintf(err, errlen, "%s: instance %u is a %s, not a forwarder", path, instance, m->name);
        fs_replay_free(rp);
        return -1;
    }
    fs_cylinder boom, stick;
    fs_swing_motor swing;
    fs_valve_spec valve;
    fs_profile_actuators(fs_replay_params(rp), &boom, &stick, &swing, &valve);
    fs_replay_free(rp);
    if (valve_override)
        valve = *valve_override;
    static const char *const names[7] = {"t",       "dp[0]",   "dp[1]",  "dp[2]",
                                         "flow[0]", "flow[1]", "flow[2]"};
    double *col[7];
    int n = fs_read_columns(path, instance, names, 7, col, err, errlen);
    if (n < 0)
        return -1;
    fs_fw_sizing_init(out, &valve);
    for (int k = 0; k < n; k++) {
        const double dp[3] = {col[1][k], col[2][k], col[3][k]};
        const double q[3] = {col[4][k], col[5][k], col[6][k]};
        if (isfinite(dp[0] + dp[1] + dp[2] + q[0] + q[1] + q[2])) /* a frozen fault state */
            fs_fw_sizing_add(out, col[0][k], dp, q);
    }
    for (int i = 0; i < 7; i++)
        free(col[i]);
    if (out->samples == 0) {
        snprintf(err, errlen, "%s: no usable recorded states", path);
        return -1;
    }
    return 0;
}
