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
const OPERATOR = "foxglove-test-operator-token-0123456789abcdef";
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
        { name: "op", token: OPERATOR, role: "operator" },
        { name: "op2", token: OPERATOR + "-2", role: "operator" },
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
  const tfTopics = [];
  for (const ch of chans) {
    assert.equal(ch.encoding, "json");
    assert.equal(ch.schemaEncoding, "jsonschema");
    if (ch.topic.endsWith("/tf")) {
      // Each instance's link frames, under the schema name Foxglove's 3D panel knows.
      assert.match(ch.topic, /^\/fieldsim\/\d+\/tf$/);
      assert.equal(ch.schemaName, "foxglove.FrameTransforms");
      tfTopics.push(ch.topic);
      continue;
    }
    assert.match(ch.topic, /^\/fieldsim\/\d+\/state$/);
    const m = /^fieldsim\.(\w+)\.LiveState$/.exec(ch.schemaName);
    assert.ok(m, ch.schemaName);
    byModel[m[1]] = ch;
  }
  assert.deepEqual(Object.keys(byModel).sort(), ["forwarder", "shovel"]);
  assert.deepEqual(
    tfTopics.sort(),
    Object.values(byModel).map((ch) => ch.topic.replace(/state$/, "tf")).sort(),
    "a frames channel per instance",
  );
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
  const states = chans.filter((ch) => ch.topic.endsWith("/state"));
  c.ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 6, channelId: states[0].id }] }));
  c.ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 6, channelId: states[1].id }] }));
  st = await c.next("status", (s) => /id 6 is in use/.test(s.message));
  assert.equal(st.level, 2);
  c.ws.send("not json");
  st = await c.next("status", (s) => /JSON object/.test(s.message));
  assert.equal(st.level, 2);
  c.ws.send(JSON.stringify({ op: "getParameters", parameterNames: [] }));
  st = await c.next("status", (s) => /does not support/.test(s.message));
  assert.equal(st.level, 2);
  c.ws.send(new Uint8Array([0x02, 1, 0, 0, 0, 0x7b, 0x7d]));
  st = await c.next("status", (s) => /binary opcode 0x02/.test(s.message));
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
  const tfCh = adv.find((x) => x.topic === topic.replace(/state$/, "tf"));
  assert.ok(tfCh, "its frames channel too");
  const gone = await c.next("unadvertise", (ids) => ids.includes(ch.id));
  assert.deepEqual([...gone].sort(), [ch.id, tfCh.id].sort(), "both of its channels, nothing else");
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

// A fieldsim.v1 admin connection: send(op) returns the reply to its id.
async function adminV1() {
  const v1 = new WebSocket(`ws://127.0.0.1:${port}/`, ["fieldsim.v1"]);
  const replies = [];
  v1.on("message", (d) => replies.push(JSON.parse(d.toString())));
  await new Promise((r) => v1.on("open", r));
  let nextId = 100;
  const send = async (msg) => {
    const id = nextId++;
    v1.send(JSON.stringify({ ...msg, id }));
    for (let k = 0; k < 200; k++) {
      const r = replies.find((x) => x.id === id);
      if (r) return r;
      await new Promise((res) => setTimeout(res, 50));
    }
    throw new Error("no reply to " + JSON.stringify(msg));
  };
  assert.equal((await send({ op: "hello", token: ADMIN })).type, "reply");
  return { v1, send, close: () => v1.close() };
}

// Quaternion algebra for composing the received transforms (Hamilton
// convention, as Foxglove's: rotate v by q as q v q*).
const qmul = (a, b) => ({
  w: a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
  x: a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
  y: a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
  z: a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w,
});
const qrot = (q, v) => {
  const r = qmul(qmul(q, { w: 0, x: v[0], y: v[1], z: v[2] }), { w: q.w, x: -q.x, y: -q.y, z: -q.z });
  return [r.x, r.y, r.z];
};

// World pose (in the instance's root frame) of every child frame of one
// FrameTransforms message: parents resolved by name, whatever the order.
function composeFrames(msg, root) {
  const byChild = new Map(msg.transforms.map((t) => [t.child_frame_id, t]));
  const pose = new Map([[root, { p: [0, 0, 0], q: { w: 1, x: 0, y: 0, z: 0 } }]]);
  const resolve = (name, depth = 0) => {
    if (pose.has(name)) return pose.get(name);
    assert.ok(depth < 20 && byChild.has(name), `frame ${name} reaches the root`);
    const t = byChild.get(name);
    const parent = resolve(t.parent_frame_id, depth + 1);
    const tr = [t.translation.x, t.translation.y, t.translation.z];
    const off = qrot(parent.q, tr);
    const p = { p: parent.p.map((x, i) => x + off[i]), q: qmul(parent.q, t.rotation) };
    pose.set(name, p);
    return p;
  };
  for (const t of msg.transforms) resolve(t.child_frame_id);
  return pose;
}

function assertNear(got, want, tol, what) {
  for (let i = 0; i < 3; i++)
    assert.ok(Math.abs(got[i] - want[i]) <= tol, `${what}[${i}]: ${got[i]} vs ${want[i]}`);
}

// One state and one FrameTransforms of the same publication: the instance is
// paused, both channels subscribed, then stepped once.
async function stateAndFrames(c, admin, instance) {
  const chans = await c.next("advertise", (chs) => chs.some((ch) => ch.topic === `/fieldsim/${instance}/tf`));
  const stateCh = chans.find((ch) => ch.topic === `/fieldsim/${instance}/state`);
  const tfCh = chans.find((ch) => ch.topic === `/fieldsim/${instance}/tf`);
  const schema = JSON.parse(tfCh.schema);
  assert.equal(schema.title, "foxglove.FrameTransforms");
  assert.equal(schema.properties.transforms.type, "array");
  assert.equal(schema.properties.transforms.items.title, "foxglove.FrameTransform");
  const sState = c.client.subscribe(stateCh.id);
  const sTf = c.client.subscribe(tfCh.id);
  await new Promise((r) => setTimeout(r, 200));
  const t0 = Date.now() / 1000;
  assert.equal((await admin.send({ op: "step", instance, n: 1 })).type, "reply");
  const decode = (m) => JSON.parse(new TextDecoder().decode(m.data));
  const state = decode(await c.next("message", (m) => m.subscriptionId === sState));
  const tf = decode(await c.next("message", (m) => m.subscriptionId === sTf));
  for (const t of tf.transforms) {
    const n = Math.hypot(t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w);
    assert.ok(Math.abs(n - 1) < 1e-12, "unit quaternion");
    assert.ok(Number.isInteger(t.timestamp.sec) && t.timestamp.nsec >= 0 && t.timestamp.nsec < 1e9);
    const ts = t.timestamp.sec + t.timestamp.nsec / 1e9;
    assert.ok(Math.abs(ts - t0) < 60, "stamped with the wall clock");
    assert.match(t.child_frame_id, new RegExp(`^fieldsim/${instance}/\\w+$`));
  }
  return { state, pose: composeFrames(tf, `fieldsim/${instance}/world`) };
}

test("foxglove.FrameTransforms: the composed link frames against a hand computation", async () => {
  const admin = await adminV1();
  // A 5-link forwarder on a fixed base with the thesis lengths given here.
  const L = { d1: 0.786, l1: 0.153, l2: 4.118, l3: 4.229, l4: 0.24, l5: 2.0 };
  const fw = await admin.send({ op: "create", model: "forwarder", params: { variant: "5dof", ...L } });
  assert.equal(fw.type, "reply", JSON.stringify(fw));
  const sh = await admin.send({ op: "create", model: "shovel" });
  assert.equal(sh.type, "reply", JSON.stringify(sh));
  for (const id of [fw.instance, sh.instance])
    assert.equal((await admin.send({ op: "pause", instance: id })).type, "reply");
  const c = connect({ protocols: [FOX, "fieldsim-token." + OBSERVER] });

  {
    const { state, pose } = await stateAndFrames(c, admin, fw.instance);
    const [q1, q2, q3, q4] = state.q;
    // Thesis Eq. 2.53–2.57: the stick tip (origin of the pin's frame).
    const r = L.l1 + L.l2 * Math.cos(q2) + L.l3 * Math.cos(q2 + q3);
    const tip = [Math.cos(q1) * r, Math.sin(q1) * r, L.d1 + L.l2 * Math.sin(q2) + L.l3 * Math.sin(q2 + q3)];
    const f = (n) => pose.get(`fieldsim/${fw.instance}/${n}`);
    assertNear(f("pin").p, tip, 1e-9, "forwarder stick tip by hand");
    assertNear(f("pin").p, state.tip, 1e-9, "forwarder stick tip against the state");
    assertNear(f("grapple").p, state.grapple, 1e-9, "forwarder grapple against the state");
    // The pin's x axis along the elevation q2 + q3 + q4, in the arm's plane.
    const e = q2 + q3 + q4;
    assertNear(qrot(f("pin").q, [1, 0, 0]), [Math.cos(q1) * Math.cos(e), Math.sin(q1) * Math.cos(e), Math.sin(e)], 1e-9, "pin x axis");
    for (const n of ["base", "swing", "boom", "stick", "pin", "head", "grapple"]) assert.ok(f(n), n);
  }
  {
    const { state, pose } = await stateAndFrames(c, admin, sh.instance);
    const [th1, th3, d4] = state.q;
    const f = (n) => pose.get(`fieldsim/${sh.instance}/${n}`);
    // Table 2.1 by hand: the boom foot L1 out along the swing, the shipper
    // shaft L2 further up the 45° boom.
    const c1 = Math.cos(th1), s1 = Math.sin(th1), k = Math.SQRT1_2;
    assertNear(f("boom").p, [c1 * state.L1, s1 * state.L1, 0], 1e-9, "boom foot by hand");
    const rho = state.L1 + k * state.L2;
    assertNear(f("saddle").p, [c1 * rho, s1 * rho, k * state.L2], 1e-9, "shipper shaft by hand");
    assertNear(f("boom").p, state.boom_foot, 1e-9, "boom foot against the state");
    assertNear(f("saddle").p, state.saddle, 1e-9, "saddle against the state");
    assertNear(f("handle_axis").p, state.handle_axis, 1e-9, "handle axis against the state");
    assertNear(f("dipper").p, state.bucket, 1e-9, "bucket against the state");
    // The handle slides d4 along the dipper frame's z from the handle axis.
    const dz = f("dipper").p.map((x, i) => x - f("handle_axis").p[i]);
    assert.ok(Math.abs(Math.hypot(...dz) - Math.abs(d4)) < 1e-9, "crowd extension d4");
    void th3;
  }
  // Destroyed while both channels are subscribed: unadvertised, and the server goes on.
  const c2 = connect({ protocols: [FOX, "fieldsim-token." + OBSERVER] });
  await c2.next("advertise");
  for (const id of [fw.instance, sh.instance]) await admin.send({ op: "destroy", instance: id });
  await c.next("unadvertise", (ids) => ids.length === 2);
  await c2.next("unadvertise");
  c.client.close();
  c2.client.close();
  const c3 = connect({ protocols: [FOX, "fieldsim-token." + OBSERVER] });
  await c3.next("serverInfo");
  c3.client.close();
  admin.close();
});

test("clientPublish: an operator drives an instance through its command topic; an observer is refused", async () => {
  const admin = await adminV1();
  const fw = await admin.send({ op: "create", model: "forwarder", params: { control: "joystick" } });
  assert.equal(fw.type, "reply", JSON.stringify(fw));
  const topic = `/fieldsim/${fw.instance}/command`;
  const decode = (m) => JSON.parse(new TextDecoder().decode(m.data));
  const enc = (o) => new TextEncoder().encode(typeof o === "string" ? o : JSON.stringify(o));
  const leased = async () => {
    const r = await admin.send({ op: "list_instances" });
    return r.instances.find((x) => x.id === fw.instance).leased;
  };

  // The observer: its advertisement is refused, its data lands nowhere.
  const o = connect({ protocols: [FOX, "fieldsim-token." + OBSERVER] });
  const oInfo = await o.next("serverInfo");
  assert.ok(oInfo.capabilities.includes("clientPublish"));
  assert.deepEqual(oInfo.supportedEncodings, ["json"]);
  const oChan = o.client.advertise({ topic, encoding: "json", schemaName: "fieldsim.forwarder.Command" });
  let st = await o.next("status", (s) => /operator role/.test(s.message));
  assert.equal(st.level, 2);
  o.client.sendMessage(oChan, enc({ fields: { axis: [1, 0, 0] } }));
  st = await o.next("status", (s) => /not advertised/.test(s.message));
  assert.equal(st.level, 2);
  assert.equal(await leased(), false, "the observer took no lease");

  // The operator: advertising takes the lease; commands move the swing.
  const c = connect({ protocols: [FOX, "fieldsim-token." + OPERATOR] });
  const chans = await c.next("advertise", (chs) => chs.some((ch) => ch.topic === `/fieldsim/${fw.instance}/state`));
  const stateCh = chans.find((ch) => ch.topic === `/fieldsim/${fw.instance}/state`);
  const sub = c.client.subscribe(stateCh.id);
  const first = decode(await c.next("message", (m) => m.subscriptionId === sub));
  const cChan = c.client.advertise({ topic, encoding: "json", schemaName: "fieldsim.forwarder.Command" });
  for (let k = 0; k < 50 && !(await leased()); k++) await new Promise((r) => setTimeout(r, 50));
  assert.equal(await leased(), true, "advertising the command topic took the lease");

  // Malformed frames: each answered with a status, none crashes or applies.
  const bad = [
    new Uint8Array([0x01]),
    new Uint8Array([0x01, cChan, 0]),
    Uint8Array.from([0x01, cChan, 0, 0, 0, ...enc("{not json")]),
    Uint8Array.from([0x01, cChan, 0, 0, 0, ...enc({ fields: { no_such_field: 1 } })]),
    Uint8Array.from([0x01, cChan, 0, 0, 0, ...enc({ fields: { axis: "fast" } })]),
    Uint8Array.from([0x01, cChan, 0, 0, 0, ...enc({ fields: { axis: [1e400, 0, 0] } })]),
    Uint8Array.from([0x01, cChan, 0, 0, 0, ...enc([1, 2, 3])]),
    Uint8Array.from([0x01, 0xff, 0xff, 0xff, 0xff, ...enc({ fields: { axis: [1, 0, 0] } })]),
  ];
  const nStatus = () => c.seen.filter((e) => e.name === "status" && e.arg.level === 2).length;
  const before = nStatus();
  for (const b of bad) c.ws.send(b);
  for (let k = 0; k < 100 && nStatus() < before + bad.length; k++) await new Promise((r) => setTimeout(r, 50));
  assert.equal(nStatus(), before + bad.length, "one error status per malformed frame");
  const still = decode(await c.next("message", (m) => m.subscriptionId === sub && decode(m).step > first.step));
  assert.equal(still.seq, 0, "no malformed frame became a command");

  c.client.sendMessage(cChan, enc({ fields: { axis: [0.8, 0, 0] } }));
  const moved = decode(
    await c.next("message", (m) => m.subscriptionId === sub && Math.abs(decode(m).q[0] - first.q[0]) > 0.01),
  );
  assert.ok(moved.seq >= 1, "the state shows the applied command");
  assert.ok(moved.qd[0] > 0, "swinging the commanded way");

  // A second operator cannot take over through its own advertisement.
  const c2 = connect({ protocols: [FOX, "fieldsim-token." + OPERATOR + "-2"] });
  await c2.next("serverInfo");
  c2.client.advertise({ topic, encoding: "json", schemaName: "fieldsim.forwarder.Command" });
  st = await c2.next("status", (s) => /^advertise: /.test(s.message));
  assert.equal(st.level, 2);

  // Unadvertising releases the lease; the other operator may then drive.
  c.client.unadvertise(cChan);
  for (let k = 0; k < 50 && (await leased()); k++) await new Promise((r) => setTimeout(r, 50));
  assert.equal(await leased(), false, "unadvertise released the lease");
  const c2Chan = c2.client.advertise({ topic, encoding: "json", schemaName: "fieldsim.forwarder.Command" });
  for (let k = 0; k < 50 && !(await leased()); k++) await new Promise((r) => setTimeout(r, 50));
  assert.equal(await leased(), true);
  // Closing the connection releases it too.
  void c2Chan;
  c2.client.close();
  for (let k = 0; k < 50 && (await leased()); k++) await new Promise((r) => setTimeout(r, 50));
  assert.equal(await leased(), false, "closing released the lease");
  for (const x of [o, c]) x.client.close();
  await admin.send({ op: "destroy", instance: fw.instance });
  admin.close();
});
