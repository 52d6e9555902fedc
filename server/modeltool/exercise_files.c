/* exercise_files.c — exercise files by path or by shipped name. */
#include "exercise_files.h"

#include <dirent.h>
#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "exercise.h"
#include "fs_paths.h"

static int is_file(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

int fs_exercise_find(const char *arg, char *out, size_t cap)
{
    snprintf(out, cap, "%s", arg);
    if (is_file(arg) || strchr(arg, '/'))
        return is_file(arg) ? 0 : -1;
    char rel[PATH_MAX];
    snprintf(rel, sizeof rel, "exercises/%s", arg);
    if (fs_paths_data(rel, out, cap) == 0 && is_file(out))
        return 0;
    snprintf(rel, sizeof rel, "exercises/%s.json", arg);
    if (fs_paths_data(rel, out, cap) == 0 && is_file(out))
        return 0;
    snprintf(out, cap, "%s", arg);
    return -1;
}

static int by_name(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

int fs_exercise_list(FILE *out, char *err, size_t errlen)
{
    char dir[PATH_MAX];
    if (fs_paths_data("exercises", dir, sizeof dir) != 0) {
        snprintf(err, errlen, "no exercises directory in the data dir (fs_paths)");
        return -1;
    }
    DIR *d = opendir(dir);
    if (!d) {
        snprintf(err, errlen, "cannot read %s", dir);
        return -1;
    }
    char *names[256];
    int n = 0;
    for (struct dirent *e; (e = readdir(d)) != NULL && n < 256;) {
        size_t len = strlen(e->d_name);
        if (len > 5 && !strcmp(e->d_name + len - 5, ".json"))
            names[n++] = strndup(e->d_name, len - 5);
    }
    closedir(d);
    qsort(names, (size_t)n, sizeof names[0], by_name);
    int listed = 0;
    for (int i = 0; i < n; i++) {
        char path[PATH_MAX + 300], why[300];
        fs_exercise ex;
        snprintf(path, sizeof path, "%s/%s.json", dir, names[i]);
        if (names[i] && fs_exercise_load(path, &ex, why, sizeof why) == 0) {
            fprintf(out, "%-24s %-10s %s\n", names[i], ex.machine, ex.title);
            fs_exercise_free(&ex);
            listed++;
        } else if (names[i]) {
            fprintf(stderr, "fieldsim-model exercise list: %s: %s\n", path, why);
        }
        free(names[i]);
    }
    return listed;
}
