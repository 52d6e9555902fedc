/* config.h — fieldsimd's configuration: config/fieldsimd.json, parsed and
 * validated once at start-up.
 *
 * The default file is embedded in the binary (fs_config_default_json), so
 * `fieldsimd` with no arguments runs. A file given with --config replaces it
 * entirely (it is not merged). Command-line flags then override single
 * values (see main.c).
 *
 * Schema (every key optional; defaults in brackets):
 *   "server":   {"id": 0            server id on the DDS domain, 1..2^32-1;
 *                                   0 derives one from host name and pid,
 *                "workers": 0        worker threads; 0 = one per core,
 *                "max_instances": 4096,
 *                "rt_priority": 0,   1..99: workers SCHED_FIFO (needs CAP_SYS_NICE)
 *                "pin_workers": false} worker i pinned to the i-th CPU of the process
 *   "defaults": {"dt": 0.001        s, step of a new instance,
 *                "rtf": 1.0         real-time factor (0 = as fast as possible;
 *                                   "rate" is its old spelling, still accepted),
 *                "publish_hz": 50}  state publication rate
 *   "dds":      {"enabled": true,
 *                "domain": 0        DDS domain id,
 *                "accept_any_create": true  handle creates addressed to server 0,
 *                "directory_period_s": 1.0  ServerInfo/InstanceInfo refresh,
 *                "rt_priority": 0   1..99: the publisher thread SCHED_FIFO
 *                                   (needs CAP_SYS_NICE; above the workers')}
 *   "instances": [{"machine": "forwarder"|"shovel", "count": 1,
 *                  "overrides": {"param": number|"text"}, "dt", "rtf",
 *                  "publish_hz"}]   created at start-up
 *   "gateway":  {...}               handed to the gateway as is (gateway.h);
 *                                   absent = no gateway.
 *   "record":   {"enabled": true    admins may record instances (the record op),
 *                "dir": "."         where recordings go (docs/recording.md),
 *                "all": false       record every instance from its creation,
 *                "state_hz": 50     state sample rate, sim-time Hz (0 = every step),
 *                "queue_bytes": 0   per-instance queue; 0 = the recorder's default,
 *                "compress": true}  zstd chunks
 * Unknown keys are errors (a typo must not silently fall back to a default).
 *
 * Ownership: fs_config owns `root` (a jansson reference); gateway and the
 * instances' overrides point into it. Not thread-safe; main owns it.
 */
#ifndef FS_CONFIG_H
#define FS_CONFIG_H

#include <stddef.h>
#include <stdint.h>
#include <stdbool.h>
#include <jansson.h>

#define FS_CONFIG_MAX_BOOT 64

typedef struct fs_config_boot {
    const char *machine; /* points into root */
    unsigned count;
    const json_t *overrides;     /* object or NULL; borrowed from root */
    double dt, rate, publish_hz; /* < 0 = use defaults */
} fs_config_boot;

typedef struct fs_config {
    json_t *root;

    uint32_t server_id;
    unsigned workers;
    unsigned max_instances;
    int rt_priority;
    bool pin_workers;

    double dt, rate, publish_hz;

    bool dds_enabled;
    int dds_domain;
    bool accept_any_create;
    double directory_period_s;
    int dds_rt_priority;

    fs_config_boot boot[FS_CONFIG_MAX_BOOT];
    unsigned n_boot;

    const json_t *gateway; /* borrowed from root; NULL = no gateway */

    bool record_enabled, record_all, record_compress;
    const char *record_dir; /* points into root, or "." */
    double record_state_hz;
    size_t record_queue_bytes;
} fs_config;

/* The embedded default (config/fieldsimd.json at build time). */
extern const char fs_config_default_json[];

/* Parse and validate JSON text (source names it in errors). Returns 0, or
 * -1 with a one-line reason in err; on failure cfg holds nothing to free. */
int fs_config_parse(fs_config *cfg, const char *text, const char *source, char *err, size_t errlen);

/* Read a file and parse it. */
int fs_config_load(fs_config *cfg, const char *path, char *err, size_t errlen);

void fs_config_free(fs_config *cfg);

#endif
