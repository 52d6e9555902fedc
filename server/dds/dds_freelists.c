/* dds_freelists.c — fill Cyclone DDS's free lists once, at start-up.
 *
 * Why: Cyclone DDS 0.10 (Debian's) never returns two kinds of small objects
 * to malloc: serialized samples (ddsi_serdata_default.c: buffers of at most
 * MAX_SIZE_FOR_POOL = 256 bytes, up to MAX_POOL_SIZE = 8192 per domain) and
 * writer-history nodes (dds_whc.c, MAX_FREELIST_SIZE 8192). A freed one goes
 * to a free list until the list is full; the lists are per-thread magazines
 * (q_freelist.c: 4 of 256 entries, plus full magazines on a shared list that
 * stops at the limit less one magazine), so an allocation on one thread
 * misses entries another thread freed, mallocs, and the list grows. Under
 * client churn the server's heap therefore rose by about 1-4 MB/h for hours
 * until the lists were full (heaptrack: 256-byte samples from every writer,
 * ServerInfo, replies, unregisters, none in a writer history or reader
 * cache; a soak without DDS clients is flat).
 *
 * A list entry also keeps its buffer's size, and the receive path grows a
 * reused entry in place: a sample of 129-256 bytes taken off the wire into
 * an entry of 128 is reallocated to 256 (serdata_default_append, 128-byte
 * chunks) and goes back to the list at 256. So a list filled with 128-byte
 * entries still grew, by 128 bytes per entry (about 1.1 MB in all), one
 * received command or request at a time (measured: docs/benchmarks.md,
 * Memory under churn). The write path never does that: a sample that does
 * not fit its entry is re-serialized into a 4 KB stream buffer
 * (ddsi_cdrstream.c, dds_ostream_grow), too big to go back to the list.
 *
 * All limits are compile-time constants with no configuration or QoS
 * behind them, so the fix here is to pay the bounded cost at once, with
 * entries as large as any reuse needs: build 8448 samples of 252 bytes
 * (see sample_of_pooled_max) through the receive path's constructor (ddsi_serdata_from_ser_iov,
 * which sizes a new buffer to the sample, where a write would round it to 128 or 4096), write them
 * into a transient-local KEEP_ALL writer of a private topic (each held with a history node), then
 * delete it: every one lands in the free lists, which are then full, of entries that never grow.
 * Costs the lists' size once full (8448 samples of about 390 bytes with their history nodes) at
 * once, which the server reached anyway after some hours of clients coming and going. What stays
 * unfilled is bounded and small: the three magazines of other threads (at most 768 entries of each
 * kind, about 0.4 MB).
 */
#include "dds_server_int.h"

#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include <dds/ddsi/ddsi_serdata.h>

/* Cyclone's two list limits (see above) plus a margin for the fill thread's magazine. */
#define FREELIST_FILL 8448
/* The largest buffer a sample free-list entry keeps (MAX_SIZE_FOR_POOL). */
#define POOLED_SAMPLE_MAX 256

/* The topic's sertype, which Cyclone does not hand out except with a
 * sample: write one and take it back as serialized data. */
static const struct ddsi_sertype *topic_sertype(dds_entity_t participant, dds_entity_t topic,
                                                const dds_qos_t *q, dds_entity_t w)
{
    const struct ddsi_sertype *type = NULL;
    dds_entity_t r = dds_create_reader(participant, topic, q, NULL);
    if (r < 0)
        return NULL;
    fieldsim_Request rq;
    memset(&rq, 0, sizeof rq);
    rq.overrides = (char *)"";
    struct ddsi_serdata *sd = NULL;
    dds_sample_info_t si;
    if (dds_write(w, &rq) == DDS_RETCODE_OK && dds_takecdr(r, &sd, 1, &si, 0) == 1) {
        type = sd->type; /* lives as long as the topic */
        ddsi_serdata_unref(sd);
    }
    dds_delete(r);
    return type;
}

/* The CDR (header included) of a Request of the largest size up to
 * POOLED_SAMPLE_MAX, found by lengthening its overrides string; its size in
 * *size. A list entry made from it keeps a buffer of that size less the
 * 4-byte CDR header, which must hold what any pooled sample needs: the
 * receive path takes an entry for samples of up to POOLED_SAMPLE_MAX bytes,
 * header included, so up to POOLED_SAMPLE_MAX - 4 bytes of data; a write
 * that does not fit leaves the list anyway (see above). Request ends in a
 * double, so its size moves in steps of 8 (252, then 260): 252 it is.
 * 0, or -1 when no length reaches POOLED_SAMPLE_MAX - 4. */
static int sample_of_pooled_max(const struct ddsi_sertype *type, unsigned char *cdr, uint32_t *size)
{
    char text[POOLED_SAMPLE_MAX];
    fieldsim_Request rq;
    memset(&rq, 0, sizeof rq);
    rq.overrides = text;
    *size = 0;
    for (size_t len = 0; len < sizeof text; len++) {
        memset(text, 'x', len);
        text[len] = 0;
        struct ddsi_serdata *sd = ddsi_serdata_from_sample(type, SDK_DATA, &rq);
        if (!sd)
            return -1;
        uint32_t n = ddsi_serdata_size(sd);
        if (n <= POOLED_SAMPLE_MAX) {
            ddsi_serdata_to_ser(sd, 0, n, cdr);
            *size = n;
        }
        ddsi_serdata_unref(sd);
        if (n > POOLED_SAMPLE_MAX)
            break;
    }
    return *size >= POOLED_SAMPLE_MAX - 4 ? 0 : -1;
}

void fs_dds_fill_freelists(dds_entity_t participant)
{
    char name[64];
    snprintf(name, sizeof name, "fieldsim_freelist_fill_%ld", (long)getpid());
    dds_entity_t topic = dds_create_topic(participant, &fieldsim_Request_desc, name, NULL, NULL);
    if (topic < 0)
        return; /* e.g. a secure domain whose governance does not allow it: no harm */
    dds_qos_t *q = dds_create_qos();
    dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
    dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
    dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
    dds_qset_durability_service(q, 0, DDS_HISTORY_KEEP_ALL, 0, DDS_LENGTH_UNLIMITED,
                                DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
    /* Nobody else uses this topic: a partition of its own keeps peers from
     * matching it while it exists. */
    const char *part = name;
    dds_qset_partition(q, 1, &part);
    dds_entity_t w = dds_create_writer(participant, topic, q, NULL);
    const struct ddsi_sertype *type = w >= 0 ? topic_sertype(participant, topic, q, w) : NULL;
    dds_delete_qos(q);
    unsigned char cdr[POOLED_SAMPLE_MAX];
    uint32_t size;
    if (type && sample_of_pooled_max(type, cdr, &size) == 0) {
        /* One key for all: one instance, every sample kept (KEEP_ALL). */
        const ddsrt_iovec_t iov = {.iov_base = cdr, .iov_len = size};
        for (uint32_t i = 0; i < FREELIST_FILL; i++) {
            struct ddsi_serdata *sd = ddsi_serdata_from_ser_iov(type, SDK_DATA, 1, &iov, size);
            if (!sd || dds_writecdr(w, sd) != DDS_RETCODE_OK) /* consumes sd */
                break;
        }
    }
    if (w >= 0)
        dds_delete(w); /* frees every sample and history node into the lists */
    dds_delete(topic);
}
