/* test_paths.c — fs_paths.h: runtime files are found from the binary.
 *
 * This test binary lives in <build>/tests/deploy, so its data dir is the
 * build tree's staged <build>/share/fieldsim (CMake passes the expected path
 * as FS_TEST_STAGED_DATADIR, computed independently of fs_paths.c), whatever
 * the working directory. The environment overrides and the config-dir rule
 * (the administrator's copy wins over the shipped default) are checked with
 * a temporary directory tree made here. */
#include <limits.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmocka.h>

#include "fs_paths.h"

static char *real(const char *p)
{
    static char buf[PATH_MAX];
    assert_non_null(realpath(p, buf));
    return buf;
}

static void datadir_is_found_from_the_binary_not_the_cwd(void **state)
{
    (void)state;
    unsetenv("FIELDSIM_DATADIR");
    char want[PATH_MAX];
    snprintf(want, sizeof want, "%s", real(FS_TEST_STAGED_DATADIR));
    char got[PATH_MAX];
    assert_int_equal(chdir("/"), 0);
    assert_int_equal(fs_paths_datadir(got, sizeof got), 0);
    assert_string_equal(real(got), want);
    assert_int_equal(chdir("/tmp"), 0);
    assert_int_equal(fs_paths_datadir(got, sizeof got), 0);
    assert_string_equal(real(got), want);
    /* the station and the default Cyclone config are in it */
    assert_int_equal(fs_paths_data("web/index.html", got, sizeof got), 0);
    assert_int_equal(access(got, R_OK), 0);
    assert_int_equal(fs_paths_data("no/such/file", got, sizeof got), -1);
    assert_string_equal(got, "");
    /* a build tree has no config dir of its own: the shipped default */
    unsetenv("FIELDSIM_CONFDIR");
    assert_int_equal(fs_paths_config("cyclonedds.xml", got, sizeof got), 0);
    char shipped[PATH_MAX + 32];
    snprintf(shipped, sizeof shipped, "%s/config/cyclonedds.xml", want);
    assert_string_equal(real(got), real(shipped));
}

static void write_file(const char *path)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs("x\n", f);
    fclose(f);
}

static void environment_and_config_dir(void **state)
{
    (void)state;
    char root[] = "/tmp/fs-paths-XXXXXX";
    assert_non_null(mkdtemp(root));
    char data[256], conf[256], p[PATH_MAX], got[PATH_MAX];
    snprintf(data, sizeof data, "%s/data", root);
    snprintf(conf, sizeof conf, "%s/conf", root);
    assert_int_equal(mkdir(data, 0700), 0);
    snprintf(p, sizeof p, "%s/config", data);
    assert_int_equal(mkdir(p, 0700), 0);
    snprintf(p, sizeof p, "%s/config/a.json", data);
    write_file(p);
    snprintf(p, sizeof p, "%s/config/b.json", data);
    write_file(p);
    assert_int_equal(mkdir(conf, 0700), 0);
    snprintf(p, sizeof p, "%s/a.json", conf);
    write_file(p);

    setenv("FIELDSIM_DATADIR", data, 1);
    setenv("FIELDSIM_CONFDIR", conf, 1);
    assert_int_equal(fs_paths_datadir(got, sizeof got), 0);
    assert_string_equal(got, data);
    /* a.json: the administrator's copy; b.json: only the shipped one */
    assert_int_equal(fs_paths_config("a.json", got, sizeof got), 0);
    snprintf(p, sizeof p, "%s/a.json", conf);
    assert_string_equal(got, p);
    assert_int_equal(fs_paths_config("b.json", got, sizeof got), 0);
    snprintf(p, sizeof p, "%s/config/b.json", data);
    assert_string_equal(got, p);
    assert_int_equal(fs_paths_config("c.json", got, sizeof got), -1);

    /* no config dir given: <prefix>/etc/fieldsim for a prefix that is not
     * the configured one (here <root>/share/fieldsim -> <root>/etc/fieldsim) */
    unsetenv("FIELDSIM_CONFDIR");
    snprintf(p, sizeof p, "%s/share", root);
    assert_int_equal(mkdir(p, 0700), 0);
    snprintf(p, sizeof p, "%s/share/fieldsim", root);
    assert_int_equal(mkdir(p, 0700), 0);
    setenv("FIELDSIM_DATADIR", p, 1);
    assert_int_equal(fs_paths_confdir(got, sizeof got), 0);
    snprintf(p, sizeof p, "%s/etc/fieldsim", root);
    assert_string_equal(got, p);

    /* a data dir that does not exist is an error, not a silent fallback */
    setenv("FIELDSIM_DATADIR", "/nonexistent/fieldsim", 1);
    assert_int_equal(fs_paths_datadir(got, sizeof got), -1);
    /* too small a buffer is an error with an empty result */
    setenv("FIELDSIM_DATADIR", data, 1);
    char tiny[4];
    assert_int_equal(fs_paths_datadir(tiny, sizeof tiny), -1);
    assert_string_equal(tiny, "");
    unsetenv("FIELDSIM_DATADIR");

    char cmd[PATH_MAX + 16];
    snprintf(cmd, sizeof cmd, "rm -rf %s", root);
    assert_int_equal(system(cmd), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(datadir_is_found_from_the_binary_not_the_cwd),
        cmocka_unit_test(environment_and_config_dir),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
