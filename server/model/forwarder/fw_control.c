/* fw_control.c — set-point PD + gravity feed-forward (thesis Sec. 6.3, Eq. 6.17–6.25,
 * docs/models.md F6), joystick set-point integration (docs/models.md F9). */
#include "fw_control.h"

#include <math.h>

#include "core/linalg.h"
#include "fw_dynamics.h"
#include "fw_kinematics.h"

void fs_fw_control_gains(const fs_fw_params *p, double load, const double qs[3], fs_fw_gains *g)
{
    fs_fw_mech m;
    double roll = p->compliant ? 0.0 : p->tilt_roll, pitch = p->compliant ? 0.0 : p->tilt_pitch;
    fs_fw_mech_fixed(p, load, roll, pitch, &m);
    double qn[5] = {qs[0], qs[1], qs[2], 0.0, 0.0};
    if (m.n_arm == 5)
        qn[3] = -(M_PI / 2.0 + qs[1] + qs[2] - pitch); /* Eq. 6.24 / 6.25 */
    double mdiag[5], G[5];
    /* Fast path (composite inertias, one NE pass, one kinematics pass); the
     * same numbers as the reference path up to round-off
     * (tests/forwarder/test_fw_model.c). Joystick mode runs this every step
     * the set-point moves. */
    fs_fw_mass_diagonal_gravity(&m, qn, mdiag, G);
    for (int i = 0; i < 3; i++) {
        double w = 2.0 * M_PI * p->nu[i];
        g->mii[i] = mdiag[i];
        g->kp[i] = w * w * g->mii[i];
        g->kv[i] = 2.0 * p->zeta[i] * w * g->mii[i];
        g->tff[i] = G[i];
    }
}

void fs_fw_control_torque(const fs_fw_gains *g, const double qs[3], const double qs_rate[3],
                          const double q[3], const double qd[3], double tau[3])
{
    for (int i = 0; i < 3; i++)
        tau[i] = g->tff[i] + g->kp[i] * (qs[i] - q[i]) + g->kv[i] * (qs_rate[i] - qd[i]);
}

unsigned fs_fw_clamp_setpoint(const fs_fw_params *p, double qs[3])
{
    if (!p->limits)
        return 0;
    const double *lo = p->q_lo, *hi = p->q_hi; /* from fs_fw_params_finalize */
    unsigned mask = 0;
    for (int i = 0; i < 3; i++) {
        if (qs[i] < lo[i])
            qs[i] = lo[i], mask |= 1u << i;
        else if (qs[i] > hi[i])
            qs[i] = hi[i], mask |= 1u << i;
    }
    return mask;
}

static double clamp_axis(double a)
{
    if (!isfinite(a))
        return 0.0;
    return a > 1.0 ? 1.0 : (a < -1.0 ? -1.0 : a);
}

unsigned fs_fw_joystick_advance(const fs_fw_params *p, const double axes[3], int cartesian,
                                double dt, double qs[3], double qs_rate[3])
{
    double rate[3] = {0, 0, 0};
    if (cartesian) {
        double j[9], v[3];
        for (int i = 0; i < 3; i++)
            v[i] = clamp_axis(axes[i]) * p->tip_speed_max;
        fs_fw_tip_jacobian(p, qs, j);
        if (fabs(fs_fw_tip_jacobian_det(p, qs)) < 1e-3 || fs_lu_solve(3, j, v, rate) != 0)
            rate[0] = rate[1] = rate[2] = 0.0;
    } else {
        for (int i = 0; i < 3; i++)
            rate[i] = clamp_axis(axes[i]) * p->rate_max[i];
    }
    /* Keep the direction: scale all rates by the worst excess. */
    double scale = 1.0;
    for (int i = 0; i < 3; i++)
        if (fabs(rate[i]) > p->rate_max[i] && fabs(rate[i]) > 0.0)
            scale = fmin(scale, p->rate_max[i] / fabs(rate[i]));
    for (int i = 0; i < 3; i++) {
        qs_rate[i] = rate[i] * scale;
        qs[i] += qs_rate[i] * dt;
    }
    unsigned mask = fs_fw_clamp_setpoint(p, qs);
    for (int i = 0; i < 3; i++)
        if (mask & (1u << i))
            qs_rate[i] = 0.0;
    return mask;
}
