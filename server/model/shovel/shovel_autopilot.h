/* shovel_autopilot.h — the scripted dig cycle of docs/models.md S10: swing empty to the
 * face, approach the toe, dig along a straight path into the pile until the
 * bucket is full, exit upward, swing loaded to the truck, dump, repeat.
 *
 * fs_sh_autopilot() is a pure function of (params, state): it returns motor
 * speed references and may request a dipper trip; its own phase, timer and
 * progress live in the state (ap_* fields) and are advanced by the step.
 * The engine or a CLI drives it by sending FS_SH_CMD_AUTOPILOT commands.
 */
#ifndef FS_SHOVEL_AUTOPILOT_H
#define FS_SHOVEL_AUTOPILOT_H

#include "shovel_types.h"

/* Fill motor speed references wref[3] [rad/s]; *trip = 1 requests a dump.
 * Advances the autopilot fields of s by dt. */
void fs_sh_autopilot(const fs_shovel_params *p, fs_shovel_state *s, double dt, double wref[3],
                     int *trip);

/* Poses of the cycle (joint coordinates), for tests and docs. */
void fs_sh_autopilot_poses(const fs_shovel_params *p, double dig_start6[3], double dig_dir6[3],
                           double exit6[3], double *dump_swing);

#endif
