/* dds_peers.h — who wrote a sample: the participant behind a remote (or
 * local) writer and the role that writer was allowed to take.
 *
 * The DDS adapter never trusts the client_id string a sample carries: a
 * client is the pair (writer's participant GUID, client_id), and its role
 * comes from the partition of its Request writer. Without DDS Security the
 * GUID only stops the casual spoofer (another process using a name it read
 * off the wire); with DDS Security the participant is authenticated and the
 * access-control plugin only lets an identity create a writer in the
 * partitions its signed permissions document grants, so the partition is
 * the identity's role (docs/dds.md, "DDS Security").
 *
 * Roles by Request-writer partition:
 *   FS_DDS_PARTITION_ADMIN or the default partition  admin
 *   FS_DDS_PARTITION_OPERATOR                        operator
 *   any other partition                              observer (no requests)
 * A writer in several partitions gets the least of their roles.
 *
 * Threading: a cache is used from one thread at a time per call, guarded by
 * its own mutex (command readers' listeners may run on different Cyclone
 * threads). Lookups call dds_get_matched_publication_data, which takes
 * Cyclone locks but does no I/O.
 */
#ifndef FS_DDS_PEERS_H
#define FS_DDS_PEERS_H

#include <pthread.h>
#include <stdbool.h>

#include <dds/dds.h>

#define FS_DDS_PARTITION_ADMIN    "fieldsim.admin"
#define FS_DDS_PARTITION_OPERATOR "fieldsim.operator"

typedef enum fs_dds_role {
    FS_DDS_ROLE_OBSERVER = 0,
    FS_DDS_ROLE_OPERATOR = 1,
    FS_DDS_ROLE_ADMIN = 2
} fs_dds_role;

typedef struct fs_dds_peer {
    dds_guid_t participant; /* the writer's participant */
    fs_dds_role role;       /* from the writer's partitions */
} fs_dds_peer;

#define FS_DDS_PEER_CACHE 64

/* Publication handle -> peer, for the writers a reader saw recently. */
typedef struct fs_dds_peer_cache {
    pthread_mutex_t lock;
    struct {
        dds_instance_handle_t writer; /* 0 = empty */
        fs_dds_peer peer;
        unsigned long long used; /* for least-recently-used replacement */
    } slot[FS_DDS_PEER_CACHE];
    unsigned long long clock;
} fs_dds_peer_cache;

void fs_dds_peer_cache_init(fs_dds_peer_cache *c);
void fs_dds_peer_cache_destroy(fs_dds_peer_cache *c);

/* The peer behind `writer` as matched by `reader`. false when the writer is
 * no longer matched (gone between the sample and the lookup): the caller
 * drops the sample. A cached entry is trusted for as long as Cyclone keeps
 * the handle (handles are never reused within a process). */
bool fs_dds_peer_lookup(fs_dds_peer_cache *c, dds_entity_t reader, dds_instance_handle_t writer,
                        fs_dds_peer *out);

/* The role that a writer QoS's partitions give (see above). */
fs_dds_role fs_dds_role_of_partitions(const dds_qos_t *qos);

const char *fs_dds_role_name(fs_dds_role r);

#endif
