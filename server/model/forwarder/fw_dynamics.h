/* fw_dynamics.h — equations of motion of every forwarder variant (thesis Ch. 3, Sec. 6.1,
 * docs/models.md F3).
 *
 * A mechanism (fs_fw_mech) is the rigid-body description of one variant with
 * one payload: the arm as a modified-DH chain (3 or 5 links) plus, on a
 * compliant base, the base body on its tires. Generalized coordinates are in
 * the thesis order: [z, qx, qy,] q1 … q_n_arm (thesis Sec. 3.3, Eq. 3.53–3.56, 3.67–3.71,
 * docs/models.md F1).
 *
 *   M(q) q̈ + V(q, q̇) + G(q) = T        (Eq. 3.51–3.52, 3.72)
 *
 * fs_fw_ne() returns the raw generalized forces of the Newton–Euler recursion
 * (thesis Sec. 3.1, Eq. 3.4–3.31; Sec. 3.3, Eq. 3.53–3.72, App. B, docs/models.md F3) — gravity
 * included, no joint friction, no tire forces; M comes from unit-acceleration passes with the
 * thesis symmetrisation in faithful mode (thesis Eq. 3.51–3.52, 3.72, App. B, docs/models.md F3);
 * forward dynamics solves by Cholesky (thesis Sec. 6.1–6.2, Eq. 6.1–6.16, docs/models.md F3).
 *
 * Ownership: plain values, built by the caller (on the stack is fine).
 * Threading: pure functions. Units: SI.
 */
#ifndef FS_FW_DYNAMICS_H
#define FS_FW_DYNAMICS_H

#include "core/chain.h"
#include "fw_mech.h"
#include "fw_params.h"

/* The mechanism of p's variant carrying `load` kg: lumped at the stick tip
 * (3-link arm, Sec 5.2.2, Eq. 5.52–5.64 in general parallel-axis form) or as a
 * tree at frame 6 merged into the head (5-link arm, docs/models.md F2). */
void fs_fw_mech_build(const fs_fw_params *p, double load, fs_fw_mech *m);

/* The load the mechanism carries with `tree` kg in the head: tree, plus tip_load on a
 * 3-link arm (Sec 5.2.2). */
double fs_fw_carried_load(const fs_fw_params *p, double tree);

/* The mechanism carrying `load`: finalized params' own (fs_fw_params.mech) when it carries that
 * load, else built into tmp. The same numbers either way. */
const fs_fw_mech *fs_fw_mech_for(const fs_fw_params *p, double load, fs_fw_mech *tmp);

/* The same arm (p->n_arm links) on a fixed base with the given tilt
 * (wR0 = Ry(pitch) Rx(roll)), carrying `load` as above. Used for the
 * controller's nominal model and the inverse-dynamics profiles. */
void fs_fw_mech_fixed(const fs_fw_params *p, double load, double roll, double pitch, fs_fw_mech *m);

/* Raw generalized forces Q (n entries). qd and qdd may be NULL (zero). */
void fs_fw_ne(const fs_fw_mech *m, const double *q, const double *qd, const double *qdd, double g,
              double *Q);

/* Mass matrix (n x n row-major). thesis_sym: faithful-mode symmetrisation
 * rule of thesis Eq. 3.51–3.52, 3.72, App. B, docs/models.md F3; otherwise the raw ∂Q/∂q̈ (exactly
 * symmetric for a fixed base and in exact mode, where the lower triangle is mirrored). */
void fs_fw_mass_matrix(const fs_fw_mech *m, const double *q, int thesis_sym, double *M);

/* The same matrix by the composite-rigid-body method (all spatial vectors in
 * frame 0, composite inertias of each subtree): O(n²) instead of n
 * Newton–Euler passes. thesis_sym as above; in faithful mode the entries are
 * the very coefficients the symmetrisation rule picks (arm rows: the outer
 * row; base block: the lower-index row), so both functions agree to
 * round-off. This is what forward dynamics uses. */
void fs_fw_mass_matrix_crba(const fs_fw_mech *m, const double *q, int thesis_sym, double *M);

/* V + G with friction by the fast path (fw_eval.c); equals fs_fw_bias. */
void fs_fw_bias_fast(const fs_fw_mech *m, const double *q, const double *qd, double *h);

/* What the controller's gains need, from one kinematics pass: the diagonal
 * of M (n entries, the same numbers as fs_fw_mass_matrix_crba's diagonal)
 * and G(q) (n entries, = fs_fw_bias_fast at q̇ = 0). */
void fs_fw_mass_diagonal_gravity(const fs_fw_mech *m, const double *q, double *mdiag, double *G);

/* Gravity G(q) and bias V + G (with joint friction b_i q̇_i), n entries. */
void fs_fw_gravity(const fs_fw_mech *m, const double *q, double *G);
void fs_fw_bias(const fs_fw_mech *m, const double *q, const double *qd, double *h);

/* Kinematics and the factored M at one configuration, reused while q stays
 * the same (RKN4 evaluates stages 2 and 3 at one q). A plain value on the
 * caller's stack; set valid = 0 before first use and whenever m changes. */
typedef struct fs_fw_kin {
    double c[FS_CHAIN_MAX_LINKS], s[FS_CHAIN_MAX_LINKS]; /* cos, sin of q_i */
    double rw0[9];                                       /* base in the world */
    double cx, sx;                                       /* cos, sin of roll */
} fs_fw_kin;

/* The sprung base's orientation in the world from the cosines and sines of
 * its roll qx and pitch qy (thesis Eq. 3.54: R = Ry(qy) Rx(qx)), row-major. */
static inline void fs_fw_base_rotation(double cx, double sx, double cy, double sy, double r[9])
{
    r[0] = cy, r[1] = sy * sx, r[2] = sy * cx;
    r[3] = 0.0, r[4] = cx, r[5] = -sx;
    r[6] = -sy, r[7] = cy * sx, r[8] = cy * cx;
}

typedef struct fs_fw_eval_cache {
    int valid; /* 0: empty (set by the caller); 1: q, kin, L hold; 2: q and kin hold, L is
                  the factor at a held pose (fs_fw_eval_hold); 3: as 2, and hb is the bias
                  V + G at a held state (fs_fw_eval_hold_bias); -1: M failed */
    double q[FS_FW_NMAX];
    fs_fw_kin kin;
    double L[FS_FW_NMAX * FS_FW_NMAX], inv[FS_FW_NMAX]; /* Cholesky factor, 1/L_ii */
    /* Trig anchor: angles (arm joints, then roll, pitch) of the first
     * configuration after valid = 0, with their cos and sin from libm. Later
     * configurations within 1/16 rad (the RKN/RK4 stages of one step) get
     * theirs by the angle-sum formulas from it, to round-off. */
    double ta[FS_CHAIN_MAX_LINKS + 2], ca[FS_CHAIN_MAX_LINKS + 2], sa[FS_CHAIN_MAX_LINKS + 2];
    double hb[FS_FW_NMAX]; /* valid = 3: the held bias V + G (with joint friction) */
} fs_fw_eval_cache;

/* cos and sin of arm joint i at angle qi from the trig anchor of a cache
 * that has evaluated at least one configuration (libm when qi is far from
 * it): for quantities at the end of a step, e.g. the cylinder geometry. */
void fs_fw_eval_arm_trig(const fs_fw_eval_cache *c, int i, double qi, double *cs, double *sn);

/* Make the cache hold configuration q (kinematics and the factor of M) and
 * return its kinematics, or NULL if M is not positive definite there (the
 * cache is then emptied). */
const fs_fw_kin *fs_fw_eval_at(const fs_fw_mech *m, fs_fw_eval_cache *c, const double *q);

/* A trig anchor kept from step to step (fs_fw_eval_cache's ta, ca, sa with
 * a flag): angles with their cos and sin from libm. valid = 0: none yet. */
typedef struct fs_fw_trig_anchor {
    double t[FS_CHAIN_MAX_LINKS + 2], c[FS_CHAIN_MAX_LINKS + 2], s[FS_CHAIN_MAX_LINKS + 2];
    int valid;
} fs_fw_trig_anchor;

/* Fast path: empty the cache, then evaluate M and its factor at pose qm and
 * hold them for every configuration fs_fw_eval_at gets until the cache is
 * emptied again (kinematics still follow q). The trig anchor: with a NULL
 * or a != valid, qm anchors every angle (libm); with a valid a, the cache
 * takes a's anchor and only the angles of qm farther than 1/16 rad from it
 * are re-anchored (libm), the others take the angle sums from it. A
 * non-NULL a then holds the cache's anchor (valid). Returns 0, or -1 if M
 * is not positive definite at qm. */
int fs_fw_eval_hold(const fs_fw_mech *m, fs_fw_eval_cache *c, const double *qm,
                    fs_fw_trig_anchor *a);

/* fs_fw_eval_hold, and also the bias V + G (with joint friction) at the
 * state (qm, qdm), held for every fs_fw_forward_dynamics_cached until the
 * cache is emptied: the forward dynamics then solve M(qm) q̈ = T − h(qm, qdm)
 * with only T following the stage. Returns 0, or -1 as fs_fw_eval_hold. */
int fs_fw_eval_hold_bias(const fs_fw_mech *m, fs_fw_eval_cache *c, const double *qm,
                         const double *qdm, fs_fw_trig_anchor *a);

int fs_fw_forward_dynamics_cached(const fs_fw_mech *m, fs_fw_eval_cache *c, const double *q,
                                  const double *qd, const double *T, double *qdd);

/* The bias V + G (with joint friction) at (q, q̇), h (n entries), with the
 * kinematics of a cache that holds q (fs_fw_eval_at(m, c, q) returned
 * non-NULL): the same numbers as fs_fw_forward_dynamics_cached's bias. */
void fs_fw_eval_bias(const fs_fw_mech *m, const fs_fw_eval_cache *c, const double *qd, double *h);

/* q̈ = M⁻¹ (T − h) with the factor a cache holds (valid >= 1) and a given
 * bias h (n entries). */
void fs_fw_forward_dynamics_bias(const fs_fw_mech *m, const fs_fw_eval_cache *c, const double *T,
                                 const double *h, double *qdd);

/* q̈ = M⁻¹ (T − h) with M's factor and the bias h of a cache that holds
 * both (valid = 3, fs_fw_eval_hold_bias): no kinematics at the stage's
 * configuration. */
void fs_fw_forward_dynamics_held(const fs_fw_mech *m, const fs_fw_eval_cache *c, const double *T,
                                 double *qdd);

/* q̈ = M⁻¹ (T − V − G) with the mechanism's own symmetrisation (thesis rule
 * in faithful mode). Returns 0, or -1 if M is not positive definite. */
int fs_fw_forward_dynamics(const fs_fw_mech *m, const double *q, const double *qd, const double *T,
                           double *qdd);

/* Tire generalized forces −K X − B Ẋ for the base rows (Eq. 3.67–3.71). */
void fs_fw_tire_forces(const fs_fw_params *p, const double *q, const double *qd, double out[3]);

/* Static base equilibrium (thesis Sec. 6.3.2, docs/models.md F3) for arm angles qa (n_arm): solves
 * G_base(X, qa) + K X = 0 by Newton. Returns 0 or -1 (no convergence). */
int fs_fw_base_equilibrium(const fs_fw_params *p, const fs_fw_mech *m, const double *qa,
                           double X[3]);

/* The same with the tool contacts left out when tools = 0 (a start pose
 * with the head in the ground). */
int fs_fw_base_equilibrium_ex(const fs_fw_params *p, const fs_fw_mech *m, const double *qa,
                              int tools, double X[3]);
int fs_fw_static_equilibrium_ex(const fs_fw_params *p, const fs_fw_mech *m, int pendulum, int tools,
                                double *q);

/* Static equilibrium of the passive coordinates at q (n entries, updated in
 * place): the base (when compliant) and, with pendulum = 1 on a 5-link arm,
 * the pin and head hanging (G4 = G5 = 0), the powered joints held. Newton
 * from the given q (start near Eq. 6.25 for the hanging branch). Returns 0
 * or -1. */
int fs_fw_static_equilibrium(const fs_fw_params *p, const fs_fw_mech *m, int pendulum, double *q);

/* World poses of the bodies: body 0 is the base (identity pose on a fixed
 * base), bodies 1..n_arm the arm links, body n_arm+1 frame 6 (5-link arm) or
 * the stick tip (3-link). Positions relative to the base COM (compliant) or
 * to the fixed frame 0 (fixed). r: row-major 3x3. */
void fs_fw_body_poses(const fs_fw_mech *m, const double *q, double r[][9], double pos[][3]);

/* Total energy [J]: ½ q̇ᵀ M q̇ (raw M) + gravity potential + tire springs (k
 * from p; zero springs on a fixed base). Conserved in exact mode without
 * damping and control (case R9 (docs/models.md F7)). */
double fs_fw_energy(const fs_fw_params *p, const fs_fw_mech *m, const double *q, const double *qd);

#endif
