/* fw_faults.h — the hydraulic faults an instructor injects into a forwarder
 * (docs/training.md, "Faults"), kept in the instance's state (fs_fw_state):
 *
 *   line_pressure_loss  function i's supply line loses pressure: its valve
 *                       sees value · P_op (value = fraction left, 0.05 … 1);
 *   stuck_spool         function i's spool stays where it is now: in
 *                       hydraulic mode the spool position, in joystick and
 *                       set-point mode the rate the function moved at (the
 *                       joystick rate is what drives the spool there);
 *   supply_pressure     the pump delivers value · P_op to every valve.
 *
 * How each control mode feels a pressure p_i = P_op · supply · line_i < P_op
 * at function i (swing, boom, stick):
 *   hydraulic  the valves' supply is p_i (fw_hydraulics.h): flow, speed and
 *              force follow from the valve law. The port relief valves keep
 *              their setting P_op (they are on the actuator side);
 *   joystick / set-point (no valve model): the actuator's force is limited
 *              to what the pressure gives on its average area,
 *              |f_i| ≤ p_i A_i (A: swing displacement per rad, area_b,
 *              area_s, Eq. 5.49–5.51), and in joystick mode the rate at full
 *              deflection scales by √(p_i / P_op): the valve law Q = c u √Δp_v
 *              (Eq. 5.88) of an unloaded actuator, Δp_v ≈ p_i.
 * A healthy machine (no fault) runs exactly the code it ran before: every
 * hook is skipped while no fault is active.
 *
 * Ownership: plain values inside the state. Threading: pure functions.
 */
#ifndef FS_FW_FAULTS_H
#define FS_FW_FAULTS_H

#include <stdint.h>

#include "fw_params.h"
#include "model.h"

enum { FS_FW_FAULT_LINE = 0, FS_FW_FAULT_STUCK = 1, FS_FW_FAULT_SUPPLY = 2, FS_FW_N_FAULTS = 3 };

typedef struct fs_fw_faults {
    uint32_t line_mask;  /* bit i: function i's line lost pressure */
    uint32_t stuck_mask; /* bit i: function i's spool is stuck */
    uint32_t supply_on;  /* the pump delivers supply_frac · P_op */
    uint32_t pad;
    double line_frac[3];   /* pressure left at function i's valve [1] */
    double supply_frac;    /* pressure the pump delivers [1] */
    double stuck_spool[3]; /* hydraulic mode: the held spool position [1] */
    double stuck_rate[3];  /* joystick / set-point: the held set-point rate [rad/s] */
} fs_fw_faults;

extern const fs_fault_kind fs_fw_fault_kinds[FS_FW_N_FAULTS];

static inline int fs_fw_faults_any(const fs_fw_faults *f)
{
    return (f->line_mask | f->stuck_mask | f->supply_on) != 0;
}

/* Fraction of P_op that reaches function i's valve (1 when healthy). */
double fs_fw_faults_pressure_frac(const fs_fw_faults *f, int i);

/* Inject or clear f (checked) into faults; spool and qs_rate are the state's
 * spool positions and set-point rates now (what a stuck spool keeps). */
void fs_fw_faults_apply(fs_fw_faults *faults, const fs_fault *f, const double spool[3],
                        const double qs_rate[3]);

/* Joystick and set-point modes, after the set-point was advanced from
 * qs_before to qs with rates qs_rate over dt: stuck functions move at their
 * held rate, derated ones (joystick mode) at √(p_i / P_op) of theirs; the
 * limits are applied again. Returns the new limit mask. */
unsigned fs_fw_faults_setpoint(const fs_fw_params *p, const fs_fw_faults *f, int joystick,
                               double dt, const double qs_before[3], double qs[3],
                               double qs_rate[3], unsigned limit_mask);

/* Joystick and set-point modes: clamp the actuator torques tau (swing,
 * boom, stick) at arm angles qa to the force the derated pressure gives. */
void fs_fw_faults_limit_torque(const fs_fw_params *p, const fs_fw_faults *f, const double qa[3],
                               double tau[3]);

#endif
