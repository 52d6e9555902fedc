/* rig_stats.c — see rig_stats.h. */
#include "rig_stats.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

int rig_samples_add(rig_samples *s, double x)
{
    if (s->n == s->cap) {
        size_t cap = s->cap ? 2 * s->cap : 1024;
        double *v = realloc(s->v, cap * sizeof *v);
        if (!v)
            return -1;
        s->v = v;
        s->cap = cap;
    }
    s->v[s->n++] = x;
    s->sorted = 0;
    return 0;
}

void rig_samples_clear(rig_samples *s)
{
    s->n = 0;
    s->sorted = 1;
}

void rig_samples_free(rig_samples *s)
{
    free(s->v);
    memset(s, 0, sizeof *s);
}

int rig_samples_merge(rig_samples *dst, const rig_samples *src)
{
    for (size_t i = 0; i < src->n; i++)
        if (rig_samples_add(dst, src->v[i]) != 0)
            return -1;
    return 0;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

double rig_percentile(rig_samples *s, double p)
{
    if (s->n == 0)
        return NAN;
    if (!s->sorted) {
        qsort(s->v, s->n, sizeof *s->v, cmp_double);
        s->sorted = 1;
    }
    if (p <= 0)
        return s->v[0];
    /* rank = ceil(p/100 * n), 1-based; computed in integers of 1e-6 % so
     * 99.9 % of 1000 is exactly rank 999, not 999.0000000001 -> 1000. */
    unsigned long long num = (unsigned long long)llround(p * 1e6);
    unsigned long long rank = (num * s->n + 100000000ull - 1) / 100000000ull;
    if (rank < 1)
        rank = 1;
    if (rank > s->n)
        rank = s->n;
    return s->v[rank - 1];
}

double rig_mean(const rig_samples *s)
{
    if (s->n == 0)
        return NAN;
    double sum = 0;
    for (size_t i = 0; i < s->n; i++)
        sum += s->v[i];
    return sum / (double)s->n;
}

void rig_summarize(rig_samples *s, rig_summary *o)
{
    o->n = s->n;
    o->mean = rig_mean(s);
    o->p50 = rig_percentile(s, 50);
    o->p90 = rig_percentile(s, 90);
    o->p99 = rig_percentile(s, 99);
    o->p999 = rig_percentile(s, 99.9);
    o->max = rig_percentile(s, 100);
}
