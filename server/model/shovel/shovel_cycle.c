/* shovel_cycle.c — see shovel_cycle.h. */
#include "shovel_cycle.h"

#include <math.h>
#include <string.h>

#include "shovel_step.h"

int fs_sh_cycle_measure(const fs_shovel_params *p, fs_shovel_state *s, double dt, double t_max,
                        fs_sh_cycle *out, int max_cycles)
{
    fs_shovel_command c;
    fs_shovel_command_neutral(p, &c);
    c.mode = FS_SH_CMD_AUTOPILOT;
    int n = 0;
    fs_sh_cycle cur;
    memset(&cur, 0, sizeof cur);
    const uint32_t start = s->ap_cycles;
    for (double t = 0; t < t_max && n < max_cycles; t += dt) {
        const uint32_t ph = s->ap_phase;
        fs_shovel_step(p, s, &c, dt);
        cur.duration += dt;
        if (ph < FS_SH_CYCLE_PHASES)
            cur.phase_time[ph] += dt;
        cur.payload = fmax(cur.payload, s->payload);
        if (cur.payload > 0 && s->payload <= 0.0)
            cur.dumped = 1;
        for (int j = 0; j < 3; j++) {
            const double pw = s->v[j] * s->ia[j];
            cur.energy_net += pw * dt;
            cur.energy_motoring += fmax(pw, 0.0) * dt;
            cur.i_peak[j] = fmax(cur.i_peak[j], fabs(s->ia[j]));
            if (fabs(s->ia[j]) >= 0.98 * p->motor[j].i_max)
                cur.t_at_limit[j] += dt;
        }
        if (s->ap_cycles != start + (uint32_t)n) {
            out[n++] = cur;
            memset(&cur, 0, sizeof cur);
        }
    }
    return n;
}
