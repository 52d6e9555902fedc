/* forwarder_track.c — a closed-loop DDS controller for the forwarder crane.
 *
 * Drives a forwarder instance in its set-point control mode ("control":
 * "setpoint", thesis Sec. 6.3, Eq. 6.17–6.25, docs/models.md F6: the model's PD + gravity
 * feed-forward follows the commanded joint set-point) along a quintic joint trajectory (thesis
 * Eq. 5.33–5.48, docs/models.md F5, Eq. 5.33–5.48: zero velocity and acceleration at both ends) for
 * swing, boom and stick, and closes an outer loop around it: the set-point sent is setpoint =
 * q_d(t) + k_i ∫ (q_d − q) dt so the steady-state error the PD leaves under gravity and base
 * coupling (case R7 (docs/models.md F7): 0.02–0.17° on the 8-dof model) is integrated away. Time is
 * the instance's sim time from the state samples, so the controller works at any real-time factor.
 * It reports the tracking error (RMS and max during the motion, final after settling) and exits 0
 * when the final error of every joint is below --goal degrees.
 *
 *   fieldsim-forwarder-track [--domain N] [--server ID] [--instance ID]
 *       [--tf S] [--settle S] [--rate R] [--goal DEG] [--ki 1/S]
 *       [--hold S] [--delta SWING,BOOM,STICK (rad)]
 * Without --instance it creates its own instance (and destroys it at the end).
 */
#include <getopt.h>
#include <inttypes.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catalog.h"
#include "dds_client.h"
#include "fs_cli.h"

#define R2D (180.0 / M_PI)

/* Integral action on boom and stick only: gravity leaves them a steady-state
 * offset (case R7 (docs/models.md F7): −0.10°, −0.17°), the swing has almost none (0.02°) and is
 * the slowest, lightly damped loop (R6: 6.2 s to settle), which an integrator
 * would only make oscillate. */
static const double KI_SCALE[3] = {0.0, 1.0, 1.0};

/* An instance of our own starts at rest at a pose inside the joint limits
 * and with the hanging head clear of the ground (boom 1.0 rad, stick
 * -1.9 rad), with the set-point on that pose and the pin and head hanging
 * at equilibrium. */
#define OWN_OVERRIDES                                                                              \
    "{\"control\": \"setpoint\", \"q0[1]\": 1.0, \"q0[2]\": -1.9, \"qd[0]\": 0, "                  \
    "\"qd[1]\": 1.0, \"qd[2]\": -1.9, \"q0_pin_hanging\": 1}"

/* Quintic with zero end velocity/acceleration: s(τ) = 10τ³ − 15τ⁴ + 6τ⁵. */
static double quintic(double q0, double qf, double t, double tf)
{
    if (t <= 0)
        return q0;
    if (t >= tf)
        return qf;
    double u = t / tf;
    return q0 + (qf - q0) * u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
}

typedef struct args {
    int domain;
    uint32_t server;
    uint64_t instance;
    double tf, settle, rate, goal_deg, ki, hold, gamma;
    double delta[3];
} args;

/* Options by getopt_long, so "--opt=value" and "--opt value" both work; a
 * stray operand or an unknown option is a usage error. */
static int parse(int argc, char **argv, args *a)
{
    enum {
        O_DOMAIN = 256,
        O_SERVER,
        O_INSTANCE,
        O_TF,
        O_SETTLE,
        O_RATE,
        O_GOAL,
        O_GAMMA,
        O_HOLD,
        O_KI,
        O_DELTA
    };
    static const struct option opts[] = {{"domain", required_argument, NULL, O_DOMAIN},
                                         {"server", required_argument, NULL, O_SERVER},
                                         {"instance", required_argument, NULL, O_INSTANCE},
                                         {"tf", required_argument, NULL, O_TF},
                                         {"settle", required_argument, NULL, O_SETTLE},
                                         {"rate", required_argument, NULL, O_RATE},
                                         {"goal", required_argument, NULL, O_GOAL},
                                         {"gamma", required_argument, NULL, O_GAMMA},
                                         {"hold", required_argument, NULL, O_HOLD},
                                         {"ki", required_argument, NULL, O_KI},
                                         {"delta", required_argument, NULL, O_DELTA},
                                         {NULL, 0, NULL, 0}};
    *a = (args){0, 0, 0, 12.0, 10.0, 1.0, 0.1, 0.5, 1.0, 100.0, {0.6, 0.25, -0.3}};
    int o;
    while ((o = getopt_long(argc, argv, "", opts, NULL)) != -1) {
        const char *v = optarg;
        switch (o) {
        case O_DOMAIN:
            a->domain = atoi(v);
            break;
        case O_SERVER:
            a->server = (uint32_t)strtoul(v, NULL, 0);
            break;
        case O_INSTANCE:
            a->instance = strtoull(v, NULL, 0);
            break;
        case O_TF:
            a->tf = atof(v);
            break;
        case O_SETTLE:
            a->settle = atof(v);
            break;
        case O_RATE:
            a->rate = atof(v);
            break;
        case O_GOAL:
            a->goal_deg = atof(v);
            break;
        case O_GAMMA:
            a->gamma = atof(v);
            break;
        case O_HOLD:
            a->hold = atof(v);
            break;
        case O_KI:
            a->ki = atof(v);
            break;
        case O_DELTA:
            if (sscanf(v, "%lf,%lf,%lf", &a->delta[0], &a->delta[1], &a->delta[2]) != 3)
                return -1;
            break;
        default:
            return -1;
        }
    }
    if (optind < argc)
        return -1;
    return a->tf > 0 && a->settle >= 0 && a->rate > 0 ? 0 : -1;
}

static void usage(FILE *out)
{
    fprintf(out, "usage: fieldsim-forwarder-track [--domain N] [--server ID] [--instance "
                 "ID] [--tf S] [--settle S] [--rate R] [--goal DEG] [--ki 1/S] [--hold S] "
                 "[--delta S,B,K]\n"
                 "Exit status: 0 done, 1 the run fell short (goal, cycles) or a request was "
                 "refused, 2 usage, 3 no DDS participant or no instance.\n");
}

/* The whole-struct command to start from: the hold the lease reply carries
 * (docs/dds.md, "Starting from the hold": the counters the instance last
 * acted on, its tree_mass, its held pose), or from an older server the hold
 * of the instance's initial state under its overrides. A command from zeros
 * would fire a reset the instance already used (counter 0) and drop a
 * tree_mass override. */
static int start_command(fs_dds_client *c, uint64_t instance, const fs_dds_reply *take,
                         fieldsim_ForwarderCommand *cmd)
{
    const fs_model *model = fs_catalog_find("forwarder");
    fs_wire_map map;
    char err[256];
    _Alignas(max_align_t) unsigned char start[512];
    memset(cmd, 0, sizeof *cmd);
    if (!model || model->command_size > sizeof start ||
        fs_wire_map_build(&map, model, &fs_wire_machines[FS_WIRE_FORWARDER], err, sizeof err)) {
        fprintf(stderr, "forwarder-track: this build's forwarder does not match its DDS types\n");
        return -1;
    }
    fs_dds_instance_entry e;
    if (!(take->start_count &&
          fs_wire_command_unflatten(model, take->start_command, take->start_count, start) == 0) &&
        (fs_dds_wait_instance(c, instance, true, 2.0, &e) != 0 ||
         fs_catalog_start_command(model, e.overrides, start, err, sizeof err) != 0)) {
        fprintf(stderr, "forwarder-track: no start command for %" PRIu64 "\n", instance);
        return -1;
    }
    fs_wire_command_to_wire(&map, start, cmd);
    return 0;
}

int main(int argc, char **argv)
{
    fs_cli_standard(argc, argv, "fieldsim-forwarder-track", usage);
    args a;
    if (parse(argc, argv, &a)) {
        usage(stderr);
        return 2;
    }
    char err[256];
    fs_dds_client *c = fs_dds_client_create(a.domain, NULL, true, err, sizeof err);
    if (!c) {
        fprintf(stderr, "forwarder-track: %s\n", err);
        return 3;
    }
    fs_dds_reply r;
    int own = a.instance == 0, status = 1;
    if (own && fs_dds_create(c, a.server, "forwarder", OWN_OVERRIDES, 0.001, a.rate, 200.0, 5.0,
                             &a.instance, &r) != 0) {
        fprintf(stderr, "forwarder-track: create: %s\n", r.reason);
        fs_dds_client_destroy(c);
        return 3;
    }
    if (fs_dds_simple(c, fieldsim_OP_TAKE_CONTROL, a.instance, 5.0, &r) != 0) {
        fprintf(stderr, "forwarder-track: take control: %s\n", r.reason);
        goto out;
    }
    fieldsim_ForwarderState s;
    if (fs_dds_wait_state(c, FS_WIRE_FORWARDER, a.instance, 5.0, &s) != 0) {
        fprintf(stderr, "forwarder-track: no state from %" PRIu64 "\n", a.instance);
        goto out;
    }
    if (s.control != 0)
        fprintf(stderr,
                "forwarder-track: warning: instance is not in set-point mode (control "
                "%u); set-points are ignored\n",
                s.control);
    /* Start from the set-point the instance holds now (inside its limits),
     * and let it settle there for --hold seconds before the motion. */
    double q0[3], qf[3], integ[3] = {0, 0, 0}, lead[3] = {0, 0, 0};
    for (int j = 0; j < 3; j++) {
        q0[j] = s.setpoint[j];
        qf[j] = q0[j] + a.delta[j];
    }
    const double t0 = s.hdr.sim_time + a.hold;
    double sum_sq[3] = {0}, max_e[3] = {0}, last_t = t0, final_e[3] = {0};
    long n_motion = 0;
    fieldsim_ForwarderCommand cmd;
    if (start_command(c, a.instance, &r, &cmd) != 0)
        goto out;
    cmd.instance = a.instance;
    printf("forwarder-track: instance %" PRIu64 ", quintic over %.1f s (sim), delta = (%.3f, "
           "%.3f, %.3f) rad, k_i = %.2f 1/s\n",
           a.instance, a.tf, a.delta[0], a.delta[1], a.delta[2], a.ki);
    for (;;) {
        double t = s.hdr.sim_time - t0, dt = t < 0 ? 0 : s.hdr.sim_time - last_t;
        last_t = s.hdr.sim_time;
        for (int j = 0; j < 3; j++) {
            double qd = quintic(q0[j], qf[j], t, a.tf);
            double vd =
                (quintic(q0[j], qf[j], t + 1e-3, a.tf) - quintic(q0[j], qf[j], t - 1e-3, a.tf)) /
                2e-3;
            double e = qd - s.q[j];
            /* During the motion a PD follower lags by about T·q̇_d: learn T
             * online (gradient rule, dT/dt = γ e q̇_d) and lead by it. After
             * the motion, integrate the remaining steady-state offset. */
            lead[j] += a.gamma * e * vd * dt;
            if (lead[j] < 0)
                lead[j] = 0;
            if (lead[j] > 5.0)
                lead[j] = 5.0;
            if (t > a.tf)
                integ[j] += e * dt;
            cmd.setpoint[j] = qd + lead[j] * vd + a.ki * KI_SCALE[j] * integ[j];
            if (t >= 0 && t <= a.tf) {
                sum_sq[j] += e * e;
                if (fabs(e) > max_e[j])
                    max_e[j] = fabs(e);
            }
            if (t > a.tf + a.settle - 1.0 && fabs(e) > fabs(final_e[j]))
                final_e[j] = e; /* worst error over the last second */
        }
        if (t >= 0 && t <= a.tf)
            n_motion++;
        if (t >= a.tf + a.settle)
            break;
        cmd.hdr.seq = fs_dds_next_seq(c);
        fs_dds_send_command(c, FS_WIRE_FORWARDER, &cmd);
        if (fs_dds_wait_state(c, FS_WIRE_FORWARDER, a.instance, 2.0, &s) != 0) {
            fprintf(stderr, "forwarder-track: state stopped arriving\n");
            goto out;
        }
    }
    static const char *const names[] = {"swing", "boom", "stick"};
    int ok = 1;
    for (int j = 0; j < 3; j++) {
        double rms = n_motion ? sqrt(sum_sq[j] / (double)n_motion) : 0;
        int good = fabs(final_e[j]) * R2D < a.goal_deg;
        ok &= good;
        printf("  %-5s  rms %.4f deg  max %.4f deg  final (worst of last 1 s) %.5f deg  %s\n",
               names[j], rms * R2D, max_e[j] * R2D, final_e[j] * R2D, good ? "ok" : "NOT REACHED");
    }
    printf("forwarder-track: goal |final error| < %.3f deg: %s\n", a.goal_deg,
           ok ? "reached" : "not reached");
    status = ok ? 0 : 1;
    fs_dds_simple(c, fieldsim_OP_RELEASE_CONTROL, a.instance, 2.0, &r);
out:
    if (own)
        fs_dds_simple(c, fieldsim_OP_DESTROY, a.instance, 2.0, &r);
    fs_dds_client_destroy(c);
    return status;
}
