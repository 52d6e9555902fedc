/* gw_directory.h — backend rows (gw_backend.h) to the directory's JSON: the
 * instance and server objects of list_instances, list_servers and the
 * "directory" message (docs/protocol.md). The only place that knows those
 * keys.
 *
 * Threading: the service thread (the list calls go to the backend, which
 * answers there without blocking). Ownership: returned JSON and row arrays
 * belong to the caller (json_decref / free).
 */
#ifndef FS_GW_DIRECTORY_H
#define FS_GW_DIRECTORY_H

#include <stddef.h>
#include <jansson.h>

#include "gw_backend.h"

json_t *gw_encode_instance(const gw_instance_row *row);
json_t *gw_encode_instances(const gw_instance_row *rows, size_t n);
json_t *gw_encode_servers(const gw_server_row *rows, size_t n);

/* Every row the backend lists now (malloc'ed; *n of them; NULL when out of
 * memory, with *n = 0). */
gw_instance_row *gw_list_instances(const gw_backend *be, size_t *n);
gw_server_row *gw_list_servers(const gw_backend *be, size_t *n);

/* List and encode in one go. */
json_t *gw_directory_instances(const gw_backend *be);
json_t *gw_directory_servers(const gw_backend *be);

#endif
