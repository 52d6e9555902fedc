/* trajectory.c — trapezoid/cubic/quintic profiles and their use at joint or
 * piston level. See trajectory.h. */
#include "trajectory.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

double fs_traj_trapezoid_accel(double dx, double tf)
{
    return 16.0 * dx / (3.0 * tf * tf);
}

void fs_traj_eval(const fs_traj *tr, double t, double *x, double *xd, double *xdd)
{
    double tf = tr->tf, dx = tr->x1 - tr->x0;
    double p, v, a;
    if (t <= 0.0) {
        p = tr->x0, v = 0.0, a = 0.0;
    } else if (t >= tf) {
        p = tr->x1, v = 0.0, a = 0.0;
    } else if (tr->kind == FS_TRAJ_TRAPEZOID) {
        /* Eq. 5.1–5.19: accelerate tf/4, coast tf/2, decelerate tf/4. */
        double acc = fs_traj_trapezoid_accel(dx, tf), vmax = acc * tf / 4.0;
        if (t <= tf / 4.0) {
            p = tr->x0 + 0.5 * acc * t * t, v = acc * t, a = acc;
        } else if (t <= 0.75 * tf) {
            p = tr->x0 + acc * tf * tf / 32.0 + vmax * (t - tf / 4.0), v = vmax, a = 0.0;
        } else {
            double r = tf - t;
            p = tr->x1 - 0.5 * acc * r * r, v = acc * r, a = -acc;
        }
    } else if (tr->kind == FS_TRAJ_CUBIC) {
        double s = t / tf; /* Eq. 5.20–5.32 */
        p = tr->x0 + dx * (3.0 * s * s - 2.0 * s * s * s);
        v = dx / tf * (6.0 * s - 6.0 * s * s);
        a = dx / (tf * tf) * (6.0 - 12.0 * s);
    } else {
        double s = t / tf, s2 = s * s, s3 = s2 * s; /* Eq. 5.33–5.48 */
        p = tr->x0 + dx * (10.0 * s3 - 15.0 * s3 * s + 6.0 * s3 * s2);
        v = dx / tf * (30.0 * s2 - 60.0 * s3 + 30.0 * s2 * s2);
        a = dx / (tf * tf) * (60.0 * s - 180.0 * s2 + 120.0 * s3);
    }
    if (x)
        *x = p;
    if (xd)
        *xd = v;
    if (xdd)
        *xdd = a;
}

void fs_traj_coeffs(const fs_traj *tr, double a[6])
{
    double tf = tr->tf, dx = tr->x1 - tr->x0;
    for (int i = 0; i < 6; i++)
        a[i] = 0.0;
    a[0] = tr->x0;
    if (tr->kind == FS_TRAJ_TRAPEZOID) {
        a[2] = 0.5 * fs_traj_trapezoid_accel(dx, tf);
    } else if (tr->kind == FS_TRAJ_CUBIC) {
        a[2] = 3.0 * dx / (tf * tf);
        a[3] = -2.0 * dx / (tf * tf * tf);
    } else {
        a[3] = 10.0 * dx / (tf * tf * tf);
        a[4] = -15.0 * dx / (tf * tf * tf * tf);
        a[5] = 6.0 * dx / (tf * tf * tf * tf * tf);
    }
}

double fs_traj_peak_speed(const fs_traj *tr)
{
    double r = fabs(tr->x1 - tr->x0) / tr->tf;
    switch (tr->kind) {
    case FS_TRAJ_TRAPEZOID:
        return 4.0 / 3.0 * r;
    case FS_TRAJ_CUBIC:
        return 1.5 * r;
    default:
        return 1.875 * r;
    }
}

double fs_traj_peak_accel(const fs_traj *tr)
{
    double r = fabs(tr->x1 - tr->x0) / (tr->tf * tr->tf);
    switch (tr->kind) {
    case FS_TRAJ_TRAPEZOID:
        return 16.0 / 3.0 * r;
    case FS_TRAJ_CUBIC:
        return 6.0 * r;
    default:
        return 10.0 / sqrt(3.0) * r; /* at s = 1/2 ∓ √3/6 */
    }
}

static const char *const kind_names[] = {"trapezoid", "cubic", "quintic"};

int fs_traj_kind_parse(const char *name, fs_traj_kind *kind)
{
    for (int i = 0; i < 3; i++)
        if (!strcmp(name, kind_names[i])) {
            *kind = (fs_traj_kind)i;
            return 0;
        }
    return -1;
}

const char *fs_traj_kind_name(fs_traj_kind kind)
{
    return (unsigned)kind < 3 ? kind_names[kind] : "?";
}

fs_arm_traj fs_arm_traj_standard(const fs_cylinder *boom, const fs_cylinder *stick)
{
    return (fs_arm_traj){.kind = FS_TRAJ_QUINTIC,
                         .piston_level = 1,
                         .tf = 12.0,
                         .start = {0.0, boom->x_min, stick->x_min},
                         .end = {M_PI / 2.0, boom->x_max, stick->x_max},
                         .boom = *boom,
                         .stick = *stick};
}

static int inside(double v, double lo, double hi)
{
    /* a relative slack of 1e-12 so the computed limit angles themselves pass */
    double eps = 1e-12 * (fabs(lo) + fabs(hi) + 1.0);
    return v >= lo - eps && v <= hi + eps;
}

int fs_arm_traj_check(const fs_arm_traj *tr, const fs_swing_motor *swing, char *err, size_t errlen)
{
    static const char *const axis[3] = {"swing", "boom", "stick"};
    if (!isfinite(tr->tf) || tr->tf <= 0.0) {
        snprintf(err, errlen, "trajectory duration tf must be a positive number of seconds");
        return -1;
    }
    if ((unsigned)tr->kind > FS_TRAJ_QUINTIC) {
        snprintf(err, errlen, "unknown trajectory kind");
        return -1;
    }
    if (fs_cylinder_check(&tr->boom) || fs_cylinder_check(&tr->stick)) {
        snprintf(err, errlen, "invalid cylinder geometry");
        return -1;
    }
    for (int i = 0; i < 3; i++) {
        const double v[2] = {tr->start[i], tr->end[i]};
        for (int k = 0; k < 2; k++) {
            if (!isfinite(v[k])) {
                snprintf(err, errlen, "%s %s value is not a finite number", axis[i],
                         k ? "end" : "start");
                return -1;
            }
            double lo, hi;
            const char *unit = "rad";
            if (i == 0) {
                if (!swing)
                    continue;
                lo = swing->q_min, hi = swing->q_max;
            } else {
                const fs_cylinder *c = i == 1 ? &tr->boom : &tr->stick;
                if (tr->piston_level)
                    lo = c->x_min, hi = c->x_max, unit = "m";
                else
                    lo = fs_cylinder_q_min(c), hi = fs_cylinder_q_max(c);
            }
            if (!inside(v[k], lo, hi)) {
                snprintf(err, errlen, "%s %s %.6g %s is outside [%.6g, %.6g]", axis[i],
                         k ? "end" : "start", v[k], unit, lo, hi);
                return -1;
            }
        }
    }
    return 0;
}

int fs_arm_traj_eval(const fs_arm_traj *tr, double t, fs_arm_sample *out)
{
    fs_traj ax[3];
    for (int i = 0; i < 3; i++)
        ax[i] = (fs_traj){.kind = tr->kind, .x0 = tr->start[i], .x1 = tr->end[i], .tf = tr->tf};
    fs_traj_eval(&ax[0], t, &out->q[0], &out->qd[0], &out->qdd[0]);
    for (int i = 1; i < 3; i++) {
        const fs_cylinder *c = i == 1 ? &tr->boom : &tr->stick;
        int k = i - 1;
        if (tr->piston_level) {
            fs_traj_eval(&ax[i], t, &out->x[k], &out->xd[k], &out->xdd[k]);
            if (fs_cylinder_to_joint(c, out->x[k], out->xd[k], out->xdd[k], &out->q[i], &out->qd[i],
                                     &out->qdd[i]))
                return -1;
        } else {
            fs_traj_eval(&ax[i], t, &out->q[i], &out->qd[i], &out->qdd[i]);
            out->x[k] = fs_cylinder_length(c, out->q[i]);
            out->xd[k] = fs_cylinder_speed(c, out->q[i], out->qd[i]);
            out->xdd[k] = fs_cylinder_accel(c, out->q[i], out->qd[i], out->qdd[i]);
        }
    }
    return 0;
}
