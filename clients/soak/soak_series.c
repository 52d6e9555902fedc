/* soak_series.c — see soak_series.h. */
#include "soak_series.h"

#include <math.h>
#include <string.h>

static int names_server(const char *line, pid_t pid, unsigned long long start_ticks)
{
    int p;
    unsigned long long st;
    return sscanf(line, "# fieldsim-soak series v1 pid %d start %llu", &p, &st) == 2 &&
           (pid_t)p == pid && st == start_ticks;
}

int soak_series_open(soak_series *s, const char *path, pid_t pid, unsigned long long start_ticks)
{
    memset(s, 0, sizeof *s);
    if (!path)
        return 0;
    FILE *old = fopen(path, "r");
    char line[256];
    if (old && fgets(line, sizeof line, old) && names_server(line, pid, start_ticks)) {
        double t, heap, rss;
        while (fgets(line, sizeof line, old))
            if (sscanf(line, "%lf,%lf,%lf", &t, &heap, &rss) == 3) {
                rig_samples_add(&s->t, t);
                rig_samples_add(&s->heap_mb, heap);
                rig_samples_add(&s->rss_mb, rss);
                s->t_offset = t + 1;
            }
        s->continued = 1;
    }
    if (old)
        fclose(old);
    s->f = fopen(path, s->continued ? "a" : "w");
    if (!s->f)
        return -1;
    if (!s->continued)
        fprintf(s->f, "# fieldsim-soak series v1 pid %d start %llu\nt_s,heap_mb,rss_mb\n", (int)pid,
                start_ticks);
    fflush(s->f);
    return 0;
}

void soak_series_add(soak_series *s, double t_run, double heap_mb, double rss_mb)
{
    double t = s->t_offset + t_run;
    if (isnan(heap_mb))
        return;
    rig_samples_add(&s->t, t);
    rig_samples_add(&s->heap_mb, heap_mb);
    rig_samples_add(&s->rss_mb, rss_mb);
    if (s->f) {
        fprintf(s->f, "%.1f,%.4f,%.2f\n", t, heap_mb, rss_mb);
        fflush(s->f); /* a chunk killed mid-way keeps what it measured */
    }
}

void soak_series_close(soak_series *s)
{
    if (s->f)
        fclose(s->f);
    rig_samples_free(&s->t);
    rig_samples_free(&s->heap_mb);
    rig_samples_free(&s->rss_mb);
    memset(s, 0, sizeof *s);
}
