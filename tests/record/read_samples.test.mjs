// read_samples.test.mjs — the independent check of fieldsim's MCAP writer:
// @mcap/core (the reference TypeScript implementation) must read every file
// listed in the manifest with every schema, channel and message intact, read
// a crashed file up to its last complete chunk, and detect a corrupted chunk.
//   SAMPLES=DIR node --test read_samples.test.mjs
// DIR holds *.mcap and manifest files (*.json) written by the C side.
import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync, readdirSync } from "node:fs";
import { join } from "node:path";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import * as zstd from "@foxglove/wasm-zstd";

const dir = process.env.SAMPLES;
assert.ok(dir, "SAMPLES must name the directory of sample files");
await zstd.isLoaded;
const decompressHandlers = {
  zstd: (buf, size) => zstd.decompress(buf, Number(size)),
};
const text = new TextDecoder();

function bufferReadable(bytes) {
  return {
    size: async () => BigInt(bytes.length),
    read: async (offset, length) => bytes.subarray(Number(offset), Number(offset + length)),
  };
}

function checkSchemasAndChannels(schemasById, channelsById, want) {
  assert.equal(schemasById.size, want.schemas.length, "schema count");
  for (const s of want.schemas) {
    const got = schemasById.get(s.id);
    assert.ok(got, `schema ${s.id} present`);
    assert.equal(got.name, s.name);
    assert.equal(got.encoding, s.encoding);
    assert.equal(text.decode(got.data), s.data);
    if (s.encoding === "jsonschema") JSON.parse(text.decode(got.data)); // valid JSON Schema text
  }
  assert.equal(channelsById.size, want.channels.length, "channel count");
  for (const c of want.channels) {
    const got = channelsById.get(c.id);
    assert.ok(got, `channel ${c.id} present`);
    assert.equal(got.topic, c.topic);
    assert.equal(got.schemaId, c.schema_id);
    assert.equal(got.messageEncoding, c.encoding);
    assert.deepEqual(Object.fromEntries(got.metadata), c.metadata);
  }
}

function checkMessages(got, want, n) {
  assert.equal(got.length, n, "message count");
  for (let i = 0; i < n; i++) {
    const g = got[i], w = want[i];
    assert.equal(g.channelId, w.channel, `message ${i} channel`);
    assert.equal(g.sequence, w.sequence, `message ${i} sequence`);
    assert.equal(g.logTime, BigInt(w.log_time), `message ${i} log time`);
    assert.equal(text.decode(g.data), w.data, `message ${i} data`);
    if (w.json) assert.deepEqual(JSON.parse(text.decode(g.data)), w.json);
  }
}

// A small JSON Schema check (the subset fieldsim's schemas use: object
// properties, required, number / integer / string / null types, arrays with
// fixed lengths): every message must match its channel's schema, so a tool
// that plots by schema (Foxglove) finds every field by name.
function validate(schema, value, path) {
  const types = Array.isArray(schema.type) ? schema.type : [schema.type];
  const is = {
    object: (v) => v !== null && typeof v === "object" && !Array.isArray(v),
    array: (v) => Array.isArray(v),
    number: (v) => typeof v === "number",
    integer: (v) => Number.isInteger(v),
    string: (v) => typeof v === "string",
    null: (v) => v === null,
  };
  assert.ok(types.some((t) => is[t](value)), `${path}: ${JSON.stringify(value)} is not ${types}`);
  if (is.object(value) && schema.properties) {
    for (const k of schema.required ?? []) assert.ok(k in value, `${path}.${k} missing`);
    for (const [k, v] of Object.entries(value)) {
      assert.ok(schema.properties[k], `${path}.${k} is not in the schema`);
      validate(schema.properties[k], v, `${path}.${k}`);
    }
  }
  if (is.array(value)) {
    if (schema.minItems !== undefined) assert.ok(value.length >= schema.minItems, `${path} too short`);
    if (schema.maxItems !== undefined) assert.ok(value.length <= schema.maxItems, `${path} too long`);
    value.forEach((v, i) => validate(schema.items, v, `${path}[${i}]`));
  }
}

function checkAgainstSchemas(messages, channelsById, schemasById) {
  const parsed = new Map();
  for (const msg of messages) {
    const ch = channelsById.get(msg.channelId);
    let schema = parsed.get(ch.schemaId);
    if (!schema) {
      schema = JSON.parse(text.decode(schemasById.get(ch.schemaId).data));
      parsed.set(ch.schemaId, schema);
    }
    validate(schema, JSON.parse(text.decode(msg.data)), ch.topic);
  }
}

// Every record a streaming reader sees, in file order.
function streamRead(bytes) {
  const reader = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  reader.append(bytes);
  const schemas = new Map(), channels = new Map(), messages = [];
  for (let r; (r = reader.nextRecord()); ) {
    if (r.type === "Schema") schemas.set(r.id, r);
    else if (r.type === "Channel") channels.set(r.id, r);
    else if (r.type === "Message") messages.push(r);
  }
  return { schemas, channels, messages, done: reader.done() };
}

const manifests = readdirSync(dir).filter((f) => f.endsWith(".json"));
assert.ok(manifests.length > 0, "at least one manifest");
for (const m of manifests) {
  const manifest = JSON.parse(readFileSync(join(dir, m), "utf8"));
  for (const [file, want] of Object.entries(manifest)) {
    const bytes = new Uint8Array(readFileSync(join(dir, file)));
    if (want.expect === "complete") {
      test(`${file}: indexed read, every schema, channel and message intact`, async () => {
        const reader = await McapIndexedReader.Initialize({
          readable: bufferReadable(bytes),
          decompressHandlers,
        });
        checkSchemasAndChannels(reader.schemasById, reader.channelsById, want);
        const got = [];
        for await (const msg of reader.readMessages({ validateCrcs: true })) got.push(msg);
        // The indexed reader yields by log time; the samples are written in
        // log-time order (ties keep file order within a chunk).
        const order = (a, b) => (a.logTime < b.logTime ? -1 : a.logTime > b.logTime ? 1 : 0);
        const wantSorted = [...want.messages]
          .map((w, i) => ({ ...w, i }))
          .sort((a, b) => order({ logTime: BigInt(a.log_time) }, { logTime: BigInt(b.log_time) }) || a.i - b.i);
        checkMessages(got, wantSorted, want.messages.length);
        if (want.fieldsim) {
          checkAgainstSchemas(got, reader.channelsById, reader.schemasById);
          const topics = [...reader.channelsById.values()].map((c) => c.topic);
          for (const kind of ["setup", "command", "state", "event"])
            assert.equal(topics.filter((t) => t.endsWith(`/${kind}`)).length, 2, kind);
          const states = got.filter((m) => reader.channelsById.get(m.channelId).topic.endsWith("/state"));
          assert.ok(states.length > 20, "states recorded");
        }
        assert.equal(reader.statistics.messageCount, BigInt(want.messages.length));
        assert.equal(reader.statistics.channelCount, want.channels.length);
        assert.equal(reader.chunkIndexes.length, reader.statistics.chunkCount);
        for (const c of want.channels) {
          const n = want.messages.filter((x) => x.channel === c.id).length;
          assert.equal(reader.statistics.channelMessageCounts.get(c.id), BigInt(n));
        }
      });
      test(`${file}: streaming read with CRC validation`, () => {
        const r = streamRead(bytes);
        assert.ok(r.done, "a complete file ends with footer and magic");
        checkSchemasAndChannels(r.schemas, r.channels, want);
        checkMessages(r.messages, want.messages, want.messages.length);
      });
    } else if (want.expect === "truncated") {
      test(`${file}: a crashed recording reads up to its last complete chunk`, async () => {
        await assert.rejects(
          McapIndexedReader.Initialize({ readable: bufferReadable(bytes), decompressHandlers }),
          "no footer: the indexed reader refuses it",
        );
        const r = streamRead(bytes);
        assert.equal(r.done, false);
        checkSchemasAndChannels(r.schemas, r.channels, want);
        assert.ok(want.readable_messages > 0 && want.readable_messages < want.messages.length);
        checkMessages(r.messages, want.messages, want.readable_messages);
      });
    } else if (want.expect === "corrupt") {
      test(`${file}: a corrupted chunk is detected`, async () => {
        const reader = await McapIndexedReader.Initialize({
          readable: bufferReadable(bytes),
          decompressHandlers,
        });
        await assert.rejects(async () => {
          for await (const _ of reader.readMessages({ validateCrcs: true })) void _;
        }, /crc/i);
        assert.throws(() => streamRead(bytes), /crc/i);
      });
    }
  }
}
