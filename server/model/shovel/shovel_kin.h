/* shovel_kin.h — closed-form kinematics of the shovel front (thesis Ch. 2, Table 2.1, Eq. 2.1–2.52,
 * docs/models.md S2): forward kinematics of the bucket frame {5}, the work-site frame {6}, the
 * corrected inverse kinematics, the analytic Jacobian, and the thesis's printed IK (2.51)–(2.52)
 * kept only to document its error (docs/models.md S2, erratum 1).
 *
 * All functions are pure; q = (θ1, θ3, d4) [rad, rad, m]; positions in m.
 */
#ifndef FS_SHOVEL_KIN_H
#define FS_SHOVEL_KIN_H

#include "shovel_types.h"

/* Planar form (thesis Eq. 2.7–2.29, docs/models.md S2): radius from the swing axis and height of
 * {5}. */
void fs_sh_planar(const fs_shovel_params *p, double th3, double d4, double *rho, double *z);

/* Origin of {5} in {0}. */
void fs_sh_fk(const fs_shovel_params *p, const double q[3], double p0[3]);

/* Rotation 0R5 (row-major; columns x5, y5, z5 in {0}). */
void fs_sh_rot05(const double q[3], double r[9]);

/* {0} → {6} and back (thesis Eq. 2.7–2.29, docs/models.md S2: x6 = x0 forward, y6 down, z6 = y0
 * lateral). */
void fs_sh_to_site(const fs_shovel_params *p, const double p0[3], double p6[3]);
void fs_sh_from_site(const fs_shovel_params *p, const double p6[3], double p0[3]);
/* Vectors (no translation) {0} → {6}. */
void fs_sh_vec_to_site(const double v0[3], double v6[3]);

/* Analytic Jacobian 0J (row-major 3x3) of the {5} origin: ṗ0 = J q̇ (thesis Ch. 3, Eq. 3.1–3.34,
 * docs/models.md S2). */
void fs_sh_jacobian(const fs_shovel_params *p, const double q[3], double j[9]);

/* Origin of {5} in {0}, 0J and 0R5 from one evaluation of the trigonometry
 * (any output may be NULL). */
void fs_sh_pose(const fs_shovel_params *p, const double q[3], double p0[3], double j[9],
                double r[9]);

/* fs_sh_pose with cs = (cos θ1, sin θ1, cos θ3, sin θ3) given. */
void fs_sh_pose_trig(const fs_shovel_params *p, const double q[3], const double cs[4], double p0[3],
                     double j[9], double r[9]);
/* Corrected inverse kinematics (thesis Eq. 2.30–2.52, docs/models.md S2) of a point in {0}, branch
 * facing the target and d4 > 0. Returns 0, or -1 when the point is closer than L3 to the shipper
 * shaft line (no solution). */
int fs_sh_ik(const fs_shovel_params *p, const double p0[3], double q[3]);

/* The thesis's printed (2.51): s3 = (L1 + Pz − c1 Px − s1 Py)/(√2 L3), with
 * c1, s1 from (2.50). Returns the raw value (it can leave [-1, 1], erratum 1). */
double fs_sh_ik_thesis_s3(const fs_shovel_params *p, const double p0[3]);

#endif
