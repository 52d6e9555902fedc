/* dds_server_test.h — an engine and the DDS server over it, started, as
 * the DDS tests that talk to a server build them: n workers, the test's
 * domain, the server's periods as fieldsimd's defaults (directory every
 * 0.2 s; creates default to dt 1 ms, rtf 1, 50 Hz states). */
#ifndef FS_DDS_SERVER_TEST_H
#define FS_DDS_SERVER_TEST_H

#include <stdint.h>
#include <stdio.h>

#include "dds_server.h"
#include "engine.h"

/* *engine and *server made and started (either may be set when it fails:
 * fs_test_dds_down frees what there is). 0, or -1 with the reason on
 * stderr. */
static inline int fs_test_dds_up(int domain, uint32_t server_id, unsigned n_workers,
                                 fs_engine **engine, fs_dds_server **server)
{
    char err[256] = "";
    fs_engine_config ec;
    fs_engine_config_default(&ec);
    ec.n_workers = n_workers;
    *server = NULL;
    *engine = fs_engine_create(&ec, err, sizeof err);
    if (!*engine || fs_engine_start(*engine) != FS_OK) {
        fprintf(stderr, "engine: %s\n", err);
        return -1;
    }
    fs_dds_server_config dc = {domain, server_id, 1, 0.2, 0.001, 1.0, 50.0};
    *server = fs_dds_server_create(*engine, &dc, err, sizeof err);
    if (!*server || fs_dds_server_start(*server, err, sizeof err)) {
        fprintf(stderr, "server: %s\n", err);
        return -1;
    }
    return 0;
}

/* Server first (it listens to the engine), then the engine. NULLs ok. */
static inline void fs_test_dds_down(fs_engine *engine, fs_dds_server *server)
{
    fs_dds_server_destroy(server);
    fs_engine_destroy(engine);
}

/* A writer on a topic of type desc that matches nobody (its name is its
 * own), in a participant of its own on domain: dds_lookup_instance on it
 * tells whether a key is still in the domain's instance map, which this
 * process shares with the server. *pp gets the participant (delete it). */
static inline dds_entity_t fs_test_key_probe(int domain, const dds_topic_descriptor_t *desc,
                                             dds_entity_t *pp)
{
    *pp = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
    dds_entity_t t = dds_create_topic(*pp, desc, "fieldsim_test_key_probe", NULL, NULL);
    return t < 0 ? t : dds_create_writer(*pp, t, NULL, NULL);
}

#endif
