/* forwarder_demo.c — `fieldsim-model forwarder demo` (what `make run` runs
 * until fieldsimd exists): the thesis's 8-dof set-point run of Table 6.4
 * (swing 0 → 10°, boom 0 → −10°, stick 0 → −10°, pendulums hanging, base in
 * static equilibrium, RKN h = 0.01 s, 20 s), summarised for a human:
 * gains, settling, overshoot, final errors, peak torques and pressures, base
 * motion, and the cost of a step. Any other variant or mode works through
 * the common options. */
#include <math.h>
#include <string.h>
#include <time.h>

#include "forwarder/forwarder.h"
#include "forwarder/fw_kinematics.h"
#include "forwarder/valves.h"
#include "forwarder_verbs.h"

static const double DEG = M_PI / 180.0;

static void help(void)
{
    printf(
        "usage: fieldsim-model forwarder demo [options]\n"
        "  -T SECONDS   duration (default 20, Table 6.4)\n"
        "  --dt SECONDS step (default 0.01, Table 6.4)\n"
        "  --no-hydraulic  skip part two (hydraulic mode: boom valve open, light vs heavy tree)\n"
        "Runs the set-point scenario of Table 6.2/6.4 without joint limits (the thesis's\n"
        "own run starts outside the stick stroke, docs/models.md F11) and prints a summary.\n%s",
        fw_common_help);
}

static double now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e9 + ts.tv_nsec;
}

/* Part two: the hydraulic mode. From rest with the valves closed, open the
 * boom valve fully for 3 s, then close it again, once without and once with
 * a heavy tree: the heavy tree leaves less pressure for the valve, so the
 * boom rises more slowly; closing the valve stops it (the closed spool and the
 * check valves trap the oil). */
static void hydraulic_demo(const fs_fw_params *base)
{
    fs_fw_params p = *base;
    p.control = FS_FW_CTRL_HYDRAULIC;
    p.limits = 1;
    char err[200];
    if (fs_fw_params_finalize(&p, err, sizeof err)) {
        printf("  (hydraulic part skipped: %s)\n", err);
        return;
    }
    const double dt = 0.001, trees[2] = {0.0, 1500.0};
    printf("hydraulic mode (%s, 1 ms step, P_op %.0f bar, valve c %.2f): boom valve fully open "
           "for 3 s from rest, then closed for 1 s\n",
           fw_variant_name(p.variant), p.p_supply / FS_BAR, p.c_valve);
    for (int k = 0; k < 2; k++) {
        p.tree_mass = trees[k];
        fs_fw_state s;
        fs_fw_command cmd;
        fs_fw_obs o;
        fs_fw_state_init(&p, &s);
        fs_fw_command_neutral(&p, &cmd);
        fs_fw_observe(&p, &s, &o);
        double q_start = o.q[1], q_open = 0, x0 = o.piston[0], x_open = 0, pmax = 0;
        for (int i = 0; i < 4000; i++) {
            cmd.axis[1] = i < 3000 ? 1.0 : 0.0;
            fs_fw_step(&p, &s, &cmd, dt);
            fs_fw_observe(&p, &s, &o);
            pmax = fmax(pmax, fmax(o.p_a[1], o.p_b[1]));
            if (i == 2999)
                q_open = o.q[1], x_open = o.piston[0];
        }
        printf("  tree %4.0f kg: boom %+.2f -> %+.2f deg in 3 s (mean piston speed %.4f m/s), "
               "then %+.3f deg more after the valve closes, peak chamber %.0f bar%s\n",
               trees[k], q_start / DEG, q_open / DEG, (x_open - x0) / 3.0, (o.q[1] - q_open) / DEG,
               pmax / FS_BAR, s.fault ? "  (fault!)" : "");
    }
}

enum { OPT_NO_HYDRAULIC = FS_CLI_VERB_ID, OPT_DT };

static const struct option options[] = {
    {"no-hydraulic", no_argument, NULL, OPT_NO_HYDRAULIC},
    {"dt", required_argument, NULL, OPT_DT},
    {NULL, 0, NULL, 0},
};

int fw_verb_demo(fw_cli *c, int argc, char **argv)
{
    double T = 20.0, dt = 0.01;
    int hydraulic = 1;
    c->p.control = FS_FW_CTRL_SETPOINT;
    c->p.limits = 0;
    fs_cli_parser g;
    if (fw_begin(c, &g, argc, argv, "T:", options))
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
        case OPT_NO_HYDRAULIC:
            hydraulic = 0;
            break;
        case 'T':
            if (fw_number(c, "-T", g.arg, 0.01, 1e5, &T))
                return 2;
            break;
        case OPT_DT:
            if (fw_number(c, "--dt", g.arg, 1e-5, 0.05, &dt))
                return 2;
            break;
        default: /* FS_CLI_USAGE, printed */
            return 2;
        }
    }
    if (fw_finalize(c))
        return 2;
    const fs_fw_params *p = &c->p;
    fs_fw_state s;
    fs_fw_command cmd;
    fs_fw_obs o;
    fs_fw_state_init(p, &s);
    fs_fw_command_neutral(p, &cmd);
    fs_fw_observe(p, &s, &o);

    const char *jn[5] = {"swing", "boom", "stick", "pin", "head"};
    double q0[5], qd[3];
    for (int i = 0; i < 5; i++)
        q0[i] = o.q[i];
    for (int i = 0; i < 3; i++)
        qd[i] = o.setpoint[i];
    printf("FERIC forwarder demo: %s model, %s base, %s control, h = %g s, %g s\n",
           fw_variant_name(p->variant),
           p->compliant
               ? (p->base_mode == FS_FW_BASE_EXACT ? "exact compliant" : "faithful compliant")
               : "fixed",
           p->control == FS_FW_CTRL_SETPOINT ? "set-point PD + gravity feed-forward (thesis Sec. "
                                               "6.3, Eq. 6.17–6.25, docs/models.md F6)"
                                             : "other",
           dt, T);
    printf("  start  q = (%.2f, %.2f, %.2f", q0[0] / DEG, q0[1] / DEG, q0[2] / DEG);
    if (p->n_arm == 5)
        printf(", %.2f, %.2f", q0[3] / DEG, q0[4] / DEG);
    printf(") deg");
    if (p->compliant)
        printf("; base equilibrium z = %.4f m, roll %.3f, pitch %.3f deg", o.base[0],
               o.base[1] / DEG, o.base[2] / DEG);
    printf("\n  target q = (%.2f, %.2f, %.2f) deg\n", qd[0] / DEG, qd[1] / DEG, qd[2] / DEG);

    double lim_lo[3], lim_hi[3];
    long n_dp[3] = {0, 0, 0};
    fs_fw_joint_limits(p, lim_lo, lim_hi);
    long steps = lround(T / dt);
    double peak_tau[3] = {0}, t_peak[3] = {0}, peak_dp[3] = {0}, over[3] = {0};
    double settle[3] = {0}, lo45[2] = {INFINITY, INFINITY}, hi45[2] = {-INFINITY, -INFINITY};
    double zr[3][2] = {{INFINITY, -INFINITY}, {INFINITY, -INFINITY}, {INFINITY, -INFINITY}};
    double e0 = o.energy, cost = 0;
    for (long k = 0; k <= steps; k++) {
        double t = k * dt;
        fs_fw_observe(p, &s, &o);
        for (int i = 0; i < 3; i++) {
            if (fabs(o.tau[i]) > peak_tau[i])
                peak_tau[i] = fabs(o.tau[i]), t_peak[i] = t;
            /* Outside a stroke the linkage has no meaning (the thesis's run starts
             * at q3 = 0, beyond the stick cylinder): count pressures inside only. */
            if (o.q[i] >= lim_lo[i] && o.q[i] <= lim_hi[i])
                peak_dp[i] = fmax(peak_dp[i], fabs(o.dp[i])), n_dp[i]++;
            double step = qd[i] - q0[i], err = o.q[i] - qd[i];
            if (step != 0 && err * step > 0)
                over[i] = fmax(over[i], fabs(err));
            if (fabs(err) > 0.02 * fabs(step))
                settle[i] = t; /* last time outside the 2 % band */
        }
        for (int i = 0; i < 2 && p->n_arm == 5; i++)
            lo45[i] = fmin(lo45[i], o.q[3 + i]), hi45[i] = fmax(hi45[i], o.q[3 + i]);
        for (int i = 0; i < 3 && p->compliant; i++)
            zr[i][0] = fmin(zr[i][0], o.base[i]), zr[i][1] = fmax(zr[i][1], o.base[i]);
        if (k == steps || s.fault)
            break;
        double t0 = now_ns();
        fs_fw_step(p, &s, &cmd, dt);
        cost += now_ns() - t0;
    }
    if (s.fault) {
        fprintf(stderr, "fieldsim-model forwarder demo: the dynamics failed at t = %g s\n", s.t);
        return 1;
    }
    printf("  gains (Eq. 6.21-6.22, zeta = %.2g/%.2g/%.2g, nu = %.2g/%.2g/%.2g Hz):\n", p->zeta[0],
           p->zeta[1], p->zeta[2], p->nu[0], p->nu[1], p->nu[2]);
    for (int i = 0; i < 3; i++)
        printf("    %-5s kp = %9.0f N m/rad  kv = %9.0f N m s/rad  feed-forward %8.0f N m\n", jn[i],
               s.gains.kp[i], s.gains.kv[i], fabs(s.gains.tff[i]) < 0.5 ? 0.0 : s.gains.tff[i]);
    printf("  response over %g s:\n", T);
    for (int i = 0; i < 3; i++) {
        printf("    %-5s final %8.4f deg  error %+8.4f deg  2%% settling %5.2f s  overshoot "
               "%6.3f deg  peak |tau| %7.0f N m at %5.2f s  peak |dp| ",
               jn[i], o.q[i] / DEG, (qd[i] - o.q[i]) / DEG, settle[i], over[i] / DEG, peak_tau[i],
               t_peak[i]);
        if (n_dp[i])
            printf("%6.1f bar\n", peak_dp[i] / FS_BAR);
        else
            printf("n/a (never inside its stroke)\n");
    }
    if (p->n_arm == 5)
        printf("    pendulums: pin %.2f deg (range %.2f .. %.2f), head %.3f deg (range %.2f .. "
               "%.2f); pin at rest would hang at %.2f deg (Eq. 6.24/6.25)\n",
               o.q[3] / DEG, lo45[0] / DEG, hi45[0] / DEG, o.q[4] / DEG, lo45[1] / DEG,
               hi45[1] / DEG,
               -(90.0 + (o.q[1] + o.q[2]) / DEG - (p->compliant ? o.base[2] / DEG : 0)));
    if (p->compliant)
        printf("    base: z %.4f .. %.4f m, roll %.3f .. %.3f deg, pitch %.3f .. %.3f deg; final "
               "(%.4f m, %.3f, %.3f deg)\n",
               zr[0][0], zr[0][1], zr[1][0] / DEG, zr[1][1] / DEG, zr[2][0] / DEG, zr[2][1] / DEG,
               o.base[0], o.base[1] / DEG, o.base[2] / DEG);
    printf("    (peak |dp| counts only the samples inside each cylinder's stroke)\n");
    printf("    total energy %.1f J at start, %.1f J at the end (the controller and the "
           "friction do work)\n",
           e0, o.energy);
    double ns = cost / (double)(steps > 0 ? steps : 1);
    printf("  cost: %.1f us per step, %.0fx faster than real time (thesis SGI R4400: 8-dof "
           "11.87 ms, 5-dof 1.50 ms per step)\n",
           ns / 1e3, dt * 1e9 / ns);
    if (hydraulic)
        hydraulic_demo(p);
    return 0;
}
