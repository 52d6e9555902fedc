/* mcap_samples.c — write sample MCAP files with the fieldsim writer and a
 * manifest (samples.json) of what each must contain, computed here from the
 * inputs, not from the files. The node test (read_samples.test.mjs) reads the
 * files with the independent @mcap/core reader and compares.
 *
 *   mcap-samples DIR
 *
 * Files: plain.mcap (uncompressed, small chunks), zstd.mcap (zstd, many
 * chunks), crashed.mcap (zstd, the writer abandoned mid-recording and the
 * last chunk cut in half: readable up to its last complete chunk),
 * corrupt.mcap (plain.mcap with one byte of one message flipped: the chunk
 * CRC must catch it).
 */
#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "mcap_writer.h"

static const char *schema_a = "{\"type\":\"object\",\"properties\":{\"x\":{\"type\":\"number\"}}}";
static const char *schema_b =
    "{\"type\":\"object\",\"properties\":{\"kind\":{\"type\":\"string\"}}}";

static void die(const char *what)
{
    fprintf(stderr, "mcap-samples: %s\n", what);
    exit(1);
}

/* Write one sample; records the expectation in `entry`. Messages after
 * `complete_msgs` (when nonzero) are left in an unflushed chunk. Returns the
 * number of messages in complete chunks. */
static size_t write_sample(const char *path, fs_mcap_compression comp, size_t chunk_size,
                           unsigned n_msgs, int abandon, json_t *entry)
{
    fs_mcap_writer_options opt = {.compression = comp, .chunk_size = chunk_size};
    char err[200];
    fs_mcap_writer *w = fs_mcap_open(path, &opt, err, sizeof err);
    if (!w)
        die(err);
    uint16_t sa = fs_mcap_add_schema(w, "sample.A", "jsonschema", schema_a, strlen(schema_a));
    uint16_t sb = fs_mcap_add_schema(w, "sample.B", "jsonschema", schema_b, strlen(schema_b));
    const char *keys[] = {"machine", "unit"};
    const char *vals[] = {"toy", "m"};
    uint16_t c1 = fs_mcap_add_channel(w, sa, "/one/state", "json", keys, vals, 2);
    uint16_t c2 = fs_mcap_add_channel(w, sa, "/two/state", "json", NULL, NULL, 0);
    uint16_t c3 = fs_mcap_add_channel(w, sb, "/one/event", "json", NULL, NULL, 0);
    if (!sa || !sb || !c1 || !c2 || !c3)
        die(fs_mcap_error(w));

    json_t *schemas = json_array(), *channels = json_array(), *msgs = json_array();
    json_array_append_new(schemas, json_pack("{s:i,s:s,s:s,s:s}", "id", sa, "name", "sample.A",
                                             "encoding", "jsonschema", "data", schema_a));
    json_array_append_new(schemas, json_pack("{s:i,s:s,s:s,s:s}", "id", sb, "name", "sample.B",
                                             "encoding", "jsonschema", "data", schema_b));
    json_array_append_new(channels, json_pack("{s:i,s:i,s:s,s:s,s:{s:s,s:s}}", "id", c1,
                                              "schema_id", sa, "topic", "/one/state", "encoding",
                                              "json", "metadata", "machine", "toy", "unit", "m"));
    json_array_append_new(channels,
                          json_pack("{s:i,s:i,s:s,s:s,s:{}}", "id", c2, "schema_id", sa, "topic",
                                    "/two/state", "encoding", "json", "metadata"));
    json_array_append_new(channels,
                          json_pack("{s:i,s:i,s:s,s:s,s:{}}", "id", c3, "schema_id", sb, "topic",
                                    "/one/event", "encoding", "json", "metadata"));
    size_t flushed = 0;
    uint64_t t0 = 1700000000000000000ull;
    for (unsigned i = 0; i < n_msgs; i++) {
        char data[128];
        uint16_t ch;
        if (i % 10 == 9) {
            ch = c3;
            snprintf(data, sizeof data, "{\"kind\":\"event-%u\"}", i);
        } else {
            ch = i % 2 ? c2 : c1;
            snprintf(data, sizeof data, "{\"x\":%.17g}", 0.001 * i * i - 3.25);
        }
        uint64_t t = t0 + (uint64_t)i * 20000000ull;
        uint64_t before = fs_mcap_bytes(w);
        if (fs_mcap_write(w, ch, i, t, t, data, strlen(data)) != 0)
            die(fs_mcap_error(w));
        char ts[32]; /* log times exceed 2^53: a decimal string for JavaScript */
        snprintf(ts, sizeof ts, "%llu", (unsigned long long)t);
        json_array_append_new(msgs, json_pack("{s:i,s:i,s:s,s:s}", "channel", ch, "sequence", i,
                                              "log_time", ts, "data", data));
        if (fs_mcap_bytes(w) != before) /* a chunk went out: messages 0..i are safe */
            flushed = i + 1;
    }
    if (abandon) {
        fs_mcap_abandon(w);
    } else {
        if (fs_mcap_close(w) != 0)
            die("close failed");
        flushed = n_msgs;
    }
    json_object_set_new(entry, "schemas", schemas);
    json_object_set_new(entry, "channels", channels);
    json_object_set_new(entry, "messages", msgs);
    json_object_set_new(entry, "readable_messages", json_integer((json_int_t)flushed));
    return flushed;
}

static void copy_file(const char *from, const char *to, long keep)
{
    FILE *a = fopen(from, "rb"), *b = fopen(to, "wb");
    if (!a || !b)
        die("copy");
    int ch;
    long n = 0;
    while ((keep < 0 || n < keep) && (ch = fgetc(a)) != EOF) {
        fputc(ch, b);
        n++;
    }
    fclose(a);
    fclose(b);
}

int main(int argc, char **argv)
{
    if (argc != 2)
        die("usage: mcap-samples DIR");
    char path[4096];
    json_t *manifest = json_object();
#define P(name) (snprintf(path, sizeof path, "%s/%s", argv[1], name), path)

    json_t *e = json_pack("{s:s}", "expect", "complete");
    write_sample(P("plain.mcap"), FS_MCAP_NONE, 1024, 120, 0, e);
    json_object_set_new(manifest, "plain.mcap", e);

    e = json_pack("{s:s}", "expect", "complete");
    write_sample(P("zstd.mcap"), FS_MCAP_ZSTD, 4096, 2000, 0, e);
    json_object_set_new(manifest, "zstd.mcap", e);

    /* A crash: the writer never closes, then the last chunk is half written. */
    e = json_pack("{s:s}", "expect", "truncated");
    char full[4096];
    snprintf(full, sizeof full, "%s/crashed-full.mcap", argv[1]);
    write_sample(full, FS_MCAP_ZSTD, 2048, 1000, 1, e);
    struct stat st;
    if (stat(full, &st) != 0)
        die("stat");
    /* Append half of a chunk record's bytes: what a crash mid-write leaves. */
    copy_file(full, P("crashed.mcap"), -1);
    {
        FILE *f = fopen(path, "ab");
        unsigned char partial[300];
        partial[0] = 0x06; /* a Chunk opcode, length 5000, 291 bytes of it */
        for (int i = 0; i < 8; i++)
            partial[1 + i] = (unsigned char)((5000 >> (8 * i)) & 0xff);
        memset(partial + 9, 0xAB, sizeof partial - 9);
        fwrite(partial, 1, sizeof partial, f);
        fclose(f);
    }
    unlink(full);
    json_object_set_new(manifest, "crashed.mcap", e);

    /* Corruption: flip one byte of one message's data inside plain.mcap. */
    e = json_pack("{s:s}", "expect", "corrupt");
    char plain[4096];
    snprintf(plain, sizeof plain, "%s/plain.mcap", argv[1]);
    copy_file(plain, P("corrupt.mcap"), -1);
    {
        FILE *f = fopen(path, "r+b");
        fseek(f, 0, SEEK_END);
        long n = ftell(f);
        char *buf = malloc((size_t)n);
        fseek(f, 0, SEEK_SET);
        if (fread(buf, 1, (size_t)n, f) != (size_t)n)
            die("read");
        const char *needle = "event-49";
        char *hit = memmem(buf, (size_t)n, needle, strlen(needle));
        if (!hit)
            die("corrupt: marker not found");
        fseek(f, (long)(hit - buf) + 6, SEEK_SET);
        fputc('X', f);
        fclose(f);
        free(buf);
    }
    json_object_set_new(manifest, "corrupt.mcap", e);

    if (json_dump_file(manifest, P("samples.json"), JSON_INDENT(1)) != 0)
        die("manifest");
    json_decref(manifest);
    return 0;
}
