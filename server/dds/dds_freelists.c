/* dds_freelists.c — fill Cyclone DDS's free lists once, at start-up.
 *
 * Why: Cyclone DDS 0.10 (Debian's) never returns two kinds of small objects
 * to malloc: serialized samples of up to 256 bytes (ddsi_serdata_default.c,
 * MAX_POOL_SIZE 8192 per domain) and writer-history nodes (dds_whc.c,
 * MAX_FREELIST_SIZE 8192). A freed one goes to a free list until the list
 * holds 8192; the lists are per-thread magazines, so an allocation on one
 * thread misses entries another thread freed, mallocs, and the list grows.
 * Under client churn the server's heap therefore rose by about 1-4 MB/h for
 * hours until the lists were full (heaptrack: the retained blocks were
 * 256-byte samples from every writer, ServerInfo, replies, unregisters, none
 * in a writer history or reader cache; a soak without DDS clients is flat).
 * Both limits are compile-time constants with no configuration or QoS
 * behind them, so the fix here is to pay the bounded cost at once: write
 * 8192 small samples into a transient-local KEEP_ALL writer of a private
 * topic (each write holds a sample and a history node), then delete it, and
 * every one of them lands in the free lists, which are then full. The heap
 * after warm-up is then flat, so a soak can judge our own allocations.
 * Costs about 5 MB, the lists' size once full, which the server reached
 * anyway after some hours of clients coming and going.
 */
#include "dds_server_int.h"

#include <stdio.h>
#include <string.h>
#include <unistd.h>

/* Cyclone's two limits (see above) plus a margin for the per-thread magazines. */
#define FREELIST_FILL 8448

void fs_dds_fill_freelists(dds_entity_t participant)
{
    char name[64];
    snprintf(name, sizeof name, "fieldsim_freelist_fill_%ld", (long)getpid());
    dds_entity_t topic = dds_create_topic(participant, &fieldsim_ServerInfo_desc, name, NULL, NULL);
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
    dds_delete_qos(q);
    if (w >= 0) {
        /* Small samples (buffered at 128 bytes). Samples of 129-256
         * bytes, which Cyclone buffers at 256 (the most an entry keeps),
         * made the fill itself allocate about 37 MB on the way, left free
         * but resident: measured, not worth it. */
        fieldsim_ServerInfo si;
        memset(&si, 0, sizeof si);
        for (uint32_t i = 0; i < FREELIST_FILL; i++) {
            si.server_id = i;
            if (dds_write(w, &si) != DDS_RETCODE_OK)
                break;
        }
        dds_delete(w); /* frees every sample and history node into the lists */
    }
    dds_delete(topic);
}
