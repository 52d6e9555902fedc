/* shovel_cycle.h — figures of the autopilot's dig cycle (shovel_autopilot.h,
 * docs/models.md S10): run the model under the autopilot and report, per
 * completed cycle (dump to dump), its duration and phase times, the payload
 * it dumped, the drives' electrical energy and the largest armature current
 * of each drive against its limit.
 *
 * Energy: ∫ Σ_j v_j i_j dt over the cycle, armature power of the three
 * drives (motoring counts positive, regeneration negative: the net is what
 * the supply delivers with regeneration returned); also the motoring part
 * alone. Ownership: plain values; the state is the caller's. Threading: pure.
 * Units: s, kg, J, A.
 */
#ifndef FS_SHOVEL_CYCLE_H
#define FS_SHOVEL_CYCLE_H

#include "shovel_types.h"

#define FS_SH_CYCLE_PHASES 6 /* FS_SH_AP_SWING_EMPTY .. FS_SH_AP_DUMP */

typedef struct fs_sh_cycle {
    double duration;                       /* [s] */
    double phase_time[FS_SH_CYCLE_PHASES]; /* time in each autopilot phase [s] */
    double payload;                        /* largest payload in the cycle (what was dumped) [kg] */
    double energy_net, energy_motoring;    /* [J] */
    double i_peak[3];                      /* max |i_a| of swing, hoist, crowd [A] */
    double t_at_limit[3];                  /* time with |i_a| >= 0.98 i_max [s] */
    int dumped;                            /* the payload went to zero at the dump */
} fs_sh_cycle;

/* Step the autopilot (mode 3) from state s with step dt for up to t_max
 * seconds, filling out[0..max_cycles) with the cycles completed; the first
 * starts where s is (fs_shovel_state_init: at the face). Returns the number
 * of completed cycles. */
int fs_sh_cycle_measure(const fs_shovel_params *p, fs_shovel_state *s, double dt, double t_max,
                        fs_sh_cycle *out, int max_cycles);

#endif
