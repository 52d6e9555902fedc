/* dds_keyref.c — unregister a key from a writer whose history indexes it,
 * and hand back the instance-map reference Cyclone DDS 0.x keeps for it.
 *
 * Why: Cyclone keeps one entry per key in the domain's instance map
 * (ddsi_tkmap: the serialized key and a 24-byte instance, about 280 bytes),
 * shared by every writer history and reader cache holding that key, and
 * freed with the last reference. A writer history (dds_whc.c) takes a
 * reference when a key enters its index (the first write of the key) and,
 * in every 0.x release (0.10.2 is Debian's), never drops it: when the key
 * is unregistered the index entry is freed and its reference forgotten
 * (free_one_instance_from_idx; fixed upstream in 11.0, "Fix tkmap_instance
 * leak in WHC"). So every key a history ever indexed stayed in the map for
 * the life of the process: one InstanceInfo key per instance ever created
 * (the directory writer is transient-local, so its history indexes every
 * key), one Reply key per client id ever answered (the reply writer's
 * deadline makes its history take every write: dds_server.c). No QoS or
 * configuration avoids the index (transient-local and a deadline are what
 * the directory and the reply writer need), so the server returns the
 * reference itself, right after the unregister that forgot it.
 *
 * The reference is the history's only if the history held the key when it
 * was unregistered: it does from any successful write of the key until its
 * unregister, and the callers know that (they wrote the key and have not
 * unregistered it since). Returning a reference that was not forgotten
 * would free an entry another holder still uses, so callers that are not
 * sure call plain dds_unregister_instance. Needs Cyclone's own headers
 * (ddsi_*, as dds_freelists.c); with a Cyclone that fixed it (11.0 and
 * later) this file returns nothing.
 *
 * Threading: fs_dds_keyref_init at set-up; fs_dds_unregister_indexed from
 * the one thread that writes and unregisters on that writer (the service
 * thread).
 */
#include "dds_server_int.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <dds/ddsi/ddsi_domaingv.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsi/ddsi_tkmap.h>
#include <dds/ddsi/q_thread.h>
#include <dds/version.h>

#if DDS_VERSION_MAJOR == 0
#define HISTORY_FORGETS_REFERENCE 1
#else
#define HISTORY_FORGETS_REFERENCE 0
#endif

int fs_dds_keyref_init(fs_dds_keyref *k, dds_entity_t participant,
                       const dds_topic_descriptor_t *desc)
{
    memset(k, 0, sizeof *k);
    if (!HISTORY_FORGETS_REFERENCE)
        return 0;
    /* Cyclone hands out a topic's type only with a sample: write one on a
     * private topic of the same type (same serialization, so its keys are
     * the same map entries) and take it back serialized. The topic stays
     * (it keeps the type alive); its partition is its own, so nobody else
     * matches the writer or the reader. */
    char name[80];
    snprintf(name, sizeof name, "fieldsim_keyref_%s_%ld", desc->m_typename, (long)getpid());
    for (char *p = name; *p; p++)
        if (*p == ':')
            *p = '_';
    k->topic = dds_create_topic(participant, desc, name, NULL, NULL);
    if (k->topic < 0) {
        k->topic = 0;
        return -1;
    }
    dds_qos_t *q = dds_create_qos();
    dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
    const char *part = name;
    dds_qset_partition(q, 1, &part);
    dds_entity_t w = dds_create_writer(participant, k->topic, q, NULL);
    dds_entity_t r = dds_create_reader(participant, k->topic, q, NULL);
    dds_delete_qos(q);
    void *sample = calloc(1, desc->m_size);
    struct ddsi_serdata *sd = NULL;
    dds_sample_info_t si;
    if (w > 0 && r > 0 && sample && dds_write(w, sample) == DDS_RETCODE_OK &&
        dds_takecdr(r, &sd, 1, &si, 0) == 1) {
        k->type = sd->type; /* lives as long as the topic */
        ddsi_serdata_unref(sd);
    }
    free(sample);
    if (r > 0)
        dds_delete(r);
    if (w > 0)
        dds_delete(w);
    return k->type ? 0 : -1;
}

/* Drop the reference the history forgot for key: ours from the lookup and
 * the forgotten one. Awake for Cyclone's garbage collector while the map
 * entry is in hand (as Cyclone's own calls are). */
static void return_forgotten(const fs_dds_keyref *k, const void *key)
{
    struct ddsi_domaingv *gv = ddsrt_atomic_ldvoidp(&k->type->gv);
    if (!gv)
        return;
    struct thread_state *thr = lookup_thread_state();
    thread_state_awake(thr, gv);
    struct ddsi_serdata *sd = ddsi_serdata_from_sample(k->type, SDK_KEY, key);
    struct ddsi_tkmap_instance *tk = sd ? ddsi_tkmap_find(gv->m_tkmap, sd, false) : NULL;
    if (tk) {
        /* Ours and the forgotten one at least; anything less means the
         * caller was wrong about the history: then keep the entry. */
        bool forgotten_there = ddsrt_atomic_ld32(&tk->m_refc) >= 2;
        ddsi_tkmap_instance_unref(gv->m_tkmap, tk);
        if (forgotten_there)
            ddsi_tkmap_instance_unref(gv->m_tkmap, tk);
    }
    if (sd)
        ddsi_serdata_unref(sd);
    thread_state_asleep(thr);
}

dds_return_t fs_dds_unregister_indexed(const fs_dds_keyref *k, dds_entity_t writer, const void *key)
{
    dds_return_t rc = dds_unregister_instance(writer, key);
    if (rc == DDS_RETCODE_OK && k->type)
        return_forgotten(k, key);
    return rc;
}
