/* ctl_gateway.c — the fieldsim-ctl commands that go through a gateway
 * (fieldsim.v1 over WebSocket, clients/wsc/gwc.h): replay and exercises,
 * which DDS has no request for yet, and recording when the command names a
 * gateway (--gateway / --token; without, ctl_record.c asks over DDS).
 *
 *   fieldsim-ctl record start INSTANCE [--name F.mcap] [--state-hz HZ] [GW]
 *   fieldsim-ctl record stop INSTANCE [GW]
 *   fieldsim-ctl replay NAME.mcap [--rtf R] [--source ID] [GW]
 *   fieldsim-ctl replay-seek INSTANCE STEP [GW]
 *   fieldsim-ctl exercise start FILE|NAME [--station S] [--wait] [GW]
 *   fieldsim-ctl exercise stop INSTANCE [GW] | exercise list [GW]
 *   GW: [--gateway HOST:PORT] [--token T]
 *
 * The gateway defaults to 127.0.0.1:8080; the token to $FIELDSIM_TOKEN (these
 * ops need the admin role; local mode on loopback needs none). Prints the
 * reply as one JSON line. `exercise start` sends FILE's exercise itself
 * (a file this client reads), or, when no such file exists here, NAME for
 * one of the server's exercises; with --wait it then prints the
 * exercise_end event as a second line when the run is over.
 * Exit status as fieldsim-ctl's. */
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ctl_gateway.h"
#include "gwc.h"

static int usage(void)
{
    fprintf(stderr,
            "usage: fieldsim-ctl COMMAND ... [--gateway HOST:PORT] [--token T]\n"
            "  record start INSTANCE [--name F.mcap] [--state-hz HZ] | record stop INSTANCE\n"
            "  replay NAME.mcap [--rtf R] [--source ID] | replay-seek INSTANCE STEP\n"
            "  exercise start FILE.json|NAME [--station S] [--wait] | exercise stop INSTANCE\n"
            "  | exercise list\n");
    return 2;
}

static int number(const char *s, double *out)
{
    char *end;
    *out = strtod(s, &end);
    return end != s && *end == 0 ? 0 : -1;
}

/* exercise start's operand: the exercise a local file holds, else the
 * name of one of the server's. NULL (reason printed) for an unreadable file. */
static json_t *exercise_arg(const char *arg)
{
    FILE *f = fopen(arg, "r");
    if (!f)
        return json_string(arg);
    json_error_t jerr;
    json_t *doc = json_loadf(f, JSON_REJECT_DUPLICATES, &jerr);
    fclose(f);
    if (!doc || !json_is_object(doc)) {
        fprintf(stderr, "fieldsim-ctl: %s: line %d column %d: %s\n", arg, jerr.line, jerr.column,
                doc ? "an exercise is a JSON object" : jerr.text);
        json_decref(doc);
        return NULL;
    }
    return doc;
}

typedef struct end_wait {
    char instance[32];
    json_t *end; /* the exercise_end event of that instance */
} end_wait;

static void on_end(void *user, const json_t *msg)
{
    end_wait *w = user;
    const char *ev = json_string_value(json_object_get(msg, "event"));
    const char *id = json_string_value(json_object_get(msg, "instance"));
    if (!w->end && ev && id && !strcmp(ev, "exercise_end") && !strcmp(id, w->instance))
        w->end = json_incref((json_t *)msg);
}

static void print_line(const json_t *j)
{
    char *text = json_dumps(j, JSON_COMPACT | JSON_SORT_KEYS | JSON_REAL_PRECISION(17));
    printf("%s\n", text ? text : "{}");
    fflush(stdout);
    free(text);
}

int ctl_gateway(int argc, char **argv, double timeout)
{
    const char *cmd = argv[0];
    const char *gateway = "127.0.0.1:8080", *token = getenv("FIELDSIM_TOKEN");
    const char *name = NULL, *station = NULL;
    double state_hz = -1, rtf = 1, source = 0;
    int wait = 0;
    enum { O_GATEWAY = 256, O_TOKEN, O_NAME, O_STATE_HZ, O_RTF, O_SOURCE, O_STATION, O_WAIT };
    static const struct option opts[] = {{"gateway", required_argument, NULL, O_GATEWAY},
                                         {"token", required_argument, NULL, O_TOKEN},
                                         {"name", required_argument, NULL, O_NAME},
                                         {"state-hz", required_argument, NULL, O_STATE_HZ},
                                         {"rtf", required_argument, NULL, O_RTF},
                                         {"source", required_argument, NULL, O_SOURCE},
                                         {"station", required_argument, NULL, O_STATION},
                                         {"wait", no_argument, NULL, O_WAIT},
                                         {NULL, 0, NULL, 0}};
    int o;
    optind = 0; /* glibc: a fresh scan (main's getopt_long ran before) */
    while ((o = getopt_long(argc, argv, "", opts, NULL)) != -1) {
        if (o == O_GATEWAY)
            gateway = optarg;
        else if (o == O_TOKEN)
            token = optarg;
        else if (o == O_NAME)
            name = optarg;
        else if (o == O_STATION)
            station = optarg;
        else if (o == O_WAIT)
            wait = 1;
        else if ((o == O_STATE_HZ && number(optarg, &state_hz) == 0) ||
                 (o == O_RTF && number(optarg, &rtf) == 0) ||
                 (o == O_SOURCE && number(optarg, &source) == 0))
            ;
        else
            return usage();
    }
    /* The operands, left at the end by getopt_long. */
    const char *pos[3] = {NULL, NULL, NULL};
    int n_pos = argc - optind;
    if (n_pos > 3)
        return usage();
    for (int k = 0; k < n_pos; k++)
        pos[k] = argv[optind + k];
    json_t *req = NULL;
    if (!strcmp(cmd, "record") && n_pos == 2 &&
        (!strcmp(pos[0], "start") || !strcmp(pos[0], "stop"))) {
        req = json_pack("{s:s,s:s,s:s}", "op", "record", "action", pos[0], "instance", pos[1]);
        if (name)
            json_object_set_new(req, "name", json_string(name));
        if (state_hz >= 0)
            json_object_set_new(req, "state_hz", json_real(state_hz));
    } else if (!strcmp(cmd, "replay") && n_pos == 1) {
        req = json_pack("{s:s,s:s,s:f,s:f}", "op", "replay", "name", pos[0], "rtf", rtf, "source",
                        source);
    } else if (!strcmp(cmd, "replay-seek") && n_pos == 2) {
        double step;
        if (number(pos[1], &step) != 0)
            return usage();
        req = json_pack("{s:s,s:s,s:f}", "op", "replay_seek", "instance", pos[0], "step", step);
    } else if (!strcmp(cmd, "exercise") && n_pos == 2 && !strcmp(pos[0], "start")) {
        json_t *ex = exercise_arg(pos[1]);
        if (!ex)
            return 2;
        req = json_pack("{s:s,s:o}", "op", "exercise_start", "exercise", ex);
        if (station)
            json_object_set_new(req, "station", json_string(station));
    } else if (!strcmp(cmd, "exercise") && n_pos == 2 && !strcmp(pos[0], "stop")) {
        req = json_pack("{s:s,s:s}", "op", "exercise_stop", "instance", pos[1]);
    } else if (!strcmp(cmd, "exercise") && n_pos == 1 && !strcmp(pos[0], "list")) {
        req = json_pack("{s:s}", "op", "exercise_list");
    } else {
        return usage();
    }
    char host[256];
    const char *colon = strrchr(gateway, ':');
    int port = colon ? atoi(colon + 1) : 0;
    if (!colon || port <= 0 || port > 65535 || (size_t)(colon - gateway) >= sizeof host) {
        json_decref(req);
        fprintf(stderr, "fieldsim-ctl: --gateway wants HOST:PORT\n");
        return 2;
    }
    memcpy(host, gateway, (size_t)(colon - gateway));
    host[colon - gateway] = 0;
    char err[256];
    fs_gwc *g = fs_gwc_open(host, port, token, NULL, timeout, err, sizeof err);
    if (!g) {
        json_decref(req);
        fprintf(stderr, "fieldsim-ctl: gateway %s: %s\n", gateway, err);
        return 3;
    }
    end_wait ew = {0};
    fs_gwc_on_message(g, on_end, &ew);
    json_t *reply = fs_gwc_call(g, req, timeout, err, sizeof err);
    if (!reply) {
        fs_gwc_close(g);
        fprintf(stderr, "fieldsim-ctl: %s: %s\n", cmd, err);
        return err[0] ? 1 : 3;
    }
    print_line(reply);
    int rc = 0;
    if (wait && !strcmp(cmd, "exercise") && !strcmp(pos[0], "start")) {
        snprintf(ew.instance, sizeof ew.instance, "%s",
                 json_string_value(json_object_get(reply, "instance")));
        /* The run ends by itself (goal, time limit, a stop): wait for it. */
        while (!ew.end && fs_gwc_poll(g, 1.0) >= 0)
            ;
        if (ew.end)
            print_line(ew.end);
        else
            rc = 3;
    }
    json_decref(reply);
    json_decref(ew.end);
    fs_gwc_close(g);
    return rc;
}
