/* mcap_reader.c — linear MCAP reader (see mcap_reader.h). Record layouts as
 * in the MCAP specification; every length read from the file is checked
 * against what remains before it is used. */
#include "mcap_reader.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>
#include <zstd.h>

#include "mcap_buf.h"
#include "mcap_format.h"

/* A chunk larger than this uncompressed is refused (a hostile size field
 * must not make us allocate without bound). DEFAULT [P]. */
#define MAX_CHUNK_BYTES ((uint64_t)1 << 30)

typedef struct cursor {
    const uint8_t *p;
    size_t n;
    int bad;
} cursor;

static uint64_t take(cursor *c, unsigned bytes)
{
    if (c->bad || c->n < bytes) {
        c->bad = 1;
        return 0;
    }
    uint64_t v = fs_le_get(c->p, bytes);
    c->p += bytes;
    c->n -= bytes;
    return v;
}

static const uint8_t *take_bytes(cursor *c, uint64_t len)
{
    if (c->bad || c->n < len) {
        c->bad = 1;
        return NULL;
    }
    const uint8_t *p = c->p;
    c->p += len;
    c->n -= (size_t)len;
    return p;
}

/* A String as a malloc'ed NUL-terminated copy (NULL when malformed). */
static char *take_str(cursor *c)
{
    uint64_t len = take(c, 4);
    const uint8_t *p = take_bytes(c, len);
    if (!p)
        return NULL;
    char *s = malloc(len + 1);
    if (!s) {
        c->bad = 1;
        return NULL;
    }
    memcpy(s, p, len);
    s[len] = 0;
    return s;
}

typedef struct pass {
    const fs_mcap_visitor *v;
    void *user;
    fs_mcap_read_info *info;
    char *err;
    size_t errlen;
} pass;

static int bad(pass *ps, const char *what, uint64_t at)
{
    snprintf(ps->err, ps->errlen, "malformed MCAP: %s at byte %llu", what, (unsigned long long)at);
    return -1;
}

static int on_schema(pass *ps, cursor c, uint64_t at)
{
    uint16_t id = (uint16_t)take(&c, 2);
    char *name = take_str(&c), *enc = take_str(&c);
    uint64_t len = take(&c, 4);
    const uint8_t *data = take_bytes(&c, len);
    int rc = 0;
    if (c.bad || !name || !enc)
        rc = bad(ps, "schema record", at);
    else if (ps->v->schema)
        rc = ps->v->schema(ps->user, id, name, enc, data, (size_t)len);
    free(name);
    free(enc);
    return rc;
}

static int on_channel(pass *ps, cursor c, uint64_t at)
{
    uint16_t id = (uint16_t)take(&c, 2);
    uint16_t schema = (uint16_t)take(&c, 2);
    char *topic = take_str(&c), *enc = take_str(&c);
    int rc = 0;
    if (c.bad || !topic || !enc)
        rc = bad(ps, "channel record", at);
    else if (ps->v->channel)
        rc = ps->v->channel(ps->user, id, schema, topic, enc);
    free(topic);
    free(enc);
    return rc;
}

static int on_message(pass *ps, cursor c, uint64_t at)
{
    uint16_t ch = (uint16_t)take(&c, 2);
    uint32_t seq = (uint32_t)take(&c, 4);
    uint64_t log_time = take(&c, 8);
    (void)take(&c, 8); /* publish_time */
    if (c.bad)
        return bad(ps, "message record", at);
    ps->info->messages++;
    return ps->v->message ? ps->v->message(ps->user, ch, seq, log_time, c.p, c.n) : 0;
}

static int records(pass *ps, const uint8_t *p, size_t n, size_t start, int in_chunk);

static int on_chunk(pass *ps, cursor c, uint64_t at)
{
    (void)take(&c, 8); /* message_start_time */
    (void)take(&c, 8); /* message_end_time */
    uint64_t usize = take(&c, 8);
    uint32_t crc = (uint32_t)take(&c, 4);
    char *comp = take_str(&c);
    uint64_t len = take(&c, 8);
    const uint8_t *data = take_bytes(&c, len);
    if (c.bad || !comp) {
        free(comp);
        return bad(ps, "chunk record", at);
    }
    const uint8_t *plain = data;
    uint8_t *owned = NULL;
    int rc = 0;
    if (!strcmp(comp, "zstd")) {
        if (usize > MAX_CHUNK_BYTES) {
            free(comp);
            return bad(ps, "chunk too large", at);
        }
        owned = malloc(usize ? usize : 1);
        size_t got = owned ? ZSTD_decompress(owned, usize, data, len) : 0;
        if (!owned || ZSTD_isError(got) || got != usize)
            rc = bad(ps, "zstd chunk does not decompress to its size", at);
        plain = owned;
    } else if (comp[0] != 0) {
        snprintf(ps->err, ps->errlen, "MCAP chunk at byte %llu: compression \"%s\" not supported",
                 (unsigned long long)at, comp);
        rc = -1;
    } else if (usize != len) {
        rc = bad(ps, "uncompressed chunk size mismatch", at);
    }
    free(comp);
    if (rc == 0 && crc != 0 && (uint32_t)crc32(crc32(0L, Z_NULL, 0), plain, (uInt)usize) != crc) {
        snprintf(ps->err, ps->errlen, "MCAP chunk at byte %llu: CRC mismatch (corrupted)",
                 (unsigned long long)at);
        rc = -1;
    }
    if (rc == 0) {
        ps->info->chunks++;
        rc = records(ps, plain, (size_t)usize, 0, 1);
    }
    free(owned);
    return rc;
}

/* Walk <op><u64 len><content> records. In the data section a record cut
 * off by the end of the file marks a truncated (crashed) recording. */
static int records(pass *ps, const uint8_t *p, size_t n, size_t start, int in_chunk)
{
    size_t off = start;
    while (off < n) {
        if (n - off < 9 || fs_le_get(p + off + 1, 8) > n - off - 9) {
            if (in_chunk)
                return bad(ps, "record overruns its chunk", off);
            ps->info->truncated = 1;
            return 0;
        }
        uint8_t op = p[off];
        uint64_t len = fs_le_get(p + off + 1, 8);
        cursor c = {p + off + 9, (size_t)len, 0};
        uint64_t at = off;
        off += 9 + (size_t)len;
        int rc = 0;
        switch (op) {
        case FS_MCAP_OP_SCHEMA:
            rc = on_schema(ps, c, at);
            break;
        case FS_MCAP_OP_CHANNEL:
            rc = on_channel(ps, c, at);
            break;
        case FS_MCAP_OP_MESSAGE:
            rc = on_message(ps, c, at);
            break;
        case FS_MCAP_OP_CHUNK:
            rc = in_chunk ? bad(ps, "chunk inside a chunk", at) : on_chunk(ps, c, at);
            break;
        case FS_MCAP_OP_DATA_END:
            if (!in_chunk) {
                uint32_t want = (uint32_t)take(&c, 4);
                uint32_t got = (uint32_t)crc32(crc32(0L, Z_NULL, 0), p, (uInt)at);
                if (c.bad)
                    return bad(ps, "data end record", at);
                if (want != 0 && want != got) {
                    snprintf(ps->err, ps->errlen, "MCAP data section CRC mismatch (corrupted)");
                    return -1;
                }
                ps->info->complete = 1;
                return 0; /* the summary repeats what was read */
            }
            break;
        default: /* Header, Message Index, unknown and private records */
            break;
        }
        if (rc != 0)
            return rc;
    }
    if (!in_chunk)
        ps->info->truncated = 1;
    return 0;
}

int fs_mcap_read_buffer(const uint8_t *data, size_t len, const fs_mcap_visitor *v, void *user,
                        fs_mcap_read_info *info, char *err, size_t errlen)
{
    fs_mcap_read_info local;
    if (!info)
        info = &local;
    memset(info, 0, sizeof *info);
    static const fs_mcap_visitor none = {0};
    pass ps = {v ? v : &none, user, info, err, errlen};
    if (len < FS_MCAP_MAGIC_LEN || memcmp(data, FS_MCAP_MAGIC, FS_MCAP_MAGIC_LEN) != 0) {
        snprintf(err, errlen, "not an MCAP file (bad magic)");
        return -1;
    }
    if (len < FS_MCAP_MAGIC_LEN + 9 || data[FS_MCAP_MAGIC_LEN] != FS_MCAP_OP_HEADER) {
        snprintf(err, errlen, "MCAP file without a header");
        return -1;
    }
    /* Records start after the magic; the CRC in Data End covers the file
     * from its first byte, so offsets stay file offsets. */
    return records(&ps, data, len, FS_MCAP_MAGIC_LEN, 0);
}

int fs_mcap_read_file(const char *path, const fs_mcap_visitor *v, void *user,
                      fs_mcap_read_info *info, char *err, size_t errlen)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        snprintf(err, errlen, "%s: %s", path, strerror(errno));
        return -1;
    }
    fs_buf b = {0};
    uint8_t tmp[65536];
    size_t got;
    while ((got = fread(tmp, 1, sizeof tmp, f)) > 0)
        fs_buf_put(&b, tmp, got);
    int io = ferror(f);
    fclose(f);
    if (io || b.oom) {
        snprintf(err, errlen, "%s: %s", path, io ? "read error" : "out of memory");
        fs_buf_free(&b);
        return -1;
    }
    int rc = fs_mcap_read_buffer(b.p, b.n, v, user, info, err, errlen);
    fs_buf_free(&b);
    return rc;
}
