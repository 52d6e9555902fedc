/* shovel_cycle.c — a lock-step DDS controller for the shovel's dig cycle.
 *
 * Creates (or attaches to) a shovel instance, turns lock-step on, takes the
 * control lease and then owns the instance's clock: it advances the
 * simulation --batch steps at a time with OP_STEP requests and looks at every
 * resulting state before asking for more (CARLA-style synchronous mode), so
 * the run is the same however slow or fast the controller and the network
 * are. The motion comes from the model's dig-cycle autopilot (command mode 3:
 * swing empty, approach, dig, exit, swing loaded, dump; docs/models.md S10); the
 * controller sequences it, chooses the digging condition, and measures the
 * cycle in sim time: per-phase durations, cycle time (from one "swing empty"
 * start to the next) and payload dumped. It exits 0 when --cycles complete
 * cycles were seen within --max-sim seconds of sim time.
 *
 *   fieldsim-shovel-cycle [--domain N] [--server ID] [--instance ID]
 *       [--cycles N] [--hard] [--batch STEPS] [--max-sim S]
 */
#include <getopt.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dds_client.h"
#include "fs_cli.h"

#define N_PHASES 6
static const char *const phase_names[N_PHASES] = {"swing empty", "approach",     "dig",
                                                  "exit",        "swing loaded", "dump"};

typedef struct args {
    int domain, cycles, hard;
    uint32_t server;
    uint64_t instance;
    unsigned batch;
    double max_sim;
} args;

/* Options by getopt_long, so "--opt=value" and "--opt value" both work; a
 * stray operand or an unknown option is a usage error. */
static int parse(int argc, char **argv, args *a)
{
    enum { O_HARD = 256, O_DOMAIN, O_SERVER, O_INSTANCE, O_CYCLES, O_BATCH, O_MAX_SIM };
    static const struct option opts[] = {{"hard", no_argument, NULL, O_HARD},
                                         {"domain", required_argument, NULL, O_DOMAIN},
                                         {"server", required_argument, NULL, O_SERVER},
                                         {"instance", required_argument, NULL, O_INSTANCE},
                                         {"cycles", required_argument, NULL, O_CYCLES},
                                         {"batch", required_argument, NULL, O_BATCH},
                                         {"max-sim", required_argument, NULL, O_MAX_SIM},
                                         {NULL, 0, NULL, 0}};
    *a = (args){0, 1, 0, 0, 0, 20, 400.0};
    int o;
    while ((o = getopt_long(argc, argv, "", opts, NULL)) != -1) {
        const char *v = optarg;
        switch (o) {
        case O_HARD:
            a->hard = 1;
            break;
        case O_DOMAIN:
            a->domain = atoi(v);
            break;
        case O_SERVER:
            a->server = (uint32_t)strtoul(v, NULL, 0);
            break;
        case O_INSTANCE:
            a->instance = strtoull(v, NULL, 0);
            break;
        case O_CYCLES:
            a->cycles = atoi(v);
            break;
        case O_BATCH:
            a->batch = (unsigned)atoi(v);
            break;
        case O_MAX_SIM:
            a->max_sim = atof(v);
            break;
        default:
            return -1;
        }
    }
    if (optind < argc)
        return -1;
    return a->cycles > 0 && a->batch > 0 && a->max_sim > 0 ? 0 : -1;
}

/* Ask for `steps` steps and wait for the state that ends the batch. */
static int advance(fs_dds_client *c, uint64_t inst, unsigned steps, uint64_t *step,
                   fieldsim_ShovelState *s)
{
    fieldsim_Request q;
    fs_dds_reply r;
    fs_dds_request_init(&q, fieldsim_OP_STEP, inst);
    q.steps = steps;
    if (fs_dds_request(c, &q, 5.0, &r) != 0 || r.status != fieldsim_STATUS_OK) {
        fprintf(stderr, "shovel-cycle: step: %s\n", r.reason);
        return -1;
    }
    const uint64_t want = *step + steps;
    do {
        if (fs_dds_wait_state(c, FS_WIRE_SHOVEL, inst, 5.0, s) != 0) {
            fprintf(stderr, "shovel-cycle: no state after step\n");
            return -1;
        }
    } while (s->hdr.step < want);
    *step = s->hdr.step;
    return 0;
}

static void usage(FILE *out)
{
    fprintf(out, "usage: fieldsim-shovel-cycle [--domain N] [--server ID] [--instance ID] "
                 "[--cycles N] [--hard] [--batch STEPS] [--max-sim S]\n"
                 "Exit status: 0 done, 1 the run fell short (goal, cycles) or a request was "
                 "refused, 2 usage, 3 no DDS participant or no instance.\n");
}

int main(int argc, char **argv)
{
    fs_cli_standard(argc, argv, "fieldsim-shovel-cycle", usage);
    args a;
    if (parse(argc, argv, &a)) {
        usage(stderr);
        return 2;
    }
    char err[256];
    fs_dds_client *c = fs_dds_client_create(a.domain, NULL, true, err, sizeof err);
    if (!c) {
        fprintf(stderr, "shovel-cycle: %s\n", err);
        return 3;
    }
    fs_dds_reply r;
    int own = a.instance == 0, status = 1;
    /* publish rarely on its own: the last step of every batch is published
     * anyway, and that is the sample this controller waits for */
    if (own &&
        fs_dds_create(c, a.server, "shovel", NULL, 0.001, 1.0, 1.0, 5.0, &a.instance, &r) != 0) {
        fprintf(stderr, "shovel-cycle: create: %s\n", r.reason);
        fs_dds_client_destroy(c);
        return 3;
    }
    if (fs_dds_simple(c, fieldsim_OP_TAKE_CONTROL, a.instance, 5.0, &r) != 0) {
        fprintf(stderr, "shovel-cycle: take control: %s\n", r.reason);
        goto out;
    }
    fieldsim_Request q;
    fs_dds_request_init(&q, fieldsim_OP_LOCKSTEP, a.instance);
    q.lockstep_on = true;
    q.lockstep_timeout = 2.0; /* a dead controller frees the instance after 2 s */
    q.lockstep_fallback = fieldsim_FALLBACK_PAUSE;
    if (fs_dds_request(c, &q, 5.0, &r) != 0 || r.status != fieldsim_STATUS_OK) {
        fprintf(stderr, "shovel-cycle: lock-step: %s\n", r.reason);
        goto out;
    }
    /* the autopilot command; sent once (commands are latest-wins) and
     * re-sent with each batch so a lost sample cannot matter */
    fieldsim_ShovelCommand cmd;
    memset(&cmd, 0, sizeof cmd);
    cmd.instance = a.instance;
    cmd.mode = 3;
    cmd.digging = a.hard ? 1 : 0;
    fieldsim_ShovelState s;
    memset(&s, 0, sizeof s);
    uint64_t step = 0;
    /* the current step: one step applies the command and reports it */
    cmd.hdr.seq = fs_dds_next_seq(c);
    fs_dds_send_command(c, FS_WIRE_SHOVEL, &cmd);
    if (advance(c, a.instance, 1, &step, &s))
        goto out;
    step = s.hdr.step;
    double phase_start = s.hdr.sim_time, cycle_start = -1, sum_cycle = 0;
    double phase_time[N_PHASES] = {0};
    int phase = (int)s.autopilot_phase, cycles = 0;
    double dumped = 0, payload_before = s.payload;
    printf("shovel-cycle: instance %" PRIu64 ", %s digging, lock-step batches of %u steps\n",
           a.instance, a.hard ? "hard" : "easy", a.batch);
    while (cycles < a.cycles && s.hdr.sim_time < a.max_sim) {
        cmd.hdr.seq = fs_dds_next_seq(c);
        fs_dds_send_command(c, FS_WIRE_SHOVEL, &cmd);
        if (advance(c, a.instance, a.batch, &step, &s))
            goto out;
        int now = (int)s.autopilot_phase;
        if (now == phase)
            continue;
        double t = s.hdr.sim_time;
        if (cycle_start >= 0 && phase >= 0 && phase < N_PHASES)
            phase_time[phase] += t - phase_start; /* only within complete cycles */
        if (phase == 5 && cycle_start >= 0)
            dumped += payload_before;
        if (now == 0) { /* a new cycle starts with "swing empty" */
            if (cycle_start >= 0) {
                cycles++;
                sum_cycle += t - cycle_start;
                printf("  cycle %d: %.2f s sim (payload dumped %.0f kg, hdi %.3g, cdi %.3g)\n",
                       cycles, t - cycle_start, payload_before, s.hdi, s.cdi);
            }
            cycle_start = t;
        }
        if (now == 5)
            payload_before = s.payload;
        phase = now;
        phase_start = t;
    }
    if (cycles >= a.cycles) {
        printf("shovel-cycle: mean cycle time %.2f s over %d cycle(s); per cycle:",
               sum_cycle / cycles, cycles);
        for (int k = 0; k < N_PHASES; k++)
            printf(" %s %.2f s%s", phase_names[k], phase_time[k] / cycles,
                   k + 1 < N_PHASES ? "," : "\n");
        printf("shovel-cycle: payload dumped %.0f kg\n", dumped);
        status = 0;
    } else
        printf("shovel-cycle: only %d complete cycle(s) within %.0f s sim\n", cycles, a.max_sim);
    fs_dds_request_init(&q, fieldsim_OP_LOCKSTEP, a.instance);
    q.lockstep_on = false;
    fs_dds_request(c, &q, 2.0, &r);
    fs_dds_simple(c, fieldsim_OP_RELEASE_CONTROL, a.instance, 2.0, &r);
out:
    if (own)
        fs_dds_simple(c, fieldsim_OP_DESTROY, a.instance, 2.0, &r);
    fs_dds_client_destroy(c);
    return status;
}
