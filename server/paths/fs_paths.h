/* fs_paths.h — where fieldsim's runtime files are, found from the program
 * (or shared library) itself: never from the working directory, never from
 * the source tree a binary was built from.
 *
 * Two directories matter:
 *   data dir    read-only files shipped with fieldsim: the browser station
 *               ("web/"), default configs ("config/"), the IDL ("idl/"),
 *               the joystick mapping files ("mappings/"), the training
 *               exercises ("exercises/"). Installed at
 *               <prefix>/share/fieldsim; a build tree stages the same layout
 *               at <build>/share/fieldsim (symbolic links to the sources,
 *               made by CMake), so a binary finds it the same way in both.
 *   config dir  the files an administrator edits: /etc/fieldsim for a /usr
 *               install, <prefix>/etc/fieldsim otherwise. Optional.
 *
 * The data dir is the first that exists of:
 *   1. $FIELDSIM_DATADIR;
 *   2. <d>/share/fieldsim where <d> is the directory of the file that holds
 *      this code (the executable, or libfieldsim-client.so for a controller
 *      built out of tree) or one of its three parents: <prefix>/bin/x,
 *      <prefix>/lib/<multiarch>/x.so, <build>/server/x and
 *      <build>/clients/y/x all reach it;
 *   3. the data dir of the configured install prefix.
 * The config dir is $FIELDSIM_CONFDIR, else the one belonging to the prefix
 * of the data dir found.
 *
 * Threading: reentrant (no state). Ownership: results go into the caller's
 * buffer. Every function returns 0 on success and -1 when nothing exists
 * there (out is then an empty string) or the path does not fit.
 */
#ifndef FS_PATHS_H
#define FS_PATHS_H

#include <stddef.h>

/* The data dir (absolute, no trailing slash). */
int fs_paths_datadir(char *out, size_t cap);

/* <data dir>/<rel> when that file or directory exists. */
int fs_paths_data(const char *rel, char *out, size_t cap);

/* The config dir, whether or not it exists (-1 only when no data dir is
 * found and FIELDSIM_CONFDIR is unset). */
int fs_paths_confdir(char *out, size_t cap);

/* A configuration file by name: <config dir>/<name> when it exists (the
 * administrator's copy), else <data dir>/config/<name> (the shipped default). */
int fs_paths_config(const char *name, char *out, size_t cap);

#endif
