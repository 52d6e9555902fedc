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
 * thread, or the destroying thread once it has stopped).
 */
#include "dds_server_int.h"

#include <dds/ddsi/ddsi_domaingv.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsi/ddsi_sertype.h>
#include <dds/ddsi/ddsi_tkmap.h>
#include <dds/ddsi/q_thread.h>
#include <dds/version.h>

#if DDS_VERSION_MAJOR == 0
#define HISTORY_FORGETS_REFERENCE 1
#else
#define HISTORY_FORGETS_REFERENCE 0
#endif

int fs_dds_keyref_init(fs_dds_keyref *k, dds_entity_t participant)
{
    k->gv = NULL;
    if (!HISTORY_FORGETS_REFERENCE)
        return 0;
    /* The domain's instance map hangs on the domain, which Cyclone hands
     * out only through a sample's type: take the participant's own entry
     * from a reader of the built-in participant topic (local, so no topic
     * of ours and nothing DDS Security's permissions would have to allow). */
    dds_entity_t r = dds_create_reader(participant, DDS_BUILTIN_TOPIC_DCPSPARTICIPANT, NULL, NULL);
    if (r < 0)
        return -1;
    struct ddsi_serdata *sd = NULL;
    dds_sample_info_t si;
    if (dds_takecdr(r, &sd, 1, &si, 0) == 1) {
        k->gv = ddsrt_atomic_ldvoidp(&sd->type->gv); /* lives as long as the domain */
        ddsi_serdata_unref(sd);
    }
    dds_delete(r);
    return k->gv ? 0 : -1;
}

/* Drop the reference the history forgot for the key of handle ih: ours
 * from the lookup and the forgotten one. Awake for Cyclone's garbage
 * collector while the map entry is in hand (as Cyclone's own calls are).
 * The lookup by handle scans the map (a few thousand entries at most: one
 * per live instance and client), once per destroyed instance or departed
 * client. */
static void return_forgotten(const fs_dds_keyref *k, dds_instance_handle_t ih)
{
    struct thread_state *thr = lookup_thread_state();
    thread_state_awake(thr, k->gv);
    struct ddsi_tkmap_instance *tk = ddsi_tkmap_find_by_id(k->gv->m_tkmap, ih);
    if (tk) {
        /* Ours and the forgotten one at least; anything less means the
         * caller was wrong about the history: then keep the entry. */
        bool forgotten_there = ddsrt_atomic_ld32(&tk->m_refc) >= 2;
        ddsi_tkmap_instance_unref(k->gv->m_tkmap, tk);
        if (forgotten_there)
            ddsi_tkmap_instance_unref(k->gv->m_tkmap, tk);
    }
    thread_state_asleep(thr);
}

dds_return_t fs_dds_unregister_indexed(const fs_dds_keyref *k, dds_entity_t writer, const void *key)
{
    /* the key's handle while the history still holds it */
    dds_instance_handle_t ih = k->gv ? dds_lookup_instance(writer, key) : DDS_HANDLE_NIL;
    dds_return_t rc = dds_unregister_instance(writer, key);
    if (rc == DDS_RETCODE_OK && ih != DDS_HANDLE_NIL)
        return_forgotten(k, ih);
    return rc;
}
