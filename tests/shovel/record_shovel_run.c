/* record_shovel_run.c — a shovel run with known inputs, twice: recorded by
 * the engine's recorder into OUT.mcap (the path fieldsimd takes), and
 * stepped directly through the model interface into OUT.csv with the
 * columns `shovel simulate` writes, sampled at the same steps. Voltage mode:
 * the swing drive gets a 2 Hz sine of 150 V (held over each 20 ms block),
 * the hoist a ±100 V pseudo-random binary sequence (a fixed LCG: the same
 * every run), the crowd nothing.
 *
 *   record-shovel-run OUT.mcap OUT.csv
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "record_run.h"
#include "shovel/shovel.h"
#include "sim_util.h"

enum { BLOCKS = 1000, STEPS = 20 }; /* 20 s at 1 ms steps, states at 50 Hz */
static const double DT = 1e-3, F_SINE = 2.0;

static void put(const fs_model *m, void *cmd, const char *name, unsigned k, double v)
{
    for (unsigned i = 0; i < m->n_command_fields; i++) {
        const fs_field *f = &m->command_fields[i];
        if (strcmp(f->name, name) != 0 || k >= f->count)
            continue;
        if (f->type == FS_FIELD_F64)
            memcpy((char *)cmd + f->offset + k * sizeof v, &v, sizeof v);
        else {
            uint32_t u = (uint32_t)v;
            memcpy((char *)cmd + f->offset + k * sizeof u, &u, sizeof u);
        }
        return;
    }
    fprintf(stderr, "no command field %s\n", name);
    exit(1);
}

typedef struct inputs {
    uint32_t lcg;
    double hoist;
} inputs;

static void command(void *user, int block, void *cmd)
{
    inputs *in = user;
    const fs_model *m = &fs_shovel_model;
    if (block % 12 == 0) { /* a new hoist level every 240 ms */
        in->lcg = in->lcg * 1664525u + 1013904223u;
        in->hoist = (in->lcg >> 31) ? 100.0 : -100.0;
    }
    put(m, cmd, "mode", 0, 2);
    put(m, cmd, "direct", 0, 150.0 * sin(2 * M_PI * F_SINE * block * STEPS * DT));
    put(m, cmd, "direct", 1, in->hoist);
    put(m, cmd, "direct", 2, 0.0);
}

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: record-shovel-run OUT.mcap OUT.csv\n");
        return 2;
    }
    const fs_model *m = &fs_shovel_model;
    char err[300];
    void *p = calloc(1, m->params_size), *s = calloc(1, m->state_size);
    void *cmd = calloc(1, m->command_size), *obs = calloc(1, m->obs_size);
    unsigned char *mask = calloc(m->n_obs_fields, 1);
    m->params_default(p);
    if (m->params_finalize(p, err, sizeof err)) {
        fprintf(stderr, "%s\n", err);
        return 1;
    }
    inputs in = {.lcg = 12345u};
    if (fs_record_run(argv[1], m, p, DT, 1.0 / (STEPS * DT), BLOCKS, STEPS, command, &in, err,
                      sizeof err)) {
        fprintf(stderr, "%s\n", err);
        return 1;
    }
    /* The same run straight through the model. */
    FILE *f = fopen(argv[2], "w");
    if (!f || fs_sim_select_fields(m, "voltage_reported,current_reported,motor_angle,motor_speed",
                                   mask, err, sizeof err)) {
        fprintf(stderr, "%s\n", f ? err : argv[2]);
        return 1;
    }
    fs_sim_csv_header(m, mask, f);
    in.lcg = 12345u;
    m->state_init(p, s);
    m->command_neutral(p, cmd);
    m->observe(p, s, obs); /* the recording holds the state it began in */
    fs_sim_csv_row(m, mask, 0.0, obs, f);
    for (int k = 0; k < BLOCKS; k++) {
        command(&in, k, cmd);
        for (int j = 0; j < STEPS; j++)
            m->step(p, s, cmd, DT);
        m->observe(p, s, obs);
        fs_sim_csv_row(m, mask, (k + 1) * STEPS * DT, obs, f);
    }
    fclose(f);
    free(p), free(s), free(cmd), free(obs), free(mask);
    return 0;
}
