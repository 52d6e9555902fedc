/* latency.c — fieldsim-latency --dds: command-to-state latency over DDS.
 *
 * Sends N commands to one instance, one at a time, each with a fresh
 * sequence number, and for each measures the wall time from dds_write of the
 * command to the arrival of the first state sample whose cmd_seq echoes it
 * (the engine applies a command at the next step boundary and stamps every
 * state it publishes with the seq of the last command applied). The target
 * instance publishes every step, so the figure is: DDS command path + wait
 * for the step boundary (≤ dt) + one step + DDS state path. Commands are sent
 * at a random phase of the step clock (interval + U(0, dt)), so the wait for
 * the step boundary is sampled uniformly.
 * --load K creates K more instances (of both machines, 50 Hz publication) on
 * the same server for the duration of the run, to measure under load.
 *
 *   fieldsim-latency --dds [--domain N] [--server ID] [--instance ID]
 *       [--machine forwarder|shovel] [--count N] [--interval MS] [--load K]
 *       [--dt S]
 * Prints p50/p90/p99/max/mean in ms and the number of commands whose echo
 * never came (within 1 s).
 */
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "dds_client.h"

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double pct(const double *sorted, int n, double p)
{
    if (n <= 0)
        return NAN;
    int i = (int)ceil(p / 100.0 * n) - 1;
    return sorted[i < 0 ? 0 : (i >= n ? n - 1 : i)];
}

static void sleep_ms(double ms)
{
    struct timespec ts = {(time_t)(ms / 1000), (long)(fmod(ms, 1000.0) * 1e6)};
    nanosleep(&ts, NULL);
}

/* --ws (and N concurrent controllers on either transport) is
 * fieldsim-latency-ws (clients/latency_ws, H7): run it with the same
 * arguments minus --ws, from beside this binary in the build tree, else
 * from PATH. */
static int exec_latency_ws(int argc, char **argv, int ws_index)
{
    char **args = calloc((size_t)argc + 1, sizeof *args);
    if (!args)
        return 2;
    int n = 0;
    args[n++] = "fieldsim-latency-ws";
    for (int i = 1; i < argc; i++)
        if (i != ws_index)
            args[n++] = argv[i];
    args[n] = NULL;
    const char *slash = strrchr(argv[0], '/');
    if (slash) {
        char path[4096];
        snprintf(path, sizeof path, "%.*s/../latency_ws/fieldsim-latency-ws",
                 (int)(slash - argv[0]), argv[0]);
        execv(path, args);
    }
    execvp("fieldsim-latency-ws", args);
    fprintf(stderr, "fieldsim-latency: --ws runs fieldsim-latency-ws, not found: %s\n",
            strerror(errno));
    free(args);
    return 2;
}

int main(int argc, char **argv)
{
    for (int i = 1; i < argc; i++)
        if (strcmp(argv[i], "--ws") == 0)
            return exec_latency_ws(argc, argv, i);
    int domain = 0, count = 1000, load = 0, dds = 0;
    uint32_t server = 0;
    uint64_t instance = 0;
    double interval_ms = 5.0, dt = 0.001;
    const char *machine = "forwarder";
    for (int i = 1; i < argc; i++) {
        const char *k = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (strcmp(k, "--dds") == 0) {
            dds = 1;
            continue;
        }
        if (!v)
            goto usage;
        if (strcmp(k, "--domain") == 0)
            domain = atoi(v);
        else if (strcmp(k, "--server") == 0)
            server = (uint32_t)strtoul(v, NULL, 0);
        else if (strcmp(k, "--instance") == 0)
            instance = strtoull(v, NULL, 0);
        else if (strcmp(k, "--machine") == 0)
            machine = v;
        else if (strcmp(k, "--count") == 0)
            count = atoi(v);
        else if (strcmp(k, "--interval") == 0)
            interval_ms = atof(v);
        else if (strcmp(k, "--load") == 0)
            load = atoi(v);
        else if (strcmp(k, "--dt") == 0)
            dt = atof(v);
        else
            goto usage;
        i++;
    }
    if (!dds || count <= 0 || load < 0 || !fs_wire_find(machine))
        goto usage;

    char err[256];
    fs_dds_client *c = fs_dds_client_create(domain, NULL, true, err, sizeof err);
    if (!c) {
        fprintf(stderr, "fieldsim-latency: %s\n", err);
        return 3;
    }
    fs_dds_reply r;
    if (server == 0) {
        if (fs_dds_wait_servers(c, 1, 5.0) != 0) {
            fprintf(stderr, "fieldsim-latency: no server on domain %d\n", domain);
            return 3;
        }
        fieldsim_ServerInfo si[1];
        fs_dds_list_servers(c, si, 1);
        server = si[0].server_id;
    }
    uint64_t *loaded = calloc((size_t)load + 1, sizeof *loaded);
    int n_loaded = 0;
    for (int i = 0; i < load; i++) {
        const char *m = i % 2 ? "shovel" : "forwarder";
        if (fs_dds_create(c, server, m, NULL, 0.001, 1.0, 50.0, 5.0, &loaded[n_loaded], &r) == 0)
            n_loaded++;
        else
            fprintf(stderr, "fieldsim-latency: load instance %d: %s\n", i, r.reason);
    }
    int own = instance == 0;
    /* publish every step: publish_hz at the step rate */
    if (own &&
        fs_dds_create(c, server, machine, NULL, dt, 1.0, 1.0 / dt, 5.0, &instance, &r) != 0) {
        fprintf(stderr, "fieldsim-latency: create: %s\n", r.reason);
        return 3;
    }
    /* commands apply only from the lease holder */
    if (fs_dds_simple(c, fieldsim_OP_TAKE_CONTROL, instance, 5.0, &r) != 0) {
        fprintf(stderr, "fieldsim-latency: take control: %s\n", r.reason);
        return 3;
    }
    fs_wire_machine m = (fs_wire_machine)(fs_wire_find(machine) - fs_wire_machines);
    const fs_wire_types *t = &fs_wire_machines[m];
    union {
        fieldsim_ForwarderState f;
        fieldsim_ShovelState s;
    } st;
    union {
        fieldsim_ForwarderCommand f;
        fieldsim_ShovelCommand s;
    } cmd;
    memset(&cmd, 0, sizeof cmd);
    *fs_wire_command_instance(t, &cmd) = instance;
    if (fs_dds_wait_state(c, m, instance, 5.0, &st) != 0) {
        fprintf(stderr, "fieldsim-latency: no state from %" PRIu64 "\n", instance);
        return 3;
    }
    /* let discovery and the first samples settle */
    for (int i = 0; i < 200; i++)
        fs_dds_wait_state(c, m, instance, 0.1, &st);

    srand((unsigned)fs_dds_now_ns());
    double *lat = malloc((size_t)count * sizeof *lat);
    int n = 0, lost = 0;
    for (int i = 0; i < count; i++) {
        uint64_t seq = fs_dds_next_seq(c);
        fs_wire_command_hdr(t, &cmd)->seq = seq;
        int64_t t0 = fs_dds_now_ns();
        fs_dds_send_command(c, m, &cmd);
        int got = 0;
        while (!got) {
            if (fs_dds_wait_state(c, m, instance, 1.0, &st) != 0)
                break;
            got = fs_wire_state_hdr(t, &st)->cmd_seq >= seq;
        }
        if (got)
            lat[n++] = (double)(fs_dds_now_ns() - t0) * 1e-6;
        else
            lost++;
        /* A random fraction of a step on top of the interval: otherwise the
         * send time locks to a fixed phase of the step clock (the loop is
         * driven by the states) and the wait for the step boundary would be
         * the same every time instead of uniform over one step. */
        sleep_ms(interval_ms + 1000.0 * dt * ((double)rand() / RAND_MAX));
    }
    qsort(lat, (size_t)n, sizeof *lat, cmp_double);
    double mean = 0;
    for (int i = 0; i < n; i++)
        mean += lat[i] / n;
    printf("fieldsim-latency --dds: %s instance %" PRIu64 " (dt %.4g s, state every step), "
           "%d other instance(s) on server %" PRIu32 "\n",
           machine, instance, dt, n_loaded, server);
    printf("commands %d  echoed %d  lost %d\n", count, n, lost);
    printf("latency ms: p50 %.3f  p90 %.3f  p99 %.3f  max %.3f  mean %.3f\n", pct(lat, n, 50),
           pct(lat, n, 90), pct(lat, n, 99), n ? lat[n - 1] : NAN, mean);
    if (own)
        fs_dds_simple(c, fieldsim_OP_DESTROY, instance, 2.0, &r);
    for (int i = 0; i < n_loaded; i++)
        fs_dds_simple(c, fieldsim_OP_DESTROY, loaded[i], 2.0, &r);
    free(lat);
    free(loaded);
    fs_dds_client_destroy(c);
    return 0;
usage:
    fprintf(stderr, "usage: fieldsim-latency --dds [--domain N] [--server ID] [--instance ID] "
                    "[--machine forwarder|shovel] [--count N] [--interval MS] [--load K] [--dt S]\n"
                    "       fieldsim-latency --ws [options of fieldsim-latency-ws: WebSocket, "
                    "1..N concurrent controllers, CSV]\n");
    return 2;
}
