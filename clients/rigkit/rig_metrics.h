/* rig_metrics.h — one gauge from a server's Prometheus /metrics page, read
 * over plain HTTP on loopback (the soak watches the server's heap this way).
 *
 * Units: whatever the metric says (bytes for *_bytes). Threading: blocking,
 * reentrant; one short-lived connection per call, bounded by timeout_s.
 */
#ifndef FS_RIG_METRICS_H
#define FS_RIG_METRICS_H

/* GET http://host:port/metrics and parse the sample of the unlabelled
 * metric name into *out. 0, or -1 (unreachable, timeout, no such sample). */
int rig_metric_get(const char *host, int port, const char *name, double timeout_s, double *out);

/* The value of the unlabelled sample name in a Prometheus text page, or -1
 * when it has none (pure; comments and labelled samples are skipped). */
int rig_metric_parse(const char *page, const char *name, double *out);

#endif
