/* shovel_cycle_cli.c — `fieldsim-model shovel cycle`: the autopilot's dig
 * cycle figures (shovel_cycle.h): cycle time and phase times, payload,
 * armature energy per cycle and each drive's peak current against its limit. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "shovel/shovel_cycle.h"
#include "shovel/shovel_step.h"
#include "shovel_verbs.h"

static const char help[] =
    "usage: fieldsim-model shovel cycle [--cycles N] [--dt S] [options]\n"
    "Run the autopilot dig cycle (docs/models.md S10) from the start at the face\n"
    "and report each completed cycle (dump to dump): duration and phase times,\n"
    "payload dumped, armature energy (net and motoring) and each drive's peak\n"
    "current against its limit. The first cycle starts at the face and is\n"
    "shorter; the following ones are the steady cycle.\n"
    "  --cycles N   cycles to complete (default 3)\n"
    "  --dt S       step (default 0.001)\n";

enum { OPT_CYCLES = FS_CLI_VERB_ID, OPT_DT };

static const struct option options[] = {
    {"cycles", required_argument, NULL, OPT_CYCLES},
    {"dt", required_argument, NULL, OPT_DT},
    {NULL, 0, NULL, 0},
};

int sh_verb_cycle(sh_cli *c, int argc, char **argv)
{
    double cycles = 3, dt = 1e-3;
    fs_cli_parser g;
    if (sh_begin(c, &g, argc, argv, NULL, options))
        return 2;
    for (int id; (id = fs_cli_next(&g)) != FS_CLI_END;) {
        int r = sh_common_option(c, id, g.arg);
        if (r < 0)
            return 2;
        if (r)
            continue;
        switch (id) {
        case FS_CLI_HELP:
            fputs(help, stdout);
            fputs(sh_common_help, stdout);
            return 0;
        case OPT_CYCLES:
            if (sh_number(c, "--cycles", g.arg, 1, 100, &cycles))
                return 2;
            break;
        case OPT_DT:
            if (sh_number(c, "--dt", g.arg, 1e-5, 0.01, &dt))
                return 2;
            break;
        default: /* FS_CLI_USAGE, printed */
            return 2;
        }
    }
    if (sh_finalize(c))
        return 2;
    fs_shovel_state *s = malloc(sizeof *s);
    fs_sh_cycle *cy = calloc((size_t)cycles, sizeof *cy);
    if (!s || !cy) {
        free(s), free(cy);
        return sh_fail(c, "out of memory");
    }
    fs_shovel_state_init(&c->p, s);
    const int n = fs_sh_cycle_measure(&c->p, s, dt, 120.0 * cycles, cy, (int)cycles);
    static const char *const drive[3] = {"swing", "hoist", "crowd"};
    for (int k = 0; k < n; k++) {
        const fs_sh_cycle *y = &cy[k];
        printf("cycle %d: %.1f s (swing empty %.1f, approach %.1f, dig %.1f, exit %.1f, "
               "swing loaded %.1f, dump %.1f); payload %.0f kg%s; energy %.2f MJ net, %.2f MJ "
               "motoring\n",
               k + 1, y->duration, y->phase_time[0], y->phase_time[1], y->phase_time[2],
               y->phase_time[3], y->phase_time[4], y->phase_time[5], y->payload,
               y->dumped ? " dumped" : " NOT dumped", y->energy_net / 1e6,
               y->energy_motoring / 1e6);
        printf("  peak current");
        for (int j = 0; j < 3; j++)
            printf("  %s %.0f / %.0f A (%.1f s at the limit)", drive[j], y->i_peak[j],
                   c->p.motor[j].i_max, y->t_at_limit[j]);
        printf("\n");
    }
    free(s), free(cy);
    if (n < (int)cycles)
        return sh_fail(c, "only %d of %.0f cycles completed", n, cycles);
    return 0;
}
