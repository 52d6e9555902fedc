/* toy_model.h — a small fs_model for engine tests and the capacity benchmark
 * before (and beside) the real machines: a damped mass-spring oscillator
 * driven by a force command, with a discrete "kick" event counter and a
 * torn-command detector. Knows nothing about the engine. */
#ifndef FS_TOY_MODEL_H
#define FS_TOY_MODEL_H

#include <stdint.h>

#include "model.h"

typedef struct toy_params {
    double k;      /* spring stiffness, N/m */
    double c;      /* damping, N s/m */
    double m;      /* mass, kg */
    double x0;     /* initial position, m */
    uint32_t work; /* extra arithmetic per step, iterations (to make steps costly) */
} toy_params;

typedef struct toy_state {
    double t;           /* s, accumulated by the model itself */
    double steps;       /* steps taken, counted by the model itself */
    double x, v;        /* m, m/s */
    double sink;        /* result of the extra work (keeps it from being optimized out) */
    uint32_t kick_seen; /* last kick counter acted on */
    uint32_t kicks;     /* kick events acted on */
    uint32_t torn;      /* commands whose two halves disagreed */
} toy_state;

typedef struct toy_command {
    double u;       /* force, N */
    double u_check; /* must be -u: a torn (half-written) command would break it */
    uint32_t kick;  /* event counter: each increment is one kick */
} toy_command;

typedef struct toy_obs {
    double t, steps, x, v;
    uint32_t kicks, torn;
} toy_obs;

extern const fs_model toy_model;

#endif
