/* dds_qos.h — topic names and QoS of the fieldsim DDS API, in one place so
 * the server and every client agree (docs/dds.md lists them).
 *
 *   state       best-effort, volatile, keep-last 1 per instance (telemetry:
 *               a lost sample is superseded by the next one)
 *   command     reliable, volatile, keep-last 1 per instance (latest wins;
 *               discrete events are counters, so a replaced sample loses none)
 *   request,    reliable, volatile, keep-last 64 per client
 *   reply
 *   directory   reliable, transient-local, keep-last 1 per instance (a late
 *               joiner receives every live InstanceInfo / ServerInfo)
 *
 * Threading: the functions return new QoS objects; the caller deletes them
 * with dds_delete_qos. Any thread.
 */
#ifndef FS_DDS_QOS_H
#define FS_DDS_QOS_H

#include <stdint.h>
#include <dds/dds.h>

#define FS_DDS_TOPIC_REQUEST       "fieldsim_Request"
#define FS_DDS_TOPIC_REPLY         "fieldsim_Reply"
#define FS_DDS_TOPIC_INSTANCE_INFO "fieldsim_InstanceInfo"
#define FS_DDS_TOPIC_SERVER_INFO   "fieldsim_ServerInfo"

/* Global instance id on the wire: server id in the high 32 bits. */
#define FS_DDS_GID(server_id, local_id) (((uint64_t)(server_id) << 32) | (uint32_t)(local_id))
#define FS_DDS_GID_SERVER(gid)          ((uint32_t)((gid) >> 32))
#define FS_DDS_GID_LOCAL(gid)           ((uint32_t)((gid)&0xffffffffu))

#define FS_DDS_REQUEST_DEPTH 64

static inline dds_qos_t *fs_dds_qos_state(void)
{
    dds_qos_t *q = dds_create_qos();
    dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
    dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
    return q;
}

static inline dds_qos_t *fs_dds_qos_command(void)
{
    dds_qos_t *q = dds_create_qos();
    dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
    dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
    return q;
}

static inline dds_qos_t *fs_dds_qos_request(void)
{
    dds_qos_t *q = dds_create_qos();
    dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, FS_DDS_REQUEST_DEPTH);
    dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
    return q;
}

static inline dds_qos_t *fs_dds_qos_directory(void)
{
    dds_qos_t *q = dds_create_qos();
    dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
    dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
    return q;
}

/* Point Cyclone at cyclonedds.xml when CYCLONEDDS_URI is unset: the config
 * dir's copy, else the shipped default in the data dir (fs_paths.h; found
 * from the library's location, never the working directory). Call before
 * the first dds_create_participant. */
void fs_dds_default_uri(void);

#endif
