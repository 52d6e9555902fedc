/* shovel_test_util.h — shared setup for the shovel tests. */
#ifndef SHOVEL_TEST_UTIL_H
#define SHOVEL_TEST_UTIL_H

#include "fs_test.h"
#include "shovel/shovel_params.h"

#define DEG (M_PI / 180.0)

/* Defaults (recommended variant) finalized; fails the test on error. */
static inline void sh_params(fs_shovel_params *p)
{
    char err[200];
    fs_shovel_params_default(p);
    if (fs_shovel_params_finalize(p, err, sizeof err) != 0)
        fail_msg("finalize: %s", err);
}

/* The thesis-literal rigid-body parameter set of thesis Ch. 4, docs/models.md S4 (the D-cases). */
static inline void sh_params_thesis_body(fs_shovel_params *p)
{
    char err[200];
    fs_shovel_params_default(p);
    p->handle_cm = FS_SH_CM_MOVING;
    p->thesis_inertia = 1;
    p->thesis_boom_cm = 1;
    if (fs_shovel_params_finalize(p, err, sizeof err) != 0)
        fail_msg("finalize: %s", err);
}

static inline void sh_finalize(fs_shovel_params *p)
{
    char err[200];
    if (fs_shovel_params_finalize(p, err, sizeof err) != 0)
        fail_msg("finalize: %s", err);
}

static inline double sh_urand(unsigned *s)
{
    *s = *s * 1103515245u + 12345u;
    return ((*s >> 8) & 0xffffff) / (double)0xffffff;
}

#endif
