/* gw_prom.h — Prometheus text-format output (exposition format 0.0.4):
 * families written with their HELP and TYPE once, then samples with
 * labels, label values escaped as the format requires; plus the metrics
 * every fieldsim process exports (fieldsim_build_info and the standard
 * process_* family of the Prometheus client libraries, read from /proc).
 *
 * Ownership: a gw_prom writes into the caller's buffer; when it runs out,
 * len keeps counting and truncated is set so the caller can retry bigger.
 * Threading: reentrant. */
#ifndef GW_PROM_H
#define GW_PROM_H

#include <stddef.h>
#include <stdint.h>

typedef struct gw_prom {
    char *buf;
    size_t cap, len; /* len may exceed cap: then truncated = 1 */
    int truncated;
} gw_prom;

void gw_prom_init(gw_prom *p, char *buf, size_t cap);
/* "# HELP name help\n# TYPE name type\n" */
void gw_prom_family(gw_prom *p, const char *name, const char *type, const char *help);
/* name{k1="v1",...} value — labels as n_labels pairs (key, value). */
void gw_prom_sample(gw_prom *p, const char *name, const char *const *labels, unsigned n_labels,
                    double value);
/* The same for a counter's exact integer value. */
void gw_prom_sample_u64(gw_prom *p, const char *name, const char *const *labels, unsigned n_labels,
                        uint64_t value);
/* A family with one unlabelled sample. */
void gw_prom_gauge(gw_prom *p, const char *name, const char *help, double v);
void gw_prom_counter(gw_prom *p, const char *name, const char *help, uint64_t v);

/* fieldsim_build_info{version,role} 1 and process_cpu_seconds_total,
 * process_resident_memory_bytes, process_virtual_memory_bytes,
 * process_open_fds, process_max_fds, process_start_time_seconds. */
void gw_prom_process(gw_prom *p, const char *role);

#endif
