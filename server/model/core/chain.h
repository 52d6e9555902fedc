/* chain.h — serial kinematic chains in modified Denavit–Hartenberg form
 * (Craig's convention) and their recursive Newton–Euler dynamics.
 *
 * A chain is an immutable description: an ordered list of links, each with the
 * joint that moves it (revolute, prismatic or fixed) and the rigid body
 * attached to it. Both machines build one: the forwarder crane (5 revolute
 * links) and the shovel (R, fixed, R, fixed, P).
 *
 * Ownership: fs_chain is a plain value; callers own it and may copy it.
 * Threading: every function is pure and reentrant; no globals, no allocation.
 * Units: SI (m, rad, kg, kg·m², N, N·m).
 *
 * Generalized coordinates: one per moving (non-fixed) joint, in chain order.
 * The joint variable adds to the DH theta offset (revolute) or to d (prismatic).
 */
#ifndef FS_CHAIN_H
#define FS_CHAIN_H

#define FS_CHAIN_MAX_LINKS 8

typedef enum { FS_JOINT_REVOLUTE = 0, FS_JOINT_PRISMATIC = 1, FS_JOINT_FIXED = 2 } fs_joint_type;

typedef struct fs_link {
    fs_joint_type type;
    double alpha;       /* α_{i-1}: twist about x_{i-1} [rad] */
    double a;           /* a_{i-1}: distance along x_{i-1} [m] */
    double d;           /* d_i: offset along z_i [m] (prismatic: added to q) */
    double theta;       /* θ_i offset [rad] (revolute: added to q) */
    int use_origin;     /* nonzero: origin[] replaces (a, -sα d, cα d) as the */
    double origin[3];   /*   fixed part of the link origin in frame i-1 [m] */
    double mass;        /* [kg] */
    double com[3];      /* centre of mass in frame i [m] */
    double inertia[9];  /* inertia about the COM, axes of frame i [kg m^2] */
    /* Trigonometry cache filled by fs_chain_finalize (cos/sin of alpha and
     * theta, and the values they were taken of): transforms skip the trig of
     * constant parts while alpha/theta still equal the cached values. */
    int trig_cached;
    double trig_alpha, trig_theta, ca, sa, ct, st;
} fs_link;

typedef struct fs_chain {
    int n_links;
    int n_dof; /* moving joints; set by fs_chain_finalize */
    fs_link link[FS_CHAIN_MAX_LINKS];
} fs_chain;

/* Motion of frame 0, expressed in frame 0. For gravity use Craig's trick:
 * vd includes an upward acceleration g (vd = R_w0^T (0, 0, g) on a still base). */
typedef struct fs_base_motion {
    double w[3];  /* angular velocity [rad/s] */
    double wd[3]; /* angular acceleration [rad/s^2] */
    double vd[3]; /* linear acceleration of the origin, gravity trick included [m/s^2] */
} fs_base_motion;

/* An external load acting ON link i (not by it): force f applied at point p,
 * plus a free moment n; all in frame i. A zero wrench means no load. */
typedef struct fs_wrench {
    double f[3]; /* [N] */
    double n[3]; /* [N m] */
    double p[3]; /* [m] */
} fs_wrench;

/* Counts moving joints and returns n_dof, or -1 if the chain is malformed
 * (too many links, unknown joint type, negative mass, non-finite numbers). */
int fs_chain_finalize(fs_chain *chain);

/* Pose of link i (0-based) relative to link i-1 for joint value qi. */
void fs_chain_link_transform(const fs_link *link, double qi, double r[9], double p[3]);

/* Poses of every link frame in frame 0: r0[i] and p0[i] for link i (0-based).
 * q has n_dof entries. */
void fs_chain_forward(const fs_chain *chain, const double *q, double r0[][9], double p0[][3]);

/* Recursive Newton–Euler inverse dynamics (Craig, Eq. 3.4–3.31 of the
 * forwarder thesis; Eq. 4.5–4.50 of the shovel thesis).
 *   q, qd, qdd: n_dof each; base: motion of frame 0 (NULL = still, no gravity);
 *   ext: n_links wrenches or NULL.
 * Outputs: tau (n_dof generalized forces, N m or N); base_wrench (optional,
 * may be NULL): the force [0..2] and moment [3..5] about the origin of frame 0,
 * in frame 0, that the base must exert on link 1 — i.e. R01 f1 and
 * R01 n1 + P01 x R01 f1. */
void fs_chain_rne(const fs_chain *chain, const double *q, const double *qd, const double *qdd,
                  const fs_base_motion *base, const fs_wrench *ext, double *tau,
                  double base_wrench[6]);

/* Joint-space mass matrix (n_dof x n_dof, row-major), still base, as the sum
 * over bodies of J_vᵀ m J_v + J_ωᵀ I J_ω (body Jacobians at the COM). Exactly
 * symmetric by construction; O(links · dof²). */
void fs_chain_mass_matrix(const fs_chain *chain, const double *q, double *m);

/* The same matrix by n_dof unit-acceleration RNE passes (no gravity, no
 * velocity): column j = RNE(q, 0, e_j). Used as an independent check and by
 * models whose base is not still. */
void fs_chain_mass_matrix_rne(const fs_chain *chain, const double *q, double *m);

/* Total kinetic energy of the chain bodies for a still base [J]. */
double fs_chain_kinetic_energy(const fs_chain *chain, const double *q, const double *qd);

#endif
