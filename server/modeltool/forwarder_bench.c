/* forwarder_bench.c — `fieldsim-model forwarder bench`: the cost of one
 * model step per variant and mode (best of N timed runs of many steps), side
 * by side with MuJoCo stepping the exported URDF of the same rigid chain with
 * RK4 at the same step, and the sizes of the model's structs. A benchmark,
 * not a test: it asserts nothing. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "forwarder/forwarder.h"
#include "forwarder_export.h"
#include "forwarder_verbs.h"
#include "mujoco_bench.h"

static void help(void)
{
    printf("usage: fieldsim-model forwarder bench [options]\n"
           "  --only 3dof|5dof|6dof|8dof   one variant (default all four, plus the 8-dof\n"
           "                               joystick and hydraulic modes)\n"
           "  --dt SECONDS    step (default 0.001)\n"
           "  --steps N       steps per timed run (default 20000)\n"
           "  --repeats N     timed runs, best kept (default 5)\n"
           "  --no-mujoco     skip the MuJoCo comparison\n%s",
           fw_common_help);
}

static double now_ns(void)
{
    struct timespec ts;
    /* CPU time of this thread: on a shared machine the time it is descheduled
     * would otherwise dominate the figures. */
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e9 + ts.tv_nsec;
}

/* Best ns per fs_fw_step over `repeats` runs from the same initial state. */
static double bench_model(const fs_fw_params *p, double dt, long steps, int repeats, int *fault)
{
    fs_fw_state s0, s;
    fs_fw_command cmd;
    fs_fw_state_init(p, &s0);
    fs_fw_command_neutral(p, &cmd);
    if (p->control == FS_FW_CTRL_JOYSTICK || p->control == FS_FW_CTRL_HYDRAULIC)
        cmd.axis[0] = 0.3, cmd.axis[1] = 0.5, cmd.axis[2] = -0.4; /* something moving */
    double best = 1e300;
    *fault = 0;
    for (int r = 0; r < repeats; r++) {
        memcpy(&s, &s0, sizeof s);
        double t0 = now_ns();
        for (long k = 0; k < steps; k++)
            fs_fw_step(p, &s, &cmd, dt);
        double ns = (now_ns() - t0) / (double)steps;
        best = fmin(best, ns);
        *fault |= s.fault;
    }
    return best;
}

/* MuJoCo on the same rigid chain (URDF export), RK4, the same step, from the
 * model's initial state. */
static double bench_mujoco(const fs_fw_params *p, double dt, long steps, int repeats, char *err,
                           size_t errlen)
{
    fs_fw_params q = *p;
    q.limits = 0; /* continuous joints: no constraint rows, as in the model */
    double load = p->n_arm == 3 ? p->tip_load + p->tree_mass : p->tree_mass;
    char *urdf = p->compliant ? fs_fw_urdf_string_moving_base(&q, p->n_arm, load, 1e-9)
                              : fs_fw_urdf_string(&q, p->n_arm, load, 1e-9);
    if (!urdf) {
        snprintf(err, errlen, "URDF export failed");
        return NAN;
    }
    fs_mj *mj = fs_mj_load_urdf(urdf, err, errlen);
    free(urdf);
    if (!mj)
        return NAN;
    /* The same scenario as the model's set-point run, with MuJoCo's own
     * passive joint springs standing in for the tires and for thesis Sec. 6.3, Eq. 6.17–6.25,
     * docs/models.md F6 law: τ = G(q_d) + K_p (q_d − q) − K_v q̇ with K from Eq. 6.21–6.22 on
     * MuJoCo's M(q_d); the pendulum friction as joint damping. */
    fs_fw_state s;
    fs_fw_state_init(p, &s);
    const int n = p->n, nb = p->nb;
    double qj[FS_FW_NMAX], qn[FS_FW_NMAX], tau[FS_FW_NMAX] = {0}, h[FS_FW_NMAX];
    double mass[FS_FW_NMAX * FS_FW_NMAX];
    for (int i = 0; i < n; i++)
        qj[i] = s.q[i];
    if (p->compliant) {
        qj[1] = s.q[2], qj[2] = s.q[1]; /* MuJoCo order: z, pitch, roll */
        fs_mj_set_joint_spring(mj, 0, p->k_z, p->b_z, 0.0);
        fs_mj_set_joint_spring(mj, 1, p->k_pitch, p->b_pitch, 0.0);
        fs_mj_set_joint_spring(mj, 2, p->k_roll, p->b_roll, 0.0);
    }
    for (int i = 0; i < n; i++)
        qn[i] = qj[i];
    for (int i = 0; i < 3; i++)
        qn[nb + i] = s.qs[i];
    fs_mj_dynamics(mj, qn, NULL, mass, h);
    for (int i = 0; i < 3; i++) {
        double w = 2.0 * M_PI * p->nu[i], mii = mass[(nb + i) * n + nb + i];
        tau[nb + i] = h[nb + i];
        fs_mj_set_joint_spring(mj, nb + i, w * w * mii, 2.0 * p->zeta[i] * w * mii, s.qs[i]);
    }
    for (int i = 3; i < p->n_arm; i++)
        fs_mj_set_joint_spring(mj, nb + i, 0.0, p->bj[i], 0.0);
    fs_mj_use_rk4(mj, dt);
    double ns = fs_mj_bench_clock(mj, qj, NULL, tau, steps, repeats, CLOCK_THREAD_CPUTIME_ID);
    fs_mj_free(mj);
    return ns;
}

enum { OPT_NO_MUJOCO = FS_CLI_VERB_ID, OPT_ONLY, OPT_DT, OPT_STEPS, OPT_REPEATS };

static const struct option options[] = {
    {"no-mujoco", no_argument, NULL, OPT_NO_MUJOCO},
    {"only", required_argument, NULL, OPT_ONLY},
    {"dt", required_argument, NULL, OPT_DT},
    {"steps", required_argument, NULL, OPT_STEPS},
    {"repeats", required_argument, NULL, OPT_REPEATS},
    {NULL, 0, NULL, 0},
};

int fw_verb_bench(fw_cli *c, int argc, char **argv)
{
    const char *only = NULL;
    double dt = 0.001, steps = 20000, repeats = 5;
    int mujoco = 1;
    fs_cli_parser g;
    if (fw_begin(c, &g, argc, argv, NULL, options))
        return 2;
    for (int id; (id = fs_cli_next(&g)) != FS_CLI_END;) {
        int r = fw_common_option(c, id, g.arg);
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
        case OPT_ONLY:
            only = g.arg;
            break;
        case OPT_DT:
            if (fw_number(c, "--dt", g.arg, 1e-6, 0.1, &dt))
                return 2;
            break;
        case OPT_STEPS:
            if (fw_number(c, "--steps", g.arg, 1, 1e9, &steps))
                return 2;
            break;
        case OPT_REPEATS:
            if (fw_number(c, "--repeats", g.arg, 1, 1000, &repeats))
                return 2;
            break;
        default: /* FS_CLI_USAGE, printed */
            return 2;
        }
    }
    struct {
        fs_fw_variant variant;
        fs_fw_control control;
        fs_fw_integrator integrator;
    } runs[15] = {{FS_FW_3DOF, FS_FW_CTRL_SETPOINT, FS_FW_INTEGRATOR_FULL},
                  {FS_FW_5DOF, FS_FW_CTRL_SETPOINT, FS_FW_INTEGRATOR_FULL},
                  {FS_FW_6DOF, FS_FW_CTRL_SETPOINT, FS_FW_INTEGRATOR_FULL},
                  {FS_FW_8DOF, FS_FW_CTRL_SETPOINT, FS_FW_INTEGRATOR_FULL},
                  {FS_FW_8DOF, FS_FW_CTRL_JOYSTICK, FS_FW_INTEGRATOR_FULL},
                  {FS_FW_8DOF, FS_FW_CTRL_HYDRAULIC, FS_FW_INTEGRATOR_FULL},
                  {FS_FW_8DOF, FS_FW_CTRL_SETPOINT, FS_FW_INTEGRATOR_HELD},
                  {FS_FW_8DOF, FS_FW_CTRL_JOYSTICK, FS_FW_INTEGRATOR_HELD},
                  {FS_FW_8DOF, FS_FW_CTRL_HYDRAULIC, FS_FW_INTEGRATOR_HELD},
                  {FS_FW_8DOF, FS_FW_CTRL_SETPOINT, FS_FW_INTEGRATOR_MIDSTEP},
                  {FS_FW_8DOF, FS_FW_CTRL_JOYSTICK, FS_FW_INTEGRATOR_MIDSTEP},
                  {FS_FW_8DOF, FS_FW_CTRL_HYDRAULIC, FS_FW_INTEGRATOR_MIDSTEP},
                  {FS_FW_8DOF, FS_FW_CTRL_SETPOINT, FS_FW_INTEGRATOR_LINEAR},
                  {FS_FW_8DOF, FS_FW_CTRL_JOYSTICK, FS_FW_INTEGRATOR_LINEAR},
                  {FS_FW_8DOF, FS_FW_CTRL_HYDRAULIC, FS_FW_INTEGRATOR_LINEAR}};
    int n_runs = (int)(sizeof runs / sizeof runs[0]);
    if (only) {
        fs_fw_params tmp = c->p;
        char err[200];
        if (fs_fw_params_set(&tmp, "variant", 0, only, err, sizeof err))
            return fw_fail(c, "--only %s: expected 3dof, 5dof, 6dof or 8dof", only);
        runs[0].variant = tmp.variant;
        runs[0].control = c->p.control;
        runs[0].integrator = c->p.integrator;
        n_runs = 1;
    }
    if (fw_finalize(c))
        return 2;
    printf("forwarder model step cost (thread CPU time): dt = %g s, %ld steps per run, best of "
           "%d runs\n",
           dt, (long)steps, (int)repeats);
    printf("sizeof: state %zu B (limit 4096), params %zu B, command %zu B, observation %zu B\n",
           sizeof(fs_fw_state), sizeof(fs_fw_params), sizeof(fs_fw_command), sizeof(fs_fw_obs));
    if (mujoco)
        printf("MuJoCo %s: the exported URDF of the same rigid chain (6/8-dof: base joints "
               "with the tire springs), RK4, same dt\n",
               fs_mj_version());
    printf("%-8s %-10s %-10s %-10s %12s %14s %12s %8s\n", "variant", "control", "base",
           "integrator", "ns/step", "real-time x", "MuJoCo ns", "ratio");
    static const char *const ctrl[] = {"setpoint", "joystick", "hydraulic", "torque"};
    static const char *const integ[] = {"full", "held", "midstep", "linear"};
    fs_fw_params defaults;
    fs_fw_params_default(&defaults);
    double aim_ns = NAN;
    for (int k = 0; k < n_runs; k++) {
        fs_fw_params p = c->p;
        p.variant = runs[k].variant;
        p.control = runs[k].control;
        p.integrator = runs[k].integrator;
        p.limits = 0; /* the thesis set-point starts outside the stick stroke */
        char err[1200];
        if (fs_fw_params_finalize(&p, err, sizeof err))
            return fw_fail(c, "%s", err);
        int fault;
        double ns = bench_model(&p, dt, (long)steps, (int)repeats, &fault);
        double mj = NAN;
        if (mujoco) {
            mj = bench_mujoco(&p, dt, (long)steps, (int)repeats, err, sizeof err);
            if (isnan(mj))
                fprintf(stderr, "bench: MuJoCo comparison skipped: %s\n", err);
        }
        if (p.variant == FS_FW_8DOF && p.control == FS_FW_CTRL_HYDRAULIC &&
            p.integrator == defaults.integrator)
            aim_ns = ns;
        printf("%-8s %-10s %-10s %-10s %12.0f %14.0f %12.0f %8.2f%s\n", fw_variant_name(p.variant),
               ctrl[p.control],
               p.compliant ? (p.base_mode == FS_FW_BASE_EXACT ? "exact" : "faithful") : "fixed",
               integ[p.integrator], ns, dt * 1e9 / ns, mj, ns / mj, fault ? "  (fault!)" : "");
    }
    if (!isnan(aim_ns) && fabs(dt - 0.001) < 1e-12)
        printf("aim: a complete 8-dof hydraulic step (default integrator, %s) in <= 1.0 us "
               "at dt = 1 ms; measured %.2f us: %s\n",
               integ[defaults.integrator], aim_ns / 1e3, aim_ns <= 1000 ? "met" : "NOT met");
    printf("ratio = our ns per step / MuJoCo ns per step. MuJoCo steps the rigid chain with\n"
           "its passive joint springs as tires and as the set-point PD law (gravity\n"
           "feed-forward as a constant applied force); it has no hydraulics: for the\n"
           "joystick and hydraulic rows it runs the same set-point scenario.\n"
           "integrator (docs/models.md F8): full = M, its factor and the bias V + G at\n"
           "every RK stage; held = M once per step at the mid-step pose; midstep = M and\n"
           "V + G once per step at the mid-step state (contacts, controller, cylinders\n"
           "and pressures at every stage); linear = midstep with the wheel contacts\n"
           "linearised about the mid-step pose (their force laws at every stage).\n");
    return 0;
}
