/* ctl.c — fieldsim-ctl: the command line over the fieldsim DDS API.
 *
 *   fieldsim-ctl [--domain N] [--timeout S] COMMAND [ARGS]
 *     servers                         list the servers of the domain
 *     list                            list the instances of every server
 *     create MACHINE [--server ID] [--overrides JSON] [--dt S] [--rate R] [--publish HZ]
 *     destroy|pause|resume|reset|take|release INSTANCE
 *     step INSTANCE N                 advance N steps (paused or lock-step)
 *     rate INSTANCE R                 real-time factor (0 = as fast as possible)
 *     publish INSTANCE HZ             state publication rate
 *     lockstep INSTANCE on|off [--lock-timeout S] [--fallback run|pause]
 *     ping [SERVER]                   request round trip to a server
 *     watch INSTANCE [--count N] [--format text|jsonl|csv]
 *                                     print the instance's state as it arrives
 *                                     (jsonl / csv: every field; ctl_format.c)
 *     record start|stop INSTANCE [--name F.mcap] [--state-hz HZ]
 *                                     its server records it (over DDS,
 *                                     ctl_record.c; with --gateway/--token
 *                                     through a gateway)
 *     replay NAME.mcap, replay-seek INSTANCE STEP
 *                                     through a gateway (ctl_gateway.c)
 *     exercise start FILE [--station NAME] [--wait], exercise stop INSTANCE,
 *     exercise list                   live exercises, through a gateway
 * Exit status: 0 ok, 1 the server refused (reason printed), 2 usage, 3 no reply.
 */
#include <errno.h>
#include <getopt.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "ctl_format.h"
#include "ctl_gateway.h"
#include "ctl_record.h"
#include "fs_cli.h"
#include "dds_client.h"

static void usage(FILE *out)
{
    fprintf(out, "usage: fieldsim-ctl [--domain N] [--timeout S] COMMAND [ARGS]\n"
                 "  servers | list\n"
                 "  create MACHINE [--server ID] [--overrides JSON] [--dt S] [--rate R] "
                 "[--publish HZ]\n"
                 "  destroy|pause|resume|reset|take|release INSTANCE\n"
                 "  step INSTANCE N | rate INSTANCE R | publish INSTANCE HZ\n"
                 "  lockstep INSTANCE on|off [--lock-timeout S] [--fallback run|pause]\n"
                 "  ping [SERVER] | watch INSTANCE [--count N] [--all] [--format text|jsonl|csv]\n"
                 "  record start|stop INSTANCE [--name F.mcap] [--state-hz HZ] | "
                 "replay NAME.mcap [--rtf R]\n"
                 "  | replay-seek INSTANCE STEP\n"
                 "  exercise start FILE [--station NAME] [--wait] | exercise stop INSTANCE | "
                 "exercise list\n"
                 "  (record: over DDS, or through a gateway with --gateway/--token;\n"
                 "   replay ... exercise: through a gateway: [--gateway HOST:PORT] [--token T])\n");
}

static int parse_u64(const char *s, uint64_t *out)
{
    char *end;
    errno = 0;
    unsigned long long v = strtoull(s, &end, 0);
    if (errno || !*s || *end)
        return -1;
    *out = v;
    return 0;
}

static int parse_num(const char *s, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (errno || !*s || *end)
        return -1;
    *out = v;
    return 0;
}

static int report(int rc, const fs_dds_reply *r, const char *what)
{
    if (rc != 0 && r->status == fieldsim_STATUS_OK) {
        fprintf(stderr, "fieldsim-ctl: %s: %s\n", what, r->reason);
        return 3;
    }
    if (r->status != fieldsim_STATUS_OK) {
        fprintf(stderr, "fieldsim-ctl: %s: %s: %s\n", what, fs_dds_status_name(r->status),
                r->reason);
        return 1;
    }
    return 0;
}

static int cmd_servers(fs_dds_client *c, double timeout)
{
    fs_dds_wait_servers(c, 1, timeout);
    fieldsim_ServerInfo s[256];
    int n = fs_dds_list_servers(c, s, 256);
    printf("%-10s %-16s %7s %7s %9s %6s %10s %8s %9s\n", "server", "host", "pid", "workers",
           "instances", "load", "late", "slips", "uptime_s");
    for (int i = 0; i < n && i < 256; i++)
        printf("%-10" PRIu32 " %-16s %7" PRIu32 " %7" PRIu32 " %9" PRIu32 " %6.3f %10" PRIu64
               " %8" PRIu64 " %9.1f\n",
               s[i].server_id, s[i].host, s[i].pid, s[i].workers, s[i].instances, s[i].load,
               s[i].late_steps, s[i].slips, s[i].uptime);
    return n > 0 ? 0 : 3;
}

static int cmd_list(fs_dds_client *c, double timeout)
{
    fs_dds_wait_servers(c, 1, timeout);
    /* InstanceInfo arrives right after ServerInfo; give it a moment */
    fs_dds_instance_entry *e = malloc(4096 * sizeof *e);
    if (!e)
        return 3;
    int n = 0, prev = -1;
    for (int tries = 0; tries < 10 && n != prev; tries++) {
        prev = n;
        struct timespec ts = {0, 50000000};
        nanosleep(&ts, NULL);
        n = fs_dds_list_instances(c, e, 4096);
    }
    printf("%-20s %-10s %-9s %8s %6s %8s %-8s %-8s %12s %10s %s\n", "instance", "server", "machine",
           "dt", "rate", "pub_hz", "mode", "lockstep", "sim_time_s", "late", "controller");
    for (int i = 0; i < n && i < 4096; i++) {
        const fieldsim_InstanceInfo *ii = &e[i].info;
        printf("%-20" PRIu64 " %-10" PRIu32 " %-9s %8.4g %6.3g %8.4g %-8s %-8s %12.3f %10" PRIu64
               " %s\n",
               ii->instance, ii->server_id, ii->machine, ii->dt, ii->rate, ii->publish_hz,
               ii->paused ? "paused" : "running", ii->lockstep ? "on" : "off", ii->sim_time,
               ii->late_steps, ii->controller[0] ? ii->controller : "-");
    }
    free(e);
    return 0;
}

/* Print the header and every machine field of a state sample, one line. */
static void print_state(fs_wire_machine m, void *sample, int all)
{
    const fs_wire_types *t = &fs_wire_machines[m];
    const fieldsim_StateHeader *h = fs_wire_state_hdr(t, sample);
    printf("step %" PRIu64 " t %.4f cmd_seq %" PRIu64 " flags %s%s%s", h->step, h->sim_time,
           h->cmd_seq, h->flags & fieldsim_FLAG_PAUSED ? "P" : "-",
           h->flags & fieldsim_FLAG_LOCKSTEP ? "L" : "-",
           h->flags & fieldsim_FLAG_CONTROLLED ? "C" : "-");
    unsigned shown = all ? t->n_state_fields : (t->n_state_fields < 3 ? t->n_state_fields : 3);
    for (unsigned i = 0; i < shown; i++) {
        const fs_field *f = &t->state_fields[i];
        printf(" %s", f->name);
        for (unsigned k = 0; k < f->count && k < 8; k++) {
            const char *p = (const char *)sample + f->offset;
            if (f->type == FS_FIELD_F64)
                printf("%s%.5g", k ? "," : "=", ((const double *)p)[k]);
            else
                printf("%s%" PRIu32, k ? "," : "=", ((const uint32_t *)p)[k]);
        }
    }
    printf("\n");
    fflush(stdout);
}

static int cmd_watch(fs_dds_client *c, uint64_t inst, long count, int all, int format,
                     double timeout)
{
    fs_dds_instance_entry e;
    if (fs_dds_wait_instance(c, inst, true, timeout, &e) != 0) {
        fprintf(stderr, "fieldsim-ctl: watch: instance %" PRIu64 " is not in the directory\n",
                inst);
        return 1;
    }
    const fs_wire_types *t = fs_wire_find(e.info.machine);
    if (!t) {
        fprintf(stderr, "fieldsim-ctl: watch: unknown machine \"%s\"\n", e.info.machine);
        return 1;
    }
    fs_wire_machine m = (fs_wire_machine)(t - fs_wire_machines);
    union {
        fieldsim_ForwarderState f;
        fieldsim_ShovelState s;
    } st;
    for (long i = 0; count <= 0 || i < count; i++) {
        if (fs_dds_wait_state(c, m, inst, timeout, &st) != 0) {
            fprintf(stderr, "fieldsim-ctl: watch: no state within %.1f s\n", timeout);
            return 3;
        }
        if (format == CTL_FORMAT_JSONL) {
            ctl_print_jsonl(t, &st);
        } else if (format == CTL_FORMAT_CSV) {
            if (i == 0)
                ctl_print_csv_header(t);
            ctl_print_csv(t, &st);
        } else {
            print_state(m, &st, all);
        }
    }
    return 0;
}

int main(int argc, char **argv)
{
    fs_cli_standard(argc, argv, "fieldsim-ctl", usage);
    int domain = 0;
    double timeout = 3.0;
    const char *env = getenv("FIELDSIM_DOMAIN");
    if (env)
        domain = atoi(env);
    /* getopt_long ("--opt=value" and "--opt value"); "+": the options before
     * COMMAND are ours, the command's own are parsed below. */
    enum { O_DOMAIN = 256, O_TIMEOUT };
    static const struct option global[] = {{"domain", required_argument, NULL, O_DOMAIN},
                                           {"timeout", required_argument, NULL, O_TIMEOUT},
                                           {NULL, 0, NULL, 0}};
    int o;
    while ((o = getopt_long(argc, argv, "+", global, NULL)) != -1) {
        double v;
        if (o == O_DOMAIN && parse_num(optarg, &v) == 0)
            domain = (int)v;
        else if (!(o == O_TIMEOUT && parse_num(optarg, &timeout) == 0)) {
            usage(stderr);
            return 2;
        }
    }
    int i = optind;
    if (i >= argc) {
        usage(stderr);
        return 2;
    }
    /* The command's options may follow its operands (create MACHINE
     * --server ID): permuting getopt_long over the command's own argv (its
     * argv[0] is the command), which leaves the operands at the end. */
    int sub_argc = argc - i;
    char **sub_argv = argv + i;
    const char *cmd = argv[i++];
    /* Recording goes over DDS (its server records it), or through a
     * gateway when the command names one; replay and exercises have no DDS
     * request yet: through a gateway. */
    if (!strcmp(cmd, "record") && !ctl_record_wants_gateway(sub_argc, sub_argv))
        return ctl_record_dds(domain, timeout, sub_argc, sub_argv);
    if (!strcmp(cmd, "record") || !strcmp(cmd, "replay") || !strcmp(cmd, "replay-seek") ||
        !strcmp(cmd, "exercise"))
        return ctl_gateway(sub_argc, sub_argv, timeout);
    char err[256];
    int want_state = strcmp(cmd, "watch") == 0;
    fs_dds_client *c = fs_dds_client_create(domain, NULL, want_state, err, sizeof err);
    if (!c) {
        fprintf(stderr, "fieldsim-ctl: %s\n", err);
        return 3;
    }
    int rc = 2;
    fs_dds_reply r;
    uint64_t inst = 0;
    static const struct {
        const char *name;
        fieldsim_Op op;
    } simple[] = {{"destroy", fieldsim_OP_DESTROY},   {"pause", fieldsim_OP_PAUSE},
                  {"resume", fieldsim_OP_RESUME},     {"reset", fieldsim_OP_RESET},
                  {"take", fieldsim_OP_TAKE_CONTROL}, {"release", fieldsim_OP_RELEASE_CONTROL}};

    if (strcmp(cmd, "servers") == 0) {
        rc = cmd_servers(c, timeout);
        goto done;
    }
    if (strcmp(cmd, "list") == 0) {
        rc = cmd_list(c, timeout);
        goto done;
    }
    if (strcmp(cmd, "create") == 0) {
        enum { O_OVERRIDES = 256, O_SERVER, O_DT, O_RATE, O_PUBLISH };
        static const struct option copts[] = {{"overrides", required_argument, NULL, O_OVERRIDES},
                                              {"server", required_argument, NULL, O_SERVER},
                                              {"dt", required_argument, NULL, O_DT},
                                              {"rate", required_argument, NULL, O_RATE},
                                              {"publish", required_argument, NULL, O_PUBLISH},
                                              {NULL, 0, NULL, 0}};
        const char *overrides = NULL;
        double dt = 0, rate = -1, pub = 0, server = 0;
        optind = 0; /* glibc: start a fresh scan */
        while ((o = getopt_long(sub_argc, sub_argv, "", copts, NULL)) != -1) {
            if (o == O_OVERRIDES)
                overrides = optarg;
            else if ((o == O_SERVER && parse_num(optarg, &server) == 0) ||
                     (o == O_DT && parse_num(optarg, &dt) == 0) ||
                     (o == O_RATE && parse_num(optarg, &rate) == 0) ||
                     (o == O_PUBLISH && parse_num(optarg, &pub) == 0))
                ;
            else
                goto usage;
        }
        if (optind + 1 != sub_argc)
            goto usage;
        const char *machine = sub_argv[optind];
        int q = fs_dds_create(c, (uint32_t)server, machine, overrides, dt, rate, pub, timeout,
                              &inst, &r);
        rc = report(q, &r, "create");
        if (rc == 0)
            printf("%" PRIu64 "\n", inst);
        goto done;
    }
    if (strcmp(cmd, "ping") == 0) {
        fieldsim_Request q;
        fs_dds_request_init(&q, fieldsim_OP_PING, 0);
        uint64_t server = 0;
        if (i < argc && parse_u64(argv[i++], &server) != 0)
            goto usage;
        q.server_id = (uint32_t)server;
        int64_t t0 = fs_dds_now_ns();
        int x = fs_dds_request(c, &q, timeout, &r);
        rc = report(x, &r, "ping");
        if (rc == 0)
            printf("server %" PRIu32 ": %.3f ms\n", r.server_id,
                   (double)(fs_dds_now_ns() - t0) * 1e-6);
        goto done;
    }
    if (i >= argc || parse_u64(argv[i++], &inst) != 0)
        goto usage;
    for (size_t k = 0; k < sizeof simple / sizeof simple[0]; k++)
        if (strcmp(cmd, simple[k].name) == 0) {
            if (i != argc)
                goto usage;
            rc = report(fs_dds_simple(c, simple[k].op, inst, timeout, &r), &r, cmd);
            goto done;
        }
    fieldsim_Request q;
    if (strcmp(cmd, "step") == 0 || strcmp(cmd, "rate") == 0 || strcmp(cmd, "publish") == 0) {
        double v;
        if (i + 1 != argc || parse_num(argv[i], &v) != 0)
            goto usage;
        fs_dds_request_init(&q,
                            cmd[0] == 's'   ? fieldsim_OP_STEP
                            : cmd[0] == 'r' ? fieldsim_OP_SET_RATE
                                            : fieldsim_OP_SET_PUBLISH,
                            inst);
        q.steps = v >= 0 && v < 4294967296.0 ? (uint32_t)v : 0;
        q.rate = v;
        q.publish_hz = v;
        rc = report(fs_dds_request(c, &q, timeout, &r), &r, cmd);
        goto done;
    }
    if (strcmp(cmd, "lockstep") == 0) {
        enum { O_LOCK_TIMEOUT = 256, O_FALLBACK };
        static const struct option lopts[] = {
            {"lock-timeout", required_argument, NULL, O_LOCK_TIMEOUT},
            {"fallback", required_argument, NULL, O_FALLBACK},
            {NULL, 0, NULL, 0}};
        fs_dds_request_init(&q, fieldsim_OP_LOCKSTEP, inst);
        q.lockstep_timeout = 1.0;
        q.lockstep_fallback = fieldsim_FALLBACK_RUN;
        optind = 0;
        while ((o = getopt_long(sub_argc, sub_argv, "", lopts, NULL)) != -1) {
            if (o == O_LOCK_TIMEOUT && parse_num(optarg, &q.lockstep_timeout) == 0)
                ;
            else if (o == O_FALLBACK)
                q.lockstep_fallback =
                    strcmp(optarg, "pause") == 0 ? fieldsim_FALLBACK_PAUSE : fieldsim_FALLBACK_RUN;
            else
                goto usage;
        }
        /* Operands left: INSTANCE on|off. */
        if (optind + 2 != sub_argc)
            goto usage;
        q.lockstep_on = strcmp(sub_argv[optind + 1], "on") == 0;
        rc = report(fs_dds_request(c, &q, timeout, &r), &r, cmd);
        goto done;
    }
    if (strcmp(cmd, "watch") == 0) {
        enum { O_COUNT = 256, O_ALL, O_FORMAT };
        static const struct option wopts[] = {{"count", required_argument, NULL, O_COUNT},
                                              {"all", no_argument, NULL, O_ALL},
                                              {"format", required_argument, NULL, O_FORMAT},
                                              {NULL, 0, NULL, 0}};
        long count = 0;
        int all = 0, format = CTL_FORMAT_TEXT;
        optind = 0;
        while ((o = getopt_long(sub_argc, sub_argv, "", wopts, NULL)) != -1) {
            if (o == O_COUNT)
                count = atol(optarg);
            else if (o == O_ALL)
                all = 1;
            else if (o == O_FORMAT && (format = ctl_format_parse(optarg)) >= 0)
                ;
            else
                goto usage;
        }
        if (optind + 1 != sub_argc)
            goto usage;
        rc = cmd_watch(c, inst, count, all, format, timeout);
        goto done;
    }
usage:
    usage(stderr);
    rc = 2;
done:
    fs_dds_client_destroy(c);
    return rc;
}
