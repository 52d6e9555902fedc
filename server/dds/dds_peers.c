/* dds_peers.c — writer -> participant and role (dds_peers.h). */
#include "dds_peers.h"

#include <string.h>

void fs_dds_peer_cache_init(fs_dds_peer_cache *c)
{
    memset(c, 0, sizeof *c);
    pthread_mutex_init(&c->lock, NULL);
}

void fs_dds_peer_cache_destroy(fs_dds_peer_cache *c)
{
    pthread_mutex_destroy(&c->lock);
}

static fs_dds_role role_of_partition(const char *name)
{
    if (name[0] == '\0' || strcmp(name, FS_DDS_PARTITION_ADMIN) == 0)
        return FS_DDS_ROLE_ADMIN;
    if (strcmp(name, FS_DDS_PARTITION_OPERATOR) == 0)
        return FS_DDS_ROLE_OPERATOR;
    return FS_DDS_ROLE_OBSERVER;
}

fs_dds_role fs_dds_role_of_partitions(const dds_qos_t *qos)
{
    uint32_t n = 0;
    char **ps = NULL;
    if (!qos || !dds_qget_partition(qos, &n, &ps) || n == 0)
        return FS_DDS_ROLE_ADMIN; /* the default partition */
    fs_dds_role role = FS_DDS_ROLE_ADMIN;
    for (uint32_t i = 0; i < n; i++) {
        fs_dds_role r = role_of_partition(ps[i] ? ps[i] : "");
        if (r < role)
            role = r;
        dds_free(ps[i]);
    }
    dds_free(ps);
    return role;
}

const char *fs_dds_role_name(fs_dds_role r)
{
    switch (r) {
    case FS_DDS_ROLE_ADMIN:
        return "admin";
    case FS_DDS_ROLE_OPERATOR:
        return "operator";
    default:
        return "observer";
    }
}

static bool lookup_uncached(dds_entity_t reader, dds_instance_handle_t writer, fs_dds_peer *out)
{
    dds_builtintopic_endpoint_t *ep = dds_get_matched_publication_data(reader, writer);
    if (!ep)
        return false;
    out->participant = ep->participant_key;
    out->role = fs_dds_role_of_partitions(ep->qos);
    dds_builtintopic_free_endpoint(ep);
    return true;
}

bool fs_dds_peer_lookup(fs_dds_peer_cache *c, dds_entity_t reader, dds_instance_handle_t writer,
                        fs_dds_peer *out)
{
    if (writer == 0)
        return false;
    pthread_mutex_lock(&c->lock);
    int victim = 0;
    for (int i = 0; i < FS_DDS_PEER_CACHE; i++) {
        if (c->slot[i].writer == writer) {
            c->slot[i].used = ++c->clock;
            *out = c->slot[i].peer;
            pthread_mutex_unlock(&c->lock);
            return true;
        }
        if (c->slot[i].used < c->slot[victim].used)
            victim = i;
    }
    bool ok = lookup_uncached(reader, writer, out);
    if (ok) {
        c->slot[victim].writer = writer;
        c->slot[victim].peer = *out;
        c->slot[victim].used = ++c->clock;
    }
    pthread_mutex_unlock(&c->lock);
    return ok;
}
