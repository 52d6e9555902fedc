/* fw_sizing.h — the valve-sizing verdict (thesis Sec. 5.3, Eq. 5.49–5.50,
 * 5.80–5.88, docs/models.md F4; valves.h) over a run of the whole machine
 * rather than the 3-dof inverse-dynamics profile (profile.h):
 *
 *   - a simulated run of any variant (the 5/8-dof machine with pin, head and
 *     sprung base) whose PD controller (docs/models.md F6) follows an arm
 *     trajectory (by default the standard one, F5) as a moving set-point
 *     with its rate (joystick mode, the axes chosen each step to put the
 *     set-point on the trajectory);
 *   - a recorded session (an MCAP file of fieldsimd's recorder,
 *     docs/recording.md): the recorded states' actuator load pressures `dp`
 *     and flows `flow` at every recorded state, the valve from the
 *     recording's own params.
 *
 * Either way each sample's load pressure Δp = f/A and flow Q = A·ẋ
 * (swing: D·n·q̇1/2π) are the machine's own (fs_fw_obs), taken against
 * the valve's capacity c·√Δp_v at full opening, and the three verdicts
 * (swing, boom, stick) plus the pump's total draw are summarised.
 *
 * Ownership: plain values. Threading: no shared state. Units: SI.
 */
#ifndef FS_FW_SIZING_H
#define FS_FW_SIZING_H

#include <stddef.h>
#include <stdint.h>

#include "forwarder/fw_params.h"
#include "forwarder/profile.h"
#include "forwarder/trajectory.h"
#include "forwarder/valves.h"

/* The large tree of thesis Sec. 5.2.3 (the 1500 kg load of the 3-dof cases is
 * the 955 kg head plus this tree; the 5/8-dof machine carries its own head). */
#define FS_FW_SIZING_TREE_LARGE 545.0

typedef struct fs_fw_sizing {
    fs_valve_spec valve;
    fs_valve_verdict v[3]; /* swing, boom, stick */
    double flow_total_max; /* max_t Σ|Q_i| [m³/s] */
    double t_begin, t_end; /* simulated time covered [s] */
    double track_err_max;  /* simulated runs: max_t,i |q_i − q_des,i| [rad] (else 0) */
    int samples;
} fs_fw_sizing;

void fs_fw_sizing_init(fs_fw_sizing *s, const fs_valve_spec *valve);
/* One sample: time [s], load pressures dp[3] [Pa], flows q[3] [m³/s]. */
void fs_fw_sizing_add(fs_fw_sizing *s, double t, const double dp[3], const double q[3]);
int fs_fw_sizing_adequate(const fs_fw_sizing *s);

/* Simulate the machine of params p (any variant and base; control is set to
 * joystick, the start pose to the trajectory's start, the tree to tree_mass
 * [kg], the tool's ground contact off: the thesis's trajectory starts with
 * the stick tip below the wheels' ground) along tr with step dt [s], sampling every `every` steps,
 * for tr->tf + settle [s]. Returns 0, or -1 with a reason (bad parameters, the trajectory leaves
 * the cylinders, the step faulted or tipped over). */
int fs_fw_size_simulated(const fs_fw_params *p, const fs_arm_traj *tr, double tree_mass, double dt,
                         int every, double settle, fs_fw_sizing *out, char *err, size_t errlen);

/* Over a recorded forwarder instance (0 = the first in the file). The valve
 * is the recording's own params' unless valve_override is given. Returns 0,
 * or -1 with a reason (not a forwarder, unreadable, no states). */
int fs_fw_size_recording(const char *path, uint32_t instance, const fs_valve_spec *valve_override,
                         fs_fw_sizing *out, char *err, size_t errlen);

#endif
