/* test_lat_timers.c — the latency rig's timer queue (clients/latency/
 * lat_timers.h) against a plain array scanned for its minimum, over random
 * sets, moves and removals, and the earliest-first order it hands out. */
#include "fs_test.h"

#include <stdlib.h>

#include "lat_timers.h"

/* The reference: every queued index with its deadline, scanned. */
typedef struct ref {
    double when[64];
    int queued[64];
} ref;

static double ref_min(const ref *r, int n)
{
    double m = INFINITY;
    for (int i = 0; i < n; i++)
        if (r->queued[i] && r->when[i] < m)
            m = r->when[i];
    return m;
}

static void test_matches_a_scan(void **st)
{
    (void)st;
    enum { N = 64 };
    lat_timers t;
    ref r = {0};
    assert_int_equal(lat_timers_init(&t, N), 0);
    assert_int_equal(lat_timers_first(&t), -1);
    srand(4242);
    for (int step = 0; step < 20000; step++) {
        int i = rand() % N;
        if (rand() % 4 == 0) {
            lat_timers_remove(&t, i);
            r.queued[i] = 0;
        } else {
            double w = (double)(rand() % 1000) * 1e-3; /* ties on purpose */
            lat_timers_set(&t, i, w);
            r.when[i] = w;
            r.queued[i] = 1;
        }
        int first = lat_timers_first(&t);
        double m = ref_min(&r, N);
        if (first < 0) {
            assert_true(isinf(m));
        } else {
            assert_true(r.queued[first]);
            assert_true(r.when[first] == m);
        }
    }
    lat_timers_fini(&t);
}

static void test_hands_out_earliest_first(void **st)
{
    (void)st;
    enum { N = 500 };
    lat_timers t;
    assert_int_equal(lat_timers_init(&t, N), 0);
    srand(7);
    for (int i = 0; i < N; i++)
        lat_timers_set(&t, i, (double)rand() / RAND_MAX);
    for (int i = 0; i < N; i += 3) /* move a third once more */
        lat_timers_set(&t, i, (double)rand() / RAND_MAX);
    double last = -1;
    int count = 0, i;
    while ((i = lat_timers_first(&t)) >= 0) {
        assert_true(t.when[i] >= last);
        last = t.when[i];
        lat_timers_remove(&t, i);
        lat_timers_remove(&t, i); /* twice: nothing */
        count++;
    }
    assert_int_equal(count, N);
    lat_timers_set(&t, N, 0.0); /* out of range: ignored */
    lat_timers_set(&t, -1, 0.0);
    assert_int_equal(lat_timers_first(&t), -1);
    lat_timers_fini(&t);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_matches_a_scan),
        cmocka_unit_test(test_hands_out_earliest_first),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
