/* gw_prom.c — Prometheus text format and the process metrics (gw_prom.h).
 * Hand-written: Debian has no C Prometheus client library (libprom is not
 * packaged), and the format is a few lines of printf. */
#include "gw_prom.h"

#include <dirent.h>
#include <malloc.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <unistd.h>

#include "fs_version.h"

void gw_prom_init(gw_prom *p, char *buf, size_t cap)
{
    p->buf = buf;
    p->cap = cap;
    p->len = 0;
    p->truncated = 0;
    if (cap)
        buf[0] = 0;
}

__attribute__((format(printf, 2, 3))) static void put(gw_prom *p, const char *fmt, ...)
{
    size_t room = p->len < p->cap ? p->cap - p->len : 0;
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(room ? p->buf + p->len : NULL, room, fmt, ap);
    va_end(ap);
    if (n < 0)
        return;
    if ((size_t)n >= room) {
        p->truncated = 1;
        if (room)
            p->buf[p->len] = 0; /* never a half-written line */
    }
    p->len += (size_t)n;
    if (p->truncated && p->len > p->cap)
        return;
}

void gw_prom_family(gw_prom *p, const char *name, const char *type, const char *help)
{
    put(p, "# HELP %s %s\n# TYPE %s %s\n", name, help, name, type);
}

/* Label values: backslash, double quote and newline escaped (the format). */
static void labels_out(gw_prom *p, const char *const *kv, unsigned n)
{
    if (!n)
        return;
    put(p, "{");
    for (unsigned i = 0; i < n; i++) {
        put(p, "%s%s=\"", i ? "," : "", kv[2 * i]);
        for (const char *c = kv[2 * i + 1]; c && *c; c++) {
            if (*c == '\\' || *c == '"')
                put(p, "\\%c", *c);
            else if (*c == '\n')
                put(p, "\\n");
            else
                put(p, "%c", *c);
        }
        put(p, "\"");
    }
    put(p, "}");
}

void gw_prom_sample(gw_prom *p, const char *name, const char *const *labels, unsigned n,
                    double value)
{
    put(p, "%s", name);
    labels_out(p, labels, n);
    put(p, " %.17g\n", value);
}

void gw_prom_sample_u64(gw_prom *p, const char *name, const char *const *labels, unsigned n,
                        uint64_t value)
{
    put(p, "%s", name);
    labels_out(p, labels, n);
    put(p, " %llu\n", (unsigned long long)value);
}

void gw_prom_gauge(gw_prom *p, const char *name, const char *help, double v)
{
    gw_prom_family(p, name, "gauge", help);
    gw_prom_sample(p, name, NULL, 0, v);
}

void gw_prom_counter(gw_prom *p, const char *name, const char *help, uint64_t v)
{
    gw_prom_family(p, name, "counter", help);
    gw_prom_sample_u64(p, name, NULL, 0, v);
}

/* Fields 14 (utime), 15 (stime), 22 (starttime), 23 (vsize), 24 (rss) of
 * /proc/self/stat (proc(5)); the command name may hold spaces, so parsing
 * starts after its closing parenthesis. */
static int self_stat(double *cpu_s, double *start_ticks, double *vsize, double *rss_pages)
{
    FILE *f = fopen("/proc/self/stat", "r");
    if (!f)
        return -1;
    char line[1024];
    int ok = fgets(line, sizeof line, f) != NULL;
    fclose(f);
    char *r = ok ? strrchr(line, ')') : NULL;
    if (!r)
        return -1;
    unsigned long long ut, st, start, vs;
    long long rss;
    /* after ')': state(3) ppid pgrp session tty tpgid flags minflt cminflt
     * majflt cmajflt utime(14) stime cutime cstime priority nice threads
     * itrealvalue starttime(22) vsize rss */
    if (sscanf(r + 2,
               "%*c %*d %*d %*d %*d %*d %*u %*u %*u %*u %*u %llu %llu %*d %*d %*d %*d %*d %*d "
               "%llu %llu %lld",
               &ut, &st, &start, &vs, &rss) != 5)
        return -1;
    double hz = (double)sysconf(_SC_CLK_TCK);
    *cpu_s = (double)(ut + st) / hz;
    *start_ticks = (double)start / hz;
    *vsize = (double)vs;
    *rss_pages = (double)rss;
    return 0;
}

static double boot_time_s(void)
{
    FILE *f = fopen("/proc/stat", "r");
    if (!f)
        return -1;
    char line[256];
    double bt = -1;
    while (fgets(line, sizeof line, f))
        if (strncmp(line, "btime ", 6) == 0) {
            bt = atof(line + 6);
            break;
        }
    fclose(f);
    return bt;
}

static int open_fds(void)
{
    DIR *d = opendir("/proc/self/fd");
    if (!d)
        return -1;
    int n = 0;
    for (struct dirent *e; (e = readdir(d));)
        n += e->d_name[0] != '.';
    closedir(d);
    return n - 1; /* the directory stream's own descriptor */
}

void gw_prom_process(gw_prom *p, const char *role)
{
    gw_prom_family(p, "fieldsim_build_info", "gauge",
                   "Always 1; the labels say which fieldsim this is.");
    const char *const bl[] = {"version", FS_VERSION, "role", role};
    gw_prom_sample(p, "fieldsim_build_info", bl, 2, 1);
    double cpu, start, vsize, rss;
    if (self_stat(&cpu, &start, &vsize, &rss) == 0) {
        gw_prom_family(p, "process_cpu_seconds_total", "counter",
                       "Total user and system CPU time spent in seconds.");
        gw_prom_sample(p, "process_cpu_seconds_total", NULL, 0, cpu);
        gw_prom_gauge(p, "process_resident_memory_bytes", "Resident memory size in bytes.",
                      rss * (double)sysconf(_SC_PAGESIZE));
        gw_prom_gauge(p, "process_virtual_memory_bytes", "Virtual memory size in bytes.", vsize);
        double bt = boot_time_s();
        if (bt > 0)
            gw_prom_gauge(p, "process_start_time_seconds",
                          "Start time of the process since unix epoch in seconds.", bt + start);
    }
    int fds = open_fds();
    if (fds >= 0)
        gw_prom_gauge(p, "process_open_fds", "Number of open file descriptors.", fds);
    struct rlimit rl;
    if (getrlimit(RLIMIT_NOFILE, &rl) == 0)
        gw_prom_gauge(p, "process_max_fds", "Maximum number of open file descriptors.",
                      (double)rl.rlim_cur);
    /* The allocator's own count of what it handed out: a leak shows here
     * as a trend, without RSS's page-granular noise and without the free
     * memory glibc keeps in its arenas (the soak judges its trend from
     * this). mallinfo2 walks the arenas under their locks, once per scrape:
     * cheap at a scrape a second, not a thing to poll fast. */
    struct mallinfo2 mi = mallinfo2();
    gw_prom_gauge(p, "fieldsim_heap_allocated_bytes",
                  "Bytes allocated with malloc and not yet freed (glibc mallinfo2 uordblks + "
                  "hblkhd).",
                  (double)(mi.uordblks + mi.hblkhd));
    gw_prom_gauge(p, "fieldsim_heap_free_bytes",
                  "Free bytes the allocator holds in its arenas (glibc mallinfo2 fordblks).",
                  (double)mi.fordblks);
}
