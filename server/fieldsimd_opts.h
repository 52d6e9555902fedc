/* fieldsimd_opts.h — fieldsimd's command line (getopt_long) and what it
 * changes in the configuration.
 *
 * Exit statuses of fieldsimd (also in --help and docs/deploy.md):
 *   0  stopped by SIGINT/SIGTERM, or --help / --version / --print-config
 *   1  a part failed to start (DDS, gateway, worker threads, metrics port)
 *   2  a bad option or configuration
 * Ownership: plain values; strings point into argv. Main thread only. */
#ifndef FIELDSIMD_OPTS_H
#define FIELDSIMD_OPTS_H

#include <jansson.h>
#include <stdint.h>

#include "config.h"

typedef enum fieldsimd_log_level {
    FIELDSIMD_LOG_ERROR = 0,
    FIELDSIMD_LOG_WARN = 1,
    FIELDSIMD_LOG_INFO = 2, /* the default */
    FIELDSIMD_LOG_DEBUG = 3
} fieldsimd_log_level;

typedef struct fieldsimd_opts {
    const char *config, *bind, *metrics_bind;
    const char *trace_hops; /* --trace-hops FILE, or NULL */
    long domain, server_id, workers, port, rt_priority, metrics_port; /* -1 = not given */
    long io_rt_priority;                                              /* -1 = not given */
    int no_dds, no_gateway, no_boot, gateway_only, print_config, pin_workers;
    fieldsimd_log_level log_level;
} fieldsimd_opts;

/* Parse argv. Returns 0; or exits 0 after --help / --version; or returns 2
 * with a one-line message on stderr. */
int fieldsimd_opts_parse(int argc, char **argv, fieldsimd_opts *o);

/* The command-line overrides applied to a loaded configuration (cfg's
 * fields) and, for the gateway, to a copy of its section: returns the
 * gateway config to start (caller json_decref's), or NULL for none. */
json_t *fieldsimd_opts_apply(const fieldsimd_opts *o, fs_config *cfg);

/* The effective configuration as JSON (what --print-config prints): cfg's
 * root with every command-line override written in, the gateway section as
 * it will start (or removed), and every secret (token values) masked. The
 * caller json_decref's it. */
json_t *fieldsimd_opts_effective(const fieldsimd_opts *o, const fs_config *cfg,
                                 const json_t *gw_cfg);

/* Cyclone DDS's log categories (DDS_LC_*) for a level: error = fatal and
 * error; warn = + warning (Cyclone's default); info = + info; debug = +
 * the trace categories of Cyclone's verbosity "fine" (config, discovery,
 * throttle). Pure. */
uint32_t fieldsimd_cyclone_log_mask(fieldsimd_log_level level);

/* Apply a level to Cyclone DDS: its log mask (dds_set_log_mask, the
 * messages on stderr), and at debug its tracing to stderr at verbosity
 * "fine" (appended to CYCLONEDDS_URI, so call before the first
 * participant). A Tracing section of the user's own CYCLONEDDS_URI stays. */
void fieldsimd_log_level_cyclone(fieldsimd_log_level level);

/* libwebsockets' log mask by level (error: errors; warn and info: errors and
 * warnings, the gateway's own default; debug: everything). Call after the
 * gateway started (it sets its default mask when it starts). */
void fieldsimd_log_level_lws(fieldsimd_log_level level);

#endif
