/* shovel_motor.h — the three DC shunt drives (thesis Sec. 5.2, thesis Table 7.1, docs/models.md S3,
 * thesis Ch. 5, 7, Sec. 9.1, docs/models.md S5): parameter sets, the derivation of the analytical
 * constants from the P&H data, the back-calculation of physical constants from the MLE
 * coefficients, and the per-motor linear model ω̇ = −a22 ω + a23 i − d T, i̇ = −a32 ω − a33 i + b3 v.
 *
 * Pure functions over plain structs; units SI on the motor shaft.
 */
#ifndef FS_SHOVEL_MOTOR_H
#define FS_SHOVEL_MOTOR_H

#include "shovel_types.h"

/* Fill the physical constants, limits and gear ratios of one set. */
void fs_sh_motor_load_set(fs_sh_motor m[3], fs_sh_motor_set set);

/* Derive a22..b3 and d from the physical constants (d = 1/J, or 1/Ia when
 * thesis_td_gain). */
void fs_sh_motor_derive(fs_sh_motor *m, int thesis_td_gain);

/* Motor-only dynamics under load torque T (motor side, N·m). */
void fs_sh_motor_deriv(const fs_sh_motor *m, double w, double i, double v, double T, double *wd,
                       double *id);

/* The analytical constants of thesis Sec. 5.2, docs/models.md S3 derived from the raw P&H data the
 * way the thesis does it (5.14)–(5.58), including its printed roundings and the crowd k2 with Ra =
 * 0.49 (erratum 5). */
typedef struct fs_sh_phdata_result {
    double Ra, kt, k2, Im, be, b, tau1, tau2, r;
} fs_sh_phdata_result;
void fs_sh_motor_from_phdata(int motor, fs_sh_phdata_result *out);

/* Back-calculation of the physical constants from the MLE coefficients
 * (a22, a23, a32, a33, b3) with the given inertia (7.35)–(7.56). */
typedef struct fs_sh_mle_result {
    double tau2, tau1, Ra, k2, b, kt;
} fs_sh_mle_result;
void fs_sh_motor_from_mle(const double coef[5], double J, fs_sh_mle_result *out);

/* The empirical (MLE) coefficients a22, a23, a32, a33, b3 of Table 7.1 / docs/models.md S5. */
extern const double fs_sh_mle_coef[3][5];
/* Armature-only inertias Ia (thesis Sec. 5.2, docs/models.md S3). */
extern const double fs_sh_armature_inertia[3];

#endif
