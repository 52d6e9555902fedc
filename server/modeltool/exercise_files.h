/* exercise_files.h — where fieldsim-model finds an exercise file: a path
 * as given, or the name of a shipped exercise in the data dir's
 * "exercises/" (server/paths/fs_paths.h: <prefix>/share/fieldsim/exercises
 * when installed, staged at <build>/share/fieldsim/exercises in a build),
 * so `fieldsim-model exercise run shovel-truck-easy` works from any
 * directory. Threading: reentrant. Ownership: results go into the caller's
 * buffer. */
#ifndef FS_EXERCISE_FILES_H
#define FS_EXERCISE_FILES_H

#include <stddef.h>
#include <stdio.h>

/* The file for `arg`: arg itself when it names an existing file; else, when
 * arg has no '/', <data dir>/exercises/<arg> or <arg>.json. Returns 0, or
 * -1 with out = arg (so the loader's error names what was asked for). */
int fs_exercise_find(const char *arg, char *out, size_t cap);

/* The shipped exercises, one line each: "<name>  <machine>  <title>", by
 * name. Returns the number listed, or -1 when there is no exercises dir
 * (message in err). */
int fs_exercise_list(FILE *out, char *err, size_t errlen);

#endif
