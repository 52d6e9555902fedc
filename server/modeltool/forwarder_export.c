/* forwarder_export.c — forwarder arm → URDF. See forwarder_export.h. */
#include "forwarder_export.h"

#include <math.h>

#include "forwarder/cylinders.h"
#include "core/linalg.h"
#include "forwarder/fw_kinematics.h"
#include "urdf.h"

void fs_fw_export_mech(const fs_fw_params *p, int n_arm, double load, fs_fw_mech *m)
{
    fs_fw_params q = *p;
    q.variant = n_arm == 3 ? FS_FW_3DOF : FS_FW_5DOF;
    q.n_arm = n_arm, q.compliant = 0, q.nb = 0, q.n = n_arm;
    fs_fw_mech_build(&q, load, m);
}

static const char *const link_names[5] = {"swing", "boom", "stick", "pin", "head"};
static const char *const joint_names[5] = {"swing_joint", "boom_joint", "stick_joint", "pin_joint",
                                           "head_joint"};

static const char *what_is_missing =
    "FERIC forwarder crane exported by fieldsim-model (docs/models.md F2, Set A).\n"
    "Rigid arm on a fixed base; frame 0 = the thesis's fixed world frame (swing axis\n"
    "at the origin, swing frame d1 above). Joint angles are the thesis's q1..q5.\n"
    "Not expressible in URDF and therefore absent: the compliant base (tire springs\n"
    "and dampers of the 6/8-dof variants), the thesis-faithful small-angle base mode\n"
    "and its symmetrisation of M, the boom/stick cylinder linkages (joints are driven\n"
    "directly; the cylinder limits appear only as joint limits), the hydraulics, the\n"
    "controller, and the pin/head viscous friction (1500 N m s/rad).";

char *fs_fw_urdf_string(const fs_fw_params *p, int n_arm, double load, double min_inertia)
{
    fs_fw_mech m;
    fs_fw_export_mech(p, n_arm, load, &m);
    double lo[5], hi[5];
    fs_fw_params q = *p;
    fs_fw_joint_limits(&q, lo, hi);
    lo[3] = lo[4] = -M_PI, hi[3] = hi[4] = M_PI; /* free pendulums: only a full turn */
    fs_urdf_opts o = {.robot = n_arm == 3 ? "feric_forwarder_3dof" : "feric_forwarder_5dof",
                      .base_link = "base",
                      .link_names = link_names,
                      .joint_names = joint_names,
                      .lower = p->limits ? lo : NULL,
                      .upper = p->limits ? hi : NULL,
                      .min_inertia = min_inertia,
                      .comment = what_is_missing};
    /* The tilt: frame 0 rotated by wR0 = Ry(pitch) Rx(roll) in the world. */
    double rx[9], ry[9], r[9];
    fs_rot_x(rx, p->tilt_roll);
    fs_rot_y(ry, p->tilt_pitch);
    fs_m3_mul(r, ry, rx);
    fs_urdf_rpy(r, o.base_rpy);
    return fs_urdf_string(&m.chain, &o);
}

static const char *moving_base_note =
    "FERIC forwarder crane on its moving base, exported by fieldsim-model (Set A).\n"
    "Frame 0 = the base COM (body of mass m0, inertia I0) on three joints\n"
    "world -> base_z (bounce, world z) -> base_pitch (y) -> base_roll (x): the exact,\n"
    "energy-consistent base of docs/models.md F3 with the coordinates ordered (z, pitch, roll).\n"
    "Not in this file: the tire springs and dampers (k_z, k_roll, k_pitch, b_z, ...;\n"
    "URDF has no springs: add them in the simulator), the thesis-faithful small-angle\n"
    "base mode, the cylinder linkages, hydraulics, controller and pin/head friction.";

char *fs_fw_urdf_string_moving_base(const fs_fw_params *p, int n_arm, double load,
                                    double min_inertia)
{
    fs_fw_params q = *p;
    q.variant = n_arm == 3 ? FS_FW_6DOF : FS_FW_8DOF;
    q.n_arm = n_arm, q.compliant = 1, q.nb = 3, q.n = n_arm + 3;
    q.base_mode = FS_FW_BASE_EXACT;
    fs_fw_mech m;
    fs_fw_mech_build(&q, load, &m);
    static const char *const jn[5] = {"swing_joint", "boom_joint", "stick_joint", "pin_joint",
                                      "head_joint"};
    fs_urdf_opts o = {.robot = n_arm == 3 ? "feric_forwarder_6dof" : "feric_forwarder_8dof",
                      .base_link = "base",
                      .link_names = link_names,
                      .joint_names = jn,
                      .base_joints = 1,
                      .base_mass = m.m0,
                      .min_inertia = min_inertia,
                      .comment = moving_base_note};
    for (int i = 0; i < 9; i++)
        o.base_inertia[i] = m.i0[i];
    return fs_urdf_string(&m.chain, &o);
}
