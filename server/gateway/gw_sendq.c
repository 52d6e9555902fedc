/* gw_sendq.c — bounded FIFO of shared messages, drawing on a shared budget. */
#include "gw_sendq.h"

#include <stdlib.h>

void gw_sendq_init(gw_sendq *q, size_t limit_bytes, gw_sendq_budget *budget)
{
    q->head = q->tail = NULL;
    q->bytes = q->count = 0;
    q->limit_bytes = limit_bytes;
    q->budget = budget;
}

gw_sendq_rc gw_sendq_push(gw_sendq *q, gw_msg *m)
{
    if (q->count && q->bytes + m->len > q->limit_bytes)
        return GW_SENDQ_FULL;
    if (q->budget && q->budget->used + m->len > q->budget->limit)
        return GW_SENDQ_BUDGET;
    gw_qnode *n = malloc(sizeof *n);
    if (!n)
        return GW_SENDQ_FULL;
    n->msg = gw_msg_ref(m);
    n->next = NULL;
    if (q->tail)
        q->tail->next = n;
    else
        q->head = n;
    q->tail = n;
    q->bytes += m->len;
    q->count++;
    if (q->budget)
        q->budget->used += m->len;
    return GW_SENDQ_OK;
}

gw_msg *gw_sendq_pop(gw_sendq *q)
{
    gw_qnode *n = q->head;
    if (!n)
        return NULL;
    q->head = n->next;
    if (!q->head)
        q->tail = NULL;
    gw_msg *m = n->msg;
    q->bytes -= m->len;
    q->count--;
    if (q->budget)
        q->budget->used -= m->len;
    free(n);
    return m;
}

void gw_sendq_clear(gw_sendq *q)
{
    gw_msg *m;
    while ((m = gw_sendq_pop(q)))
        gw_msg_unref(m);
}
