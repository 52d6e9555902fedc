/* record_drive_run.c — a recorded run for the output-error (MLE) fit of
 * `fieldsim-model shovel identify --mle`: one of the shovel's DC drives on a
 * test bench, moving freely (no load torque — the setting of the shovel
 * thesis's Sec. 7.3 fit, Eq. 7.20–7.53), recorded by the engine's recorder
 * into OUT.mcap (the path fieldsimd takes, fs_record_run).
 *
 * The bench is a small fs_model around the shovel's own drive model
 * (fs_sh_motor_deriv, ω̇ = −a22 ω + a23 i, i̇ = −a32 ω − a33 i + b3 v,
 * integrated by RK4 at the engine's 1 ms step) with the hoist drive's
 * physical constants of the consistent set moved off (J × 1.25, Ra × 0.85,
 * b × 1.2: a22, a23, a33 move by 4–20 %; a32 = k2/La and b3 = 1/La stay),
 * so a fit started from the shovel's own coefficients has to travel. Its observation is what a data
 * logger would keep: the applied armature voltage `voltage` (exact) and the measured speed and
 * current `speed_measured`, `current_measured`, the true values plus white
 * Gaussian noise of σ_ω = 0.2 rad/s and σ_i = 5 A, drawn from a hash of the
 * step count (so observe stays a pure function of the state). The voltage
 * is a random step sequence, a new level in [−200, 200] V every 0.5 s.
 * States are recorded at 100 Hz over 30 s.
 *
 *   record-drive-run OUT.mcap TRUTH.json
 *
 * TRUTH.json: {"theta": [a22, a23, a32, a33, b3], "sigma_w", "sigma_i",
 * "unmoved": the consistent set's coefficients, before the constants moved}.
 */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "record_run.h"
#include "shovel/shovel_motor.h"

enum { BLOCKS = 3000, STEPS = 10 }; /* 30 s of 1 ms steps, states at 100 Hz */
static const double DT = 1e-3, SIGMA_W = 0.2, SIGMA_I = 5.0;

typedef struct bench_params {
    fs_sh_motor m;
} bench_params;
typedef struct bench_state {
    uint64_t steps;
    double w, i, v;
} bench_state;
typedef struct bench_command {
    double v;
} bench_command;
typedef struct bench_obs {
    double voltage, speed_measured, current_measured, speed, current;
} bench_obs;

static void b_default(void *params)
{
    bench_params *p = params;
    fs_sh_motor m[3];
    fs_sh_motor_load_set(m, FS_SH_MOTORS_CONSISTENT);
    p->m = m[1];
    p->m.J *= 1.25, p->m.Ra *= 0.85, p->m.b *= 1.2;
    fs_sh_motor_derive(&p->m, 0);
}
static int b_set(void *params, const char *key, double number, const char *text, char *err,
                 size_t errlen)
{
    (void)params, (void)number, (void)text;
    snprintf(err, errlen, "no parameter %s", key);
    return -1;
}
static int b_finalize(void *params, char *err, size_t errlen)
{
    (void)params, (void)err, (void)errlen;
    return 0;
}
static void b_init(const void *params, void *state)
{
    (void)params;
    memset(state, 0, sizeof(bench_state));
}
static void b_neutral(const void *params, void *command)
{
    (void)params;
    memset(command, 0, sizeof(bench_command));
}
static void b_hold(const void *params, const void *state, const void *last, void *command)
{
    (void)state, (void)last;
    b_neutral(params, command);
}
static void b_step(const void *params, void *state, const void *command, double dt)
{
    const fs_sh_motor *m = &((const bench_params *)params)->m;
    bench_state *s = state;
    const double v = ((const bench_command *)command)->v, w = s->w, i = s->i;
    double a0, a1, b0, b1, c0, c1, d0, d1;
    fs_sh_motor_deriv(m, w, i, v, 0.0, &a0, &a1);
    fs_sh_motor_deriv(m, w + dt / 2 * a0, i + dt / 2 * a1, v, 0.0, &b0, &b1);
    fs_sh_motor_deriv(m, w + dt / 2 * b0, i + dt / 2 * b1, v, 0.0, &c0, &c1);
    fs_sh_motor_deriv(m, w + dt * c0, i + dt * c1, v, 0.0, &d0, &d1);
    s->w = w + dt / 6 * (a0 + 2 * b0 + 2 * c0 + d0);
    s->i = i + dt / 6 * (a1 + 2 * b1 + 2 * c1 + d1);
    s->v = v;
    s->steps++;
}

/* splitmix64: independent uniform bits from a counter. */
static uint64_t mix(uint64_t x)
{
    x += 0x9e3779b97f4a7c15ull;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
    return x ^ (x >> 31);
}
static double unit(uint64_t x) /* (0, 1) */
{
    return ((double)(mix(x) >> 11) + 0.5) / 9007199254740992.0;
}
/* Two standard normal draws for step k (Box–Muller). */
static void normals(uint64_t k, double *n0, double *n1)
{
    const double r = sqrt(-2.0 * log(unit(2 * k))), t = 2.0 * M_PI * unit(2 * k + 1);
    *n0 = r * cos(t), *n1 = r * sin(t);
}
static void b_observe(const void *params, const void *state, void *obs)
{
    (void)params;
    const bench_state *s = state;
    bench_obs *o = obs;
    double n0, n1;
    normals(s->steps, &n0, &n1);
    o->voltage = s->v;
    o->speed = s->w, o->current = s->i;
    o->speed_measured = s->w + SIGMA_W * n0;
    o->current_measured = s->i + SIGMA_I * n1;
}

#define OF(name, unit, doc)                                                                        \
    {                                                                                              \
#name, FS_FIELD_F64, offsetof(bench_obs, name), 1, unit, doc                               \
    }
static const fs_field obs_fields[] = {
    OF(voltage, "V", "armature voltage applied over the last step"),
    OF(speed_measured, "rad/s", "motor speed + white noise"),
    OF(current_measured, "A", "armature current + white noise"),
    OF(speed, "rad/s", "motor speed"),
    OF(current, "A", "armature current"),
};
static const fs_field command_fields[] = {
    {"v", FS_FIELD_F64, offsetof(bench_command, v), 1, "V", "armature voltage"},
};

static const fs_model drive_bench = {
    .name = "drive_bench",
    .params_size = sizeof(bench_params),
    .state_size = sizeof(bench_state),
    .command_size = sizeof(bench_command),
    .obs_size = sizeof(bench_obs),
    .params_default = b_default,
    .params_set = b_set,
    .params_finalize = b_finalize,
    .state_init = b_init,
    .command_neutral = b_neutral,
    .hold = b_hold,
    .step = b_step,
    .observe = b_observe,
    .command_fields = command_fields,
    .n_command_fields = 1,
    .obs_fields = obs_fields,
    .n_obs_fields = sizeof obs_fields / sizeof obs_fields[0],
};

static void command(void *user, int block, void *cmd)
{
    uint64_t *lcg = user;
    if (block % 50 == 0) { /* a new level every 0.5 s */
        *lcg = *lcg * 6364136223846793005ull + 1442695040888963407ull;
        ((bench_command *)cmd)->v = 200.0 * (2.0 * (double)(*lcg >> 11) / 9007199254740992.0 - 1);
    }
}

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: record-drive-run OUT.mcap TRUTH.json\n");
        return 2;
    }
    bench_params p;
    b_default(&p);
    char err[300];
    uint64_t lcg = 2024;
    if (fs_record_run(argv[1], &drive_bench, &p, DT, 1.0 / (STEPS * DT), BLOCKS, STEPS, command,
                      &lcg, err, sizeof err)) {
        fprintf(stderr, "%s\n", err);
        return 1;
    }
    FILE *f = fopen(argv[2], "w");
    if (!f) {
        perror(argv[2]);
        return 1;
    }
    fs_sh_motor set[3];
    fs_sh_motor_load_set(set, FS_SH_MOTORS_CONSISTENT);
    fs_sh_motor_derive(&set[1], 0);
    fprintf(f,
            "{\"theta\": [%.17g, %.17g, %.17g, %.17g, %.17g], \"sigma_w\": %g, \"sigma_i\": %g, "
            "\"unmoved\": [%.17g, %.17g, %.17g, %.17g, %.17g]}\n",
            p.m.a22, p.m.a23, p.m.a32, p.m.a33, p.m.b3, SIGMA_W, SIGMA_I, set[1].a22, set[1].a23,
            set[1].a32, set[1].a33, set[1].b3);
    fclose(f);
    return 0;
}
