/* shovel_autopilot.c — scripted dig cycle (docs/models.md S10) [P]: straight-line bucket
 * moves in {6} tracked through the corrected IK, and swing moves in θ1, each
 * with a trapezoidal speed profile; speed references ω* = G⁻¹(q̇_des + Kp e). */
#include "shovel_autopilot.h"

#include <math.h>

#include "core/linalg.h"
#include "shovel_kin.h"
#include "shovel_trans.h"

#define DEG (M_PI / 180.0)
/* [P] cycle geometry and speeds */
static const double KP = 2.0;                   /* joint position gain [1/s] */
static const double LINE_V = 0.9, LINE_A = 0.5; /* bucket moves [m/s, m/s²] */
/* Dig and exit speeds are kept: the diggability indices' proposed soil
 * heterogeneity was calibrated at them (docs/models.md S9, S11 S4). */
static const double EXIT_V = 0.35; /* loaded exit through the pile [m/s] */
static const double DIG_V = 0.5;   /* bucket speed in the dig [m/s] */
/* The swings are the cycle's floor. The 1450 A swing current limit gives
 * kt i_max r1 / (Im + r1² M11) = 0.073 rad/s² at the dump pose with the
 * bucket empty and 0.067 loaded (M11 1.45e7 / 1.62e7 kg m², thesis Sec. 5.2
 * drive data, Table 2.1 bodies), 0.094 at the dig start; the speed loop's
 * tracking and the hoist and crowd moving in the swing need the rest. The
 * empty swing back is the lighter (0.06: 1 s of a cycle at the limit, 0.07
 * puts it there for 3 s), the loaded one keeps more margin (0.055). Speed:
 * 98 % of the rated 108.85 rad/s × r1 = 0.2847 rad/s. Minimum 90° times
 * θ/v + v/a: 10.3 s empty, 10.7 s loaded. */
static const double SWING_V = 0.28;                               /* [rad/s] */
static const double SWING_A_EMPTY = 0.06, SWING_A_LOADED = 0.055; /* [rad/s²]: within 1450 A */
static const double DIG_ANGLE = 20 * DEG;                         /* dig path elevation in {6} */
static const double DIG_LEN = 6.0;                                /* path length (> D = 5 m) [m] */
static const double DIG_TIMEOUT = 60.0;                           /* give up a stalled dig [s] */
static const double STALL_TIME = 1.0;          /* end the pass after a 1 s hoist stall [s] */
static const double STOP_TIME = 1.0;           /* dig speed ramp-down before the exit [s] */
static const double TH3_V = 0.2, TH3_A = 0.15; /* saddle moves in the swings [rad/s, rad/s²] */
static const double D4_V = 0.6, D4_A = 0.4;    /* crowd moves in the swings [m/s, m/s²] */
static const double CLEAR = 0.1; /* exit hands over to the swing this far above the face [m] */
static const double BLEND = 0.5; /* handover rate decay in the swings [s] */

void fs_sh_autopilot_poses(const fs_shovel_params *p, double start6[3], double dir6[3],
                           double exit6[3], double *dump_swing)
{
    (void)p;
    start6[0] = -0.3, start6[1] = 0.0, start6[2] = 0.0; /* just in front of the toe */
    dir6[0] = cos(DIG_ANGLE), dir6[1] = -sin(DIG_ANGLE), dir6[2] = 0.0; /* y6 is down */
    exit6[0] = 4.0, exit6[1] = -5.5, exit6[2] = 0.0;                    /* above the face */
    *dump_swing = M_PI / 2;
}

/* Where the swing back to the face leaves the bucket: at the dig start's
 * toe distance, 0.1 m above the floor, so the swing lowers the bucket nearly
 * onto the dig start as it turns and the approach is a 0.1 m step (an
 * operator lowers while swinging). Onto the dig start itself the dig would
 * begin with the swing's handover rates and run differently from the one
 * the diggability indices were calibrated on. */
static const double HOVER6[3] = {-0.3, -0.1, 0.0};

/* Joint pose with the bucket at p6 (a point of the θ1 = 0 plane) swung to th1. */
static int pose_at(const fs_shovel_params *p, const double p6[3], double th1, double q[3])
{
    double p0[3];
    fs_sh_from_site(p, p6, p0);
    if (fs_sh_ik(p, p0, q) != 0)
        return -1;
    q[0] = th1;
    return 0;
}

/* Fraction of the rated speed a drive reaches at no load within 80 % of its
 * supply (v = c_w ω at steady state, thesis Sec. 9.2, docs/models.md S7): 1 for set C; about 0.3
 * (hoist, crowd) and 0.14 (swing) for the analytical set, whose rated speeds need kilovolts (thesis
 * Table 7.1, docs/models.md S5 gap). The cycle's speeds scale with it (docs/models.md S10). */
static double speed_scale(const fs_sh_motor *m)
{
    double w = 0.8 * m->v_max / m->c_w;
    return w >= m->w_rated ? 1.0 : w / m->w_rated;
}

/* Distance along a trapezoidal profile of length L at time t; *done at the end. */
static double trapezoid(double L, double v, double a, double t, int *done)
{
    double ta = v / a, da = 0.5 * a * ta * ta;
    if (2 * da > L) {
        ta = sqrt(L / a);
        v = a * ta;
        da = 0.5 * L;
    }
    double tc = (L - 2 * da) / v, T = 2 * ta + tc;
    *done = t >= T;
    if (t <= 0)
        return 0;
    if (t < ta)
        return 0.5 * a * t * t;
    if (t < ta + tc)
        return da + v * (t - ta);
    if (t < T) {
        double r = T - t;
        return L - 0.5 * a * r * r;
    }
    return L;
}

/* Joint rates for a bucket velocity v6 at pose q (θ1 held). */
static void joint_target(const fs_shovel_params *p, const double p6[3], const double v6[3],
                         double th1, double q_des[3], double qd_des[3])
{
    double p0[3];
    fs_sh_from_site(p, p6, p0);
    /* The moves stay in the plane of the current swing angle. */
    double rho = p0[0];
    double pp[3] = {rho * cos(th1), rho * sin(th1), p0[2]};
    if (fs_sh_ik(p, pp, q_des) != 0) {
        q_des[1] = q_des[2] = NAN;
        return;
    }
    q_des[0] = th1;
    double j[9], v0[3] = {v6[0] * cos(th1), v6[0] * sin(th1), -v6[1]};
    fs_sh_jacobian(p, q_des, j);
    /* Solve the planar 2x2 part: (radial, z) rows in the swing plane. */
    double a = j[1] * cos(th1) + j[4] * sin(th1), b = j[2] * cos(th1) + j[5] * sin(th1);
    double c = j[7], d = j[8];
    double vr = v0[0] * cos(th1) + v0[1] * sin(th1), vz = v0[2];
    double det = a * d - b * c;
    qd_des[0] = 0.0;
    qd_des[1] = (d * vr - b * vz) / det;
    qd_des[2] = (a * vz - c * vr) / det;
}

static void refs_from_joint(const fs_shovel_params *p, const fs_shovel_state *s,
                            const double q_des[3], const double qd_des[3], double wref[3])
{
    double qc[3], G[9], qd[3], gdw[3];
    for (int k = 0; k < 3; k++)
        qc[k] = qd_des[k] + KP * (q_des[k] - s->q[k]);
    fs_sh_trans_map(p, s->q, s->wm, G, qd, gdw);
    /* G is upper triangular: solve back. */
    wref[2] = qc[2] / G[8];
    wref[1] = (qc[1] - G[5] * wref[2]) / G[4];
    wref[0] = qc[0] / G[0];
}

static void bucket6(const fs_shovel_params *p, const double q[3], double p6[3])
{
    double p0[3];
    fs_sh_fk(p, q, p0);
    fs_sh_to_site(p, p0, p6);
}

static void next_phase(const fs_shovel_params *p, fs_shovel_state *s, uint32_t ph)
{
    s->ap_phase = ph;
    s->ap_t = 0.0;
    s->ap_s = 0.0;
    s->ap_stop = 0.0;
    s->ap_stall = 0.0;
    s->ap_v = 0.0;
    if (ph == FS_SH_AP_SWING_EMPTY || ph == FS_SH_AP_SWING_LOADED)
        for (int k = 0; k < 3; k++) {
            s->ap_from[k] = s->q[k];
            s->ap_v0[k] = s->qd[k];
        }
    else
        bucket6(p, s->q, s->ap_from);
}

void fs_sh_autopilot(const fs_shovel_params *p, fs_shovel_state *s, double dt, double wref[3],
                     int *trip)
{
    double start6[3], dir6[3], exit6[3], dump_swing, q_des[3], qd_des[3];
    fs_sh_autopilot_poses(p, start6, dir6, exit6, &dump_swing);
    *trip = 0;
    if (s->ap_t < 0.0)
        next_phase(p, s, FS_SH_AP_SWING_EMPTY); /* (re)start: the step sets ap_t = -1 */
    s->ap_t += dt;
    int done = 0;
    switch (s->ap_phase) {
    case FS_SH_AP_SWING_EMPTY:
    case FS_SH_AP_SWING_LOADED: {
        if (s->ap_s > 0.0 && s->payload <= 0.0) { /* the pour of the dump is over */
            s->ap_cycles++;
            s->ap_s = 0.0;
        }
        /* All three joints on one synchronized trapezoid (that of the slowest
         * joint): the hoist and crowd lower (raise) the bucket during the
         * swing, as an operator does. */
        double goal[3];
        if (pose_at(p, s->ap_phase == FS_SH_AP_SWING_EMPTY ? HOVER6 : exit6,
                    s->ap_phase == FS_SH_AP_SWING_EMPTY ? 0.0 : dump_swing, goal) != 0) {
            for (int k = 0; k < 3; k++)
                goal[k] = s->ap_from[k];
            goal[0] = s->ap_phase == FS_SH_AP_SWING_EMPTY ? 0.0 : dump_swing;
        }
        double ks = speed_scale(&p->motor[FS_SH_SWING]);
        double kl = fmin(speed_scale(&p->motor[FS_SH_HOIST]), speed_scale(&p->motor[FS_SH_CROWD]));
        const double vmax[3] = {SWING_V * ks, TH3_V * kl, D4_V * kl};
        const double swing_a = s->ap_phase == FS_SH_AP_SWING_EMPTY ? SWING_A_EMPTY : SWING_A_LOADED;
        const double amax[3] = {swing_a * ks, TH3_A * kl, D4_A * kl};
        int slow = -1;
        double Tmax = 0.0, L[3];
        for (int k = 0; k < 3; k++) {
            L[k] = goal[k] - s->ap_from[k];
            double a = fabs(L[k]);
            if (a < 1e-9)
                continue;
            double ta = vmax[k] / amax[k], T;
            if (amax[k] * ta * ta > a)
                T = 2.0 * sqrt(a / amax[k]);
            else
                T = a / vmax[k] + ta;
            if (T > Tmax)
                Tmax = T, slow = k;
        }
        double sig = 1.0, sigd = 0.0;
        if (slow >= 0) {
            double a = fabs(L[slow]);
            int d2;
            double x = trapezoid(a, vmax[slow], amax[slow], s->ap_t, &done);
            double x2 = trapezoid(a, vmax[slow], amax[slow], s->ap_t + 1e-3, &d2);
            sig = x / a, sigd = (x2 - x) / a / 1e-3;
        } else {
            done = 1;
        }
        /* The rates the joints had at the handover decay over BLEND s
         * instead of stopping at once; the profile absorbs the extra travel
         * so the move still ends at the goal. */
        double e = exp(-s->ap_t / BLEND);
        for (int k = 0; k < 3; k++) {
            double drift = s->ap_v0[k] * BLEND;
            q_des[k] = s->ap_from[k] + drift * (1.0 - e) + (L[k] - drift) * sig;
            qd_des[k] = s->ap_v0[k] * e + (L[k] - drift) * sigd;
        }
        if (done && fabs(s->q[0] - goal[0]) < 0.01 && fabs(s->qd[0]) < 0.02 &&
            fabs(s->q[1] - goal[1]) < 0.02 && fabs(s->q[2] - goal[2]) < 0.05)
            next_phase(p, s,
                       s->ap_phase == FS_SH_AP_SWING_EMPTY ? FS_SH_AP_APPROACH : FS_SH_AP_DUMP);
        break;
    }
    case FS_SH_AP_APPROACH:
    case FS_SH_AP_EXIT: {
        const double *goal = s->ap_phase == FS_SH_AP_APPROACH ? start6 : exit6;
        double d[3], L;
        fs_v3_sub(d, goal, s->ap_from);
        d[2] = 0.0;
        L = fs_v3_norm(d);
        double kl = fmin(speed_scale(&p->motor[FS_SH_HOIST]), speed_scale(&p->motor[FS_SH_CROWD]));
        /* Progress along the line at a speed that ramps at la toward the
         * target (slow while a loaded bucket is still in the pile) and brakes
         * to stop at the goal. */
        double la = LINE_A * kl;
        double vt = (s->ap_phase == FS_SH_AP_EXIT && s->in_pile ? EXIT_V : LINE_V) * kl;
        vt = fmin(vt, sqrt(2.0 * la * fmax(0.0, L - s->ap_s)));
        s->ap_v += fmax(-la * dt, fmin(la * dt, vt - s->ap_v));
        s->ap_s = fmin(L, s->ap_s + s->ap_v * dt);
        double x = s->ap_s, vx = s->ap_v;
        done = L <= 1e-9 || (L - s->ap_s < 1e-3 && s->ap_v < 0.02);
        double u[3] = {0, 0, 0}, p6[3], v6[3];
        if (L > 1e-9)
            fs_v3_scale(u, d, 1.0 / L);
        for (int k = 0; k < 3; k++) {
            p6[k] = s->ap_from[k] + u[k] * x;
            v6[k] = u[k] * vx;
        }
        joint_target(p, p6, v6, s->q[0], q_des, qd_des);
        double now6[3];
        bucket6(p, s->q, now6);
        fs_v3_sub(d, goal, now6);
        d[2] = 0.0;
        /* The exit hands over to the swing once the bucket is clear of the
         * face; the swing carries on to the exit pose while turning. */
        double surf = fmin(now6[0] * tan(p->soil.beta), p->soil.Hb);
        int clear = s->ap_phase == FS_SH_AP_EXIT && !s->in_pile &&
                    (now6[0] < 0.0 || -now6[1] > surf + CLEAR);
        if ((done && fs_v3_norm(d) < 0.1) || clear)
            next_phase(p, s,
                       s->ap_phase == FS_SH_AP_APPROACH ? FS_SH_AP_DIG : FS_SH_AP_SWING_LOADED);
        break;
    }
    case FS_SH_AP_DIG: {
        /* Progress-limited: the path parameter advances only while the bucket
         * keeps up, so a stalled hoist does not wind up the position error. */
        double now6[3], des6[3], e[3];
        bucket6(p, s->q, now6);
        for (int k = 0; k < 3; k++)
            des6[k] = s->ap_from[k] + dir6[k] * s->ap_s;
        fs_v3_sub(e, des6, now6);
        /* Ramp up over 1 s; once full (or at the path end, or stalled) ramp
         * down over 1 s before the exit, so no reference jumps. */
        double dv =
            DIG_V * fmin(speed_scale(&p->motor[FS_SH_HOIST]), speed_scale(&p->motor[FS_SH_CROWD]));
        double v = dv * (s->ap_t < 1.0 ? s->ap_t : 1.0);
        if (s->ap_stop > 0.0)
            v = dv * fmax(0.0, 1.0 - s->ap_stop / STOP_TIME);
        /* smooth: full speed under 0.15 m of lag, none beyond 0.35 m */
        s->ap_s += v * dt * fmin(1.0, fmax(0.0, (0.35 - fs_v3_norm(e)) / 0.2));
        if (s->ap_s > DIG_LEN)
            s->ap_s = DIG_LEN;
        double p6[3], v6[3];
        for (int k = 0; k < 3; k++) {
            p6[k] = s->ap_from[k] + dir6[k] * s->ap_s;
            v6[k] = s->ap_s < DIG_LEN ? dir6[k] * v : 0.0;
        }
        joint_target(p, p6, v6, s->q[0], q_des, qd_des);
        /* A stalled hoist (current at its limit, bucket not advancing) ends
         * the pass with a partial fill, as an operator would. */
        const fs_sh_motor *mh = &p->motor[FS_SH_HOIST];
        int stalled = fabs(s->ia[FS_SH_HOIST]) >= 0.98 * mh->i_max && fs_v3_norm(e) >= 0.25;
        s->ap_stall = stalled ? s->ap_stall + dt : 0.0;
        if (s->ap_stall > STALL_TIME || s->ap_t > DIG_TIMEOUT)
            next_phase(p, s, FS_SH_AP_EXIT); /* stalled: leave at once */
        else if (s->ap_stop > 0.0 || s->lambda >= 1.0 || s->ap_s >= DIG_LEN - 0.5 * DIG_V)
            s->ap_stop += dt;
        if (s->ap_stop > STOP_TIME)
            next_phase(p, s, FS_SH_AP_EXIT);
        break;
    }
    case FS_SH_AP_DUMP:
    default:
        /* Trip, and swing back at once, as an operator does: the door opens
         * and the bucket empties (soil dump_time) during the swing's first
         * second, when it has turned by less than 2°. The cycle counts when
         * the bucket is empty (ap_s marks the pour in the swing back). */
        *trip = 1;
        for (int k = 0; k < 3; k++) {
            q_des[k] = s->q[k];
            qd_des[k] = 0.0;
        }
        next_phase(p, s, FS_SH_AP_SWING_EMPTY);
        s->ap_s = 1.0;
        break;
    }
    if (isnan(q_des[1]) || isnan(q_des[2])) {
        wref[0] = wref[1] = wref[2] = 0.0;
        return;
    }
    refs_from_joint(p, s, q_des, qd_des, wref);
}
