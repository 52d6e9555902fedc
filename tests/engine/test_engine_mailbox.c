/* test_engine_mailbox.c — the triple-buffer mailbox on one thread: latest
 * wins, a take sees each post at most once, the consumer's slot is never the
 * one a producer writes next. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "mailbox.h"

typedef struct {
    double a;
    uint32_t n;
} cmd_t;

static _Alignas(16) unsigned char mem[1024];

static void test_initial_command_until_first_post(void **st)
{
    (void)st;
    fs_mailbox m;
    cmd_t init = {1.5, 7};
    fs_mailbox_init(&m, mem, sizeof init, &init);
    assert_true(fs_mailbox_bytes(sizeof init) <= sizeof mem);
    assert_int_equal(fs_mailbox_take(&m), 0);
    uint64_t seq = 99, client = 99;
    const cmd_t *c = fs_mailbox_front(&m, &seq, &client);
    assert_memory_equal(c, &init, sizeof init);
    assert_int_equal(seq, 0);
    assert_int_equal(client, 0);
}

static void test_latest_wins_and_taken_once(void **st)
{
    (void)st;
    fs_mailbox m;
    cmd_t init = {0, 0};
    fs_mailbox_init(&m, mem, sizeof init, &init);
    for (uint32_t i = 1; i <= 5; i++) {
        cmd_t c = {i * 0.5, i};
        fs_mailbox_post(&m, 100 + i, 42, &c);
    }
    assert_int_equal(fs_mailbox_take(&m), 1);
    uint64_t seq, client;
    const cmd_t *c = fs_mailbox_front(&m, &seq, &client);
    assert_int_equal(c->n, 5);
    assert_int_equal(seq, 105);
    assert_int_equal(client, 42);
    assert_int_equal(fs_mailbox_take(&m), 0); /* nothing new: keep the same command */
    c = fs_mailbox_front(&m, &seq, NULL);
    assert_int_equal(c->n, 5);
}

/* Alternating posts and takes: every take returns exactly the post before it,
 * and a post never overwrites the command the consumer is reading. */
static void test_alternating_posts_never_touch_front(void **st)
{
    (void)st;
    fs_mailbox m;
    cmd_t init = {0, 0};
    fs_mailbox_init(&m, mem, sizeof init, &init);
    for (uint32_t i = 1; i <= 1000; i++) {
        cmd_t c = {(double)i, i};
        fs_mailbox_post(&m, i, 1, &c);
        if (i % 3 == 0) {
            assert_int_equal(fs_mailbox_take(&m), 1);
            const cmd_t *f = fs_mailbox_front(&m, NULL, NULL);
            assert_int_equal(f->n, i);
            cmd_t copy = *f;
            cmd_t d = {-1.0, 0xFFFFFFFFu};
            fs_mailbox_post(&m, 0, 1, &d); /* two posts: both land in other slots */
            fs_mailbox_post(&m, 0, 1, &d);
            assert_memory_equal(fs_mailbox_front(&m, NULL, NULL), &copy, sizeof copy);
            assert_int_equal(fs_mailbox_take(&m), 1);
            assert_int_equal(((const cmd_t *)fs_mailbox_front(&m, NULL, NULL))->n, 0xFFFFFFFFu);
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_initial_command_until_first_post),
        cmocka_unit_test(test_latest_wins_and_taken_once),
        cmocka_unit_test(test_alternating_posts_never_touch_front),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
