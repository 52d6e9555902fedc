/* fs_paths.c — runtime file lookup relative to the binary (fs_paths.h). */
#define _GNU_SOURCE /* dladdr, Dl_info */
#include "fs_paths.h"

#include <dlfcn.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* Set by CMake (server/paths/CMakeLists.txt) from GNUInstallDirs. */
#ifndef FS_INSTALL_DATADIR_REL
#define FS_INSTALL_DATADIR_REL "share"
#endif
#ifndef FS_INSTALL_FULL_DATADIR
#define FS_INSTALL_FULL_DATADIR "/usr/local/share"
#endif
#ifndef FS_INSTALL_FULL_SYSCONFDIR
#define FS_INSTALL_FULL_SYSCONFDIR "/usr/local/etc"
#endif
#ifndef FS_INSTALL_SYSCONFDIR_REL
#define FS_INSTALL_SYSCONFDIR_REL "etc"
#endif

#define DATA_SUFFIX "/" FS_INSTALL_DATADIR_REL "/fieldsim"

static int is_dir(const char *p)
{
    struct stat st;
    return stat(p, &st) == 0 && S_ISDIR(st.st_mode);
}

static int put(char *out, size_t cap, const char *a, const char *b)
{
    int n = snprintf(out, cap, "%s%s", a, b ? b : "");
    if (n < 0 || (size_t)n >= cap) {
        if (cap)
            out[0] = 0;
        return -1;
    }
    return 0;
}

/* The absolute path of the file holding this code: a shared library's own
 * path from dladdr, the executable's from /proc/self/exe (dladdr names the
 * main program by argv[0], which may be relative to the working directory). */
static int this_object(char *out, size_t cap)
{
    Dl_info info;
    const char *name = NULL;
    if (dladdr((void *)&fs_paths_datadir, &info) && info.dli_fname && info.dli_fname[0] == '/')
        name = info.dli_fname;
    char buf[PATH_MAX];
    if (!name) {
        ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
        if (n <= 0)
            return -1;
        buf[n] = 0;
        name = buf;
    }
    char *real = realpath(name, NULL);
    int rc = put(out, cap, real ? real : name, NULL);
    free(real);
    return rc;
}

static void parent(char *p)
{
    char *slash = strrchr(p, '/');
    if (slash && slash != p)
        *slash = 0;
    else if (slash)
        p[1] = 0;
}

int fs_paths_datadir(char *out, size_t cap)
{
    const char *env = getenv("FIELDSIM_DATADIR");
    if (env && env[0])
        return is_dir(env) ? put(out, cap, env, NULL) : (put(out, cap, "", NULL), -1);
    char dir[PATH_MAX];
    if (this_object(dir, sizeof dir) == 0) {
        for (int up = 0; up < 4 && strcmp(dir, "/") != 0; up++) {
            parent(dir);
            char cand[PATH_MAX];
            if (put(cand, sizeof cand, strcmp(dir, "/") ? dir : "", DATA_SUFFIX) == 0 &&
                is_dir(cand))
                return put(out, cap, cand, NULL);
        }
    }
    if (is_dir(FS_INSTALL_FULL_DATADIR "/fieldsim"))
        return put(out, cap, FS_INSTALL_FULL_DATADIR "/fieldsim", NULL);
    put(out, cap, "", NULL);
    return -1;
}

static int exists(const char *p)
{
    return access(p, F_OK) == 0;
}

int fs_paths_data(const char *rel, char *out, size_t cap)
{
    char dir[PATH_MAX], p[PATH_MAX];
    if (fs_paths_datadir(dir, sizeof dir) ||
        snprintf(p, sizeof p, "%s/%s", dir, rel) >= (int)sizeof p || !exists(p)) {
        put(out, cap, "", NULL);
        return -1;
    }
    return put(out, cap, p, NULL);
}

int fs_paths_confdir(char *out, size_t cap)
{
    const char *env = getenv("FIELDSIM_CONFDIR");
    if (env && env[0])
        return put(out, cap, env, NULL);
    char dir[PATH_MAX];
    if (fs_paths_datadir(dir, sizeof dir))
        return put(out, cap, "", NULL), -1;
    /* the installed prefix has its configured sysconfdir (/etc for /usr) */
    if (strcmp(dir, FS_INSTALL_FULL_DATADIR "/fieldsim") == 0)
        return put(out, cap, FS_INSTALL_FULL_SYSCONFDIR "/fieldsim", NULL);
    /* a relocated prefix or a build tree: <prefix>/etc/fieldsim */
    size_t n = strlen(dir), s = strlen(DATA_SUFFIX);
    if (n >= s)
        dir[n - s] = 0;
    char p[PATH_MAX];
    if (snprintf(p, sizeof p, "%s/" FS_INSTALL_SYSCONFDIR_REL "/fieldsim", dir) >= (int)sizeof p)
        return put(out, cap, "", NULL), -1;
    return put(out, cap, p, NULL);
}

int fs_paths_config(const char *name, char *out, size_t cap)
{
    char dir[PATH_MAX], p[PATH_MAX];
    if (fs_paths_confdir(dir, sizeof dir) == 0 &&
        snprintf(p, sizeof p, "%s/%s", dir, name) < (int)sizeof p && exists(p))
        return put(out, cap, p, NULL);
    char rel[PATH_MAX];
    if (snprintf(rel, sizeof rel, "config/%s", name) >= (int)sizeof rel)
        return put(out, cap, "", NULL), -1;
    return fs_paths_data(rel, out, cap);
}
