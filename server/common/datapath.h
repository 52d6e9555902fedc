/* datapath.h — where the files fieldsim ships beside its programs (config/,
 * the browser station) are found at run time: relative to the running
 * executable, never to the current directory, so a program started from
 * anywhere finds the same files.
 *
 * Search order for a relative name such as "config/joystick-shovel.json":
 *   1. <directory of the executable>/../share/fieldsim/<name>   (installed:
 *      <prefix>/bin/prog next to <prefix>/share/fieldsim/)
 *   2. <source directory>/<name>, the tree the program was built from (a
 *      program run from its build directory; compiled in as FS_SOURCE_DIR).
 *
 * Pure C, no allocation; any thread. */
#ifndef FS_DATAPATH_H
#define FS_DATAPATH_H

#include <stddef.h>

/* Write the first existing candidate for `name` into out (cap bytes) and
 * return 0; -1 if none exists (out then holds the installed candidate, for
 * the error message) or the name is absolute or climbs with "..". */
int fs_data_path(const char *name, char *out, size_t cap);

#endif
