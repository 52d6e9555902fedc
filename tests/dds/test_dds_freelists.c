/* test_dds_freelists.c — Cyclone's free lists are full once the DDS adapter
 * exists (server/dds/dds_freelists.c): a burst of as many small samples and
 * writer-history nodes as the lists hold, written and freed, leaves the heap
 * where it was. Without the fill at start-up the same burst grows it by the
 * lists' size (about 4 MB), which is what the soak saw as a slow trend.
 * And the entries are filled at their largest: samples taken in off the
 * wire (Cyclone's receive path, ddsi_serdata_from_ser_iov) of 129-256 bytes
 * reuse them without growing them; filled with 128-byte entries, as the
 * start-up fill first did, every reuse grew one by 128 bytes, for good.
 * glibc's own count (mallinfo2), so not under AddressSanitizer (its
 * allocator replaces glibc's): skipped there, visibly. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>
#include <dds/ddsi/ddsi_serdata.h>

#include "dds_server_int.h"
#include "dds_test.h"

/* The DDS adapter on a one-worker engine, as fieldsimd builds it: creating
 * it fills the free lists (what the tests measure against). */
typedef struct {
    fs_engine *engine;
    fs_dds_server *server;
} adapter;

static adapter adapter_up(uint32_t server_id)
{
    char err[256];
    fs_engine_config ec;
    fs_engine_config_default(&ec);
    ec.n_workers = 1;
    adapter a = {fs_engine_create(&ec, err, sizeof err), NULL};
    assert_non_null(a.engine);
    fs_dds_server_config dc = {
        .domain = fs_test_domain(), .server_id = server_id, .directory_period_s = 1};
    a.server = fs_dds_server_create(a.engine, &dc, err, sizeof err);
    assert_non_null(a.server);
    return a;
}

static void adapter_down(adapter *a)
{
    fs_dds_server_destroy(a->server);
    fs_engine_destroy(a->engine);
}

static void test_burst_after_create_costs_no_heap(void **st)
{
    (void)st;
#ifdef FS_UNDER_ASAN
    skip();
#endif
    adapter a = adapter_up(77);
    fs_dds_server *s = a.server;
    size_t before = fs_test_heap_bytes();
    fs_dds_fill_freelists(s->participant); /* the same burst once more */
    size_t after = fs_test_heap_bytes();
    long grew = (long)after - (long)before;
    print_message("heap before the burst %zu B, after %zu B (%+ld B)\n", before, after, grew);
    /* The burst allocates about 5 MB and frees it; with full free lists all
     * of it comes from and goes back to them. 512 KB leaves room for
     * Cyclone's own bookkeeping of the topic and writer. */
    assert_true(grew < 512 * 1024);
    adapter_down(&a);
}

/* The sertype of a Request topic on the server's participant (Cyclone
 * hands it out only with a sample). */
static const struct ddsi_sertype *request_sertype(dds_entity_t pp, dds_entity_t *topic)
{
    *topic = dds_create_topic(pp, &fieldsim_Request_desc, "fieldsim_test_freelist_rx", NULL, NULL);
    assert_true(*topic > 0);
    dds_entity_t w = dds_create_writer(pp, *topic, NULL, NULL);
    dds_entity_t r = dds_create_reader(pp, *topic, NULL, NULL);
    assert_true(w > 0 && r > 0);
    fieldsim_Request rq;
    memset(&rq, 0, sizeof rq);
    rq.overrides = (char *)"";
    assert_int_equal(dds_write(w, &rq), DDS_RETCODE_OK);
    struct ddsi_serdata *sd = NULL;
    dds_sample_info_t si;
    assert_int_equal(dds_takecdr(r, &sd, 1, &si, 0), 1);
    const struct ddsi_sertype *type = sd->type;
    ddsi_serdata_unref(sd);
    dds_delete(r);
    dds_delete(w);
    return type;
}

#define RX_BURST 4096

static void test_received_samples_reuse_entries_without_growing_them(void **st)
{
    (void)st;
#ifdef FS_UNDER_ASAN
    skip();
#endif
    adapter a = adapter_up(78);
    fs_dds_server *s = a.server;
    dds_entity_t topic;
    const struct ddsi_sertype *type = request_sertype(s->participant, &topic);
    /* A Request serialized to 200 bytes (CDR header included): between
     * the 128 a write buffers small samples at and the 256 a list entry
     * may keep. */
    char text[256];
    fieldsim_Request rq;
    memset(&rq, 0, sizeof rq);
    rq.overrides = text;
    unsigned char cdr[256];
    uint32_t size = 0;
    for (size_t len = 0; len < sizeof text && size < 200; len++) {
        memset(text, 'x', len);
        text[len] = 0;
        struct ddsi_serdata *sd = ddsi_serdata_from_sample(type, SDK_DATA, &rq);
        assert_non_null(sd);
        size = ddsi_serdata_size(sd);
        if (size >= 200 && size <= sizeof cdr)
            ddsi_serdata_to_ser(sd, 0, size, cdr);
        ddsi_serdata_unref(sd);
    }
    assert_true(size >= 200 && size <= 256);
    const ddsrt_iovec_t iov = {.iov_base = cdr, .iov_len = size};
    struct ddsi_serdata **held = malloc(RX_BURST * sizeof *held);
    assert_non_null(held);
    /* Warm the path once (Cyclone's first use may allocate for itself). */
    ddsi_serdata_unref(ddsi_serdata_from_ser_iov(type, SDK_DATA, 1, &iov, size));
    size_t before = fs_test_heap_bytes();
    /* As many held at once as the list hands out distinct entries for:
     * the burst a busy receive thread sees, here on one thread. */
    for (int i = 0; i < RX_BURST; i++) {
        held[i] = ddsi_serdata_from_ser_iov(type, SDK_DATA, 1, &iov, size);
        assert_non_null(held[i]);
    }
    for (int i = 0; i < RX_BURST; i++)
        ddsi_serdata_unref(held[i]);
    size_t after = fs_test_heap_bytes();
    free(held);
    long grew = (long)after - (long)before;
    /* Entries filled at 128 bytes grow by 128 each: 512 KB for this burst
     * (measured: +524 KB before the fill used 256-byte entries). */
    print_message("heap before %d received samples of %u B: %zu B, after %zu B (%+ld B)\n",
                  RX_BURST, size, before, after, grew);
    assert_true(grew < 64 * 1024);
    dds_delete(topic);
    adapter_down(&a);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_burst_after_create_costs_no_heap),
        cmocka_unit_test(test_received_samples_reuse_entries_without_growing_them),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
