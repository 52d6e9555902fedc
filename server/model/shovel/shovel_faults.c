/* shovel_faults.c — the shovel's injectable faults (see shovel_faults.h). */
#include "shovel_faults.h"

static const char *const DRIVES[] = {"swing", "hoist", "crowd"};

const fs_fault_kind fs_sh_fault_kinds[FS_SH_N_FAULTS] = {
    [FS_SH_FAULT_CURRENT] = {"current_limit", DRIVES, 3, 0.05, 1.0, "1",
                             "a drive's armature current limit falls: value = fraction of i_max"},
};

void fs_sh_faults_apply(fs_sh_faults *faults, const fs_fault *f)
{
    if (f->kind != FS_SH_FAULT_CURRENT || f->target > 2)
        return;
    const uint32_t bit = 1u << f->target;
    if (f->clear) {
        faults->current_mask &= ~bit;
    } else {
        faults->current_mask |= bit;
        faults->current_frac[f->target] = f->value;
    }
}
