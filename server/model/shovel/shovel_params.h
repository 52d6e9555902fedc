/* shovel_params.h — building the immutable shovel parameter block:
 * documented defaults (recommended variant, motor set C), named overrides
 * with range checks, and finalize (derived chain, motor coefficients,
 * controller gains by pole placement, discrete filters).
 *
 * Not thread-safe while being built; read-only (shareable) after finalize.
 */
#ifndef FS_SHOVEL_PARAMS_H
#define FS_SHOVEL_PARAMS_H

#include <stddef.h>

#include "shovel_types.h"

void fs_shovel_params_default(fs_shovel_params *p);

/* Set one named parameter (see docs/models.md, "Shovel" → parameters):
 * numbers by key ("L1", "soil.mu", "hoist.Ra", ...), enumerations by text
 * ("motor_set" = consistent|analytical|empirical, "variant" = thesis|
 * recommended, "transmission" = rope|gear, ...). Returns 0 or -1 + err. */
int fs_shovel_params_set(fs_shovel_params *p, const char *key, double number, const char *text,
                         char *err, size_t errlen);

/* Validate and derive. Returns 0 or -1 + err. */
int fs_shovel_params_finalize(fs_shovel_params *p, char *err, size_t errlen);

/* Combined handle+dipper principal inertias about the combined CM from the
 * thesis's prism inertias (5.92)–(5.111): mode 1 = thesis (m d² subtracted,
 * erratum 8), 0 = recommended (added, same D1, D2). */
void fs_sh_handle_dipper_inertia(int thesis, double I[3]);

/* Rectangular-prism central inertias (5.68)–(5.70) for edges a (x), b (y), c (z). */
void fs_sh_prism_inertia(double m, double a, double b, double c, double I[3]);

/* Apply the thesis-literal (1) or recommended (0) choice to every option. */
void fs_shovel_params_variant(fs_shovel_params *p, int thesis);

/* Names of the keys accepted by params_set, NULL-terminated (for --help). */
extern const char *const fs_shovel_param_keys[];

#endif
