/* fw_contact_lin.c — the wheel contacts linearised about one pose
 * (fw_contact_lin.h). The force law and the bogies' warp are fw_contact.c's
 * (wheels_at, fs_fw_contact_forces) in meaning, line for line; only the
 * wheel points' kinematics and the ground under them come from the
 * linearisation. */
#include "fw_contact_lin.h"

#include <string.h>

#include "core/linalg.h"

/* The base coordinates' Jacobian columns at a point r0 = P − o_0 from the
 * base origin: bounce e_z; roll a × r0; pitch e_y × r0. For the position
 * (jp) a is the roll axis R0 e_x (wR0 = Ry(qy) Rx(qx), Eq. 3.54); for the
 * velocity (jv) it is the frames' base_axis_x — the same in exact mode, e_x
 * in the faithful mode's small-angle rows (App. B), as fw_contact.c's point
 * velocities and generalized forces take it. */
static void base_columns(const fs_fw_frames *f, const double r0[3], double jp[3][3],
                         double jv[3][3])
{
    const double *R = f->R[0];
    const double ax[3] = {R[0], R[3], R[6]}, ey[3] = {0.0, 1.0, 0.0};
    fs_v3_set(jp[0], 0.0, 0.0, 1.0);
    fs_v3_cross(jp[1], ax, r0);
    fs_v3_cross(jp[2], ey, r0);
    fs_v3_copy(jv[0], jp[0]);
    fs_v3_cross(jv[1], f->base_axis_x, r0);
    fs_v3_copy(jv[2], jp[2]);
}

static void linearise_wheels(const fs_fw_params *p, const fs_fw_frames *f, fs_fw_contact_lin *l)
{
    double P[FS_FW_NWHEELS][3];
    fs_fw_wheel_points(p, f, P);
    const double *R = f->R[0], *ax = f->base_axis_x;
    const double ch[3] = {R[2], R[5], R[8]}, ey[3] = {0.0, 1.0, 0.0}; /* ĉ: base z axis */
    /* ω × ĉ per unit q̇x and q̇y: ω = q̇x base_axis_x + q̇y e_y (fs_fw_frames_at). */
    double wx[3], wy[3];
    fs_v3_cross(wx, ax, ch);
    fs_v3_cross(wy, ey, ch);
    /* The lever arm r = P − o_0 of a warped point is r0 − s w ĉ. */
    fs_v3_set(l->wrow, 0.0, ch[1] * ax[0] - ch[0] * ax[1], -ch[0]);
    for (int i = 0; i < FS_FW_NWHEELS; i++) {
        double h, gx, gy, r0[3], jp[3][3], jv[3][3];
        fs_fw_ground_at(p, P[i][0], P[i][1], &h, &gx, &gy);
        /* δ = h(x, y) − z: its derivative along a point motion d is g · d. */
        const double g[3] = {gx, gy, -1.0};
        fs_v3_sub(r0, P[i], f->o[0]);
        base_columns(f, r0, jp, jv);
        l->pen[i] = h - P[i][2];
        for (int j = 0; j < 3; j++) {
            l->dpen[i][j] = fs_v3_dot(g, jp[j]);
            l->vpen[i][j] = fs_v3_dot(g, jv[j]);
        }
        l->c[i] = fs_fw_at_least(ch[2] - gx * ch[0] - gy * ch[1], 1e-6);
        l->wrate[i][0] = fs_v3_dot(g, wx);
        l->wrate[i][1] = fs_v3_dot(g, wy);
        /* A vertical force F at the point: T_z += F, T_roll += F (r_y a_x −
         * r_x a_y), T_pitch += −F r_x (fs_fw_contact_forces). */
        fs_v3_set(l->row[i], 1.0, r0[1] * ax[0] - r0[0] * ax[1], -r0[0]);
    }
}

void fs_fw_contact_linearise(const fs_fw_params *p, const fs_fw_mech *m, const fs_fw_frames *f,
                             const double *q0, fs_fw_contact_lin *l)
{
    memcpy(l->q0, q0, sizeof l->q0[0] * 3);
    l->wheels = m->nb && p->contact == FS_FW_CONTACT_WHEELS;
    l->bogies = p->bogies;
    l->wmax = p->finalized ? p->bogie_warp_max : fs_fw_bogie_warp_max(p);
    if (l->wheels)
        linearise_wheels(p, f, l);
}

/* The wheels at (q, q̇): deflections and rates from the linearisation, the
 * warp and its rate as in fw_contact.c (wheels_at), the forces on the base
 * rows. */
static void wheel_forces(const fs_fw_params *p, const fs_fw_contact_lin *l, const double *q,
                         const double *qd, double *T, fs_fw_contact *out)
{
    int at_stop = 0;
    const double dq[3] = {q[0] - l->q0[0], q[1] - l->q0[1], q[2] - l->q0[2]};
    double pen[FS_FW_NWHEELS], rate[FS_FW_NWHEELS], w = 0.0;
    for (int i = 0; i < FS_FW_NWHEELS; i++) {
        pen[i] =
            l->pen[i] + (l->dpen[i][0] * dq[0] + l->dpen[i][1] * dq[1] + l->dpen[i][2] * dq[2]);
        rate[i] = l->vpen[i][0] * qd[0] + l->vpen[i][1] * qd[1] + l->vpen[i][2] * qd[2];
    }
    if (l->bogies) {
        w = fs_fw_bogie_warp_stop(fs_fw_bogie_warp_root(pen, l->c), l->wmax, &at_stop);
        double num = 0.0, den = 0.0;
        for (int i = 0; i < FS_FW_NWHEELS; i++) {
            const double s = fs_fw_wheel_warp_sign(i);
            /* the moved point's velocity adds −s w (ω × ĉ) */
            rate[i] -= s * w * (l->wrate[i][0] * qd[1] + l->wrate[i][1] * qd[2]);
            pen[i] += s * l->c[i] * w;
            if (pen[i] > 0.0)
                num += s * l->c[i] * rate[i], den += l->c[i] * l->c[i];
        }
        const double wd = at_stop || !(den > 0.0) ? 0.0 : -num / den;
        for (int i = 0; i < FS_FW_NWHEELS; i++)
            rate[i] += fs_fw_wheel_warp_sign(i) * l->c[i] * wd;
    }
    if (out)
        out->bogie_warp = w, out->bogie_stop = at_stop;
    for (int i = 0; i < FS_FW_NWHEELS; i++) {
        const double F = fs_fw_wheel_force(p, pen[i], rate[i]);
        if (out)
            out->wheel_load[i] = F, out->wheel_pen[i] = pen[i];
        if (!(F > 0.0))
            continue;
        const double sw = -fs_fw_wheel_warp_sign(i) * w;
        for (int j = 0; j < 3; j++)
            T[j] += F * (l->row[i][j] + sw * l->wrow[j]);
    }
}

void fs_fw_contact_lin_forces(const fs_fw_params *p, const fs_fw_contact_lin *l, const double *q,
                              const double *qd, double *T, fs_fw_contact *out)
{
    if (l->wheels)
        wheel_forces(p, l, q, qd, T, out);
}
