// dump_mcap.mjs FILE — every message of an MCAP file as read by @mcap/core's
// streaming reader (CRCs checked), one JSON line each: topic, sequence,
// logTime, publishTime (decimal strings: 64-bit), schema name, the payload
// as text. The independent side of test_python_mcap.py.
import { readFileSync } from "node:fs";
import { McapStreamReader } from "@mcap/core";
import * as zstd from "@foxglove/wasm-zstd";

await zstd.isLoaded;
const reader = new McapStreamReader({
  decompressHandlers: { zstd: (buf, size) => zstd.decompress(buf, Number(size)) },
  validateCrcs: true,
});
reader.append(new Uint8Array(readFileSync(process.argv[2])));
const schemas = new Map(), channels = new Map(), text = new TextDecoder();
const out = [];
for (let r; (r = reader.nextRecord()); ) {
  if (r.type === "Schema") schemas.set(r.id, r);
  else if (r.type === "Channel") channels.set(r.id, r);
  else if (r.type === "Message") {
    const ch = channels.get(r.channelId);
    out.push(JSON.stringify({
      topic: ch.topic, sequence: r.sequence, logTime: String(r.logTime),
      publishTime: String(r.publishTime), schema: schemas.get(ch.schemaId)?.name ?? "",
      data: text.decode(r.data),
    }));
  }
}
process.stdout.write(out.join("\n") + "\n");
