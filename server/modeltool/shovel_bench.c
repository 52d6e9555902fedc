/* shovel_bench.c — `fieldsim-model shovel bench`: the cost of one complete
 * shovel step (motors, controllers, dig forces, rigid body) in several
 * configurations (best of N timed runs, CLOCK_MONOTONIC), side by side with
 * MuJoCo stepping the exported URDF of the same rigid chain with RK4 at the
 * same step, and the sizes of the model's structs. A benchmark, not a test:
 * it asserts nothing. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "mujoco_bench.h"
#include "shovel/shovel.h"
#include "shovel/shovel_body.h"
#include "shovel/shovel_step.h"
#include "shovel_verbs.h"

static void help(void)
{
    printf("usage: fieldsim-model shovel bench [options]\n"
           "  --dt SECONDS    step (default 0.001)\n"
           "  --steps N       steps per timed run (default 20000)\n"
           "  --repeats N     timed runs, best kept (default 5)\n"
           "  --no-mujoco     skip the MuJoCo comparison\n"
           "  --config K      only configuration K of the table (1 = the default)\n%s",
           sh_common_help);
}

static double now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e9 + ts.tv_nsec;
}

/* This thread's CPU time: on a shared, loaded machine it excludes the time
 * the thread waited for a core (wall time includes it). */
static double cpu_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e9 + ts.tv_nsec;
}

/* A state in the middle of a dig: the autopilot run until the bucket is
 * half full (or 30 s), so dig forces, payload and engagement are active. */
static void dig_state(const fs_shovel_params *p, fs_shovel_state *s, double dt)
{
    fs_shovel_command c;
    fs_shovel_state_init(p, s);
    fs_shovel_command_neutral(p, &c);
    c.mode = FS_SH_CMD_AUTOPILOT;
    for (long k = 0; k < (long)(30.0 / dt) && s->lambda < 0.5; k++)
        fs_shovel_step(p, s, &c, dt);
}

static double bench_model(const fs_shovel_params *p, const fs_shovel_state *s0,
                          const fs_shovel_command *c, double dt, long steps, int repeats,
                          double *best_cpu)
{
    static fs_shovel_state s;
    double best = 1e300;
    *best_cpu = 1e300;
    for (int r = 0; r < repeats; r++) {
        memcpy(&s, s0, sizeof s);
        double t0 = now_ns(), c0 = cpu_ns();
        for (long k = 0; k < steps; k++)
            fs_shovel_step(p, &s, c, dt);
        best = fmin(best, (now_ns() - t0) / (double)steps);
        *best_cpu = fmin(*best_cpu, (cpu_ns() - c0) / (double)steps);
    }
    return best;
}

/* MuJoCo on the exported chain, RK4, the same dt, from the dig state, with
 * the joint forces that hold it (gravity compensation) applied. */
static double bench_mujoco(const fs_shovel_params *p, const fs_shovel_state *s, double dt,
                           long steps, int repeats, char *err, size_t errlen)
{
    char *urdf = sh_urdf_string(p, 0);
    if (!urdf) {
        snprintf(err, errlen, "URDF export failed");
        return NAN;
    }
    fs_mj *mj = fs_mj_load_urdf(urdf, err, errlen);
    free(urdf);
    if (!mj)
        return NAN;
    const double g[3] = {0, 0, -p->g};
    fs_mj_set_gravity(mj, g);
    fs_mj_use_rk4(mj, dt);
    double h[3], zero[3] = {0, 0, 0};
    fs_sh_dynamics(p, s->q, zero, NULL, 0.0, h, NULL);
    double ns = fs_mj_bench(mj, s->q, s->qd, h, steps, repeats);
    fs_mj_free(mj);
    return ns;
}

enum { OPT_NO_MUJOCO = FS_CLI_VERB_ID, OPT_DT, OPT_STEPS, OPT_REPEATS, OPT_CONFIG };

static const struct option options[] = {
    {"no-mujoco", no_argument, NULL, OPT_NO_MUJOCO},
    {"dt", required_argument, NULL, OPT_DT},
    {"steps", required_argument, NULL, OPT_STEPS},
    {"repeats", required_argument, NULL, OPT_REPEATS},
    {"config", required_argument, NULL, OPT_CONFIG},
    {NULL, 0, NULL, 0},
};

int sh_verb_bench(sh_cli *c, int argc, char **argv)
{
    double dt = 0.001, steps = 20000, repeats = 5, only = 0;
    int mujoco = 1;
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
            help();
            return 0;
        case OPT_NO_MUJOCO:
            mujoco = 0;
            break;
        case OPT_DT:
            if (sh_number(c, "--dt", g.arg, 1e-5, 0.01, &dt))
                return 2;
            break;
        case OPT_STEPS:
            if (sh_number(c, "--steps", g.arg, 1, 1e9, &steps))
                return 2;
            break;
        case OPT_REPEATS:
            if (sh_number(c, "--repeats", g.arg, 1, 1000, &repeats))
                return 2;
            break;
        case OPT_CONFIG:
            if (sh_number(c, "--config", g.arg, 1, 4, &only))
                return 2;
            break;
        default: /* FS_CLI_USAGE, printed */
            return 2;
        }
    }
    if (sh_finalize(c))
        return 2;
    printf("shovel model step cost: dt = %g s, %ld steps per run, best of %d runs\n", dt,
           (long)steps, (int)repeats);
    printf("sizeof: state %zu B (limit 2048), params %zu B, command %zu B, observation %zu B\n",
           sizeof(fs_shovel_state), sizeof(fs_shovel_params), sizeof(fs_shovel_command),
           sizeof(fs_shovel_obs));
    static fs_shovel_state s0;
    dig_state(&c->p, &s0, dt);
    printf("start state: mid-dig, fill %.2f, payload %.0f kg, bucket force (%.0f, %.0f) N\n",
           s0.lambda, s0.payload, s0.F5[0], s0.F5[1]);
    double mj = NAN;
    char err[1200] = "";
    if (mujoco) {
        mj = bench_mujoco(&c->p, &s0, dt, (long)steps, (int)repeats, err, sizeof err);
        if (isnan(mj))
            fprintf(stderr, "bench: MuJoCo skipped: %s\n", err);
        else
            printf("MuJoCo %s: the exported URDF of the same rigid chain (3 joints), RK4, same "
                   "dt, gravity-holding joint forces: %.0f ns/step\n",
                   fs_mj_version(), mj);
    }
    printf("%-44s %8s %8s %12s %10s %11s\n", "configuration", "wall ns", "CPU ns", "real-time x",
           "MuJoCo ns", "ours/MuJoCo");
    double aim_cpu = NAN, aim_wall = NAN;
    struct {
        const char *name;
        int mode, integrator, structural_noise, hertz;
    } runs[] = {
        {"joystick, digging (default: held coupling)", FS_SH_CMD_JOYSTICK, 0, 0, 0},
        {"autopilot, digging", FS_SH_CMD_AUTOPILOT, 0, 0, 0},
        {"joystick, + modes, noise, Hertz impacts", FS_SH_CMD_JOYSTICK, 0, 1, 1},
        {"joystick, full RK4 coupling", FS_SH_CMD_JOYSTICK, 1, 0, 0},
    };
    for (size_t k = 0; k < sizeof runs / sizeof runs[0]; k++) {
        if (only > 0 && k + 1 != (size_t)only)
            continue;
        static fs_shovel_params p;
        p = c->p;
        if (runs[k].integrator)
            p.integrator = FS_SH_INTEGRATOR_FULL;
        if (runs[k].structural_noise)
            p.structural = 1, p.noise = 1;
        if (runs[k].hertz)
            p.impact = FS_SH_IMPACT_HERTZ;
        char e2[256];
        if (fs_shovel_params_finalize(&p, e2, sizeof e2))
            return sh_fail(c, "%s", e2);
        fs_shovel_command cmd;
        fs_shovel_command_neutral(&p, &cmd);
        cmd.mode = (uint32_t)runs[k].mode;
        cmd.axis[1] = 0.6, cmd.axis[2] = 0.2; /* hoist up and crowd out through the pile */
        double cpu, ns = bench_model(&p, &s0, &cmd, dt, (long)steps, (int)repeats, &cpu);
        if (k == 0)
            aim_cpu = cpu, aim_wall = ns;
        if (isnan(mj))
            printf("%-44s %8.0f %8.0f %12.0f %10s %11s\n", runs[k].name, ns, cpu, dt * 1e9 / ns,
                   "-", "-");
        else
            printf("%-44s %8.0f %8.0f %12.0f %10.0f %11.2f\n", runs[k].name, ns, cpu, dt * 1e9 / ns,
                   mj, ns / mj);
    }
    /* The aim is the default configuration's complete step at 1 ms (docs/benchmarks.md), judged
     * on the thread's CPU time: wall time also counts the waits for a core on a loaded host. */
    if (!isnan(aim_cpu) && fabs(dt - 0.001) < 1e-12)
        printf("aim: a complete default shovel step in <= 0.4 us at dt = 1 ms; measured %.2f us "
               "CPU (%.2f us wall), best of %d runs: %s\n",
               aim_cpu / 1e3, aim_wall / 1e3, (int)repeats, aim_cpu <= 400 ? "met" : "NOT met");
    printf("ratio = shovel wall ns per step / MuJoCo wall ns per step (MuJoCo steps the rigid "
           "chain only: no drives, controllers or dig forces)\n");
    return 0;
}
