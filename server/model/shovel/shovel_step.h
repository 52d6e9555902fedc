/* shovel_step.h — one fixed step of the whole shovel (docs/models.md S9): references,
 * engagement and dig forces (held over the step), controllers, DC motors and
 * the implicitly coupled rigid body integrated together by RK4, saturations,
 * reported signals, diggability sampling. Pure: same inputs, same bits out;
 * no allocation, no globals.
 */
#ifndef FS_SHOVEL_STEP_H
#define FS_SHOVEL_STEP_H

#include "shovel_types.h"

void fs_shovel_state_init(const fs_shovel_params *p, fs_shovel_state *s);
/* Set the state at rest at pose q with holding currents and integrators. */
void fs_shovel_state_at_rest(const fs_shovel_params *p, fs_shovel_state *s, const double q[3]);
void fs_shovel_command_neutral(const fs_shovel_params *p, fs_shovel_command *c);
/* last may be NULL (no command applied yet). */
void fs_shovel_hold(const fs_shovel_params *p, const fs_shovel_state *s,
                    const fs_shovel_command *last, fs_shovel_command *c);
void fs_shovel_step(const fs_shovel_params *p, fs_shovel_state *s, const fs_shovel_command *c,
                    double dt);

/* The rigid-body coupling of docs/models.md S4 at one pose: G (q̇ = G ω_m), Ġω, h, M,
 * the inverse of the motor-side inertia J + s GᵀMG, the motor-side static
 * load Gᵀh (feed-forward) and the plant load s Gᵀ(h + M Ġω). */
typedef struct fs_sh_couple {
    double G[9], gdw[3], h[3], M[9], Ainv[9], tl[3], tplant[3];
} fs_sh_couple;

/* The continuous right-hand side used by the step, exposed for tests: the
 * 12-vector y = (q, ω_m, i_a, z) → ẏ for held references wref (or voltages
 * when volt != NULL), bucket force F5 and payload mass. */
typedef struct fs_sh_rhs_in {
    const fs_shovel_params *p;
    double wref[3];
    const double *volt; /* NULL: speed control */
    double F5[2];
    double payload_inertial; /* payload mass carried as a point mass [kg] */
    double qdd_explicit[3];  /* explicit coupling: held joint accelerations */
    double i_max[3];         /* the drives' current limits now (i_max, or less with a fault) [A] */
    int use_held;            /* 1: use `held` instead of evaluating per stage */
    fs_sh_couple held;
    /* outputs of the first evaluation (the step's start) */
    int n_eval;
    double v[3], tload[3], tau[3], qdd[3];
} fs_sh_rhs_in;
void fs_sh_coupling_eval(const fs_sh_rhs_in *c, const double q[3], const double wm[3],
                         fs_sh_couple *k);
void fs_sh_rhs(void *ctx, double t, const double *y, double *yd);

#endif
