/* test_mcap_roundtrip.c — the MCAP writer against the reader, and the
 * reader against damaged files: every cut of a recording reads up to its
 * last complete chunk, a flipped byte in any chunk is reported, and random
 * damage never crashes it. (The independent reader check is the node test.)
 */
#include <stdarg.h>
#include <setjmp.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "mcap_reader.h"
#include "mcap_writer.h"

#define N_MSGS 400

typedef struct seen {
    unsigned schemas, channels, messages;
    int order_ok, data_ok;
} seen;

static int on_schema(void *u, uint16_t id, const char *name, const char *enc, const uint8_t *d,
                     size_t n)
{
    seen *s = u;
    s->schemas++;
    assert_int_equal(id, 1);
    assert_string_equal(name, "t.S");
    assert_string_equal(enc, "jsonschema");
    assert_int_equal(n, 2);
    assert_memory_equal(d, "{}", 2);
    return 0;
}

static int on_channel(void *u, uint16_t id, uint16_t schema, const char *topic, const char *enc)
{
    seen *s = u;
    s->channels++;
    assert_int_equal(schema, 1);
    assert_string_equal(topic, id == 1 ? "/a" : "/b");
    assert_string_equal(enc, "json");
    return 0;
}

static int on_message(void *u, uint16_t ch, uint32_t seq, uint64_t t, const uint8_t *d, size_t n)
{
    seen *s = u;
    char want[64];
    snprintf(want, sizeof want, "{\"i\":%u}", seq);
    if (seq != s->messages || t != 1000 + seq || ch != (seq % 3 ? 1 : 2))
        s->order_ok = 0;
    if (n != strlen(want) || memcmp(d, want, n) != 0)
        s->data_ok = 0;
    s->messages++;
    return 0;
}

static const fs_mcap_visitor visitor = {on_schema, on_channel, on_message};

/* Write a sample; returns its bytes (malloc'ed) and the file offsets after
 * each chunk with the message count up to it. */
static uint8_t *make(fs_mcap_compression comp, size_t *len, uint64_t *cut_at, unsigned *cut_msgs,
                     unsigned *n_cuts, int close)
{
    const char *path = "test_mcap_roundtrip.mcap";
    fs_mcap_writer_options opt = {.compression = comp, .chunk_size = 700};
    char err[200];
    fs_mcap_writer *w = fs_mcap_open(path, &opt, err, sizeof err);
    assert_non_null(w);
    assert_int_equal(fs_mcap_add_schema(w, "t.S", "jsonschema", "{}", 2), 1);
    assert_int_equal(fs_mcap_add_channel(w, 1, "/a", "json", NULL, NULL, 0), 1);
    assert_int_equal(fs_mcap_add_channel(w, 1, "/b", "json", NULL, NULL, 0), 2);
    *n_cuts = 0;
    for (unsigned i = 0; i < N_MSGS; i++) {
        char d[64];
        snprintf(d, sizeof d, "{\"i\":%u}", i);
        uint64_t before = fs_mcap_bytes(w);
        assert_int_equal(fs_mcap_write(w, i % 3 ? 1 : 2, i, 1000 + i, 1000 + i, d, strlen(d)), 0);
        if (fs_mcap_bytes(w) != before && cut_at) {
            cut_at[*n_cuts] = fs_mcap_bytes(w);
            cut_msgs[*n_cuts] = i + 1;
            (*n_cuts)++;
        }
    }
    if (close)
        assert_int_equal(fs_mcap_close(w), 0);
    else
        fs_mcap_abandon(w);
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    fseek(f, 0, SEEK_END);
    *len = (size_t)ftell(f);
    fseek(f, 0, SEEK_SET);
    uint8_t *b = malloc(*len);
    assert_int_equal(fread(b, 1, *len, f), *len);
    fclose(f);
    remove(path);
    return b;
}

static void roundtrip(fs_mcap_compression comp)
{
    size_t len;
    unsigned n_cuts;
    uint8_t *b = make(comp, &len, NULL, NULL, &n_cuts, 1);
    seen s = {0, 0, 0, 1, 1};
    fs_mcap_read_info info;
    char err[200];
    assert_int_equal(fs_mcap_read_buffer(b, len, &visitor, &s, &info, err, sizeof err), 0);
    assert_true(info.complete);
    assert_false(info.truncated);
    assert_int_equal(s.schemas, 1);
    assert_int_equal(s.channels, 2);
    assert_int_equal(s.messages, N_MSGS);
    assert_true(s.order_ok);
    assert_true(s.data_ok);
    assert_true(info.chunks > 5);
    free(b);
}

static void test_roundtrip_plain(void **st)
{
    (void)st;
    roundtrip(FS_MCAP_NONE);
}

static void test_roundtrip_zstd(void **st)
{
    (void)st;
    roundtrip(FS_MCAP_ZSTD);
}

/* A crash can stop the file at any byte: the reader must return what the
 * complete chunks before that byte hold, and call it truncated. */
static void test_every_cut_reads_complete_chunks(void **st)
{
    (void)st;
    uint64_t cut_at[N_MSGS];
    unsigned cut_msgs[N_MSGS], n_cuts;
    size_t len;
    uint8_t *b = make(FS_MCAP_ZSTD, &len, cut_at, cut_msgs, &n_cuts, 0);
    assert_true(n_cuts > 5);
    for (size_t cut = 8 + 9; cut <= len; cut++) {
        /* cut_at[k] is the end of chunk k's Message Index records; a cut
         * inside those records (at most 2 channels: 2 x 15 bytes + 16 per
         * message) leaves chunk k itself complete and readable. */
        unsigned want = 0, next = 0;
        for (unsigned k = 0; k < n_cuts; k++) {
            unsigned prev = k ? cut_msgs[k - 1] : 0;
            uint64_t index_bytes = 2 * 15 + 16 * (uint64_t)(cut_msgs[k] - prev);
            if (cut_at[k] <= cut)
                want = cut_msgs[k];
            else if (cut_at[k] - index_bytes <= cut && !next)
                next = cut_msgs[k];
        }
        seen s = {0, 0, 0, 1, 1};
        fs_mcap_read_info info;
        char err[200];
        int rc = fs_mcap_read_buffer(b, cut, &visitor, &s, &info, err, sizeof err);
        assert_int_equal(rc, 0);
        assert_true(info.truncated);
        if (s.messages != want)
            assert_int_equal(s.messages, next);
        assert_true(s.order_ok);
        assert_true(s.data_ok);
    }
    free(b);
}

/* One flipped byte anywhere in a chunk's records: CRC mismatch, reported. */
static void test_flipped_byte_in_chunk_detected(void **st)
{
    (void)st;
    size_t len;
    unsigned n_cuts;
    uint8_t *b = make(FS_MCAP_NONE, &len, NULL, NULL, &n_cuts, 1);
    uint8_t *hit = memmem(b, len, "{\"i\":77}", 8);
    assert_non_null(hit);
    hit[5] ^= 0x01; /* 7 -> 6: still valid JSON, still the right length */
    seen s = {0, 0, 0, 1, 1};
    char err[200];
    assert_int_equal(fs_mcap_read_buffer(b, len, &visitor, &s, NULL, err, sizeof err), -1);
    assert_non_null(strstr(err, "CRC"));
    free(b);
}

static int count_only(void *u, uint16_t ch, uint32_t seq, uint64_t t, const uint8_t *d, size_t n)
{
    (void)ch, (void)seq, (void)t, (void)d;
    *(size_t *)u += n;
    return 0;
}

/* Random damage (bytes overwritten, lengths mangled): an error or a short
 * read, never a crash or an out-of-bounds read (run under ASan). */
static void test_random_damage_is_safe(void **st)
{
    (void)st;
    size_t len;
    unsigned n_cuts;
    uint8_t *b = make(FS_MCAP_ZSTD, &len, NULL, NULL, &n_cuts, 1);
    uint8_t *d = malloc(len);
    srand(12345);
    fs_mcap_visitor v = {NULL, NULL, count_only};
    for (int trial = 0; trial < 3000; trial++) {
        memcpy(d, b, len);
        int k = 1 + rand() % 4;
        for (int j = 0; j < k; j++)
            d[8 + (size_t)rand() % (len - 8)] = (uint8_t)rand();
        size_t total = 0;
        char err[200];
        (void)fs_mcap_read_buffer(d, len, &v, &total, NULL, err, sizeof err);
    }
    free(d);
    free(b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_roundtrip_plain),
        cmocka_unit_test(test_roundtrip_zstd),
        cmocka_unit_test(test_every_cut_reads_complete_chunks),
        cmocka_unit_test(test_flipped_byte_in_chunk_detected),
        cmocka_unit_test(test_random_damage_is_safe),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
