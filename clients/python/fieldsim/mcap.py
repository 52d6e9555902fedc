"""fieldsim.mcap — a small MCAP reader in pure Python, enough for fieldsim's
recordings (docs/recording.md) and fieldsim-model's MCAP output.

Why hand-written: Debian packages no Python MCAP reader (the `mcap` package
is on PyPI only), and the client must run on Debian's python3 alone. It
follows the published MCAP specification: the magic, then records of
(opcode u8, length u64 LE, body); Schema, Channel and Message records at top
level or inside Chunks (zstd through Debian's python3-zstandard, or
uncompressed; lz4 is refused), chunk CRC32s checked; every other record
(header, indexes, statistics, summary, footer) is skipped. A file cut off
by a crash is read to its last complete record, as fieldsim's C reader does.

    from fieldsim import mcap
    for msg in mcap.read_messages("debrief.mcap"):
        print(msg.channel.topic, msg.log_time, msg.json()["step"])
"""
import json
import struct
import zlib

__all__ = ["McapError", "Schema", "Channel", "Message", "read_messages"]

MAGIC = b"\x89MCAP0\r\n"
OP_SCHEMA, OP_CHANNEL, OP_MESSAGE, OP_CHUNK, OP_FOOTER = 0x03, 0x04, 0x05, 0x06, 0x02


class McapError(Exception):
    """The file is not MCAP, or a chunk is damaged (bad CRC, bad framing)."""


class Schema:
    def __init__(self, id, name, encoding, data):
        self.id, self.name, self.encoding, self.data = id, name, encoding, data


class Channel:
    def __init__(self, id, schema, topic, message_encoding, metadata):
        self.id, self.schema, self.topic = id, schema, topic
        self.message_encoding, self.metadata = message_encoding, metadata


class Message:
    """One message: .channel, .sequence, .log_time, .publish_time (ns), .data (bytes)."""

    def __init__(self, channel, sequence, log_time, publish_time, data):
        self.channel, self.sequence = channel, sequence
        self.log_time, self.publish_time, self.data = log_time, publish_time, data

    def json(self):
        """The payload decoded as JSON (fieldsim writes every channel as JSON)."""
        return json.loads(self.data)


class _Cursor:
    def __init__(self, buf, pos=0, end=None):
        self.buf, self.pos = buf, pos
        self.end = len(buf) if end is None else end

    def take(self, n):
        if n < 0 or self.pos + n > self.end:
            raise McapError("record runs past its end")
        b = self.buf[self.pos:self.pos + n]
        self.pos += n
        return b

    def u16(self):
        return struct.unpack("<H", self.take(2))[0]

    def u32(self):
        return struct.unpack("<I", self.take(4))[0]

    def u64(self):
        return struct.unpack("<Q", self.take(8))[0]

    def string(self):
        return self.take(self.u32()).decode("utf-8")

    def map(self):
        end = self.u32() + self.pos
        if end > self.end:
            raise McapError("map runs past its record")
        out = {}
        while self.pos < end:
            k = self.string()
            out[k] = self.string()
        return out


def _decompress(kind, data, size):
    if kind == "":
        return data
    if kind == "zstd":
        try:
            import zstandard
        except ImportError as e:
            raise McapError("zstd chunk: install Debian's python3-zstandard") from e
        return zstandard.ZstdDecompressor().decompress(data, max_output_size=size)
    raise McapError("unsupported chunk compression %r" % kind)


class _Reader:
    def __init__(self):
        self.schemas, self.channels = {}, {}

    def records(self, cur, top):
        """Yield Messages of the records in cur; at top level a truncated
        record ends the file (a crash), inside a chunk it is damage."""
        while cur.pos < cur.end:
            if cur.end - cur.pos < 9:
                if top:
                    return
                raise McapError("truncated record in a chunk")
            op = cur.buf[cur.pos]
            length = struct.unpack_from("<Q", cur.buf, cur.pos + 1)[0]
            start = cur.pos + 9
            if start + length > cur.end:
                if top:
                    return
                raise McapError("record runs past its chunk")
            body = _Cursor(cur.buf, start, start + length)
            cur.pos = start + length
            if op == OP_FOOTER and top:
                return
            yield from self.record(op, body)

    def record(self, op, c):
        if op == OP_SCHEMA:
            sid, name, enc = c.u16(), c.string(), c.string()
            self.schemas[sid] = Schema(sid, name, enc, c.take(c.u32()))
        elif op == OP_CHANNEL:
            cid, sid, topic, enc = c.u16(), c.u16(), c.string(), c.string()
            self.channels[cid] = Channel(cid, self.schemas.get(sid), topic, enc, c.map())
        elif op == OP_MESSAGE:
            cid, seq, log_t, pub_t = c.u16(), c.u32(), c.u64(), c.u64()
            if cid not in self.channels:
                raise McapError("message on unknown channel %d" % cid)
            yield Message(self.channels[cid], seq, log_t, pub_t, c.take(c.end - c.pos))
        elif op == OP_CHUNK:
            c.u64(), c.u64()  # message start and end time
            size, crc, kind = c.u64(), c.u32(), c.string()
            data = _decompress(kind, c.take(c.u64()), size)
            if len(data) != size:
                raise McapError("chunk: %d bytes uncompressed, %d announced" % (len(data), size))
            if crc and zlib.crc32(data) != crc:
                raise McapError("chunk: CRC mismatch")
            yield from self.records(_Cursor(data), False)


def read_messages(path):
    """Every message of the file at path, in file order (a generator)."""
    with open(path, "rb") as f:
        buf = f.read()
    if not buf.startswith(MAGIC):
        raise McapError("%s: not an MCAP file" % path)
    yield from _Reader().records(_Cursor(buf, len(MAGIC)), True)
