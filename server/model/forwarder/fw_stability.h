/* fw_stability.h — tip-over stability of the forwarder.
 *
 * The force–angle stability measure of Papadopoulos and Rey (1996, "A new
 * measure of tipover stability margin for mobile manipulators", ICRA): for
 * the support polygon p_1 … p_m of the ground points in contact (ordered
 * counter-clockwise seen from above) and the net force f_r and moment n_r
 * (about the centre of mass c) of everything acting on machine plus load
 * except the support reactions — gravity, the inertial (d'Alembert) terms
 * and the tool's ground contact — each edge i (axis â_i from p_i to p_i+1)
 * gives
 *   l_i  = (E − â_i â_iᵀ)(p_i+1 − c)          the tip-over axis normal through c,
 *   f_i  = (E − â_i â_iᵀ) f_r,  n_i = (â_i â_iᵀ) n_r,
 *   f*_i = f_i + (l̂_i × n_i)/|l_i|            the moment as an equivalent force couple,
 *   θ_i  = σ_i acos(f̂*_i · l̂_i),  σ_i = +1 if (l̂_i × f̂*_i)·â_i > 0, else −1,
 *   β_i  = θ_i |d_i| |f_r|,  d_i = −l_i + (l_i·f̂*_i) f̂*_i,
 * and the margin is the smallest over the edges (β: that edge's). θ > 0: stable; θ = 0: on
 * the point of tipping about that edge; θ < 0: tipping. Published are
 * θ_min [rad] (the angle the net force may still turn) and its β [N m].
 *
 * The inertial terms are taken from the change of the centre-of-mass
 * velocity and of the angular momentum about the centre of mass over the
 * last step (first order, half a step late); at rest they are zero and the
 * measure is the static one.
 *
 * Threading: pure functions. Units SI.
 */
#ifndef FS_FW_STABILITY_H
#define FS_FW_STABILITY_H

#include "fw_contact.h"

/* Mass, centre of mass, its velocity and the angular momentum about it. */
typedef struct fs_fw_mass_state {
    double mass, c[3], vc[3], L[3];
} fs_fw_mass_state;

void fs_fw_mass_state_at(const fs_fw_params *p, const fs_fw_mech *m, const fs_fw_frames *f,
                         fs_fw_mass_state *ms);

/* Force–angle measure over a counter-clockwise support polygon pts[npts]
 * (npts >= 2; two points make one edge taken both ways) for net force fr
 * and moment nr about c. Writes θ_min and that edge's β. Returns the edge index of
 * the minimum, or -1 when npts < 2 (no support: θ = β = −1 by convention). */
int fs_fw_force_angle(const double (*pts)[3], int npts, const double c[3], const double fr[3],
                      const double nr[3], double *theta, double *beta);

/* Support points of the base (wheel ground points, fw_contact.h order) in
 * the world at frames f: those in contact for the wheel model (loads > 0),
 * all four otherwise (lumped tires, fixed base). Returns how many. */
int fs_fw_support_polygon(const fs_fw_params *p, const fs_fw_mech *m, const fs_fw_frames *f,
                          const fs_fw_contact *ct, double pts[4][3]);

/* 1 when the centre of mass has passed, seen from above, outside the
 * rectangle of all four wheel points (contact or not): the machine is
 * beyond its tip-over edge and falls. */
int fs_fw_past_tipping(const fs_fw_params *p, const fs_fw_mech *m, const fs_fw_frames *f,
                       const double c[3]);

#endif
