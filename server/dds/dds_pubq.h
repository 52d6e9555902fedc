/* dds_pubq.h — the bounded, lock-free hand-off from the engine's workers to
 * the DDS adapter's publisher thread (dds_server.c).
 *
 * Why: dds_write runs Cyclone's serializer and, with a reader in another
 * process, its send on the calling thread under the writer's lock; on a
 * worker that is CPU (about 15 us per state with one remote reader, more
 * than a forwarder step) and a lock that another writer of the same topic
 * holds, on the step path. Workers therefore only copy the sample into this
 * queue; one publisher thread writes.
 *
 * A multi-producer, single-consumer ring of fixed-size items (the bounded
 * queue with per-cell sequence numbers after D. Vyukov): a push claims a
 * cell with one compare-and-swap and never waits; when the ring is full the
 * push fails (the caller counts a dropped state: the state topic is
 * best-effort, keep-last 1, and the next publication supersedes it). Items
 * leave in the order their pushes claimed cells, so one producer's items
 * (one instance's states, on its worker) keep their order.
 *
 * Threading: fs_dds_pubq_push from any number of threads; fs_dds_pubq_pop
 * and fs_dds_pubq_wait from one consumer thread only; init/fini with no
 * other thread using it. Ownership: the queue owns its cells.
 */
#ifndef FS_DDS_PUBQ_H
#define FS_DDS_PUBQ_H

#include <semaphore.h>
#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>

typedef struct fs_dds_pubq {
    unsigned char *cells; /* n cells of cell_size bytes: a sequence word, then the item */
    size_t n, mask, item_size, cell_size;
    atomic_size_t head; /* next cell a producer claims */
    size_t tail;        /* next cell the consumer reads (consumer only) */
    atomic_int sleeping;
    sem_t wake;
} fs_dds_pubq;

/* capacity: a power of two >= 2. 0, or -1 (out of memory, bad capacity). */
int fs_dds_pubq_init(fs_dds_pubq *q, size_t capacity, size_t item_size);
void fs_dds_pubq_fini(fs_dds_pubq *q);

/* Copy item (item_size bytes) in; wakes the consumer if it sleeps.
 * 0, or -1 when the ring is full (nothing copied). Never blocks. */
int fs_dds_pubq_push(fs_dds_pubq *q, const void *item);
/* The same without the wake-up: the caller wakes the consumer later with
 * fs_dds_pubq_wake (a worker, at the end of its pass: one wake-up for the
 * pass's states, not one each). */
int fs_dds_pubq_push_quiet(fs_dds_pubq *q, const void *item);
/* Wake the consumer if it sleeps (pairs with fs_dds_pubq_wait: an item
 * pushed before this call is seen). Any thread. */
void fs_dds_pubq_wake(fs_dds_pubq *q);

/* Consumer: copy the oldest item out. 1, or 0 when empty. */
int fs_dds_pubq_pop(fs_dds_pubq *q, void *item);

/* Consumer: sleep until a push or timeout_ns, unless an item is already
 * there. */
void fs_dds_pubq_wait(fs_dds_pubq *q, int64_t timeout_ns);

/* Wake the consumer (for stopping it). Any thread. */
void fs_dds_pubq_kick(fs_dds_pubq *q);

#endif
