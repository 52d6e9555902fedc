/* urdf.h — write a serial chain (core/chain.h) as a URDF robot description:
 * one <link> per chain link with its mass, centre of mass and inertia tensor,
 * one <joint> per chain joint (revolute, prismatic or fixed), the joint
 * origin being the link's modified-DH transform at q = 0 and its axis the
 * link's z axis. Generic: the forwarder crane and the shovel both use it.
 *
 * What a URDF cannot say (callers should state it in opts.comment): compliant
 * bases (tire springs/dampers), viscous joint friction of the thesis form is
 * expressible (<dynamics damping>) but not written, lumped loads are merged
 * into the link, actuators/hydraulics and controllers are absent.
 *
 * Ownership: the caller owns every argument; fs_urdf_string returns a
 * malloc'd string the caller frees. Threading: reentrant. Units: SI.
 */
#ifndef FS_URDF_H
#define FS_URDF_H

#include <stdio.h>

#include "core/chain.h"

typedef struct fs_urdf_opts {
    const char *robot;              /* robot name (required) */
    const char *base_link;          /* name of frame 0 (NULL: "base") */
    const char *const *link_names;  /* n_links names, or NULL: "link1".. */
    const char *const *joint_names; /* n_links names, or NULL: "joint1".. */
    const double *lower, *upper;    /* n_dof joint limits, or NULL (revolute: continuous) */
    double base_xyz[3];             /* pose of frame 0 in the world frame: a fixed */
    double base_rpy[3];             /*   joint world → base when nonzero (tilt) [m, rad] */
    int base_joints;                /* nonzero: frame 0 moves on three joints world →
                                       "<base>_z" (prismatic along world z) → "<base>_pitch"
                                       (revolute about y) → "<base>_roll" (revolute about x)
                                       → frame 0, i.e. wR0 = Ry(pitch) Rx(roll) with bounce
                                       along world z (the forwarder's exact base, docs/models.md F3;
                                       URDF has no springs: add them in the simulator) */
    double base_mass;               /* body of frame 0 when > 0 [kg], COM at its origin */
    double base_inertia[9];         /* its inertia about the COM [kg m²] */
    double min_inertia;             /* > 0: add MuJoCo's <compiler boundinertia boundmass>
                                       so line bodies (zero Ixx) load; [kg m²] */
    const char *comment;            /* optional text written as an XML comment */
} fs_urdf_opts;

/* Write the URDF of chain to f. Returns 0, or -1 on a write error or a
 * malformed chain. */
int fs_urdf_write(FILE *f, const fs_chain *chain, const fs_urdf_opts *opts);

/* The same URDF as a NUL-terminated malloc'd string, or NULL. */
char *fs_urdf_string(const fs_chain *chain, const fs_urdf_opts *opts);

/* URDF rpy (R = Rz(yaw) Ry(pitch) Rx(roll)) of a rotation matrix (row-major). */
void fs_urdf_rpy(const double r[9], double rpy[3]);

#endif
