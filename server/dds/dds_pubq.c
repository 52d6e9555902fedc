/* dds_pubq.c — bounded MPSC hand-off (dds_pubq.h). */
#define _GNU_SOURCE /* sem_clockwait */
#include "dds_pubq.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* A cell: its sequence word, then the item. The sequence says whose turn
 * it is: == position: free for the producer claiming that position;
 * == position + 1: holds that position's item for the consumer. */
typedef struct cell_hdr {
    atomic_size_t seq;
} cell_hdr;

#define HDR_SIZE ((sizeof(cell_hdr) + 15) & ~(size_t)15)

static cell_hdr *cell_at(const fs_dds_pubq *q, size_t pos)
{
    return (cell_hdr *)(void *)(q->cells + (pos & q->mask) * q->cell_size);
}

int fs_dds_pubq_init(fs_dds_pubq *q, size_t capacity, size_t item_size)
{
    memset(q, 0, sizeof *q);
    if (capacity < 2 || (capacity & (capacity - 1)) != 0)
        return -1;
    q->n = capacity;
    q->mask = capacity - 1;
    q->item_size = item_size;
    q->cell_size = (HDR_SIZE + item_size + 15) & ~(size_t)15;
    q->cells = aligned_alloc(16, q->n * q->cell_size);
    if (!q->cells)
        return -1;
    for (size_t i = 0; i < q->n; i++)
        atomic_init(&cell_at(q, i)->seq, i);
    atomic_init(&q->head, 0);
    atomic_init(&q->sleeping, 0);
    sem_init(&q->wake, 0, 0);
    return 0;
}

void fs_dds_pubq_fini(fs_dds_pubq *q)
{
    if (!q->cells)
        return;
    sem_destroy(&q->wake);
    free(q->cells);
    q->cells = NULL;
}

int fs_dds_pubq_push(fs_dds_pubq *q, const void *item)
{
    if (fs_dds_pubq_push_quiet(q, item) != 0)
        return -1;
    fs_dds_pubq_wake(q);
    return 0;
}

void fs_dds_pubq_wake(fs_dds_pubq *q)
{
    /* Dekker pair with fs_dds_pubq_wait (both sides sequentially
     * consistent): either the consumer sees the item after announcing its
     * sleep, or we see it asleep and post. */
    if (atomic_load_explicit(&q->sleeping, memory_order_seq_cst))
        fs_dds_pubq_kick(q);
}

int fs_dds_pubq_push_quiet(fs_dds_pubq *q, const void *item)
{
    size_t pos = atomic_load_explicit(&q->head, memory_order_relaxed);
    cell_hdr *c;
    for (;;) {
        c = cell_at(q, pos);
        size_t seq = atomic_load_explicit(&c->seq, memory_order_acquire);
        intptr_t dif = (intptr_t)seq - (intptr_t)pos;
        if (dif == 0) {
            if (atomic_compare_exchange_weak_explicit(&q->head, &pos, pos + 1, memory_order_relaxed,
                                                      memory_order_relaxed))
                break;
        } else if (dif < 0) {
            return -1; /* full: the consumer has not freed this cell yet */
        } else {
            pos = atomic_load_explicit(&q->head, memory_order_relaxed);
        }
    }
    memcpy((unsigned char *)c + HDR_SIZE, item, q->item_size);
    /* seq_cst: the store half of the Dekker pair in fs_dds_pubq_wake. */
    atomic_store_explicit(&c->seq, pos + 1, memory_order_seq_cst);
    return 0;
}

static int ready(const fs_dds_pubq *q)
{
    return atomic_load_explicit(&cell_at(q, q->tail)->seq, memory_order_seq_cst) == q->tail + 1;
}

int fs_dds_pubq_pop(fs_dds_pubq *q, void *item)
{
    if (!ready(q))
        return 0;
    cell_hdr *c = cell_at(q, q->tail);
    memcpy(item, (unsigned char *)c + HDR_SIZE, q->item_size);
    atomic_store_explicit(&c->seq, q->tail + q->n, memory_order_release);
    q->tail++;
    return 1;
}

void fs_dds_pubq_wait(fs_dds_pubq *q, int64_t timeout_ns)
{
    atomic_store_explicit(&q->sleeping, 1, memory_order_seq_cst);
    if (!ready(q)) {
        struct timespec ts;
        clock_gettime(CLOCK_MONOTONIC, &ts);
        int64_t t = (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec + timeout_ns;
        ts.tv_sec = (time_t)(t / 1000000000);
        ts.tv_nsec = (long)(t % 1000000000);
        while (sem_clockwait(&q->wake, CLOCK_MONOTONIC, &ts) == -1 && errno == EINTR) {
        }
    }
    atomic_store_explicit(&q->sleeping, 0, memory_order_relaxed);
    while (sem_trywait(&q->wake) == 0) {
    }
}

void fs_dds_pubq_kick(fs_dds_pubq *q)
{
    int v = 0;
    /* One post is enough however many producers see it asleep. */
    if (sem_getvalue(&q->wake, &v) == 0 && v > 0)
        return;
    sem_post(&q->wake);
}
