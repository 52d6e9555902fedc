/* lat_timers.c — the indexed min-heap of lat_timers.h. */
#include "lat_timers.h"

#include <stdlib.h>

int lat_timers_init(lat_timers *t, int n)
{
    *t = (lat_timers){0};
    t->when = calloc((size_t)(n > 0 ? n : 1), sizeof *t->when);
    t->heap = calloc((size_t)(n > 0 ? n : 1), sizeof *t->heap);
    t->pos = calloc((size_t)(n > 0 ? n : 1), sizeof *t->pos);
    if (!t->when || !t->heap || !t->pos) {
        lat_timers_fini(t);
        return -1;
    }
    for (int i = 0; i < n; i++)
        t->pos[i] = -1;
    t->n = n;
    return 0;
}

void lat_timers_fini(lat_timers *t)
{
    free(t->when);
    free(t->heap);
    free(t->pos);
    *t = (lat_timers){0};
}

static void place(lat_timers *t, int k, int i)
{
    t->heap[k] = i;
    t->pos[i] = k;
}

static void sift_up(lat_timers *t, int k)
{
    int i = t->heap[k];
    while (k > 0) {
        int parent = (k - 1) / 2;
        if (t->when[t->heap[parent]] <= t->when[i])
            break;
        place(t, k, t->heap[parent]);
        k = parent;
    }
    place(t, k, i);
}

static void sift_down(lat_timers *t, int k)
{
    int i = t->heap[k];
    for (;;) {
        int child = 2 * k + 1;
        if (child >= t->len)
            break;
        if (child + 1 < t->len && t->when[t->heap[child + 1]] < t->when[t->heap[child]])
            child++;
        if (t->when[i] <= t->when[t->heap[child]])
            break;
        place(t, k, t->heap[child]);
        k = child;
    }
    place(t, k, i);
}

void lat_timers_set(lat_timers *t, int i, double when)
{
    if (i < 0 || i >= t->n)
        return;
    t->when[i] = when;
    int k = t->pos[i];
    if (k < 0) {
        k = t->len++;
        place(t, k, i);
    }
    sift_up(t, k);
    sift_down(t, t->pos[i]);
}

void lat_timers_remove(lat_timers *t, int i)
{
    if (i < 0 || i >= t->n || t->pos[i] < 0)
        return;
    int k = t->pos[i];
    t->pos[i] = -1;
    int last = t->heap[--t->len];
    if (k == t->len)
        return;
    place(t, k, last);
    sift_up(t, k);
    sift_down(t, t->pos[last]);
}

int lat_timers_first(const lat_timers *t)
{
    return t->len ? t->heap[0] : -1;
}
