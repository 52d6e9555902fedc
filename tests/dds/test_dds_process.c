/* test_dds_process.c — fieldsimd as a separate process on a private domain,
 * driven by the shipped clients and by a hostile peer:
 *   - both controller examples reach their goals against it;
 *   - a controller killed with SIGKILL in the middle of a lock-step run does
 *     not disturb another instance, and its own instance falls back;
 *   - a peer sending thousands of malformed requests and commands does not
 *     crash it, and it still serves afterwards;
 *   - two servers share a domain, each answering for its own instances;
 *   - SIGTERM stops it cleanly (exit status 0), a bad config exits non-zero.
 */
#include "fs_test.h"

#include <inttypes.h>
#include <signal.h>
#include <string.h>

#include "dds_client.h"
#include "dds_test.h"

#define SERVER_ID 4242u

static int g_domain;
static pid_t g_server = -1;
static fs_dds_client *g_c;
static char g_domain_s[16], g_server_s[16];
static char g_config[64];

static int setup(void **st)
{
    (void)st;
    g_domain = fs_test_domain();
    snprintf(g_domain_s, sizeof g_domain_s, "%d", g_domain);
    snprintf(g_server_s, sizeof g_server_s, "%u", SERVER_ID);
    snprintf(g_config, sizeof g_config, "/tmp/fieldsim-test-%d.json", (int)getpid());
    FILE *f = fopen(g_config, "w");
    if (!f)
        return -1;
    fprintf(f,
            "{\"server\": {\"id\": %u, \"workers\": 2},\n"
            " \"dds\": {\"domain\": %d, \"directory_period_s\": 0.2},\n"
            " \"instances\": [{\"machine\": \"forwarder\", \"publish_hz\": 100},\n"
            "               {\"machine\": \"shovel\", \"publish_hz\": 100}]}\n",
            SERVER_ID, g_domain);
    fclose(f);
    const char *argv[] = {FS_FIELDSIMD, "--config", g_config, NULL};
    g_server = fs_test_spawn(argv, 0);
    char err[256];
    g_c = fs_dds_client_create(g_domain, "process-test", true, err, sizeof err);
    if (!g_c || fs_dds_wait_servers(g_c, 1, 10.0) != 0)
        return -1;
    return 0;
}

static int teardown(void **st)
{
    (void)st;
    fs_dds_client_destroy(g_c);
    if (g_server > 0) {
        kill(g_server, SIGKILL);
        waitpid(g_server, NULL, 0);
    }
    unlink(g_config);
    return 0;
}

/* The first listed instance of a machine (a boot instance). */
static uint64_t find_instance(const char *machine)
{
    fs_dds_instance_entry e[64];
    for (int tries = 0; tries < 200; tries++) {
        int n = fs_dds_list_instances(g_c, e, 64);
        for (int i = 0; i < n && i < 64; i++)
            if (strcmp(e[i].info.machine, machine) == 0 && e[i].info.server_id == SERVER_ID &&
                !e[i].info.lockstep && !e[i].info.controller[0])
                return e[i].info.instance;
        fs_test_sleep(0.05);
    }
    fail_msg("no %s instance listed", machine);
    return 0;
}

static uint64_t state_step(fs_wire_machine m, uint64_t inst)
{
    union {
        fieldsim_ForwarderState f;
        fieldsim_ShovelState s;
    } s;
    if (fs_dds_wait_state(g_c, m, inst, 5.0, &s) != 0)
        fail_msg("no state from %" PRIu64, inst);
    return fs_wire_state_hdr(&fs_wire_machines[m], &s)->step;
}

static void test_controllers_reach_goals(void **st)
{
    (void)st;
    const char *track[] = {FS_TRACK,   "--domain", g_domain_s, "--server",
                           g_server_s, "--rate",   "4",        NULL};
    const char *cycle[] = {FS_CYCLE,   "--domain", g_domain_s, "--server",
                           g_server_s, "--cycles", "1",        NULL};
    pid_t a = fs_test_spawn(track, 0), b = fs_test_spawn(cycle, 0);
    assert_int_equal(fs_test_wait_exit(a, 60.0), 0);
    assert_int_equal(fs_test_wait_exit(b, 60.0), 0);
}

/* fieldsim-forwarder-track taking over a set-point forwarder whose reset a
 * previous controller used (and whose arm it swung out, then released): the
 * track starts from the hold in its lease reply, so the reset does not fire
 * again and the arm stays where it was held, the track's own small move
 * aside. Before, its first command carried counter 0: the instance restarted
 * from its initial state and the swing jumped back to 0 rad. */
static void test_track_starts_from_the_hold(void **st)
{
    (void)st;
    uint64_t inst = 0;
    fs_dds_reply r;
    if (fs_dds_create(g_c, SERVER_ID, "forwarder", "{\"control\": \"setpoint\"}", 0.001, 1.0, 100.0,
                      5.0, &inst, &r) != 0)
        fail_msg("create: %s", r.reason);
    assert_int_equal(fs_dds_simple(g_c, fieldsim_OP_TAKE_CONTROL, inst, 5.0, &r), 0);
    fieldsim_ForwarderCommand cmd;
    memset(&cmd, 0, sizeof cmd);
    cmd.instance = inst;
    cmd.hdr.seq = fs_dds_next_seq(g_c);
    cmd.reset = 1;
    cmd.setpoint[0] = 0.5, cmd.setpoint[1] = 0.9, cmd.setpoint[2] = -1.6;
    assert_int_equal(fs_dds_send_command(g_c, FS_WIRE_FORWARDER, &cmd), 0);
    fieldsim_ForwarderState s;
    for (int i = 0; i < 2000; i++) { /* the swing out past 0.3 rad */
        assert_int_equal(fs_dds_wait_state(g_c, FS_WIRE_FORWARDER, inst, 5.0, &s), 0);
        if (s.q[0] > 0.3)
            break;
    }
    assert_true(s.q[0] > 0.3);
    assert_int_equal(fs_dds_simple(g_c, fieldsim_OP_RELEASE_CONTROL, inst, 5.0, &r), 0);
    char id[32];
    snprintf(id, sizeof id, "%" PRIu64, inst);
    const char *track[] = {FS_TRACK, "--domain", g_domain_s, "--instance", id,
                           "--tf",   "1",        "--settle", "1",          "--hold",
                           "0.2",    "--delta",  "0.02,0,0", NULL};
    pid_t t = fs_test_spawn(track, 1);
    double lowest = s.q[0];
    int controlled = 0;
    for (int i = 0; i < 600; i++) { /* 100 Hz: 6 s, past the track's 2.2 s */
        if (fs_dds_wait_state(g_c, FS_WIRE_FORWARDER, inst, 5.0, &s) != 0)
            break;
        controlled |= (s.hdr.flags & fieldsim_FLAG_CONTROLLED) != 0;
        if (s.q[0] < lowest)
            lowest = s.q[0];
    }
    fs_test_wait_exit(t, 30.0); /* its goal is beside the point here */
    assert_true(controlled);
    if (!(lowest > 0.25))
        fail_msg("the swing went back to %.3f rad under the track (a reset fired)", lowest);
    assert_int_equal(fs_dds_simple(g_c, fieldsim_OP_DESTROY, inst, 5.0, &r), 0);
}

static void test_killed_controller_disturbs_nobody(void **st)
{
    (void)st;
    uint64_t other = find_instance("forwarder");
    const char *cycle[] = {FS_CYCLE,   "--domain", g_domain_s, "--server",
                           g_server_s, "--cycles", "1000",     NULL};
    pid_t ctl = fs_test_spawn(cycle, 1);
    /* wait for its lock-step instance to show up */
    fs_dds_instance_entry e[64];
    uint64_t victim = 0;
    for (int tries = 0; tries < 200 && !victim; tries++) {
        int n = fs_dds_list_instances(g_c, e, 64);
        for (int i = 0; i < n && i < 64; i++)
            if (e[i].info.lockstep && strcmp(e[i].info.machine, "shovel") == 0)
                victim = e[i].info.instance;
        fs_test_sleep(0.05);
    }
    assert_true(victim != 0);
    uint64_t before = state_step(FS_WIRE_FORWARDER, other);
    kill(ctl, SIGKILL);
    waitpid(ctl, NULL, 0);
    /* the victim leaves lock-step by its fallback (pause) */
    fs_dds_instance_entry v;
    int fell_back = 0;
    for (int tries = 0; tries < 300 && !fell_back; tries++) {
        if (fs_dds_wait_instance(g_c, victim, true, 1.0, &v) == 0)
            fell_back = !v.info.lockstep && v.info.paused;
        fs_test_sleep(0.05);
    }
    assert_true(fell_back);
    /* the other instance kept running throughout */
    uint64_t after = state_step(FS_WIRE_FORWARDER, other);
    assert_true(after > before);
    fs_dds_reply r;
    assert_int_equal(fs_dds_simple(g_c, fieldsim_OP_DESTROY, victim, 5.0, &r), 0);
}

/* xorshift64*: reproducible garbage */
static uint64_t g_rng = 88172645463325252ull;
static uint64_t rnd(void)
{
    g_rng ^= g_rng >> 12;
    g_rng ^= g_rng << 25;
    g_rng ^= g_rng >> 27;
    return g_rng * 2685821657736338717ull;
}

static double rnd_double(void)
{
    static const double specials[] = {NAN, INFINITY, -INFINITY, 1e308,        -1e308,
                                      0.0, -0.0,     1e-320,    4294967296.0, -1.0};
    if (rnd() % 3 == 0)
        return specials[rnd() % 10];
    double d;
    uint64_t bits = rnd();
    memcpy(&d, &bits, sizeof d);
    return d;
}

static void test_hostile_peer_cannot_crash_it(void **st)
{
    (void)st;
    uint64_t fw = find_instance("forwarder"), sh = find_instance("shovel");
    char err[256];
    fs_dds_client *evil = fs_dds_client_create(g_domain, "evil", false, err, sizeof err);
    assert_non_null(evil);
    dds_entity_t pp = fs_dds_client_participant(evil);
    dds_qos_t *qr = fs_dds_qos_request();
    dds_entity_t treq =
        dds_create_topic(pp, &fieldsim_Request_desc, FS_DDS_TOPIC_REQUEST, NULL, NULL);
    dds_entity_t w = dds_create_writer(pp, treq, qr, NULL);
    dds_delete_qos(qr);
    assert_true(w > 0);
    for (int i = 0; i < 200 && fs_dds_wait_servers(evil, 1, 0.05) != 0; i++)
        ;
    static char big[70000];
    memset(big, '[', sizeof big - 1);
    const char *overrides[] = {"",           "{",
                               "null",       "[]",
                               "{\"a\":{}}", "{\"q0[1]\": 1e308}",
                               big,          "{\"control\": 7}",
                               "\"x\"",      "{\"variant\": \"99dof\"}"};
    const uint64_t ids[] = {0, 1, fw, sh, FS_DDS_GID(SERVER_ID, 0xffffffffu), ~0ull};
    for (int i = 0; i < 3000; i++) {
        fieldsim_Request q;
        memset(&q, 0, sizeof q);
        snprintf(q.client_id, sizeof q.client_id, "evil-%d", (int)(rnd() % 300));
        q.request_id = rnd();
        q.op = (fieldsim_Op)(rnd() % 12);
        /* keep the two boot instances alive; everything else goes */
        uint64_t id = ids[rnd() % 6];
        if ((id == fw || id == sh) && (q.op == fieldsim_OP_DESTROY || q.op == fieldsim_OP_PAUSE ||
                                       q.op == fieldsim_OP_LOCKSTEP || q.op == fieldsim_OP_STEP))
            id = 1;
        q.instance = id;
        q.server_id = rnd() % 2 ? SERVER_ID : (uint32_t)rnd();
        for (size_t k = 0; k < sizeof q.machine - 1; k++)
            q.machine[k] = (char)(1 + rnd() % 255);
        if (rnd() % 2)
            snprintf(q.machine, sizeof q.machine, "%s", rnd() % 2 ? "forwarder" : "shovel");
        q.overrides = (char *)overrides[rnd() % 10];
        q.dt = rnd_double();
        q.rate = rnd_double();
        q.publish_hz = rnd_double();
        q.steps = (uint32_t)rnd();
        q.lockstep_on = rnd() % 2;
        q.lockstep_timeout = rnd_double();
        q.lockstep_fallback = (fieldsim_LockstepFallback)(rnd() % 2);
        dds_write(w, &q);
    }
    /* commands with every member random, for every instance id */
    for (int i = 0; i < 3000; i++) {
        union {
            fieldsim_ForwarderCommand f;
            fieldsim_ShovelCommand s;
        } c;
        fs_wire_machine m = (fs_wire_machine)(rnd() % 2);
        const fs_wire_types *t = &fs_wire_machines[m];
        memset(&c, 0, sizeof c);
        for (unsigned f = 0; f < t->n_command_fields; f++)
            for (unsigned k = 0; k < t->command_fields[f].count; k++) {
                char *p = (char *)&c + t->command_fields[f].offset;
                if (t->command_fields[f].type == FS_FIELD_F64)
                    ((double *)p)[k] =
                        rnd() % 4 ? (double)(int64_t)(rnd() % 2001) / 1000.0 - 1.0 : rnd_double();
                else
                    ((uint32_t *)p)[k] = rnd() % 2 ? (uint32_t)rnd() : (uint32_t)(rnd() % 5);
            }
        *fs_wire_command_instance(t, &c) =
            rnd() % 4 ? (m == FS_WIRE_FORWARDER ? fw : sh) : ids[rnd() % 6];
        fs_wire_command_hdr(t, &c)->seq = rnd();
        fs_dds_send_command(evil, m, &c);
    }
    fs_dds_client_destroy(evil);
    /* still alive, still answering, still stepping */
    fs_test_sleep(0.5);
    assert_int_equal(waitpid(g_server, NULL, WNOHANG), 0);
    fieldsim_Request q;
    fs_dds_reply r;
    fs_dds_request_init(&q, fieldsim_OP_PING, 0);
    q.server_id = SERVER_ID;
    assert_int_equal(fs_dds_request(g_c, &q, 5.0, &r), 0);
    assert_int_equal(r.status, fieldsim_STATUS_OK);
    uint64_t inst;
    assert_int_equal(
        fs_dds_create(g_c, SERVER_ID, "forwarder", NULL, 0.001, 1.0, 100.0, 5.0, &inst, &r), 0);
    uint64_t s1 = state_step(FS_WIRE_FORWARDER, inst), s2 = state_step(FS_WIRE_FORWARDER, inst);
    assert_true(s2 > s1);
    assert_int_equal(fs_dds_simple(g_c, fieldsim_OP_DESTROY, inst, 5.0, &r), 0);
}

/* Two servers on one domain: DDS is the distributed engine. Each answers for
 * its own instances only, creates land where they are addressed, and a
 * client sees both in the directory. */
static void test_two_servers_one_domain(void **st)
{
    (void)st;
    const uint32_t other_id = SERVER_ID + 1;
    char other_s[16];
    snprintf(other_s, sizeof other_s, "%u", other_id);
    const char *argv[] = {FS_FIELDSIMD, "--config",  g_config,       "--server-id",
                          other_s,      "--no-boot", "--no-gateway", NULL};
    pid_t other = fs_test_spawn(argv, 1);
    assert_int_equal(fs_dds_wait_servers(g_c, 2, 10.0), 0);
    fs_dds_reply r;
    uint64_t a, b;
    assert_int_equal(fs_dds_create(g_c, SERVER_ID, "shovel", NULL, 0.001, 1.0, 50.0, 5.0, &a, &r),
                     0);
    assert_int_equal(fs_dds_create(g_c, other_id, "shovel", NULL, 0.001, 1.0, 50.0, 5.0, &b, &r),
                     0);
    assert_int_equal(r.server_id, other_id);
    assert_int_equal(FS_DDS_GID_SERVER(a), SERVER_ID);
    assert_int_equal(FS_DDS_GID_SERVER(b), other_id);
    fs_dds_instance_entry e;
    assert_int_equal(fs_dds_wait_instance(g_c, b, true, 5.0, &e), 0);
    assert_int_equal(e.info.server_id, other_id);
    /* an op on b is answered by the other server, and only b pauses */
    assert_int_equal(fs_dds_simple(g_c, fieldsim_OP_PAUSE, b, 5.0, &r), 0);
    assert_int_equal(r.server_id, other_id);
    int paused = 0;
    for (int i = 0; i < 100 && !paused; i++) {
        fs_dds_wait_instance(g_c, b, true, 1.0, &e);
        paused = e.info.paused;
        fs_test_sleep(0.05);
    }
    assert_true(paused);
    assert_int_equal(fs_dds_wait_instance(g_c, a, true, 5.0, &e), 0);
    assert_false(e.info.paused);
    assert_int_equal(fs_dds_simple(g_c, fieldsim_OP_DESTROY, a, 5.0, &r), 0);
    /* the other server's clean stop disposes its ServerInfo and instances */
    kill(other, SIGTERM);
    assert_int_equal(fs_test_wait_exit(other, 10.0), 0);
    assert_int_equal(fs_dds_wait_instance(g_c, b, false, 5.0, NULL), 0);
}

static void test_clean_stop_and_bad_config(void **st)
{
    (void)st;
    kill(g_server, SIGTERM);
    assert_int_equal(fs_test_wait_exit(g_server, 10.0), 0);
    g_server = -1;
    /* a config with a typo is refused with a non-zero status */
    FILE *f = fopen(g_config, "w");
    assert_non_null(f);
    fprintf(f, "{\"dds\": {\"domian\": 3}}\n");
    fclose(f);
    const char *argv[] = {FS_FIELDSIMD, "--config", g_config, NULL};
    assert_int_equal(fs_test_wait_exit(fs_test_spawn(argv, 1), 10.0), 2);
    f = fopen(g_config, "w");
    fprintf(f, "{\"instances\": [{\"machine\": \"digger\"}]}\n");
    fclose(f);
    assert_int_equal(fs_test_wait_exit(fs_test_spawn(argv, 1), 10.0), 2);
    const char *missing[] = {FS_FIELDSIMD, "--config", "/nonexistent/fieldsimd.json", NULL};
    assert_int_equal(fs_test_wait_exit(fs_test_spawn(missing, 1), 10.0), 2);
}

int main(void)
{
    signal(SIGPIPE, SIG_IGN);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_controllers_reach_goals),
        cmocka_unit_test(test_track_starts_from_the_hold),
        cmocka_unit_test(test_killed_controller_disturbs_nobody),
        cmocka_unit_test(test_hostile_peer_cannot_crash_it),
        cmocka_unit_test(test_two_servers_one_domain),
        cmocka_unit_test(test_clean_stop_and_bad_config),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
