/* test_dds_freelists.c — Cyclone's free lists are full once the DDS adapter
 * exists (server/dds/dds_freelists.c): a burst of as many small samples and
 * writer-history nodes as the lists hold, written and freed, leaves the heap
 * where it was. Without the fill at start-up the same burst grows it by the
 * lists' size (about 5 MB), which is what the soak saw as a slow trend.
 * glibc's own count (mallinfo2), so not under AddressSanitizer (its
 * allocator replaces glibc's): skipped there, visibly. */
#include <malloc.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include <cmocka.h>

#include "dds_server_int.h"
#include "dds_test.h"

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define FS_UNDER_ASAN 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define FS_UNDER_ASAN 1
#endif

static size_t heap_bytes(void)
{
    struct mallinfo2 mi = mallinfo2();
    return mi.uordblks + mi.hblkhd;
}

static void test_burst_after_create_costs_no_heap(void **st)
{
    (void)st;
#ifdef FS_UNDER_ASAN
    skip();
#endif
    char err[256];
    fs_engine_config ec;
    fs_engine_config_default(&ec);
    ec.n_workers = 1;
    fs_engine *e = fs_engine_create(&ec, err, sizeof err);
    assert_non_null(e);
    fs_dds_server_config dc = {
        .domain = fs_test_domain(), .server_id = 77, .directory_period_s = 1};
    fs_dds_server *s = fs_dds_server_create(e, &dc, err, sizeof err);
    assert_non_null(s);
    size_t before = heap_bytes();
    fs_dds_fill_freelists(s->participant); /* the same burst once more */
    size_t after = heap_bytes();
    long grew = (long)after - (long)before;
    print_message("heap before the burst %zu B, after %zu B (%+ld B)\n", before, after, grew);
    /* The burst allocates about 5 MB and frees it; with full free lists all
     * of it comes from and goes back to them. 512 KB leaves room for
     * Cyclone's own bookkeeping of the topic and writer. */
    assert_true(grew < 512 * 1024);
    fs_dds_server_destroy(s);
    fs_engine_destroy(e);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_burst_after_create_costs_no_heap),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
