/* shovel_arx.h — the thesis's least-squares ARX models of the three drives
 * (7.14), (7.16), (7.18) (Ts = 0.01 s, input armature voltage, output swing
 * angle / rope position / arm extension) and a cubic root finder to analyse
 * them (thesis Sec. 7.2, Eq. 7.1–7.19, docs/models.md S5). Kept as data: the simulator uses the MLE
 * models, as the thesis did; the ARX models document the 33 Hz resonance (erratum 13).
 */
#ifndef FS_SHOVEL_ARX_H
#define FS_SHOVEL_ARX_H

typedef struct fs_sh_arx {
    double num[3]; /* b2 z² + b1 z + b0 */
    double den[4]; /* z³ + a2 z² + a1 z + a0 (den[0] = 1) */
} fs_sh_arx;

extern const fs_sh_arx fs_sh_arx_models[3]; /* swing, hoist, crowd */

/* Roots of c[0] x³ + c[1] x² + c[2] x + c[3] (c[0] != 0): re[k] + i im[k];
 * the real root first. Returns 0 or -1. */
int fs_sh_cubic_roots(const double c[4], double re[3], double im[3]);

#endif
