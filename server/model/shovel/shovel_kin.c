/* shovel_kin.c — closed-form shovel kinematics (thesis Eq. 2.7–2.29; Ch. 3, Eq. 3.1–3.34,
 * docs/models.md S2). */
#include "shovel_kin.h"

#include <math.h>

static const double K = 0.70710678118654752440; /* √2/2 */

void fs_sh_planar(const fs_shovel_params *p, double th3, double d4, double *rho, double *z)
{
    double c3 = cos(th3), s3 = sin(th3);
    *rho = K * (d4 * (s3 + c3) + p->L3 * (c3 - s3)) + K * p->L2 + p->L1;
    *z = K * (d4 * (s3 - c3) + p->L3 * (c3 + s3)) + K * p->L2;
}

void fs_sh_fk(const fs_shovel_params *p, const double q[3], double p0[3])
{
    double rho, z;
    fs_sh_planar(p, q[1], q[2], &rho, &z);
    p0[0] = cos(q[0]) * rho;
    p0[1] = sin(q[0]) * rho;
    p0[2] = z;
}

void fs_sh_rot05(const double q[3], double r[9])
{
    double c1 = cos(q[0]), s1 = sin(q[0]), c3 = cos(q[1]), s3 = sin(q[1]);
    r[0] = K * c1 * (c3 - s3), r[1] = s1, r[2] = K * c1 * (s3 + c3);
    r[3] = K * s1 * (c3 - s3), r[4] = -c1, r[5] = K * s1 * (s3 + c3);
    r[6] = K * (c3 + s3), r[7] = 0.0, r[8] = K * (s3 - c3);
}

void fs_sh_to_site(const fs_shovel_params *p, const double p0[3], double p6[3])
{
    p6[0] = p0[0] - p->x0;
    p6[1] = -(p0[2] - p->z0);
    p6[2] = p0[1] - p->y0;
}

void fs_sh_from_site(const fs_shovel_params *p, const double p6[3], double p0[3])
{
    p0[0] = p6[0] + p->x0;
    p0[1] = p6[2] + p->y0;
    p0[2] = p->z0 - p6[1];
}

void fs_sh_vec_to_site(const double v0[3], double v6[3])
{
    v6[0] = v0[0];
    v6[1] = -v0[2];
    v6[2] = v0[1];
}

void fs_sh_jacobian(const fs_shovel_params *p, const double q[3], double j[9])
{
    double c1 = cos(q[0]), s1 = sin(q[0]), c3 = cos(q[1]), s3 = sin(q[1]), d4 = q[2];
    double rho = K * (d4 * (s3 + c3) + p->L3 * (c3 - s3)) + K * p->L2 + p->L1;
    double rho3 = K * (d4 * (c3 - s3) - p->L3 * (s3 + c3));
    double z3 = K * (d4 * (c3 + s3) + p->L3 * (c3 - s3));
    double rhod = K * (s3 + c3), zd = K * (s3 - c3);
    j[0] = -s1 * rho, j[1] = c1 * rho3, j[2] = c1 * rhod;
    j[3] = c1 * rho, j[4] = s1 * rho3, j[5] = s1 * rhod;
    j[6] = 0.0, j[7] = z3, j[8] = zd;
}

void fs_sh_pose(const fs_shovel_params *p, const double q[3], double p0[3], double j[9],
                double r[9])
{
    const double cs[4] = {cos(q[0]), sin(q[0]), cos(q[1]), sin(q[1])};
    fs_sh_pose_trig(p, q, cs, p0, j, r);
}

void fs_sh_pose_trig(const fs_shovel_params *p, const double q[3], const double cs[4], double p0[3],
                     double j[9], double r[9])
{
    double c1 = cs[0], s1 = cs[1], c3 = cs[2], s3 = cs[3], d4 = q[2];
    double L3 = p->L3;
    double rho = K * (d4 * (s3 + c3) + L3 * (c3 - s3)) + K * p->L2 + p->L1;
    if (p0) {
        p0[0] = c1 * rho;
        p0[1] = s1 * rho;
        p0[2] = K * (d4 * (s3 - c3) + L3 * (c3 + s3)) + K * p->L2;
    }
    if (j) {
        double rho3 = K * (d4 * (c3 - s3) - L3 * (s3 + c3));
        double z3 = K * (d4 * (c3 + s3) + L3 * (c3 - s3));
        double rhod = K * (s3 + c3), zd = K * (s3 - c3);
        j[0] = -s1 * rho, j[1] = c1 * rho3, j[2] = c1 * rhod;
        j[3] = c1 * rho, j[4] = s1 * rho3, j[5] = s1 * rhod;
        j[6] = 0.0, j[7] = z3, j[8] = zd;
    }
    if (r) {
        r[0] = K * c1 * (c3 - s3), r[1] = s1, r[2] = K * c1 * (s3 + c3);
        r[3] = K * s1 * (c3 - s3), r[4] = -c1, r[5] = K * s1 * (s3 + c3);
        r[6] = K * (c3 + s3), r[7] = 0.0, r[8] = K * (s3 - c3);
    }
}

int fs_sh_ik(const fs_shovel_params *p, const double p0[3], double q[3])
{
    double th1 = atan2(p0[1], p0[0]);
    double c1 = cos(th1), s1 = sin(th1);
    double u = c1 * p0[0] + s1 * p0[1] - p->L1 - K * p->L2;
    double w = p0[2] - K * p->L2;
    double r2 = u * u + w * w - p->L3 * p->L3;
    if (!(r2 > 0.0))
        return -1;
    double d4 = sqrt(r2);
    double psi = atan2(w, u) - atan2(p->L3, d4);
    q[0] = th1;
    q[1] = psi + M_PI / 4.0;
    q[2] = d4;
    return 0;
}

double fs_sh_ik_thesis_s3(const fs_shovel_params *p, const double p0[3])
{
    double th1 = atan(p0[1] / p0[0]);
    return (p->L1 + p0[2] - cos(th1) * p0[0] - sin(th1) * p0[1]) / (sqrt(2.0) * p->L3);
}
