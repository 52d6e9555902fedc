/* test_dds_domain.c — fs_dds_private_domain (dds_domain.h): a claimed id
 * is this process's for its life, and other processes — the Python tests'
 * claim (tests/common/fs_domain.py) among them — get other ids while it
 * lasts. Each claimant here is a separate process holding its claim until
 * the test lets it go, which is the situation of tests running side by
 * side. */
#define _GNU_SOURCE /* pipe2 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>

#include <cmocka.h>
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include "dds_domain.h"

#define N_OTHERS 6

static void lock_path(int id, char *out, size_t cap)
{
    const char *dir = getenv("TMPDIR");
    snprintf(out, cap, "%s/fieldsim-dds-domain-%d.lock", dir && *dir ? dir : "/tmp", id);
}

static void test_a_claim_is_held_for_the_process(void **state)
{
    (void)state;
    const int id = fs_dds_private_domain();
    assert_in_range(id, FS_DDS_PRIVATE_DOMAIN_FIRST,
                    FS_DDS_PRIVATE_DOMAIN_FIRST + FS_DDS_PRIVATE_DOMAIN_COUNT - 1);
    assert_int_equal(fs_dds_private_domain(), id); /* the same id, not a second claim */
    /* Anyone else opening the lock file cannot take it while we live. */
    char path[512];
    lock_path(id, path, sizeof path);
    int fd = open(path, O_RDONLY);
    assert_true(fd >= 0);
    assert_int_equal(flock(fd, LOCK_EX | LOCK_NB), -1);
    assert_int_equal(errno, EWOULDBLOCK);
    close(fd);
}

/* A Python process claiming by tests/common/fs_domain.py: it prints its
 * id and keeps its claim until its stdin (our pipe) closes. */
typedef struct claimant {
    pid_t pid;
    int to_child; /* closing it lets the child end */
    int id;
} claimant;

static claimant python_claimant(void)
{
    claimant c = {-1, -1, -1};
    int in[2], out[2];
    /* close-on-exec: a later claimant must not inherit this one's pipe, or
     * this one's stdin would never close */
    assert_int_equal(pipe2(in, O_CLOEXEC), 0);
    assert_int_equal(pipe2(out, O_CLOEXEC), 0);
    c.pid = fork();
    assert_true(c.pid >= 0);
    if (c.pid == 0) {
        dup2(in[0], 0);
        dup2(out[1], 1);
        close(in[1]);
        close(out[0]);
        if (chdir(FS_TEST_COMMON_DIR) == 0)
            execl("/usr/bin/python3", "python3", "-c",
                  "import sys\nfrom fs_domain import private_domain\n"
                  "print(private_domain(), flush=True)\nsys.stdin.read()\n",
                  (char *)NULL);
        _exit(127);
    }
    close(in[0]);
    close(out[1]);
    c.to_child = in[1];
    char line[32] = {0};
    size_t n = 0;
    while (n + 1 < sizeof line) {
        ssize_t r = read(out[0], line + n, 1);
        if (r <= 0 || line[n] == '\n')
            break;
        n++;
    }
    close(out[0]);
    c.id = atoi(line);
    return c;
}

static void end_claimant(claimant *c)
{
    close(c->to_child);
    int st;
    waitpid(c->pid, &st, 0);
}

static void test_other_processes_get_other_ids(void **state)
{
    (void)state;
    if (access("/usr/bin/python3", X_OK) != 0)
        skip();
    const int mine = fs_dds_private_domain();
    claimant others[N_OTHERS];
    for (int i = 0; i < N_OTHERS; i++) {
        others[i] = python_claimant();
        assert_in_range(others[i].id, FS_DDS_PRIVATE_DOMAIN_FIRST,
                        FS_DDS_PRIVATE_DOMAIN_FIRST + FS_DDS_PRIVATE_DOMAIN_COUNT - 1);
        assert_int_not_equal(others[i].id, mine);
        for (int k = 0; k < i; k++)
            assert_int_not_equal(others[i].id, others[k].id);
    }
    /* A claim ends with its process: the lock of the first is free again. */
    const int freed = others[0].id;
    end_claimant(&others[0]);
    char path[512];
    lock_path(freed, path, sizeof path);
    int fd = open(path, O_RDONLY);
    assert_true(fd >= 0);
    assert_int_equal(flock(fd, LOCK_EX | LOCK_NB), 0);
    close(fd);
    for (int i = 1; i < N_OTHERS; i++)
        end_claimant(&others[i]);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_a_claim_is_held_for_the_process),
        cmocka_unit_test(test_other_processes_get_other_ids),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
