/* test_engine_commands.c — mailboxes and leases: only the holder's commands
 * apply (others counted), the applied command's seq is echoed in the state,
 * event counters survive latest-wins overwriting, and many producers
 * hammering one mailbox while the worker steps never tear a command. */
#include <pthread.h>
#include <stdatomic.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "engine_test_util.h"

static fs_instance_id make(fs_engine *e, const fs_instance_options *o)
{
    toy_params p = toy_default_params();
    fs_instance_id id = 0;
    assert_int_equal(fs_engine_create_instance(e, &toy_model, &p, o, &id), FS_OK);
    return id;
}

static toy_command cmd(double u, uint32_t kick)
{
    toy_command c = {u, -u, kick};
    return c;
}

/* Step a paused instance once and wait for the result. */
static void step1(fs_engine *e, fs_instance_id id)
{
    uint64_t s = info_of(e, id).step;
    assert_int_equal(fs_engine_step(e, id, 1), FS_OK);
    int ok;
    WAIT_UNTIL(info_of(e, id).step == s + 1 && info_of(e, id).status == FS_STATUS_PAUSED, WAIT_S,
               ok);
    assert_true(ok);
    fs_state_record rec;
    (void)obs_at_step(e, id, s + 1, &rec); /* and its publication reached the snapshot */
    assert_int_equal(rec.step, s + 1);
}

static void test_lease_only_holder_applies(void **st)
{
    (void)st;
    fs_engine *e = engine_with_workers(1);
    fs_instance_options o;
    fs_instance_options_default(&o);
    o.start_paused = 1;
    o.publish_hz = 0;
    fs_instance_id id = make(e, &o);
    assert_int_equal(fs_engine_start(e), FS_OK);
    fs_client_id a = FS_CLIENT_ID(FS_TRANSPORT_LOCAL, 1), b = FS_CLIENT_ID(FS_TRANSPORT_LOCAL, 2);
    toy_command c = cmd(1.0, 1);

    assert_int_equal(fs_engine_take_control(e, id, a, 0), FS_OK);
    assert_int_equal(fs_engine_take_control(e, id, a, 0), FS_OK); /* idempotent */
    assert_int_equal(fs_engine_take_control(e, id, b, 0), FS_ELEASE);
    assert_int_equal(info_of(e, id).lease_holder, a);
    assert_int_equal(fs_engine_command(e, id, b, 1, &c, sizeof c), FS_ENOTHOLDER);
    assert_int_equal(fs_engine_command(e, id, a, 7, &c, sizeof c), FS_OK);
    step1(e, id);
    fs_instance_info info = info_of(e, id);
    assert_int_equal(info.commands_rejected, 1);
    assert_int_equal(info.commands_received, 1);
    assert_int_equal(info.cmd_seq, 7);
    assert_int_equal(info.cmd_client, a);
    fs_state_record rec;
    toy_obs ob = obs_of(e, id, &rec);
    assert_int_equal(rec.cmd_seq, 7); /* echoed in the state record */
    assert_int_equal(rec.cmd_client, a);
    assert_int_equal(ob.kicks, 1);

    /* A non-holder's command changes nothing the model sees. */
    toy_command other = cmd(-5.0, 9);
    assert_int_equal(fs_engine_command(e, id, b, 8, &other, sizeof other), FS_ENOTHOLDER);
    step1(e, id);
    ob = obs_of(e, id, &rec);
    assert_int_equal(ob.kicks, 1);
    assert_int_equal(rec.cmd_seq, 7);
    assert_int_equal(info_of(e, id).commands_rejected, 2);

    assert_int_equal(fs_engine_release_control(e, id, b), FS_ENOTHOLDER);
    assert_int_equal(fs_engine_release_control(e, id, a), FS_OK);
    assert_int_equal(info_of(e, id).lease_holder, 0);
    /* No lease and not require_lease: anyone's command applies. */
    assert_int_equal(fs_engine_command(e, id, b, 9, &c, sizeof c), FS_OK);
    step1(e, id);
    assert_int_equal(info_of(e, id).cmd_seq, 9);

    assert_int_equal(fs_engine_take_control(e, id, a, 0), FS_OK);
    assert_int_equal(fs_engine_take_control(e, id, b, 1), FS_OK); /* forced takeover */
    assert_int_equal(info_of(e, id).lease_holder, b);
    assert_int_equal(fs_engine_client_gone(e, a, FS_HOLD_CLIENT_GONE), 0);
    assert_int_equal(fs_engine_client_gone(e, b, FS_HOLD_CLIENT_GONE), 1);
    assert_int_equal(info_of(e, id).lease_holder, 0);

    /* Bad arguments. */
    assert_int_equal(fs_engine_command(e, id, 0, 1, &c, sizeof c), FS_EINVAL);
    assert_int_equal(fs_engine_command(e, id, a, 1, &c, sizeof c - 1), FS_EINVAL);
    assert_int_equal(fs_engine_command(e, 12345, a, 1, &c, sizeof c), FS_ENOINST);
    assert_int_equal(fs_engine_take_control(e, id, 0, 0), FS_EINVAL);

    /* require_lease: nobody's commands until someone holds it. */
    o.require_lease = 1;
    fs_instance_id strict = make(e, &o);
    assert_int_equal(fs_engine_command(e, strict, a, 1, &c, sizeof c), FS_ENOTHOLDER);
    assert_int_equal(fs_engine_take_control(e, strict, a, 0), FS_OK);
    assert_int_equal(fs_engine_command(e, strict, a, 2, &c, sizeof c), FS_OK);
    step1(e, strict);
    assert_int_equal(info_of(e, strict).cmd_seq, 2);
    fs_engine_destroy(e);
}

/* The hold: computed from the instance's state and the command in effect
 * (the toy's hold is "no force, the kick counter last acted on"), posted
 * whoever holds the lease, with the seq of the command it replaces; the
 * kicks already counted never fire again. */
static void test_hold_carries_the_counter_and_seq(void **st)
{
    (void)st;
    fs_engine *e = engine_with_workers(1);
    fs_instance_options o;
    fs_instance_options_default(&o);
    o.start_paused = 1;
    o.publish_hz = 0;
    fs_instance_id id = make(e, &o);
    assert_int_equal(fs_engine_start(e), FS_OK);
    fs_client_id a = FS_CLIENT_ID(FS_TRANSPORT_LOCAL, 1);
    toy_command h;
    /* Before anything was applied: the hold of the initial state. */
    assert_int_equal(fs_engine_hold_command(e, id, &h, sizeof h), FS_OK);
    assert_int_equal(h.kick, 0);
    assert_true(h.u == 0.0 && h.u_check == 0.0);
    assert_int_equal(fs_engine_hold_command(e, id, &h, sizeof h - 1), FS_EINVAL);
    assert_int_equal(fs_engine_hold_command(e, 999, &h, sizeof h), FS_ENOINST);

    assert_int_equal(fs_engine_take_control(e, id, a, 0), FS_OK);
    toy_command c = cmd(3.0, 4); /* four kicks at once */
    assert_int_equal(fs_engine_command(e, id, a, 11, &c, sizeof c), FS_OK);
    step1(e, id);
    fs_state_record rec;
    assert_int_equal(obs_of(e, id, &rec).kicks, 4);
    assert_int_equal(fs_engine_hold_command(e, id, &h, sizeof h), FS_OK);
    assert_int_equal(h.kick, 4);
    assert_true(h.u == 0.0);

    /* Posted while a lease is held by someone else (the controller that went
     * away): it applies, the echo keeps seq 11, no kick fires. */
    assert_int_equal(fs_engine_hold(e, id, FS_HOLD_CONNECTION_LOST, a), FS_OK);
    step1(e, id);
    step1(e, id);
    toy_obs ob = obs_of(e, id, &rec);
    assert_int_equal(ob.kicks, 4);
    assert_int_equal(ob.torn, 0);
    assert_int_equal(rec.cmd_seq, 11);
    assert_int_equal(info_of(e, id).cmd_client, a);
    assert_int_equal(fs_engine_hold(e, 999, FS_HOLD_CONNECTION_LOST, a), FS_ENOINST);
    fs_engine_destroy(e);
}

/* Every lease change holds (docs/protocol.md, "When the controller goes
 * away"): release, forced take and client_gone, each with its reason, the
 * step it took effect and a count; what the departed controller still had in
 * the mailbox is dropped (its kick never fires); the next controller's
 * command ends the hold; a plain take of a free lease does not hold. */
static void test_hold_on_lease_changes(void **st)
{
    (void)st;
    fs_engine *e = engine_with_workers(1);
    fs_instance_options o;
    fs_instance_options_default(&o);
    o.start_paused = 1;
    o.publish_hz = 0;
    fs_instance_id id = make(e, &o);
    assert_int_equal(fs_engine_start(e), FS_OK);
    fs_client_id a = FS_CLIENT_ID(FS_TRANSPORT_LOCAL, 1), b = FS_CLIENT_ID(FS_TRANSPORT_LOCAL, 2),
                 c = FS_CLIENT_ID(FS_TRANSPORT_LOCAL, 3);
    fs_state_record rec;
    assert_int_equal(fs_engine_take_control(e, id, a, 0), FS_OK);
    toy_command k1 = cmd(0.0, 1), k2 = cmd(0.0, 2);
    assert_int_equal(fs_engine_command(e, id, a, 1, &k1, sizeof k1), FS_OK);
    step1(e, id);
    assert_int_equal(obs_of(e, id, &rec).kicks, 1);
    assert_int_equal(info_of(e, id).hold_reason, FS_HOLD_NONE);

    /* a's last command is still in the mailbox when a lets go. */
    assert_int_equal(fs_engine_command(e, id, a, 2, &k2, sizeof k2), FS_OK);
    uint64_t step_at = info_of(e, id).step;
    assert_int_equal(fs_engine_release_control(e, id, a), FS_OK);
    step1(e, id);
    fs_instance_info in = info_of(e, id);
    assert_int_equal(in.hold_reason, FS_HOLD_LEASE_RELEASED);
    assert_true(in.held_since == (double)step_at * in.dt);
    assert_int_equal(in.holds, 1);
    assert_int_equal(obs_of(e, id, &rec).kicks, 1); /* the dropped kick never fired */
    assert_true(rec.cmd_seq >= 1);                  /* the echo never goes back */

    /* b takes the free lease (no hold) and commands from the held command. */
    assert_int_equal(fs_engine_take_control(e, id, b, 0), FS_OK);
    toy_command from_hold;
    assert_int_equal(fs_engine_hold_command(e, id, &from_hold, sizeof from_hold), FS_OK);
    assert_int_equal(from_hold.kick, 1);
    assert_int_equal(fs_engine_command(e, id, b, 1, &from_hold, sizeof from_hold), FS_OK);
    step1(e, id);
    in = info_of(e, id);
    assert_int_equal(in.hold_reason, FS_HOLD_NONE);
    assert_int_equal(in.holds, 1);

    /* An admin takes it by force: b's control ended. */
    assert_int_equal(fs_engine_take_control(e, id, c, 1), FS_OK);
    step1(e, id);
    assert_int_equal(info_of(e, id).hold_reason, FS_HOLD_LEASE_FORCED);
    /* The admin's transport reports it gone. */
    assert_int_equal(fs_engine_client_gone(e, c, FS_HOLD_CONTROLLER_LOST), 1);
    step1(e, id);
    in = info_of(e, id);
    assert_int_equal(in.hold_reason, FS_HOLD_CONTROLLER_LOST);
    assert_int_equal(in.holds, 3);
    assert_int_equal(obs_of(e, id, &rec).kicks, 1);

    uint64_t n[FS_HOLD_N];
    fs_engine_hold_counts(e, n);
    assert_int_equal(n[FS_HOLD_LEASE_RELEASED], 1);
    assert_int_equal(n[FS_HOLD_LEASE_FORCED], 1);
    assert_int_equal(n[FS_HOLD_CONTROLLER_LOST], 1);
    assert_int_equal(n[FS_HOLD_LOCKSTEP_TIMEOUT], 0);
    assert_string_equal(fs_hold_reason_name(FS_HOLD_LEASE_FORCED), "lease_forced");
    assert_int_equal(fs_engine_hold(e, id, FS_HOLD_NONE, 0), FS_EINVAL);
    assert_int_equal(fs_engine_hold(e, id, FS_HOLD_N, 0), FS_EINVAL);
    fs_engine_destroy(e);
}

/* A lock-step controller that stops stepping: the instance holds (its
 * force command replaced: no more drive) before it falls back to running. */
static void test_hold_on_lockstep_timeout(void **st)
{
    (void)st;
    fs_engine *e = engine_with_workers(1);
    fs_instance_options o;
    fs_instance_options_default(&o);
    o.lockstep = 1;
    o.lockstep_timeout_s = 0.05;
    o.publish_hz = 0;
    fs_instance_id id = make(e, &o);
    assert_int_equal(fs_engine_start(e), FS_OK);
    fs_client_id a = FS_CLIENT_ID(FS_TRANSPORT_LOCAL, 1);
    assert_int_equal(fs_engine_take_control(e, id, a, 0), FS_OK);
    toy_command push = cmd(5.0, 0);
    assert_int_equal(fs_engine_command(e, id, a, 1, &push, sizeof push), FS_OK);
    assert_int_equal(fs_engine_step(e, id, 10), FS_OK);
    int ok;
    WAIT_UNTIL(info_of(e, id).lockstep_timeouts == 1, WAIT_S, ok);
    assert_true(ok);
    fs_instance_info in = info_of(e, id);
    assert_int_equal(in.hold_reason, FS_HOLD_LOCKSTEP_TIMEOUT);
    assert_int_equal(in.holds, 1);
    assert_true(in.held_since >= 10 * in.dt - 1e-12);
    toy_command h;
    WAIT_UNTIL(fs_engine_hold_command(e, id, &h, sizeof h) == FS_OK && h.u == 0.0, WAIT_S, ok);
    assert_true(ok); /* the command in effect is the hold: no force */
    uint64_t n[FS_HOLD_N];
    fs_engine_hold_counts(e, n);
    assert_int_equal(n[FS_HOLD_LOCKSTEP_TIMEOUT], 1);
    fs_engine_destroy(e);
}

typedef struct producer_arg {
    fs_engine *e;
    fs_instance_id id;
    fs_client_id client;
    unsigned n;
    unsigned index;
    unsigned ok, rejected;
} producer_arg;

/* Events not lost: one producer posts kick counters 1..N far faster than the
 * instance steps; intermediate commands are overwritten, yet the model acts
 * on every kick because each command carries the running count. */
static void *kick_producer(void *p)
{
    producer_arg *a = p;
    for (unsigned i = 1; i <= a->n; i++) {
        toy_command c = cmd(1e-6 * i, i);
        if (fs_engine_command(a->e, a->id, a->client, i, &c, sizeof c) == FS_OK)
            a->ok++;
    }
    return NULL;
}

static void test_events_not_lost_under_latest_wins(void **st)
{
    (void)st;
    fs_engine *e = engine_with_workers(2);
    fs_instance_options o;
    fs_instance_options_default(&o);
    o.publish_hz = 0;
    fs_instance_id id = make(e, &o);
    assert_int_equal(fs_engine_start(e), FS_OK);
    producer_arg a = {e, id, FS_CLIENT_ID(FS_TRANSPORT_LOCAL, 3), 200000, 0, 0, 0};
    pthread_t t;
    pthread_create(&t, NULL, kick_producer, &a);
    pthread_join(t, NULL);
    assert_int_equal(a.ok, a.n);
    int ok;
    WAIT_UNTIL(obs_of(e, id, NULL).kicks == a.n, WAIT_S, ok);
    assert_true(ok);
    fs_state_record rec;
    toy_obs ob = obs_of(e, id, &rec);
    assert_int_equal(ob.kicks, a.n); /* every event, exactly once */
    assert_int_equal(rec.cmd_seq, a.n);
    fs_instance_info info = info_of(e, id);
    assert_int_equal(info.commands_received, a.n);
    /* Latest wins: the worker took far fewer commands than were posted. */
    assert_true(info.commands_applied < info.commands_received);
    assert_true(info.commands_applied >= 1);
    fs_engine_destroy(e);
}

/* Posts until n commands were accepted (the flipper's lease makes some fail). */
static void *hammer(void *p)
{
    producer_arg *a = p;
    for (unsigned i = 1; a->ok < a->n; i++) {
        toy_command c = cmd(1e6 * a->index + i, 0);
        int rc = fs_engine_command(a->e, a->id, a->client, i, &c, sizeof c);
        if (rc == FS_OK)
            a->ok++;
        else if (rc == FS_ENOTHOLDER)
            a->rejected++;
        else
            break;
    }
    return NULL;
}

typedef struct flipper_arg {
    fs_engine *e;
    fs_instance_id id;
    atomic_int stop;
    unsigned flips;
} flipper_arg;

/* Takes and releases the lease as its own client while producers hammer, and
 * reads info/list/snapshot meanwhile. */
static void *flipper(void *p)
{
    flipper_arg *f = p;
    fs_client_id me = FS_CLIENT_ID(FS_TRANSPORT_LOCAL, 999);
    fs_instance_info list[4];
    toy_obs ob;
    fs_state_record rec;
    while (!atomic_load(&f->stop)) {
        if (fs_engine_take_control(f->e, f->id, me, 0) == FS_OK) {
            f->flips++;
            sleep_ms(0.2);
            fs_engine_release_control(f->e, f->id, me);
        }
        (void)fs_engine_list(f->e, list, 4);
        (void)fs_engine_snapshot(f->e, f->id, &rec, &ob, sizeof ob);
        sleep_ms(0.2);
    }
    return NULL;
}

static void test_many_producers_hammer_one_mailbox(void **st)
{
    (void)st;
    enum { P = 4, N = 50000 };
    fs_engine *e = engine_with_workers(1);
    fs_instance_options o;
    fs_instance_options_default(&o);
    o.rtf = 0; /* the worker reads the mailbox as often as it can */
    o.publish_hz = 0;
    fs_instance_id id = make(e, &o);
    assert_int_equal(fs_engine_start(e), FS_OK);
    producer_arg a[P];
    pthread_t t[P], ft;
    flipper_arg f = {e, id, 0, 0};
    atomic_init(&f.stop, 0);
    pthread_create(&ft, NULL, flipper, &f);
    for (unsigned i = 0; i < P; i++) {
        a[i] = (producer_arg){e, id, FS_CLIENT_ID(FS_TRANSPORT_LOCAL, 10 + i), N, i + 1, 0, 0};
        pthread_create(&t[i], NULL, hammer, &a[i]);
    }
    unsigned ok_total = 0, rejected_total = 0;
    for (unsigned i = 0; i < P; i++) {
        pthread_join(t[i], NULL);
        ok_total += a[i].ok;
        rejected_total += a[i].rejected;
    }
    atomic_store(&f.stop, 1);
    pthread_join(ft, NULL);
    assert_int_equal(ok_total, P * N);

    uint64_t s = info_of(e, id).step;
    int ok;
    WAIT_UNTIL(info_of(e, id).step > s + 100, WAIT_S, ok); /* later steps are published */
    assert_true(ok);
    toy_obs ob = obs_of(e, id, NULL);
    assert_int_equal(ob.torn, 0); /* never a half-written command */
    fs_instance_info info = info_of(e, id);
    assert_int_equal(info.commands_received, ok_total);
    assert_int_equal(info.commands_rejected, rejected_total);
    assert_true(info.commands_applied >= 1 && info.commands_applied <= ok_total);
    /* The command in effect is one that some producer actually posted. */
    int found = 0;
    for (unsigned i = 0; i < P; i++)
        found |= info.cmd_client == a[i].client && info.cmd_seq >= 1 &&
                 info.cmd_seq <= N + a[i].rejected;
    assert_true(found);
    fs_engine_destroy(e);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_lease_only_holder_applies),
        cmocka_unit_test(test_hold_carries_the_counter_and_seq),
        cmocka_unit_test(test_hold_on_lease_changes),
        cmocka_unit_test(test_hold_on_lockstep_timeout),
        cmocka_unit_test(test_events_not_lost_under_latest_wins),
        cmocka_unit_test(test_many_producers_hammer_one_mailbox),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
