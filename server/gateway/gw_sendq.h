/* gw_sendq.h — a client's FIFO of replies, errors and events. These are never
 * dropped; instead the queue has a byte bound, and a client that lets it
 * overflow (sends requests but never reads) is closed. All queues also draw
 * on one shared budget, so many such clients together cannot hold more than
 * a fixed total (max_clients x the per-client bound could reach GiBs). State
 * messages do not go here: they live in per-subscription latest-wins slots
 * (gw_internal.h). Service thread only. */
#ifndef FS_GW_SENDQ_H
#define FS_GW_SENDQ_H

#include <stddef.h>

#include "gw_msg.h"

/* Bytes queued over every client, and the most there may be. */
typedef struct gw_sendq_budget {
    size_t used, limit;
} gw_sendq_budget;

typedef struct gw_qnode {
    gw_msg *msg;
    struct gw_qnode *next;
} gw_qnode;

typedef struct gw_sendq {
    gw_qnode *head, *tail;
    size_t bytes, count;
    size_t limit_bytes;
    gw_sendq_budget *budget; /* shared, borrowed; may be NULL */
} gw_sendq;

typedef enum {
    GW_SENDQ_OK = 0,
    GW_SENDQ_FULL = -1,   /* this queue's bound (or out of memory) */
    GW_SENDQ_BUDGET = -2, /* the shared budget */
} gw_sendq_rc;

void gw_sendq_init(gw_sendq *q, size_t limit_bytes, gw_sendq_budget *budget);
/* Append (takes a new reference). GW_SENDQ_FULL when the queue is not empty
 * and its bound would be exceeded (one message always fits an empty queue:
 * a large listing must get through), or memory is out; GW_SENDQ_BUDGET when
 * the shared budget would be exceeded, empty queue or not. Either way the
 * message is not queued and the caller decides whom to close. */
gw_sendq_rc gw_sendq_push(gw_sendq *q, gw_msg *m);
/* Remove the head; the caller owns the returned reference. NULL if empty. */
gw_msg *gw_sendq_pop(gw_sendq *q);
void gw_sendq_clear(gw_sendq *q); /* gives its bytes back to the budget */

#endif
