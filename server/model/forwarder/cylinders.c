/* cylinders.c — triangle geometry of the boom/stick cylinders and the swing
 * motor's torque/flow/pressure relations. See cylinders.h. */
#include "cylinders.h"

#include <math.h>

static const double DEG = M_PI / 180.0;

fs_cylinder fs_cylinder_stick_default(void)
{
    return (fs_cylinder){.l1 = FS_STICK_L1S,
                         .l2 = FS_STICK_L2S,
                         .offset = M_PI + FS_STICK_PSI_DEG * DEG,
                         .x_min = FS_STICK_X_MIN,
                         .x_max = FS_STICK_X_MAX,
                         .area = FS_STICK_AREA_DEFAULT};
}

fs_cylinder fs_cylinder_boom_default(double delta_rad)
{
    return (fs_cylinder){.l1 = FS_BOOM_L1B,
                         .l2 = FS_BOOM_L2B,
                         .offset = delta_rad + FS_BOOM_PSI_DEG * DEG,
                         .x_min = FS_BOOM_X_MIN,
                         .x_max = FS_BOOM_X_MAX,
                         .area = FS_BOOM_AREA_DEFAULT};
}

fs_swing_motor fs_swing_motor_default(void)
{
    return (fs_swing_motor){.displacement = FS_SWING_D_DEFAULT,
                            .ratio = FS_SWING_N,
                            .q_min = FS_SWING_Q_MIN_DEG * DEG,
                            .q_max = FS_SWING_Q_MAX_DEG * DEG};
}

int fs_cylinder_check(const fs_cylinder *c)
{
    const double v[6] = {c->l1, c->l2, c->offset, c->x_min, c->x_max, c->area};
    for (int i = 0; i < 6; i++)
        if (!isfinite(v[i]))
            return -1;
    if (c->l1 <= 0 || c->l2 <= 0 || c->area <= 0)
        return -1;
    if (!(c->x_min > fabs(c->l1 - c->l2) && c->x_min < c->x_max && c->x_max < c->l1 + c->l2))
        return -1;
    return 0;
}

double fs_cylinder_length(const fs_cylinder *c, double q)
{
    double a = q + c->offset;
    return sqrt(c->l1 * c->l1 + c->l2 * c->l2 - 2.0 * c->l1 * c->l2 * cos(a));
}

/* The included angle α ∈ [0, π] of a piston length (law of cosines). */
static double alpha_of(const fs_cylinder *c, double x)
{
    double cosa = (c->l1 * c->l1 + c->l2 * c->l2 - x * x) / (2.0 * c->l1 * c->l2);
    if (!(cosa >= -1.0 && cosa <= 1.0))
        return NAN;
    return acos(cosa);
}

double fs_cylinder_angle(const fs_cylinder *c, double x)
{
    return alpha_of(c, x) - c->offset;
}

double fs_cylinder_q_min(const fs_cylinder *c)
{
    return fs_cylinder_angle(c, c->x_min);
}
double fs_cylinder_q_max(const fs_cylinder *c)
{
    return fs_cylinder_angle(c, c->x_max);
}

double fs_cylinder_arm(const fs_cylinder *c, double q)
{
    double a = q + c->offset;
    return c->l1 * c->l2 * sin(a) / fs_cylinder_length(c, q);
}

double fs_cylinder_speed(const fs_cylinder *c, double q, double qd)
{
    return fs_cylinder_arm(c, q) * qd;
}

/* Differentiating x² = l1² + l2² − 2 l1 l2 cos α twice:
 * x ẍ + ẋ² = l1 l2 (cos α · α̇² + sin α · α̈), with α̇ = q̇, α̈ = q̈. */
double fs_cylinder_accel(const fs_cylinder *c, double q, double qd, double qdd)
{
    double a = q + c->offset, x = fs_cylinder_length(c, q);
    double k = c->l1 * c->l2, arm = k * sin(a) / x;
    double xd = arm * qd;
    return (k * (cos(a) * qd * qd + sin(a) * qdd) - xd * xd) / x;
}

int fs_cylinder_to_joint(const fs_cylinder *c, double x, double xd, double xdd, double *q,
                         double *qd, double *qdd)
{
    double a = alpha_of(c, x);
    if (isnan(a))
        return -1;
    double k = c->l1 * c->l2, sa = sin(a);
    double ad = x * xd / (k * sa);
    if (q)
        *q = a - c->offset;
    if (qd)
        *qd = ad;
    if (qdd)
        *qdd = (xd * xd + x * xdd - k * cos(a) * ad * ad) / (k * sa);
    return 0;
}

double fs_cylinder_force(const fs_cylinder *c, double q, double tau)
{
    return tau / fs_cylinder_arm(c, q);
}

double fs_cylinder_torque(const fs_cylinder *c, double q, double force)
{
    return force * fs_cylinder_arm(c, q);
}

double fs_cylinder_flow(const fs_cylinder *c, double xd)
{
    return c->area * xd;
}
double fs_cylinder_pressure(const fs_cylinder *c, double force)
{
    return force / c->area;
}

double fs_swing_motor_shaft_torque(const fs_swing_motor *m, double tau_sw)
{
    return tau_sw / m->ratio;
}

double fs_swing_motor_flow(const fs_swing_motor *m, double q1d)
{
    return m->displacement * m->ratio * q1d / (2.0 * M_PI);
}

double fs_swing_motor_pressure(const fs_swing_motor *m, double tau_sw)
{
    return 2.0 * M_PI * (tau_sw / m->ratio) / m->displacement;
}

double fs_swing_motor_torque_of_pressure(const fs_swing_motor *m, double dp)
{
    return dp * m->displacement * m->ratio / (2.0 * M_PI);
}

double fs_swing_motor_rate_of_flow(const fs_swing_motor *m, double flow)
{
    return flow * 2.0 * M_PI / (m->displacement * m->ratio);
}
