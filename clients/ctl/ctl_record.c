/* ctl_record.c — `fieldsim-ctl record start INSTANCE [--name F.mcap]
 * [--state-hz HZ]` and `record stop INSTANCE` over DDS: the instance's own
 * server records it into its recording directory (OP_RECORD_START /
 * OP_RECORD_STOP; the admin role). With --gateway or --token the same
 * command goes through a gateway instead (ctl_gateway.c). */
#include "ctl_record.h"

#include <errno.h>
#include <getopt.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dds_client.h"

int ctl_record_wants_gateway(int argc, char **argv)
{
    for (int i = 1; i < argc; i++)
        if (!strncmp(argv[i], "--gateway", 9) || !strncmp(argv[i], "--token", 7))
            return 1;
    return 0;
}

static int usage(void)
{
    fprintf(stderr, "usage: fieldsim-ctl record start INSTANCE [--name F.mcap] [--state-hz HZ]\n"
                    "       fieldsim-ctl record stop INSTANCE\n");
    return 2;
}

/* Print s as a JSON string (the path and error come from a server). */
static void json_string(const char *s)
{
    putchar('"');
    for (; *s; s++) {
        unsigned char ch = (unsigned char)*s;
        if (ch == '"' || ch == '\\')
            printf("\\%c", ch);
        else if (ch < 0x20)
            printf("\\u%04x", ch);
        else
            putchar(ch);
    }
    putchar('"');
}

int ctl_record_dds(int domain, double timeout, int argc, char **argv)
{
    static const struct option opts[] = {{"name", required_argument, NULL, 'n'},
                                         {"state-hz", required_argument, NULL, 's'},
                                         {NULL, 0, NULL, 0}};
    const char *name = NULL;
    double hz = -1.0; /* the server's record.state_hz */
    optind = 0;
    opterr = 0;
    for (int c; (c = getopt_long(argc, argv, ":", opts, NULL)) != -1;) {
        char *end;
        switch (c) {
        case 'n':
            name = optarg;
            break;
        case 's':
            errno = 0;
            hz = strtod(optarg, &end);
            if (errno || end == optarg || *end || hz < 0)
                return usage();
            break;
        default:
            return usage();
        }
    }
    if (optind + 2 != argc || (strcmp(argv[optind], "start") && strcmp(argv[optind], "stop")))
        return usage();
    const int start = !strcmp(argv[optind], "start");
    char *end;
    errno = 0;
    uint64_t inst = strtoull(argv[optind + 1], &end, 0);
    if (errno || !*argv[optind + 1] || *end || !inst || (!start && name))
        return usage();
    char err[256];
    fs_dds_client *c = fs_dds_client_create(domain, NULL, false, err, sizeof err);
    if (!c) {
        fprintf(stderr, "fieldsim-ctl: %s\n", err);
        return 3;
    }
    fs_dds_reply r;
    int rc = fs_dds_record(c, inst, start, name, hz, timeout, &r);
    int answered = rc == 0 || r.status != fieldsim_STATUS_OK;
    fs_dds_client_destroy(c);
    if (rc != 0) {
        fprintf(stderr, "fieldsim-ctl: record %s %" PRIu64 ": %s%s%s\n", argv[optind], inst,
                answered ? fs_dds_status_name(r.status) : "", answered ? ": " : "", r.reason);
        return answered ? 1 : 3;
    }
    printf("{\"instance\": \"%" PRIu64 "\", \"action\": \"%s\", \"recording\": %u, \"path\": ",
           inst, argv[optind], r.recording);
    json_string(r.record_path);
    if (!start) {
        printf(", \"messages\": %" PRIu64 ", \"bytes\": %" PRIu64 ", \"dropped\": %" PRIu64
               ", \"error\": ",
               r.record_messages, r.record_bytes, r.record_dropped);
        json_string(r.record_error);
    }
    printf("}\n");
    return 0;
}
