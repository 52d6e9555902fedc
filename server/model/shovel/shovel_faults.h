/* shovel_faults.h — the fault an instructor injects into a shovel
 * (docs/training.md, "Faults"), kept in the instance's state:
 *
 *   current_limit  drive j's armature current limit falls to
 *                  value · i_max (value = fraction left, 0.05 … 1), e.g. a
 *                  derated or overheated converter: the drive holds
 *                  |i_j| ≤ value · i_max exactly as it holds i_max
 *                  (shovel_step.c), so the motor torque k_t i and with it
 *                  the acceleration and the force at the dipper are capped.
 *
 * A healthy drive's limit is i_max · 1 (the same bits as before).
 * Ownership: plain values inside the state. Threading: pure functions.
 */
#ifndef FS_SHOVEL_FAULTS_H
#define FS_SHOVEL_FAULTS_H

#include <stdint.h>

#include "model.h"

enum { FS_SH_FAULT_CURRENT = 0, FS_SH_N_FAULTS = 1 };

typedef struct fs_sh_faults {
    uint32_t current_mask; /* bit j: drive j's current limit is reduced */
    uint32_t pad;
    double current_frac[3]; /* fraction of i_max left [1] */
} fs_sh_faults;

extern const fs_fault_kind fs_sh_fault_kinds[FS_SH_N_FAULTS];

/* Drive j's current limit as a fraction of i_max (1 when healthy). */
static inline double fs_sh_faults_current_frac(const fs_sh_faults *f, int j)
{
    return (f->current_mask & (1u << j)) ? f->current_frac[j] : 1.0;
}

/* Inject or clear f (checked) into faults. */
void fs_sh_faults_apply(fs_sh_faults *faults, const fs_fault *f);

#endif
