/* shovel_held_rk4.h — the step's RK4 of the drives when the rigid-body coupling is held over the
 * step (integrator = held, docs/models.md S9): the same operations in the same order as
 * fs_rk4_step over fs_sh_rhs with use_held set, so the same bits (tested), written out for
 * that case. With the coupling held, nothing in a stage depends on q, so the stages carry only
 * (ω_m, i_a, z); the controller's feed-forward c_w ω* + c_d T (or the clamped voltage in
 * voltage mode) is formed once per step; no calls through a function pointer.
 * Pure: reads the params and the held coupling in c, writes y and c's first-stage outputs
 * (v, tload, tau, qdd); no allocation.
 */
#ifndef FS_SHOVEL_HELD_RK4_H
#define FS_SHOVEL_HELD_RK4_H

#include "shovel_step.h"

/* Advance y = (q, ω_m, i_a, z) by h; c->use_held must be 1 and c->n_eval 0. */
void fs_sh_rk4_held(fs_sh_rhs_in *c, double h, double y[12]);

#endif
