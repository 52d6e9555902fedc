/* test_engine_lifecycle.c — instances come and go while others run;
 * placement spreads them over the workers; listeners get every lifecycle
 * event and, after removal, no more calls; publication follows the
 * instance's rate; stop/start freeze and resume; bad config is refused. */
#include <pthread.h>
#include <stdatomic.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "engine_test_util.h"

typedef struct counting_listener {
    atomic_int created, destroyed, changed;
    atomic_int removed, calls_after_removal;
    pthread_mutex_t mu;
    fs_instance_id watch; /* record this instance's states */
    uint64_t steps[64];
    uint64_t seqs[64];
    unsigned n;
    unsigned not_lockstep;          /* watched records not flagged lock-step */
    fs_instance_status last_status; /* of the last watched record */
    atomic_uint_least64_t records;  /* all instances */
} counting_listener;

static void on_state(void *user, const fs_state_record *rec)
{
    counting_listener *l = user;
    if (atomic_load(&l->removed))
        atomic_fetch_add(&l->calls_after_removal, 1);
    atomic_fetch_add(&l->records, 1);
    if (rec->id != l->watch || rec->step == 0) /* step 0: the initial publication */
        return;
    const toy_obs *ob = rec->obs;
    pthread_mutex_lock(&l->mu); /* short, uncontended: fine for a test listener */
    if (l->n < 64 && (uint64_t)ob->steps == rec->step) {
        l->steps[l->n] = rec->step;
        l->seqs[l->n] = rec->cmd_seq;
        l->n++;
    }
    l->not_lockstep += !rec->lockstep;
    l->last_status = rec->status;
    pthread_mutex_unlock(&l->mu);
}

static void on_event(void *user, fs_lifecycle_event ev, const fs_instance_info *info)
{
    counting_listener *l = user;
    assert_non_null(info);
    if (ev == FS_EVENT_CREATED)
        atomic_fetch_add(&l->created, 1);
    else if (ev == FS_EVENT_DESTROYED)
        atomic_fetch_add(&l->destroyed, 1);
    else
        atomic_fetch_add(&l->changed, 1);
}

static void listener_init(counting_listener *l)
{
    memset(l, 0, sizeof *l);
    pthread_mutex_init(&l->mu, NULL);
}

static fs_instance_id make(fs_engine *e, const fs_instance_options *o)
{
    toy_params p = toy_default_params();
    fs_instance_id id = 0;
    assert_int_equal(fs_engine_create_instance(e, &toy_model, &p, o, &id), FS_OK);
    return id;
}

typedef struct churn_arg {
    fs_engine *e;
    unsigned rounds, done;
} churn_arg;

static void *churn(void *p)
{
    churn_arg *c = p;
    toy_params tp = toy_default_params();
    for (unsigned i = 0; i < c->rounds; i++) {
        fs_instance_options o;
        fs_instance_options_default(&o);
        o.rtf = (i % 3 == 0) ? 0 : 1;
        fs_instance_id id;
        if (fs_engine_create_instance(c->e, &toy_model, &tp, &o, &id) != FS_OK)
            continue;
        toy_command cmd = {1, -1, i};
        fs_engine_command(c->e, id, FS_CLIENT_ID(FS_TRANSPORT_LOCAL, 5), i, &cmd, sizeof cmd);
        if (fs_engine_destroy_instance(c->e, id) == FS_OK)
            c->done++;
    }
    return NULL;
}

static void test_create_destroy_while_running(void **st)
{
    (void)st;
    enum { N = 16 };
    fs_engine *e = engine_with_workers(2);
    counting_listener l;
    listener_init(&l);
    fs_listener fl = {on_state, on_event, &l};
    assert_true(fs_engine_add_listener(e, &fl) >= 0);
    assert_int_equal(fs_engine_start(e), FS_OK);
    fs_instance_id ids[N];
    for (unsigned i = 0; i < N; i++)
        ids[i] = make(e, NULL);
    int ok;
    for (unsigned i = 0; i < N; i++) {
        WAIT_UNTIL(info_of(e, ids[i]).step > 5, WAIT_S, ok);
        assert_true(ok);
    }
    /* Placement spreads identical instances over both workers. */
    unsigned on0 = 0;
    for (unsigned i = 0; i < N; i++)
        on0 += info_of(e, ids[i]).worker == 0;
    assert_true(on0 >= N / 4 && on0 <= 3 * N / 4);

    /* Churn (create + command + destroy) on another thread meanwhile. */
    churn_arg c = {e, 200, 0};
    pthread_t t;
    pthread_create(&t, NULL, churn, &c);
    for (unsigned i = 1; i < N; i += 2)
        assert_int_equal(fs_engine_destroy_instance(e, ids[i]), FS_OK);
    for (unsigned i = 1; i < N; i += 2) {
        fs_instance_info info;
        assert_int_equal(fs_engine_instance_info(e, ids[i], &info), FS_ENOINST);
        assert_int_equal(fs_engine_destroy_instance(e, ids[i]), FS_ENOINST);
    }
    /* The others never stopped. */
    uint64_t before[N];
    for (unsigned i = 0; i < N; i += 2)
        before[i] = info_of(e, ids[i]).step;
    for (unsigned i = 0; i < N; i += 2) {
        WAIT_UNTIL(info_of(e, ids[i]).step > before[i] + 20, WAIT_S, ok);
        assert_true(ok);
    }
    pthread_join(t, NULL);
    assert_int_equal(c.done, c.rounds);
    assert_int_equal(fs_engine_list(e, NULL, 0), N / 2);
    fs_instance_info list[N];
    size_t n = fs_engine_list(e, list, N);
    assert_int_equal(n, N / 2);
    for (size_t i = 1; i < n; i++)
        assert_true(list[i - 1].id < list[i].id);
    assert_int_equal(list[0].id, ids[0]);
    assert_true(list[0].memory_bytes >= sizeof(toy_params) + 2 * sizeof(toy_state));
    assert_string_equal(list[0].model->name, "toy");

    /* Ids are not reused. */
    fs_instance_id fresh = make(e, NULL);
    for (unsigned i = 0; i < N; i++)
        assert_true(fresh != ids[i]);
    assert_int_equal(atomic_load(&l.created), N + c.rounds + 1);
    assert_int_equal(atomic_load(&l.destroyed), N / 2 + c.rounds);
    fs_engine_destroy(e); /* destroys the rest, telling the listener */
    assert_int_equal(atomic_load(&l.destroyed), N + c.rounds + 1);
}

static void test_publication_and_listener_removal(void **st)
{
    (void)st;
    fs_engine *e = engine_with_workers(2);
    counting_listener l;
    listener_init(&l);
    fs_listener fl = {on_state, on_event, &l};
    int h = fs_engine_add_listener(e, &fl);
    assert_true(h >= 0);
    fs_instance_options o;
    fs_instance_options_default(&o);
    o.lockstep = 1;
    o.lockstep_timeout_s = 1000;
    o.publish_hz = 0; /* every step */
    fs_instance_id ls = make(e, &o);
    l.watch = ls;
    fs_instance_options_default(&o);
    o.publish_hz = 50;
    fs_instance_id paced = make(e, &o);
    assert_int_equal(fs_engine_start(e), FS_OK);
    toy_command c = {0.5, -0.5, 0};
    assert_int_equal(
        fs_engine_command(e, ls, FS_CLIENT_ID(FS_TRANSPORT_LOCAL, 1), 41, &c, sizeof c), FS_OK);
    assert_int_equal(fs_engine_step(e, ls, 10), FS_OK);
    int ok;
    WAIT_UNTIL(info_of(e, ls).step == 10 && info_of(e, ls).publications >= 10, WAIT_S, ok);
    assert_true(ok);
    pthread_mutex_lock(&l.mu);
    assert_int_equal(l.n, 10); /* one record per step, each matching the model's count */
    for (unsigned i = 0; i < l.n; i++) {
        assert_int_equal(l.steps[i], i + 1);
        assert_int_equal(l.seqs[i], 41);
    }
    assert_int_equal(l.not_lockstep, 0);
    assert_int_equal(l.last_status, FS_STATUS_LOCKSTEP); /* the batch's end shows the hold */
    pthread_mutex_unlock(&l.mu);

    /* 50 Hz at 1 kHz: publication is decimated, not every step. */
    WAIT_UNTIL(info_of(e, paced).step >= 500, WAIT_S, ok);
    assert_true(ok);
    fs_instance_info pi = info_of(e, paced);
    assert_true(pi.publications >= 1);
    assert_true(pi.publications <= pi.step / 10 + 2);

    /* Changes reach the listener as events. */
    int changed = atomic_load(&l.changed);
    assert_int_equal(fs_engine_pause(e, paced), FS_OK);
    assert_int_equal(fs_engine_set_rtf(e, paced, 2.0), FS_OK);
    assert_true(atomic_load(&l.changed) >= changed + 2);

    /* After removal returns, no worker calls the listener again. */
    assert_int_equal(fs_engine_set_publish_hz(e, paced, 0), FS_OK);
    assert_int_equal(fs_engine_resume(e, paced), FS_OK);
    fs_engine_remove_listener(e, h);
    atomic_store(&l.removed, 1);
    uint64_t s = info_of(e, paced).step;
    WAIT_UNTIL(info_of(e, paced).step > s + 50, WAIT_S, ok);
    assert_true(ok);
    assert_int_equal(atomic_load(&l.calls_after_removal), 0);
    fs_engine_destroy(e);
}

/* A listener that misbehaves: calls that would wait for its own worker are
 * refused instead of deadlocking, and the engine keeps stepping. */
typedef struct rude_listener {
    fs_engine *e;
    fs_instance_id id;
    atomic_int calls, refused;
} rude_listener;

static void rude_on_state(void *user, const fs_state_record *rec)
{
    rude_listener *r = user;
    if (rec->id != r->id || atomic_fetch_add(&r->calls, 1) >= 3)
        return;
    toy_params p = toy_default_params();
    fs_instance_id other;
    int a = fs_engine_destroy_instance(r->e, rec->id);
    int b = fs_engine_create_instance(r->e, &toy_model, &p, NULL, &other);
    fs_listener again = {rude_on_state, NULL, r};
    int c = fs_engine_add_listener(r->e, &again);
    fs_engine_stop(r->e);    /* refused silently */
    fs_engine_destroy(r->e); /* refused silently */
    if (a == FS_ESTATE && b == FS_ESTATE && c == FS_ESTATE)
        atomic_fetch_add(&r->refused, 1);
}

static void test_listener_cannot_deadlock_its_worker(void **st)
{
    (void)st;
    fs_engine *e = engine_with_workers(2);
    rude_listener r = {e, 0, 0, 0};
    fs_instance_options o;
    fs_instance_options_default(&o);
    o.publish_hz = 0;
    r.id = make(e, &o);
    fs_listener l = {rude_on_state, NULL, &r};
    assert_true(fs_engine_add_listener(e, &l) >= 0);
    assert_int_equal(fs_engine_start(e), FS_OK);
    int ok;
    WAIT_UNTIL(atomic_load(&r.calls) >= 3, WAIT_S, ok);
    assert_true(ok);
    assert_int_equal(atomic_load(&r.refused), 3);
    uint64_t s = info_of(e, r.id).step;
    WAIT_UNTIL(info_of(e, r.id).step > s + 20, WAIT_S, ok); /* still stepping */
    assert_true(ok);
    assert_int_equal(fs_engine_list(e, NULL, 0), 1);
    fs_engine_destroy(e);
}

static void test_stop_start_and_bad_config(void **st)
{
    (void)st;
    char err[128] = "";
    fs_engine_config bad;
    fs_engine_config_default(&bad);
    bad.afap_slice_s = -1;
    assert_null(fs_engine_create(&bad, err, sizeof err));
    assert_true(strlen(err) > 0);

    fs_engine *e = engine_with_workers(2);
    toy_params p = toy_default_params();
    fs_instance_options o;
    fs_instance_options_default(&o);
    o.dt = -0.001;
    fs_instance_id id = 0;
    assert_int_equal(fs_engine_create_instance(e, &toy_model, &p, &o, &id), FS_EINVAL);
    o.dt = 0.001;
    o.rtf = -2;
    assert_int_equal(fs_engine_create_instance(e, &toy_model, &p, &o, &id), FS_EINVAL);

    fs_instance_id ids[4];
    for (unsigned i = 0; i < 4; i++)
        ids[i] = make(e, NULL);
    sleep_ms(10);
    assert_int_equal(info_of(e, ids[0]).step, 0); /* not started: nothing steps */
    assert_int_equal(fs_engine_start(e), FS_OK);
    assert_int_equal(fs_engine_start(e), FS_OK); /* idempotent */
    int ok;
    WAIT_UNTIL(info_of(e, ids[3]).step > 10, WAIT_S, ok);
    assert_true(ok);
    fs_engine_stop(e);
    fs_engine_stop(e);
    uint64_t frozen = info_of(e, ids[3]).step;
    sleep_ms(20);
    assert_int_equal(info_of(e, ids[3]).step, frozen);
    assert_int_equal(fs_engine_destroy_instance(e, ids[0]), FS_OK); /* while stopped */
    assert_int_equal(fs_engine_start(e), FS_OK);
    WAIT_UNTIL(info_of(e, ids[3]).step > frozen + 10, WAIT_S, ok);
    assert_true(ok);
    fs_worker_info wi;
    assert_int_equal(fs_engine_worker_info(e, 0, &wi), FS_OK);
    assert_int_equal(fs_engine_worker_info(e, 2, &wi), FS_EINVAL);
    assert_int_equal(fs_engine_n_workers(e), 2);
    fs_engine_destroy(e);
    fs_engine_destroy(NULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_create_destroy_while_running),
        cmocka_unit_test(test_publication_and_listener_removal),
        cmocka_unit_test(test_listener_cannot_deadlock_its_worker),
        cmocka_unit_test(test_stop_start_and_bad_config),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
