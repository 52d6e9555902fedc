/* test_dds_pubq.c — the workers-to-publisher hand-off (server/dds/dds_pubq.h):
 * a full ring refuses without blocking, items come out in the order they
 * went in, and under several concurrent producers every item is either
 * popped exactly once, in its producer's order, or counted by that producer
 * as refused (pushed = popped + refused, an independent count on each side);
 * items pushed quietly (no wake-up: a worker's states before its pass ends)
 * reach a consumer that sleeps without a timeout to speak of once the
 * producer calls fs_dds_pubq_wake (a lost wake-up hangs the test).
 */
#include <pthread.h>
#include <setjmp.h>
#include <stdatomic.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "dds_pubq.h"

typedef struct item {
    uint32_t producer;
    uint32_t seq;
    unsigned char pad[1000]; /* about an IDL state sample */
} item;

static void test_full_ring_refuses_and_keeps_order(void **state)
{
    (void)state;
    fs_dds_pubq q;
    assert_int_equal(fs_dds_pubq_init(&q, 8, sizeof(item)), 0);
    item it = {0}, out;
    for (uint32_t i = 0; i < 8; i++) {
        it.seq = i;
        memset(it.pad, (int)i, sizeof it.pad);
        assert_int_equal(fs_dds_pubq_push(&q, &it), 0);
    }
    it.seq = 99;
    assert_int_equal(fs_dds_pubq_push(&q, &it), -1); /* full: refused, not waited */
    assert_int_equal(fs_dds_pubq_pop(&q, &out), 1);
    assert_int_equal(out.seq, 0);
    assert_int_equal(fs_dds_pubq_push(&q, &it), 0); /* one cell free again */
    for (uint32_t i = 1; i < 8; i++) {
        assert_int_equal(fs_dds_pubq_pop(&q, &out), 1);
        assert_int_equal(out.seq, i);
        assert_int_equal(out.pad[0], (unsigned char)i);
        assert_int_equal(out.pad[sizeof out.pad - 1], (unsigned char)i);
    }
    assert_int_equal(fs_dds_pubq_pop(&q, &out), 1);
    assert_int_equal(out.seq, 99);
    assert_int_equal(fs_dds_pubq_pop(&q, &out), 0); /* empty */
    fs_dds_pubq_fini(&q);
    assert_int_equal(fs_dds_pubq_init(&q, 6, sizeof(item)), -1); /* not a power of two */
}

enum { PRODUCERS = 4, PER_PRODUCER = 20000 };

typedef struct producer {
    fs_dds_pubq *q;
    uint32_t id;
    uint32_t refused; /* the producer's own count; read after join */
    atomic_int *done;
} producer;

static void *produce(void *arg)
{
    producer *p = arg;
    item it = {.producer = p->id};
    for (uint32_t i = 0; i < PER_PRODUCER; i++) {
        it.seq = i;
        it.pad[0] = (unsigned char)(i * 7u + p->id);
        if (fs_dds_pubq_push(p->q, &it) != 0)
            p->refused++;
    }
    atomic_fetch_add(p->done, 1);
    return NULL;
}

typedef struct tally {
    int64_t last[PRODUCERS];
    uint32_t popped[PRODUCERS];
} tally;

static void drain(fs_dds_pubq *q, tally *t)
{
    item out;
    while (fs_dds_pubq_pop(q, &out)) {
        assert_true(out.producer < PRODUCERS);
        assert_true((int64_t)out.seq > t->last[out.producer]); /* each producer's order */
        assert_int_equal(out.pad[0], (unsigned char)(out.seq * 7u + out.producer));
        t->last[out.producer] = out.seq;
        t->popped[out.producer]++;
    }
}

static void test_concurrent_producers_lose_nothing_unaccounted(void **state)
{
    (void)state;
    fs_dds_pubq q;
    assert_int_equal(fs_dds_pubq_init(&q, 256, sizeof(item)), 0);
    atomic_int done = 0;
    producer ps[PRODUCERS];
    pthread_t th[PRODUCERS];
    for (uint32_t i = 0; i < PRODUCERS; i++) {
        ps[i] = (producer){&q, i, 0, &done};
        pthread_create(&th[i], NULL, produce, &ps[i]);
    }
    tally t = {0};
    for (int i = 0; i < PRODUCERS; i++)
        t.last[i] = -1;
    while (atomic_load(&done) < PRODUCERS) {
        drain(&q, &t);
        fs_dds_pubq_wait(&q, 1000000);
    }
    drain(&q, &t); /* what the last pushes left */
    uint32_t refused = 0, popped = 0;
    for (int i = 0; i < PRODUCERS; i++) {
        pthread_join(th[i], NULL);
        assert_int_equal(t.popped[i] + ps[i].refused, PER_PRODUCER);
        refused += ps[i].refused;
        popped += t.popped[i];
    }
    print_message("popped %u, refused %u (ring of 256)\n", popped, refused);
    fs_dds_pubq_fini(&q);
}

enum { ROUNDS = 2000, BATCH = 5 };

typedef struct quiet_consumer {
    fs_dds_pubq *q;
    uint32_t popped;
    int in_order;
} quiet_consumer;

static void *consume_quiet(void *arg)
{
    quiet_consumer *c = arg;
    item out;
    while (c->popped < ROUNDS * BATCH) {
        while (fs_dds_pubq_pop(c->q, &out)) {
            c->in_order &= out.seq == c->popped;
            c->popped++;
        }
        if (c->popped < ROUNDS * BATCH) /* an hour: only a wake-up ends it */
            fs_dds_pubq_wait(c->q, (int64_t)3600 * 1000000000);
    }
    return NULL;
}

static void test_quiet_pushes_arrive_after_the_wake(void **state)
{
    (void)state;
    fs_dds_pubq q;
    assert_int_equal(fs_dds_pubq_init(&q, 64, sizeof(item)), 0);
    quiet_consumer c = {&q, 0, 1};
    pthread_t th;
    pthread_create(&th, NULL, consume_quiet, &c);
    item it = {.producer = 0};
    for (uint32_t r = 0; r < ROUNDS; r++) {
        for (uint32_t k = 0; k < BATCH; k++) {
            it.seq = r * BATCH + k;
            while (fs_dds_pubq_push_quiet(&q, &it) != 0) /* full: let the consumer catch up */
                fs_dds_pubq_wake(&q);
        }
        fs_dds_pubq_wake(&q); /* the pass is over */
    }
    pthread_join(th, NULL);
    assert_int_equal(c.popped, ROUNDS * BATCH);
    assert_true(c.in_order);
    fs_dds_pubq_fini(&q);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_full_ring_refuses_and_keeps_order),
        cmocka_unit_test(test_concurrent_producers_lose_nothing_unaccounted),
        cmocka_unit_test(test_quiet_pushes_arrive_after_the_wake),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
