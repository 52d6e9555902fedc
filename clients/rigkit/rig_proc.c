/* rig_proc.c — see rig_proc.h. */
#include "rig_proc.h"

#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int rig_proc_read(pid_t pid, rig_proc_sample *out)
{
    char path[64], buf[2048];
    memset(out, 0, sizeof *out);
    out->wall = now_s();
    snprintf(path, sizeof path, "/proc/%d/stat", (int)pid);
    FILE *f = fopen(path, "r");
    if (!f)
        return -1;
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = 0;
    /* The command name (field 2) is in parentheses and may hold spaces:
     * parse from the last ')'. Then state is field 3; utime, stime are 14,
     * 15; starttime is 22. */
    char *p = strrchr(buf, ')');
    if (!p)
        return -1;
    char state;
    unsigned long long utime, stime, start;
    if (sscanf(p + 2,
               "%c %*d %*d %*d %*d %*d %*u %*u %*u %*u %*u %llu %llu %*d %*d %*d %*d %*d %*d %llu",
               &state, &utime, &stime, &start) != 4)
        return -1;
    if (state == 'Z' || state == 'X')
        return -1; /* dead, not yet reaped */
    long hz = sysconf(_SC_CLK_TCK);
    out->cpu = (double)(utime + stime) / (double)(hz > 0 ? hz : 100);
    out->start_ticks = start;
    snprintf(path, sizeof path, "/proc/%d/status", (int)pid);
    f = fopen(path, "r");
    if (!f)
        return -1;
    char line[256];
    while (fgets(line, sizeof line, f)) {
        unsigned long long kb;
        unsigned t;
        if (sscanf(line, "VmRSS: %llu kB", &kb) == 1)
            out->rss = kb * 1024ull;
        else if (sscanf(line, "Threads: %u", &t) == 1)
            out->threads = t;
    }
    fclose(f);
    return 0;
}

double rig_proc_cpu_share(const rig_proc_sample *a, const rig_proc_sample *b)
{
    double dt = b->wall - a->wall;
    return dt > 0 ? (b->cpu - a->cpu) / dt : 0;
}
