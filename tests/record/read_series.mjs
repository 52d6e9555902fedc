// read_series.mjs FILE.mcap — the independent reader of fieldsim-model's MCAP
// time series: @mcap/core reads the file (indexed, CRCs validated), checks
// that it has one channel with a JSON Schema and JSON messages that match the
// schema's required properties, and prints each message as one JSON line
// ({"topic", "log_time", "schema": <parsed schema>, "data": <parsed message>}),
// for check_model_output.py to compare with the CSV and JSON Lines output.
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { McapIndexedReader } from "@mcap/core";
import * as zstd from "@foxglove/wasm-zstd";

await zstd.isLoaded;
const bytes = new Uint8Array(readFileSync(process.argv[2]));
const reader = await McapIndexedReader.Initialize({
  readable: {
    size: async () => BigInt(bytes.length),
    read: async (offset, length) => bytes.subarray(Number(offset), Number(offset + length)),
  },
  decompressHandlers: { zstd: (buf, size) => zstd.decompress(buf, Number(size)) },
});
assert.equal(reader.channelsById.size, 1, "one channel");
const [channel] = reader.channelsById.values();
const schemaRec = reader.schemasById.get(channel.schemaId);
assert.equal(schemaRec.encoding, "jsonschema");
assert.equal(channel.messageEncoding, "json");
const schema = JSON.parse(new TextDecoder().decode(schemaRec.data));
const out = [];
for await (const msg of reader.readMessages({ validateCrcs: true })) {
  const data = JSON.parse(new TextDecoder().decode(msg.data));
  for (const k of schema.required ?? []) assert.ok(k in data, `${k} missing`);
  for (const k of Object.keys(data)) assert.ok(schema.properties[k], `${k} not in the schema`);
  out.push(JSON.stringify({ topic: channel.topic, log_time: msg.logTime.toString(), schema, data }));
}
assert.equal(reader.statistics.messageCount, BigInt(out.length));
process.stdout.write(out.join("\n") + "\n");
