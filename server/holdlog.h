/* holdlog.h — one log line per hold (docs/protocol.md, "When the controller
 * goes away"): an engine listener that writes
 *   fieldsimd: instance 7 (forwarder) held: lease_released at t = 12.345 s
 * to stderr each time an instance's hold count grows, whatever route (a
 * gateway session, a DDS controller, a lock-step timeout) caused it. Lives
 * as long as the engine it listens to; fieldsimd's own. */
#ifndef FS_HOLDLOG_H
#define FS_HOLDLOG_H

#include "engine.h"

typedef struct fs_holdlog fs_holdlog;

/* Listen to e (capacity: the engine's max_instances). NULL on failure. */
fs_holdlog *fs_holdlog_start(fs_engine *e, unsigned capacity);
/* Stop listening and free. NULL is accepted. */
void fs_holdlog_stop(fs_holdlog *h);

#endif
