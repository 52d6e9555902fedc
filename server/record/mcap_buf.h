/* mcap_buf.h — a growable little-endian byte buffer for building MCAP
 * records (private to server/record). An allocation failure is sticky:
 * `oom` is set and later appends do nothing, so a caller checks once. */
#ifndef FS_MCAP_BUF_H
#define FS_MCAP_BUF_H

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

typedef struct fs_buf {
    uint8_t *p;
    size_t n, cap;
    int oom;
} fs_buf;

static inline int fs_buf_reserve(fs_buf *b, size_t more)
{
    if (b->oom)
        return -1;
    if (b->n + more <= b->cap)
        return 0;
    size_t cap = b->cap ? b->cap : 256;
    while (cap < b->n + more)
        cap *= 2;
    uint8_t *p = realloc(b->p, cap);
    if (!p) {
        b->oom = 1;
        return -1;
    }
    b->p = p;
    b->cap = cap;
    return 0;
}

static inline void fs_buf_put(fs_buf *b, const void *data, size_t len)
{
    if (len && fs_buf_reserve(b, len) == 0) {
        memcpy(b->p + b->n, data, len);
        b->n += len;
    }
}

static inline void fs_buf_u8(fs_buf *b, uint8_t v)
{
    fs_buf_put(b, &v, 1);
}

static inline void fs_buf_le(fs_buf *b, uint64_t v, unsigned bytes)
{
    uint8_t t[8];
    for (unsigned i = 0; i < bytes; i++)
        t[i] = (uint8_t)(v >> (8 * i));
    fs_buf_put(b, t, bytes);
}

static inline void fs_buf_u16(fs_buf *b, uint16_t v)
{
    fs_buf_le(b, v, 2);
}
static inline void fs_buf_u32(fs_buf *b, uint32_t v)
{
    fs_buf_le(b, v, 4);
}
static inline void fs_buf_u64(fs_buf *b, uint64_t v)
{
    fs_buf_le(b, v, 8);
}

/* MCAP String: uint32 byte length, then the bytes. */
static inline void fs_buf_str(fs_buf *b, const char *s)
{
    size_t n = s ? strlen(s) : 0;
    fs_buf_u32(b, (uint32_t)n);
    fs_buf_put(b, s, n);
}

/* Overwrite a little-endian value already appended at offset `at`. */
static inline void fs_buf_patch(fs_buf *b, size_t at, uint64_t v, unsigned bytes)
{
    if (b->oom || at + bytes > b->n)
        return;
    for (unsigned i = 0; i < bytes; i++)
        b->p[at + i] = (uint8_t)(v >> (8 * i));
}

static inline void fs_buf_free(fs_buf *b)
{
    free(b->p);
    memset(b, 0, sizeof *b);
}

static inline uint64_t fs_le_get(const uint8_t *p, unsigned bytes)
{
    uint64_t v = 0;
    for (unsigned i = 0; i < bytes; i++)
        v |= (uint64_t)p[i] << (8 * i);
    return v;
}

#endif
