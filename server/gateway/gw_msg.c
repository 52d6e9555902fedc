/* gw_msg.c — encode once, share among queues. */
#include "gw_msg.h"

#include <libwebsockets.h>
#include <stdlib.h>
#include <string.h>

_Static_assert(GW_MSG_PRE == LWS_PRE, "GW_MSG_PRE must equal LWS_PRE");

/* 10 significant digits: sub-micrometre on metres, well under any sensor
 * resolution, and a third shorter than jansson's default 17. */
#define GW_REAL_DIGITS 10

gw_msg *gw_msg_from_json(const json_t *j)
{
    size_t flags = JSON_COMPACT | JSON_REAL_PRECISION(GW_REAL_DIGITS);
    size_t len = json_dumpb(j, NULL, 0, flags);
    if (len == 0)
        return NULL;
    gw_msg *m = malloc(sizeof *m + GW_MSG_PRE + len);
    if (!m)
        return NULL;
    if (json_dumpb(j, (char *)m->buf + GW_MSG_PRE, len, flags) != len) {
        free(m);
        return NULL;
    }
    m->refs = 1;
    m->binary = 0;
    m->len = len;
    return m;
}

void gw_msg_unref(gw_msg *m)
{
    if (m && --m->refs == 0)
        free(m);
}
