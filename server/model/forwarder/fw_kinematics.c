/* fw_kinematics.c — FK, Jacobian, IK (thesis Sec. 2.2.3–2.2.7, docs/models.md F1) and cylinder
 * geometry (thesis Sec. 5.2.1–5.3.1, Eq. 5.49–5.88, docs/models.md F4). */
#include "fw_kinematics.h"

#include <math.h>

void fs_fw_tip_position(const fs_fw_params *p, const double q[3], double x[3])
{
    double c1 = cos(q[0]), s1 = sin(q[0]);
    double c2 = cos(q[1]), s2 = sin(q[1]);
    double c23 = cos(q[1] + q[2]), s23 = sin(q[1] + q[2]);
    double r = p->l1 + p->l2 * c2 + p->l3 * c23;
    x[0] = c1 * r;
    x[1] = s1 * r;
    x[2] = p->d1 + p->l2 * s2 + p->l3 * s23;
}

void fs_fw_tip_jacobian(const fs_fw_params *p, const double q[3], double j[9])
{
    double c1 = cos(q[0]), s1 = sin(q[0]);
    double c2 = cos(q[1]), s2 = sin(q[1]);
    double c23 = cos(q[1] + q[2]), s23 = sin(q[1] + q[2]);
    double a = p->l1 + p->l2 * c2 + p->l3 * c23;
    double b = p->l2 * s2 + p->l3 * s23;
    double c = p->l2 * c2 + p->l3 * c23;
    j[0] = -s1 * a, j[1] = -c1 * b, j[2] = -c1 * p->l3 * s23;
    j[3] = c1 * a, j[4] = -s1 * b, j[5] = -s1 * p->l3 * s23;
    j[6] = 0.0, j[7] = c, j[8] = p->l3 * c23;
}

double fs_fw_tip_jacobian_det(const fs_fw_params *p, const double q[3])
{
    double a = p->l1 + p->l2 * cos(q[1]) + p->l3 * cos(q[1] + q[2]);
    return -p->l2 * p->l3 * sin(q[2]) * a;
}

void fs_fw_singularity_margins(const fs_fw_params *p, const double q[3], double *sin_q3,
                               double *axis_distance)
{
    *sin_q3 = fabs(sin(q[2]));
    *axis_distance = p->l1 + p->l2 * cos(q[1]) + p->l3 * cos(q[1] + q[2]);
}

int fs_fw_inverse_kinematics(const fs_fw_params *p, const double x[3], double q[3])
{
    /* Eq. 2.59: swing points the arm plane at the target. */
    double q1 = atan2(x[1], x[0]);
    double c1 = cos(q1), s1 = sin(q1);
    /* Eq. 2.60–2.61, written with the radial distance so that c1 ≈ 0 is safe. */
    double u = c1 * x[0] + s1 * x[1] - p->l1;
    double v = x[2] - p->d1;
    double c3 = (u * u + v * v - p->l2 * p->l2 - p->l3 * p->l3) / (2.0 * p->l2 * p->l3);
    if (!(c3 >= -1.0 && c3 <= 1.0))
        return -1;
    double q3 = -acos(c3); /* Eq. 2.63: the cylinder keeps q3 negative */
    double k1 = p->l2 + p->l3 * cos(q3), k2 = p->l3 * sin(q3);
    /* Eq. 2.68 in its robust atan2 form (docs/models.md F1 step 6). */
    q[0] = q1;
    q[1] = atan2(k1 * v - k2 * u, k1 * u + k2 * v);
    q[2] = q3;
    return 0;
}

void fs_fw_grapple_position(const fs_fw_params *p, const double q[5], double x[3])
{
    /* p6 = p4 + R04 (l4,0,0) + R05 (l5,0,0) (thesis Sec. 2.2.3–2.2.7, docs/models.md F1). In frame
     * 0: x4 = (c1 ce, s1 ce, se) with elevation e = q2+q3+q4; the joint axes z2 = z3 = z4 = R01
     * Rx(π/2) ẑ = (s1, -c1, 0); column 0 of R45 is (c5, 0, -s5) in frame 4, so x5 = c5 x4 - s5 z4.
     */
    double tip[3];
    fs_fw_tip_position(p, q, tip);
    double c1 = cos(q[0]), s1 = sin(q[0]);
    double e = q[1] + q[2] + q[3];
    double ce = cos(e), se = sin(e);
    double c5 = cos(q[4]), s5 = sin(q[4]);
    double x4[3] = {ce * c1, ce * s1, se};
    double z4[3] = {s1, -c1, 0.0};
    double x5[3];
    for (int k = 0; k < 3; k++)
        x5[k] = c5 * x4[k] - s5 * z4[k];
    for (int k = 0; k < 3; k++)
        x[k] = tip[k] + p->l4 * x4[k] + p->l5 * x5[k];
}

/* ------------------------------------------------------------- cylinders */

static fs_fw_piston triangle_cs(double l1, double l2, double ca, double sa)
{
    fs_fw_piston r;
    r.x = sqrt(l1 * l1 + l2 * l2 - 2.0 * l1 * l2 * ca);
    r.dxdq = l1 * l2 * sa / r.x; /* Eq. 5.73, 5.79 */
    return r;
}

static fs_fw_piston triangle(double l1, double l2, double alpha)
{
    return triangle_cs(l1, l2, cos(alpha), sin(alpha));
}

/* cos, sin of q + offset by the angle-sum formulas. */
static fs_fw_piston triangle_sum(double l1, double l2, double c, double s, const double off[2])
{
    return triangle_cs(l1, l2, c * off[0] - s * off[1], s * off[0] + c * off[1]);
}

fs_fw_piston fs_fw_stick_piston_cs(const fs_fw_params *p, double c3, double s3)
{
    return triangle_sum(p->l1s, p->l2s, c3, s3, p->cyl_cs[1]);
}

fs_fw_piston fs_fw_boom_piston_cs(const fs_fw_params *p, double c2, double s2)
{
    return triangle_sum(p->l1b, p->l2b, c2, s2, p->cyl_cs[0]);
}

fs_fw_piston fs_fw_stick_piston(const fs_fw_params *p, double q3)
{
    return triangle(p->l1s, p->l2s, q3 + M_PI + p->psi_s);
}

fs_fw_piston fs_fw_boom_piston(const fs_fw_params *p, double q2)
{
    return triangle(p->l1b, p->l2b, q2 + p->delta + p->psi_b);
}

/* α, α̇, α̈ from x, ẋ, ẍ (thesis Fig. 5.11, Eq. 5.66–5.73, docs/models.md F4). */
static int alpha_from_piston(double l1, double l2, double x, double xd, double xdd, double a[3])
{
    double c = (l1 * l1 + l2 * l2 - x * x) / (2.0 * l1 * l2);
    if (!(c > -1.0 && c < 1.0))
        return -1;
    double al = acos(c), sa = sin(al);
    double ad = x * xd / (l1 * l2 * sa);
    a[0] = al;
    a[1] = ad;
    a[2] = (xd * xd + x * xdd - l1 * l2 * cos(al) * ad * ad) / (l1 * l2 * sa);
    return 0;
}

int fs_fw_stick_from_piston(const fs_fw_params *p, double x, double xd, double xdd, double out[3])
{
    if (alpha_from_piston(p->l1s, p->l2s, x, xd, xdd, out) != 0)
        return -1;
    out[0] -= M_PI + p->psi_s; /* Eq. 5.72 */
    return 0;
}

int fs_fw_boom_from_piston(const fs_fw_params *p, double x, double xd, double xdd, double out[3])
{
    if (alpha_from_piston(p->l1b, p->l2b, x, xd, xdd, out) != 0)
        return -1;
    out[0] -= p->delta + p->psi_b;
    return 0;
}

void fs_fw_joint_limits(const fs_fw_params *p, double lo[3], double hi[3])
{
    double a[3];
    lo[0] = p->q1_min, hi[0] = p->q1_max;
    /* x grows with α on (0, π), so the short cylinder is the low angle. */
    fs_fw_boom_from_piston(p, p->xb_min, 0, 0, a), lo[1] = a[0];
    fs_fw_boom_from_piston(p, p->xb_max, 0, 0, a), hi[1] = a[0];
    fs_fw_stick_from_piston(p, p->xs_min, 0, 0, a), lo[2] = a[0];
    fs_fw_stick_from_piston(p, p->xs_max, 0, 0, a), hi[2] = a[0];
}

double fs_fw_swing_displacement(const fs_fw_params *p)
{
    return p->motor_disp * p->gear_ratio / (2.0 * M_PI);
}
