/* gw_trace.c — the per-hop trace file (gw_trace.h). */
#include "gw_trace.h"

#include <inttypes.h>
#include <time.h>

int64_t gw_trace_now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

FILE *gw_trace_open(const char *path)
{
    FILE *f = fopen(path, "w");
    if (!f)
        return NULL;
    /* A large buffer: the service thread writes a line per command and
     * should not make a system call for each. */
    setvbuf(f, NULL, _IOFBF, 1 << 16);
    fputs("instance,seq,receive_ns,dispatch_ns,mailbox_ns,step_ns,publish_ns,fanout_ns,write_ns\n",
          f);
    return f;
}

void gw_trace_write(FILE *f, const char *instance, const gw_trace_cmd *tc)
{
    fprintf(f, "%s,%" PRIu64, instance, tc->seq);
    for (int h = 0; h < GW_HOP_N; h++)
        fprintf(f, ",%" PRId64, tc->t[h]);
    fputc('\n', f);
}
