/* shovel.h — the P&H 2300XPA electric mining shovel behind the generic model
 * interface (server/model/model.h).
 *
 *   fs_shovel_model   the descriptor: params default/set/finalize, state_init,
 *                     command_neutral, step, observe and the command and
 *                     observation field tables (what the transports publish).
 *
 * Params (fs_shovel_params) are immutable after finalize and shareable; a
 * state (fs_shovel_state, < 2 KiB) belongs to one instance; step() and
 * observe() are pure. See docs/models.md, "Shovel".
 */
#ifndef FS_SHOVEL_H
#define FS_SHOVEL_H

#include "model.h"
#include "shovel_types.h"

extern const fs_model fs_shovel_model;

void fs_shovel_observe(const fs_shovel_params *p, const fs_shovel_state *s, fs_shovel_obs *o);

#endif
