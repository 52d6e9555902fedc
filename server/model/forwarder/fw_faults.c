/* fw_faults.c — the forwarder's injectable faults (see fw_faults.h). */
#include "fw_faults.h"

#include <math.h>

#include "fw_control.h"
#include "fw_hydraulics.h"
#include "fw_kinematics.h"

static const char *const FUNCTIONS[] = {"swing", "boom", "stick"};
static const char *const PUMP[] = {"pump"};

const fs_fault_kind fs_fw_fault_kinds[FS_FW_N_FAULTS] = {
    [FS_FW_FAULT_LINE] = {"line_pressure_loss", FUNCTIONS, 3, 0.05, 1.0, "1",
                          "a function's supply line loses pressure: value = fraction of P_op left"},
    [FS_FW_FAULT_STUCK] = {"stuck_spool", FUNCTIONS, 3, 0.0, 0.0, "",
                           "a function's valve spool sticks where it is now"},
    [FS_FW_FAULT_SUPPLY] = {"supply_pressure", PUMP, 1, 0.05, 1.0, "1",
                            "the pump delivers less pressure: value = fraction of P_op"},
};

double fs_fw_faults_pressure_frac(const fs_fw_faults *f, int i)
{
    double x = f->supply_on ? f->supply_frac : 1.0;
    if (f->line_mask & (1u << i))
        x *= f->line_frac[i];
    return x;
}

void fs_fw_faults_apply(fs_fw_faults *faults, const fs_fault *f, const double spool[3],
                        const double qs_rate[3])
{
    const uint32_t bit = 1u << f->target;
    switch (f->kind) {
    case FS_FW_FAULT_LINE:
        if (f->clear) {
            faults->line_mask &= ~bit;
        } else {
            faults->line_mask |= bit;
            faults->line_frac[f->target] = f->value;
        }
        break;
    case FS_FW_FAULT_STUCK:
        if (f->clear) {
            faults->stuck_mask &= ~bit;
        } else if (!(faults->stuck_mask & bit)) { /* stuck once: it stays where it stuck */
            faults->stuck_mask |= bit;
            faults->stuck_spool[f->target] = spool[f->target];
            faults->stuck_rate[f->target] = qs_rate[f->target];
        }
        break;
    case FS_FW_FAULT_SUPPLY:
        faults->supply_on = !f->clear;
        faults->supply_frac = f->clear ? 0.0 : f->value;
        break;
    default:
        break;
    }
}

unsigned fs_fw_faults_setpoint(const fs_fw_params *p, const fs_fw_faults *f, int joystick,
                               double dt, const double qs_before[3], double qs[3],
                               double qs_rate[3], unsigned limit_mask)
{
    int changed = 0;
    for (int i = 0; i < 3; i++) {
        double rate = qs_rate[i];
        if (f->stuck_mask & (1u << i))
            rate = f->stuck_rate[i];
        else if (joystick)
            rate *= sqrt(fs_fw_faults_pressure_frac(f, i));
        else
            continue; /* set-point mode: a healthy spool goes where it is told */
        qs_rate[i] = rate;
        qs[i] = qs_before[i] + rate * dt;
        changed = 1;
    }
    if (!changed)
        return limit_mask;
    unsigned mask = fs_fw_clamp_setpoint(p, qs);
    for (int i = 0; i < 3; i++)
        if (mask & (1u << i))
            qs_rate[i] = 0.0;
    return mask;
}

void fs_fw_faults_limit_torque(const fs_fw_params *p, const fs_fw_faults *f, const double qa[3],
                               double tau[3])
{
    const double zero[3] = {0, 0, 0};
    const double area[3] = {fs_fw_swing_displacement(p), p->area_b, p->area_s};
    fs_fw_hyd_kin k;
    fs_fw_hyd_kinematics(p, qa, zero, &k);
    for (int i = 0; i < 3; i++) {
        const double frac = fs_fw_faults_pressure_frac(f, i);
        if (frac >= 1.0)
            continue;
        const double tmax = frac * p->p_supply * area[i] * fabs(k.dxdq[i]);
        tau[i] = fmax(-tmax, fmin(tmax, tau[i]));
    }
}
