/* test_engine_publish.c — what the publication hand-off tells listeners and
 * when: the first state after a new command is marked (cmd_fresh) and no
 * other is, whatever the publication rate; on_pass_end follows the states of
 * a pass on the same worker thread, and every state is followed by one; and
 * each worker steps on its own grid, shifted by index / n_workers of a period
 * against the others (so their passes do not start together). */
#include <pthread.h>
#include <stdatomic.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "engine_internal.h"
#include "engine_test_util.h"

/* ---- the grid (pure) ------------------------------------------------------ */

static void test_pace_base_is_the_next_point_of_the_shifted_grid(void **st)
{
    (void)st;
    const double p = 1e6; /* 1 ms */
    /* Phase 0: the next multiple of the period, now itself on the grid. */
    assert_int_equal(fs_pace_base(5000000, p, 0.0), 5000000);
    assert_int_equal(fs_pace_base(5000001, p, 0.0), 6000000);
    assert_int_equal(fs_pace_base(5999999, p, 0.0), 6000000);
    /* Phase 1/2: multiples of the period plus 0.5 ms. */
    assert_int_equal(fs_pace_base(5000000, p, 0.5), 5500000);
    assert_int_equal(fs_pace_base(5500000, p, 0.5), 5500000);
    assert_int_equal(fs_pace_base(5500001, p, 0.5), 6500000);
    /* Phase 1/4 of a 20 ms period, at a realistic CLOCK_MONOTONIC reading. */
    int64_t now = 33570037668123;
    int64_t b = fs_pace_base(now, 20e6, 0.25);
    assert_true(b >= now && b - now < 20000000);
    assert_int_equal((b - 5000000) % 20000000, 0);
    /* Sub-microsecond periods are not paced on a grid. */
    assert_int_equal(fs_pace_base(now, 500.0, 0.5), now);
}

/* ---- the workers' grids ------------------------------------------------------ */

static fs_instance *find(fs_engine *e, fs_instance_id id)
{
    for (unsigned s = 0; s < e->cfg.max_instances; s++)
        if (e->slots[s] && e->slots[s]->id == id)
            return e->slots[s];
    return NULL;
}

static void test_workers_step_on_grids_shifted_by_their_index(void **st)
{
    (void)st;
    enum { N = 6 };
    fs_engine *e = engine_with_workers(2);
    fs_instance_options o;
    fs_instance_options_default(&o); /* 1 ms steps at rtf 1 */
    fs_instance_id ids[N];
    toy_params prm = toy_default_params();
    for (int i = 0; i < N; i++)
        assert_int_equal(fs_engine_create_instance(e, &toy_model, &prm, &o, &ids[i]), FS_OK);
    assert_int_equal(fs_engine_start(e), FS_OK);
    int ok;
    for (int i = 0; i < N; i++) {
        WAIT_UNTIL(info_of(e, ids[i]).step >= 20, WAIT_S, ok);
        assert_true(ok);
    }
    fs_engine_stop(e); /* the workers are joined: their run state is ours to read */
    unsigned on[2] = {0, 0};
    for (int i = 0; i < N; i++) {
        fs_instance *in = find(e, ids[i]);
        assert_non_null(in);
        assert_true(in->worker < 2);
        on[in->worker]++;
        /* Worker 0 of 2 on the multiples of 1 ms, worker 1 half a period later
         * (the base moves on a slip or a mode change, always onto the grid). */
        int64_t expect_mod = in->worker == 0 ? 0 : 500000;
        assert_int_equal(in->run.pace_base_ns % 1000000, expect_mod);
    }
    assert_true(on[0] > 0 && on[1] > 0); /* placement used both */
    fs_engine_destroy(e);
}

/* ---- cmd_fresh and on_pass_end ---------------------------------------------- */

enum { MAX_RECS = 4096 };

typedef struct rec_log {
    fs_instance_id watch[2];
    pthread_mutex_t mu;
    struct {
        unsigned which;
        uint64_t seq;
        int fresh;
    } r[MAX_RECS];
    unsigned n;
    atomic_uint_least64_t states, states_before_pass_end, pass_ends, empty_pass_ends;
} rec_log;

static _Thread_local uint64_t tl_states; /* states since this thread's last pass end */

static void log_state(void *user, const fs_state_record *rec)
{
    rec_log *l = user;
    atomic_fetch_add(&l->states, 1);
    tl_states++;
    for (unsigned w = 0; w < 2; w++) {
        if (rec->id != l->watch[w])
            continue;
        pthread_mutex_lock(&l->mu); /* short, uncontended: fine for a test listener */
        if (l->n < MAX_RECS) {
            l->r[l->n].which = w;
            l->r[l->n].seq = rec->cmd_seq;
            l->r[l->n].fresh = rec->cmd_fresh;
            l->n++;
        }
        pthread_mutex_unlock(&l->mu);
    }
}

static void log_pass_end(void *user)
{
    rec_log *l = user;
    atomic_fetch_add(&l->pass_ends, 1);
    if (tl_states == 0) /* a pass end with no state of its own before it */
        atomic_fetch_add(&l->empty_pass_ends, 1);
    atomic_fetch_add(&l->states_before_pass_end, tl_states);
    tl_states = 0;
}

static uint64_t published_seq(fs_engine *e, fs_instance_id id)
{
    fs_state_record rec;
    (void)obs_of(e, id, &rec);
    return rec.cmd_seq;
}

static void test_the_first_state_with_a_new_command_is_marked_fresh(void **st)
{
    (void)st;
    static rec_log l;
    memset(&l, 0, sizeof l);
    pthread_mutex_init(&l.mu, NULL);
    fs_engine *e = engine_with_workers(2);
    fs_instance_options o;
    fs_instance_options_default(&o);
    toy_params prm = toy_default_params();
    o.publish_hz = 0; /* every step */
    assert_int_equal(fs_engine_create_instance(e, &toy_model, &prm, &o, &l.watch[0]), FS_OK);
    o.publish_hz = 50; /* every 20th step: the command waits for a publication */
    assert_int_equal(fs_engine_create_instance(e, &toy_model, &prm, &o, &l.watch[1]), FS_OK);
    fs_listener lis = {.on_state = log_state, .user = &l, .on_pass_end = log_pass_end};
    int h = fs_engine_add_listener(e, &lis);
    assert_true(h >= 0);
    fs_client_id me = FS_CLIENT_ID(FS_TRANSPORT_LOCAL, 1);
    for (unsigned w = 0; w < 2; w++)
        assert_int_equal(fs_engine_take_control(e, l.watch[w], me, 0), FS_OK);
    assert_int_equal(fs_engine_start(e), FS_OK);
    int ok;
    for (uint64_t seq = 1; seq <= 8; seq++) {
        toy_command c = {0.1 * (double)seq, 0.0, 0};
        for (unsigned w = 0; w < 2; w++)
            assert_int_equal(fs_engine_command(e, l.watch[w], me, seq, &c, sizeof c), FS_OK);
        for (unsigned w = 0; w < 2; w++) { /* published before the next command */
            WAIT_UNTIL(published_seq(e, l.watch[w]) == seq, WAIT_S, ok);
            assert_true(ok);
        }
    }
    fs_engine_stop(e);
    fs_engine_remove_listener(e, h);

    /* The expectation from the records alone: fresh exactly where an
     * instance's cmd_seq differs from its previous record's. */
    uint64_t prev[2] = {0, 0};
    unsigned fresh[2] = {0, 0}, recs[2] = {0, 0};
    assert_true(l.n < MAX_RECS);
    for (unsigned i = 0; i < l.n; i++) {
        unsigned w = l.r[i].which;
        int expect = l.r[i].seq != prev[w];
        assert_int_equal(l.r[i].fresh, expect);
        fresh[w] += (unsigned)l.r[i].fresh;
        recs[w]++;
        prev[w] = l.r[i].seq;
    }
    for (unsigned w = 0; w < 2; w++) {
        assert_int_equal(prev[w], 8);
        assert_true(fresh[w] >= 1 && fresh[w] <= 8); /* latest wins: seqs may be skipped */
        assert_true(recs[w] > fresh[w]);             /* and the other states are not marked */
    }
    /* Every state was followed by its worker's pass end, on that thread;
     * no pass end came without a state. */
    assert_true(atomic_load(&l.pass_ends) > 0);
    assert_int_equal(atomic_load(&l.empty_pass_ends), 0);
    assert_int_equal(atomic_load(&l.states_before_pass_end), atomic_load(&l.states));
    pthread_mutex_destroy(&l.mu);
    fs_engine_destroy(e);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_pace_base_is_the_next_point_of_the_shifted_grid),
        cmocka_unit_test(test_workers_step_on_grids_shifted_by_their_index),
        cmocka_unit_test(test_the_first_state_with_a_new_command_is_marked_fresh),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
