/* lat_timers.h — one deadline per controller, earliest first: the timer
 * queue of fieldsim-latency's event loop (latency_loop.c).
 *
 * An indexed binary min-heap over controller indices 0..n-1: each index has
 * at most one deadline (set again = moved), so the loop asks "which
 * controller is due next" in O(1) and re-arms one in O(log n), where a scan
 * would cost O(n) per wake-up (1000 controllers, 100 000 wake-ups/s).
 *
 * Ownership: lat_timers_init allocates, lat_timers_fini frees.
 * Threading: none (one loop thread). Units: whatever the caller stores (the
 * loop stores CLOCK_MONOTONIC seconds).
 */
#ifndef FS_LAT_TIMERS_H
#define FS_LAT_TIMERS_H

#include <stddef.h>

typedef struct lat_timers {
    double *when; /* when[i]: index i's deadline (valid while queued) */
    int *heap;    /* heap[0..len-1]: queued indices, heap-ordered by when[] */
    int *pos;     /* pos[i]: i's place in heap[], or -1 when not queued */
    int n, len;
} lat_timers;

/* n indices, none queued. 0, or -1 (out of memory). */
int lat_timers_init(lat_timers *t, int n);
void lat_timers_fini(lat_timers *t);
/* Queue index i at `when`, or move it there if queued. */
void lat_timers_set(lat_timers *t, int i, double when);
/* Take index i out of the queue (nothing if not queued). */
void lat_timers_remove(lat_timers *t, int i);
/* The queued index with the earliest deadline (ties: any), or -1 if none. */
int lat_timers_first(const lat_timers *t);

#endif
