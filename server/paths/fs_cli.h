/* fs_cli.h — the two options every fieldsim program answers the same way
 * (GNU conventions): --help prints the usage on stdout and exits 0,
 * --version prints "prog (fieldsim) VERSION" (fs_version.h: the CMake
 * project version) and exits 0. Called first thing in main, before the
 * program's own option parsing; options after "--" are left alone.
 * Header-only so the controller examples built out of tree need no more
 * than the installed headers. */
#ifndef FS_CLI_H
#define FS_CLI_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fs_version.h"

static inline void fs_cli_standard(int argc, char **argv, const char *prog,
                                   void (*usage)(FILE *out))
{
    for (int i = 1; i < argc && strcmp(argv[i], "--") != 0; i++) {
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            usage(stdout);
            exit(0);
        }
        if (strcmp(argv[i], "--version") == 0 || strcmp(argv[i], "-V") == 0) {
            FS_PRINT_VERSION(prog);
            exit(0);
        }
    }
}

#endif
