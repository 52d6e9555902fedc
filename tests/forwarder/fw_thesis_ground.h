/* fw_thesis_ground.h — the thesis's scenario for the validation cases: the
 * lumped two-way tire spring of Eq. 3.67–3.71, no tool contact (the
 * thesis's crane meets no ground; its Table 6.2 poses put the head below
 * the ground), Table 6.2's initial configuration, and the thesis's
 * integrator (RKN/RK4 with M and V + G at every stage: `full`, whatever
 * the model's default, docs/models.md F8). The model's own
 * defaults (wheel contact on terrain, a ready pose clear of the ground) are
 * tested in test_fw_ground.c. */
#ifndef FW_THESIS_GROUND_H
#define FW_THESIS_GROUND_H

#include <math.h>

#include "forwarder/fw_params.h"

static inline void thesis_ground(fs_fw_params *p)
{
    p->contact = FS_FW_CONTACT_LUMPED;
    p->tool_contact = 0;
    const double q0[5] = {0.0, 0.0, 0.0, -M_PI / 2.0, 0.0}; /* Table 6.2 */
    for (int i = 0; i < 5; i++)
        p->q0[i] = q0[i];
    p->q0_pin_hanging = 0;
    p->integrator = FS_FW_INTEGRATOR_FULL;
}

#endif
