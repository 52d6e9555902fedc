/* fw_bogie.h — base (bogie) kinematics of the forwarder thesis, Sec. 2.2.1,
 * Eq. 2.1–2.48: from the two linear gauge readings d1 (AD) and d2 (BC) to
 * the connecting link's shift d and turn θ, and from θ to the bogie angles.
 *
 *   d2² = (b/2)²(1 − cos θ)² + (d − (b/2) sin θ)²                    (2.5)
 *   d1² = (b/2)²(1 − cos θ)² + (d + (b/2) sin θ)²                    (2.6)
 *   sin θ = (d1² − d2²) / (2 d b)   (the acute angle)                 (2.9)
 *   cos θ = 1 − (d1² + d2² − 2 d²) / b²                               (2.11)
 *   4x (2x + b² − d1² − d2²)² − 4x b⁴ + b² (d1² − d2²)² = 0, x = d²   (2.14)
 *
 * The cubic (2.14) is solved with GSL's gsl_poly_solve_cubic; of its real
 * roots the thesis keeps the positive one — with d1 = d2 = d* (Eq. 2.15–2.17)
 * the cubic has the roots 0, d*² and d*² − b², and the root that gives the
 * acute θ (cos θ >= 0) is taken.
 *
 * Bogie angles (Eq. 2.30–2.48), with side-link length l and bogie radius r:
 *   P1 = −l − (b/2) sin θ,   P2 = −l + (b/2) sin θ
 *   Q_i = [(b/2 − (b/2) cos θ)² − l² + P_i² + 2 r²] / (2 r²),  S_i = P_i / r
 *   cos φ_i = Q_i + S_i sin φ_i  →  (1 + S_i²) k² + 2 Q_i S_i k + Q_i² − 1 = 0, k = sin φ_i
 * of whose roots the one with cos φ_i = Q_i + S_i k >= 0 nearest the home
 * pose (|φ| smallest) is the acute angle the thesis takes. In the printed
 * equations the piston's shift δ cancels, so φ1, φ2 are the bogies'
 * counter-rotation about the piston's position.
 *
 * l and r are not given by the thesis: fs_fw_params' bogie_link and
 * bogie_radius are proposed defaults. Pure functions; units m, rad.
 */
#ifndef FS_FW_BOGIE_H
#define FS_FW_BOGIE_H

typedef struct fs_fw_bogie_geom {
    double b; /* connecting link AB [m] (0.946, Sec. 2.2.1) */
    double l; /* side link [m] (not given) */
    double r; /* bogie radius: pivot to side-link hinge [m] (not given) */
} fs_fw_bogie_geom;

/* d and θ from the gauges by the cubic (2.14) and Eq. 2.9/2.11. Returns 0,
 * or -1 if no real positive root gives an acute θ (inconsistent readings). */
int fs_fw_bogie_from_gauges(const fs_fw_bogie_geom *g, double d1, double d2, double *d,
                            double *theta);

/* The bogie angles φ1, φ2 for link angle θ (Eq. 2.30–2.48). Returns 0, or
 * -1 if the side link cannot close (no real root). */
int fs_fw_bogie_angles(const fs_fw_bogie_geom *g, double theta, double *phi1, double *phi2);

#endif
