// The Foxglove WebSocket protocol of a real fieldsimd, read by an independent
// client: @foxglove/ws-protocol's FoxgloveClient over the `ws` package.
// FIELDSIMD names the server binary; it runs on a free loopback port (no DDS)
// with an admin and an observer token, and stops with the test.
import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { spawn } from "node:child_process";
import { mkdtempSync, writeFileSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import WebSocket from "ws";
import wsProtocol from "@foxglove/ws-protocol";
const { FoxgloveClient } = wsProtocol;

const ADMIN = "foxglove-test-admin-token-0123456789abcdef";
const OBSERVER = "foxglove-test-observer-token-0123456789abcdef";
const FOX = FoxgloveClient.SUPPORTED_SUBPROTOCOL;
let server, port, work;

function startServer() {
  work = mkdtempSync(join(tmpdir(), "fieldsim-fox-"));
  const cfg = {
    dds: { enabled: false },
    instances: [{ machine: "forwarder" }, { machine: "shovel" }],
    gateway: {
      port: 0,
      tokens: [
        { name: "admin", token: ADMIN, role: "admin" },
        { name: "obs", token: OBSERVER, role: "observer" },
      ],
    },
  };
  writeFileSync(join(work, "fieldsimd.json"), JSON.stringify(cfg));
  server = spawn(process.env.FIELDSIMD, ["--config", join(work, "fieldsimd.json"), "--no-dds", "--workers", "1"], {
    stdio: ["ignore", "ignore", "pipe"],
  });
  return new Promise((resolve, reject) => {
    let text = "";
    const timer = setTimeout(() => reject(new Error("fieldsimd did not start: " + text)), 20000);
    server.stderr.on("data", (d) => {
      text += d.toString();
      const m = /gateway http:\/\/127\.0\.0\.1:(\d+)\//.exec(text);
      if (m && !port) {
        port = Number(m[1]);
        clearTimeout(timer);
        resolve();
      }
    });
    server.on("exit", (code) => reject(new Error("fieldsimd exited " + code + ": " + text)));
  });
}

before(startServer);
after(() => {
  server?.kill("SIGTERM");
  if (work) rmSync(work, { recursive: true, force: true });
});

// A FoxgloveClient with the events it saw so far; `next(name, pred)` waits
// for one (already seen or coming), failing after 10 s.
function connect({ protocols = [FOX], headers = {}, origin } = {}) {
  const ws = new WebSocket(`ws://127.0.0.1:${port}/`, protocols, { headers, origin });
  const client = new FoxgloveClient({ ws });
  const seen = [];
  const waiters = [];
  for (const name of ["open", "serverInfo", "status", "advertise", "unadvertise", "message", "close", "error"]) {
    client.on(name, (arg) => {
      seen.push({ name, arg });
      for (const w of [...waiters]) if (w.name === name && w.pred(arg)) w.done(arg);
    });
  }
  const next = (name, pred = () => true) =>
    new Promise((resolve, reject) => {
      const hit = seen.find((e) => e.name === name && pred(e.arg));
      if (hit) return resolve(hit.arg);
      const w = { name, pred };
      const timer = setTimeout(() => reject(new Error(`no ${name} within 10 s`)), 10000);
      w.done = (arg) => {
        clearTimeout(timer);
        waiters.splice(waiters.indexOf(w), 1);
        resolve(arg);
      };
      waiters.push(w);
    });
  return { ws, client, next, seen };
}

// The upgrade fails: the server answers the handshake with an HTTP error.
function refused(opts) {
  return new Promise((resolve, reject) => {
    const ws = new WebSocket(`ws://127.0.0.1:${port}/${opts.query ?? ""}`, opts.protocols, opts);
    ws.on("open", () => {
      ws.close();
      reject(new Error("upgrade accepted"));
    });
    ws.on("unexpected-response", (_req, res) => resolve(res.statusCode));
    ws.on("error", () => resolve("error"));
  });
}

// Checks a decoded payload against a JSON Schema of the kind the server
// advertises (flat object: number, integer, string, array of numbers).
function checkAgainstSchema(schema, value) {
  assert.equal(schema.type, "object");
  const props = Object.keys(schema.properties);
  assert.ok(props.length > 3, "schema lists the model's fields");
  assert.deepEqual([...schema.required].sort(), [...props].sort(), "every field required");
  assert.deepEqual(Object.keys(value).sort(), [...props].sort(), "every schema field present, no other");
  for (const [k, p] of Object.entries(schema.properties)) {
    const v = value[k];
    const types = [].concat(p.type);
    if (types.includes("array")) {
      assert.ok(Array.isArray(v), `${k} is an array`);
      for (const x of v) assert.ok(x === null || typeof x === "number", `${k}[] numbers`);
    } else if (types.includes("integer")) {
      assert.ok(Number.isInteger(v), `${k} is an integer`);
    } else if (types.includes("number")) {
      assert.ok(v === null || typeof v === "number", `${k} is a number`);
    } else if (types.includes("string")) {
      assert.equal(typeof v, "string", `${k} is a string`);
    }
  }
}

test("observer token in the subprotocol list: serverInfo, advertisements, states by schema", async () => {
  const c = connect({ protocols: [FOX, "fieldsim-token." + OBSERVER] });
  const info = await c.next("serverInfo");
  assert.equal(c.ws.protocol, FOX);
  assert.equal(info.name, "fieldsimd");
  assert.equal(info.metadata.role, "observer");
  assert.ok(info.sessionId);
  const chans = await c.next("advertise");
  const byModel = {};
  for (const ch of chans) {
    assert.equal(ch.encoding, "json");
    assert.equal(ch.schemaEncoding, "jsonschema");
    assert.match(ch.topic, /^\/fieldsim\/\d+\/state$/);
    const m = /^fieldsim\.(\w+)\.LiveState$/.exec(ch.schemaName);
    assert.ok(m, ch.schemaName);
    byModel[m[1]] = ch;
  }
  assert.deepEqual(Object.keys(byModel).sort(), ["forwarder", "shovel"]);
  const subs = {};
  for (const [model, ch] of Object.entries(byModel)) subs[c.client.subscribe(ch.id)] = { model, ch };
  const t0 = BigInt(Date.now()) * 1000000n;
  for (const [id, { ch }] of Object.entries(subs)) {
    const schema = JSON.parse(ch.schema);
    const steps = [];
    for (let k = 0; k < 3; k++) {
      const msg = await c.next("message", (m) => m.subscriptionId === Number(id) && !steps.includes(m.timestamp));
      steps.push(msg.timestamp);
      const value = JSON.parse(new TextDecoder().decode(msg.data));
      checkAgainstSchema(schema, value);
      // The receive time is the server's wall clock (ns), near ours.
      const dt = Number(msg.timestamp - t0) / 1e9;
      assert.ok(dt > -5 && dt < 60, `timestamp ${msg.timestamp} near now`);
    }
    // Successive states: later steps, and sim_time grows with step.
    const vals = c.seen
      .filter((e) => e.name === "message" && e.arg.subscriptionId === Number(id))
      .map((e) => JSON.parse(new TextDecoder().decode(e.arg.data)));
    for (let k = 1; k < vals.length; k++) {
      assert.ok(vals[k].step > vals[k - 1].step, "steps increase");
      assert.ok(vals[k].sim_time > vals[k - 1].sim_time, "sim_time increases");
    }
  }
  // Unsubscribe: no more messages for that subscription after a pause.
  const [firstId] = Object.keys(subs).map(Number);
  c.client.unsubscribe(firstId);
  await new Promise((r) => setTimeout(r, 300));
  const before = c.seen.filter((e) => e.name === "message" && e.arg.subscriptionId === firstId).length;
  await new Promise((r) => setTimeout(r, 500));
  const afterN = c.seen.filter((e) => e.name === "message" && e.arg.subscriptionId === firstId).length;
  assert.equal(afterN, before, "no messages after unsubscribe");
  c.client.close();
});

test("errors come back as status messages", async () => {
  const c = connect({ protocols: [FOX, "fieldsim-token." + OBSERVER] });
  const chans = await c.next("advertise");
  c.ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 5, channelId: 999999 }] }));
  let st = await c.next("status", (s) => /no channel 999999/.test(s.message));
  assert.equal(st.level, 2);
  c.ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 6, channelId: chans[0].id }] }));
  c.ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 6, channelId: chans[1].id }] }));
  st = await c.next("status", (s) => /id 6 is in use/.test(s.message));
  assert.equal(st.level, 2);
  c.ws.send("not json");
  st = await c.next("status", (s) => /JSON object/.test(s.message));
  assert.equal(st.level, 2);
  c.ws.send(JSON.stringify({ op: "getParameters", parameterNames: [] }));
  st = await c.next("status", (s) => /does not support/.test(s.message));
  assert.equal(st.level, 2);
  c.ws.send(new Uint8Array([0x01, 1, 0, 0, 0, 0x7b, 0x7d]));
  st = await c.next("status", (s) => /binary opcode 0x01/.test(s.message));
  assert.equal(st.level, 2);
  // The connection survives all of that: states still arrive.
  await c.next("message", (m) => m.subscriptionId === 6);
  c.client.close();
});

test("Authorization: Bearer header; instances advertised and unadvertised as they come and go", async () => {
  const c = connect({ headers: { Authorization: "Bearer " + ADMIN } });
  const info = await c.next("serverInfo");
  assert.equal(info.metadata.role, "admin");
  const first = await c.next("advertise");
  // Create and destroy an instance over fieldsim.v1 (the admin's other door).
  const v1 = new WebSocket(`ws://127.0.0.1:${port}/`, ["fieldsim.v1"]);
  const replies = [];
  v1.on("message", (d) => replies.push(JSON.parse(d.toString())));
  await new Promise((r) => v1.on("open", r));
  const reply = async (id) => {
    for (let k = 0; k < 200; k++) {
      const r = replies.find((x) => x.id === id);
      if (r) return r;
      await new Promise((res) => setTimeout(res, 50));
    }
    throw new Error("no reply " + id);
  };
  v1.send(JSON.stringify({ op: "hello", id: 1, token: ADMIN }));
  assert.equal((await reply(1)).type, "reply");
  v1.send(JSON.stringify({ op: "create", id: 2, model: "shovel" }));
  const created = await reply(2);
  assert.equal(created.type, "reply", JSON.stringify(created));
  const topic = `/fieldsim/${created.instance}/state`;
  const adv = await c.next("advertise", (chs) => chs.some((ch) => ch.topic === topic));
  const ch = adv.find((x) => x.topic === topic);
  assert.ok(!first.some((x) => x.id === ch.id), "a new channel id");
  const sid = c.client.subscribe(ch.id);
  await c.next("message", (m) => m.subscriptionId === sid);
  v1.send(JSON.stringify({ op: "destroy", id: 3, instance: created.instance }));
  assert.equal((await reply(3)).type, "reply");
  const gone = await c.next("unadvertise", (ids) => ids.includes(ch.id));
  assert.deepEqual(gone, [ch.id]);
  v1.close();
  c.client.close();
});

test("no token, an unknown token, a token in the query, a foreign Origin: the upgrade is refused", async () => {
  // lws drops a refused upgrade (an HTTP error or a closed socket), never 101.
  const isHttpError = (r) => r === "error" || (typeof r === "number" && r >= 400);
  assert.ok(isHttpError(await refused({ protocols: [FOX] })));
  assert.ok(isHttpError(await refused({ protocols: [FOX, "fieldsim-token.not-a-token-of-this-server"] })));
  assert.ok(isHttpError(await refused({ protocols: [FOX], headers: { Authorization: "Bearer wrong" } })));
  assert.ok(isHttpError(await refused({ protocols: [FOX], query: "?token=" + ADMIN })));
  assert.ok(
    isHttpError(await refused({ protocols: [FOX, "fieldsim-token." + OBSERVER], origin: "http://evil.example" })),
  );
  // The same token and no Origin is fine (not a browser).
  const c = connect({ protocols: [FOX, "fieldsim-token." + OBSERVER] });
  await c.next("serverInfo");
  c.client.close();
});
