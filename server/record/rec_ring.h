/* rec_ring.h — a bounded single-producer / single-consumer byte queue of
 * variable-size items (the recorder's; also the live exercise scorer's,
 * server/training/live.c). The producer is one engine worker (an
 * instance's taps all come from its worker), the consumer the recorder's
 * writer thread (or the live scorer's thread); neither ever waits for the other: a push that
 * does not fit fails and the caller counts it.
 *
 * Items are 8-byte aligned; an item that would straddle the end of the
 * buffer is preceded by a wrap marker (a zero size word). */
#ifndef FS_REC_RING_H
#define FS_REC_RING_H

#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

typedef struct fs_rec_ring {
    unsigned char *buf;
    size_t cap;                 /* bytes, a multiple of 8 */
    atomic_uint_least64_t head; /* total bytes produced (producer writes) */
    atomic_uint_least64_t tail; /* total bytes consumed (consumer writes) */
} fs_rec_ring;

#define FS_REC_ALIGN(n) (((n) + 7u) & ~(size_t)7u)

/* Reserve `size` bytes (header included; size > 8, aligned) for the
 * producer; NULL when full. The first 4 bytes must hold the size. */
static inline unsigned char *fs_rec_ring_reserve(fs_rec_ring *q, size_t size, uint64_t *head_out)
{
    uint64_t head = atomic_load_explicit(&q->head, memory_order_relaxed);
    uint64_t tail = atomic_load_explicit(&q->tail, memory_order_acquire);
    size_t pos = (size_t)(head % q->cap);
    size_t pad = q->cap - pos < size ? q->cap - pos : 0;
    if (size > q->cap || (head - tail) + pad + size > q->cap)
        return NULL;
    if (pad) {
        uint32_t zero = 0;
        memcpy(q->buf + pos, &zero, sizeof zero);
        head += pad;
        pos = 0;
    }
    *head_out = head + size;
    return q->buf + pos;
}

/* Make the reserved item visible to the consumer. */
static inline void fs_rec_ring_commit(fs_rec_ring *q, uint64_t new_head)
{
    atomic_store_explicit(&q->head, new_head, memory_order_release);
}

/* The consumer's next item (NULL when empty); release it with
 * fs_rec_ring_pop(q, size). */
static inline const unsigned char *fs_rec_ring_peek(fs_rec_ring *q)
{
    for (;;) {
        uint64_t tail = atomic_load_explicit(&q->tail, memory_order_relaxed);
        uint64_t head = atomic_load_explicit(&q->head, memory_order_acquire);
        if (tail == head)
            return NULL;
        size_t pos = (size_t)(tail % q->cap);
        uint32_t size;
        memcpy(&size, q->buf + pos, sizeof size);
        if (size != 0 && q->cap - pos >= 8)
            return q->buf + pos;
        /* a wrap marker (or too little room for one): skip to the start */
        atomic_store_explicit(&q->tail, tail + (q->cap - pos), memory_order_release);
    }
}

static inline void fs_rec_ring_pop(fs_rec_ring *q, size_t size)
{
    uint64_t tail = atomic_load_explicit(&q->tail, memory_order_relaxed);
    atomic_store_explicit(&q->tail, tail + size, memory_order_release);
}

#endif
