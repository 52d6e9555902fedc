/* test_dds_record.c — OP_RECORD_START / OP_RECORD_STOP over DDS, in one
 * process: an engine with its recorder (recording directory in a temporary
 * directory) and the DDS adapter on a private domain, driven by a client
 * library participant (admin on a plain domain) and by a raw participant
 * writing requests in the operator partition. What the reply says is
 * checked against the file itself, read back with the MCAP reader (message
 * count, a state channel with states), and against the recorder's own view
 * of the instance (fs_recorder_find). */
#include "fs_test.h"

#include <dirent.h>
#include <inttypes.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "catalog.h"
#include "dds_client.h"
#include "dds_peers.h"
#include "dds_qos.h"
#include "dds_server.h"
#include "dds_test.h"
#include "engine.h"
#include "mcap_reader.h"
#include "recorder.h"

#define SERVER_ID 9u
#define TIMEOUT   5.0

static fs_engine *g_engine;
static fs_recorder *g_recorder;
static fs_dds_server *g_server;
static fs_dds_client *g_admin;
static int g_domain;
static char g_dir[64];

static int setup(void **st)
{
    (void)st;
    g_domain = fs_test_domain();
    snprintf(g_dir, sizeof g_dir, "/tmp/fs-dds-record.XXXXXX");
    if (!mkdtemp(g_dir))
        return -1;
    char err[256];
    fs_engine_config ec;
    fs_engine_config_default(&ec);
    ec.n_workers = 1;
    g_engine = fs_engine_create(&ec, err, sizeof err);
    if (!g_engine || fs_engine_start(g_engine) != FS_OK)
        return -1;
    fs_recorder_config rc;
    fs_recorder_config_default(&rc);
    rc.dir = g_dir;
    g_recorder = fs_recorder_create(g_engine, &rc, err, sizeof err);
    fs_dds_server_config dc = {g_domain, SERVER_ID, 1, 0.2, 0.001, 1.0, 50.0};
    g_server = fs_dds_server_create(g_engine, &dc, err, sizeof err);
    if (!g_recorder || !g_server)
        return -1;
    fs_dds_server_set_recorder(g_server, g_recorder);
    if (fs_dds_server_start(g_server, err, sizeof err))
        return -1;
    g_admin = fs_dds_client_create(g_domain, "rec-admin", false, err, sizeof err);
    return g_admin ? 0 : -1;
}

static int teardown(void **st)
{
    (void)st;
    fs_dds_client_destroy(g_admin);
    fs_dds_server_destroy(g_server);
    fs_recorder_destroy(g_recorder);
    fs_engine_destroy(g_engine);
    DIR *d = opendir(g_dir);
    for (struct dirent *e; d && (e = readdir(d));) {
        char p[512];
        snprintf(p, sizeof p, "%s/%s", g_dir, e->d_name);
        if (e->d_name[0] != '.')
            unlink(p);
    }
    if (d)
        closedir(d);
    rmdir(g_dir);
    return 0;
}

static int count_files(void)
{
    int n = 0;
    DIR *d = opendir(g_dir);
    for (struct dirent *e; d && (e = readdir(d));)
        n += e->d_name[0] != '.';
    if (d)
        closedir(d);
    return n;
}

static uint64_t create(void)
{
    uint64_t inst = 0;
    fs_dds_reply r;
    const char *machine = fs_catalog_at(0)->name;
    if (fs_dds_create(g_admin, SERVER_ID, machine, NULL, 0.001, 1.0, 50.0, TIMEOUT, &inst, &r))
        fail_msg("create: %s", r.reason);
    return inst;
}

typedef struct file_count {
    uint16_t state_channel;
    uint64_t messages, states;
} file_count;

static int on_channel(void *user, uint16_t id, uint16_t schema, const char *topic, const char *enc)
{
    (void)schema, (void)enc;
    size_t n = strlen(topic);
    if (n > 6 && !strcmp(topic + n - 6, "/state"))
        ((file_count *)user)->state_channel = id;
    return 0;
}

static int on_message(void *user, uint16_t ch, uint32_t seq, uint64_t t, const uint8_t *d,
                      size_t len)
{
    (void)seq, (void)t, (void)d, (void)len;
    file_count *c = user;
    c->messages++;
    c->states += ch == c->state_channel;
    return 0;
}

static void test_admin_records_an_instance(void **st)
{
    (void)st;
    uint64_t inst = create();
    fs_dds_reply r;
    int rc = fs_dds_record(g_admin, inst, true, "dds-run.mcap", 0, TIMEOUT, &r);
    if (rc)
        fail_msg("record start: %s: %s", fs_dds_status_name(r.status), r.reason);
    char want[128];
    snprintf(want, sizeof want, "%s/dds-run.mcap", g_dir);
    assert_string_equal(r.record_path, want);
    assert_true(r.recording > 0);
    assert_int_equal(r.instance, inst);
    assert_int_equal(fs_recorder_find(g_recorder, FS_DDS_GID_LOCAL(inst)), r.recording);
    const uint32_t rec = r.recording;

    /* a second start while it is recorded is refused, the first goes on */
    assert_int_not_equal(fs_dds_record(g_admin, inst, true, "again.mcap", 0, TIMEOUT, &r), 0);
    assert_int_equal(r.status, fieldsim_STATUS_BAD_REQUEST);
    assert_int_equal(fs_recorder_find(g_recorder, FS_DDS_GID_LOCAL(inst)), rec);

    fs_test_sleep(0.4); /* 1 kHz steps, every step's state recorded */
    rc = fs_dds_record(g_admin, inst, false, NULL, 0, TIMEOUT, &r);
    if (rc)
        fail_msg("record stop: %s: %s", fs_dds_status_name(r.status), r.reason);
    assert_int_equal(r.recording, rec);
    assert_string_equal(r.record_path, want);
    assert_string_equal(r.record_error, "");
    assert_int_equal(fs_recorder_find(g_recorder, FS_DDS_GID_LOCAL(inst)), 0);

    /* the file holds what the reply says, read back independently */
    file_count fc = {0};
    fs_mcap_visitor v = {.channel = on_channel, .message = on_message};
    fs_mcap_read_info info;
    char err[256];
    assert_int_equal(fs_mcap_read_file(want, &v, &fc, &info, err, sizeof err), 0);
    assert_true(info.complete);
    assert_int_equal(fc.messages, r.record_messages);
    assert_true(fc.states > 100); /* ~400 steps ran while recorded */
    struct stat sb;
    assert_int_equal(stat(want, &sb), 0);
    /* the bytes written while it recorded; the summary comes after them */
    assert_true(r.record_bytes > 0 && r.record_bytes <= (uint64_t)sb.st_size);
    assert_int_equal(r.record_dropped, 0);

    /* stopping again: nothing is recorded */
    assert_int_not_equal(fs_dds_record(g_admin, inst, false, NULL, 0, TIMEOUT, &r), 0);
    assert_int_equal(r.status, fieldsim_STATUS_BAD_REQUEST);
    fs_dds_simple(g_admin, fieldsim_OP_DESTROY, inst, TIMEOUT, &r);
}

static void test_default_name_and_bad_requests(void **st)
{
    (void)st;
    uint64_t inst = create();
    fs_dds_reply r;
    int files = count_files();
    static const char *const bad[] = {"../escape.mcap", "sub/dir.mcap", "x.txt",
                                      ".hidden.mcap",   "a b.mcap",     "/tmp/abs.mcap"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        assert_int_not_equal(fs_dds_record(g_admin, inst, true, bad[i], 0, TIMEOUT, &r), 0);
        assert_int_equal(r.status, fieldsim_STATUS_BAD_REQUEST);
        assert_non_null(strstr(r.reason, ".mcap"));
    }
    assert_int_not_equal(fs_dds_record(g_admin, inst, true, NULL, 1.0 / 0.0, TIMEOUT, &r), 0);
    assert_int_equal(r.status, fieldsim_STATUS_BAD_REQUEST);
    assert_int_equal(count_files(), files); /* nothing was created */
    assert_int_equal(fs_recorder_find(g_recorder, FS_DDS_GID_LOCAL(inst)), 0);

    /* an instance this server does not have */
    assert_int_not_equal(
        fs_dds_record(g_admin, FS_DDS_GID(SERVER_ID, 4000000u), true, NULL, 0, TIMEOUT, &r), 0);
    assert_int_equal(r.status, fieldsim_STATUS_UNKNOWN_INSTANCE);

    /* no name: the server names the file, in its directory */
    assert_int_equal(fs_dds_record(g_admin, inst, true, NULL, -1, TIMEOUT, &r), 0);
    assert_memory_equal(r.record_path, g_dir, strlen(g_dir));
    assert_int_equal(fs_dds_record(g_admin, inst, false, NULL, 0, TIMEOUT, &r), 0);
    assert_int_equal(count_files(), files + 1);
    fs_dds_simple(g_admin, fieldsim_OP_DESTROY, inst, TIMEOUT, &r);
}

/* A request in the operator partition (the role a DDS Security identity
 * with operator permissions writes in; on a plain domain the partition
 * alone says it) is answered NOT_PERMITTED and starts nothing. */
static void test_operator_is_not_permitted(void **st)
{
    (void)st;
    uint64_t inst = create();
    dds_entity_t pp = dds_create_participant((dds_domainid_t)g_domain, NULL, NULL);
    assert_true(pp > 0);
    dds_entity_t tq =
        dds_create_topic(pp, &fieldsim_Request_desc, FS_DDS_TOPIC_REQUEST, NULL, NULL);
    dds_entity_t tr = dds_create_topic(pp, &fieldsim_Reply_desc, FS_DDS_TOPIC_REPLY, NULL, NULL);
    dds_qos_t *q = fs_dds_qos_request();
    const char *part = FS_DDS_PARTITION_OPERATOR;
    dds_qset_partition(q, 1, &part);
    dds_entity_t w = dds_create_writer(pp, tq, q, NULL);
    dds_delete_qos(q);
    q = fs_dds_qos_request();
    dds_entity_t rd = dds_create_reader(pp, tr, q, NULL);
    dds_delete_qos(q);
    assert_true(w > 0 && rd > 0);
    dds_publication_matched_status_t pm = {0};
    dds_subscription_matched_status_t sm = {0};
    for (double end = fs_test_now() + TIMEOUT;
         (pm.current_count == 0 || sm.current_count == 0) && fs_test_now() < end;
         fs_test_sleep(0.02)) {
        dds_get_publication_matched_status(w, &pm);
        dds_get_subscription_matched_status(rd, &sm);
    }
    assert_true(pm.current_count > 0 && sm.current_count > 0);
    fieldsim_Request req;
    fs_dds_request_init(&req, fieldsim_OP_RECORD_START, inst);
    snprintf(req.client_id, sizeof req.client_id, "rec-operator");
    req.request_id = 1;
    snprintf(req.record_name, sizeof req.record_name, "operator.mcap");
    fieldsim_Status got = fieldsim_STATUS_OK;
    int answered = 0;
    for (double end = fs_test_now() + TIMEOUT; !answered && fs_test_now() < end;) {
        assert_int_equal(dds_write(w, &req), DDS_RETCODE_OK);
        fs_test_sleep(0.1);
        void *ptrs[4] = {0};
        dds_sample_info_t si[4];
        int n = dds_take(rd, ptrs, si, 4, 4);
        for (int i = 0; i < n; i++) {
            const fieldsim_Reply *rep = ptrs[i];
            if (si[i].valid_data && !strcmp(rep->client_id, "rec-operator") &&
                rep->request_id == 1) {
                got = rep->status;
                answered = 1;
                assert_string_equal(rep->record_path, "");
            }
        }
        if (n > 0)
            dds_return_loan(rd, ptrs, n);
    }
    assert_true(answered);
    assert_int_equal(got, fieldsim_STATUS_NOT_PERMITTED);
    assert_int_equal(fs_recorder_find(g_recorder, FS_DDS_GID_LOCAL(inst)), 0);
    char path[128];
    snprintf(path, sizeof path, "%s/operator.mcap", g_dir);
    assert_int_not_equal(access(path, F_OK), 0);
    dds_delete(pp);
    fs_dds_reply r;
    fs_dds_simple(g_admin, fieldsim_OP_DESTROY, inst, TIMEOUT, &r);
}

/* A server without a recorder answers, and says why. */
static void test_without_recorder(void **st)
{
    (void)st;
    fs_dds_server_set_recorder(g_server, NULL);
    uint64_t inst = create();
    fs_dds_reply r;
    assert_int_not_equal(fs_dds_record(g_admin, inst, true, NULL, 0, TIMEOUT, &r), 0);
    assert_int_equal(r.status, fieldsim_STATUS_BAD_REQUEST);
    assert_non_null(strstr(r.reason, "not available"));
    fs_dds_server_set_recorder(g_server, g_recorder);
    fs_dds_simple(g_admin, fieldsim_OP_DESTROY, inst, TIMEOUT, &r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_admin_records_an_instance),
        cmocka_unit_test(test_default_name_and_bad_requests),
        cmocka_unit_test(test_operator_is_not_permitted),
        cmocka_unit_test(test_without_recorder),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
