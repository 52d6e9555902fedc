/* forwarder_export.h — the forwarder crane as a URDF (via urdf.h), shared by
 * `fieldsim-model forwarder export-urdf`, `bench` and the tests.
 *
 * What is exported: the rigid arm on a fixed, optionally tilted base — the
 * 3-link arm (with the Ch.5 lumped tip load merged into the stick) or the
 * 5-link arm (pin and head, with an optional tree at frame 6 merged into the
 * head) — with the Set A masses, COMs and inertias and the joint limits.
 * What a URDF cannot express (written into the file as a comment): the
 * compliant base (tire springs and dampers of the 6/8-dof variants; a
 * floating base without springs would be a different machine), the thesis's
 * small-angle "faithful" base mode and its symmetrisation of M, the cylinder
 * linkages (the joints are driven directly), hydraulics, the controller, and
 * the pin/head viscous friction (b = 1500 N m s/rad; URDF has <dynamics
 * damping> but MuJoCo's URDF import ignores it, so it is left out).
 *
 * Ownership: fs_fw_urdf_string returns malloc'd text the caller frees.
 */
#ifndef FS_FORWARDER_EXPORT_H
#define FS_FORWARDER_EXPORT_H

#include <stdio.h>

#include "forwarder/fw_dynamics.h"
#include "forwarder/fw_params.h"

/* The fixed-base mechanism that the URDF describes: n_arm = 3 or 5, the load
 * (tip load or tree) and the base tilt from p (tilt_roll, tilt_pitch). */
void fs_fw_export_mech(const fs_fw_params *p, int n_arm, double load, fs_fw_mech *m);

/* The URDF text; min_inertia > 0 adds MuJoCo's inertia bound (line bodies
 * such as the pin have Ixx = 0, which MuJoCo rejects). NULL on failure. */
char *fs_fw_urdf_string(const fs_fw_params *p, int n_arm, double load, double min_inertia);

/* The arm on its moving base (6/8-dof rigid chain): frame 0 is the base COM
 * carrying the base body (m0, I0), on three joints world → z → pitch → roll
 * (urdf.h base_joints), so the coordinates are (z, qy, qx, q1 …) — the exact
 * base mode of thesis Sec. 3.3, Eq. 3.53–3.72, App. B, docs/models.md F3 with the thesis's qx/qy
 * swapped. The tires are NOT in the URDF (no springs in URDF); a simulator adds k, b on those
 * joints (fs_mj_set_joint_spring). */
char *fs_fw_urdf_string_moving_base(const fs_fw_params *p, int n_arm, double load,
                                    double min_inertia);

#endif
