/* datapath.c — see datapath.h. */
#include "datapath.h"

#include <stdio.h>
#include <string.h>
#include <unistd.h>

#ifndef FS_SOURCE_DIR
#define FS_SOURCE_DIR ""
#endif

static int exists(const char *path)
{
    return access(path, R_OK) == 0;
}

/* The executable's directory (from /proc/self/exe), or "" if unknown. */
static void exe_dir(char *out, size_t cap)
{
    char buf[4096];
    ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
    out[0] = '\0';
    if (n <= 0)
        return;
    buf[n] = '\0';
    char *slash = strrchr(buf, '/');
    if (!slash)
        return;
    *slash = '\0';
    snprintf(out, cap, "%s", buf);
}

int fs_data_path(const char *name, char *out, size_t cap)
{
    if (!name || !out || cap == 0)
        return -1;
    out[0] = '\0';
    if (name[0] == '/' || strstr(name, ".."))
        return -1;
    char dir[4096];
    exe_dir(dir, sizeof dir);
    int fit = 0;
    if (dir[0]) {
        fit = snprintf(out, cap, "%s/../share/fieldsim/%s", dir, name) < (int)cap;
        if (fit && exists(out))
            return 0;
    }
    if (FS_SOURCE_DIR[0]) {
        char src[4096];
        if (snprintf(src, sizeof src, "%s/%s", FS_SOURCE_DIR, name) < (int)sizeof src &&
            exists(src) && strlen(src) < cap) {
            memcpy(out, src, strlen(src) + 1);
            return 0;
        }
    }
    if (!fit)
        out[0] = '\0';
    return -1;
}
