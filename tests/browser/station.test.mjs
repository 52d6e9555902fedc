// station.test.mjs — the web station in headless Chromium (Debian's package,
// driven by playwright-core): load the page, create an instance, take
// control, and check the arming rules (docs/rigs.md): nothing is commanded
// until the operator arms with centred sticks; a blur sends neutral and
// disarms; a reconnect and a gamepad arriving disarm; a pad without the
// standard mapping is refused. The mapping table shown is compared with the
// mapping file itself (read from config/ here, and as the gateway serves it).
// Saves a screenshot as a test artifact.
//
//   HOST_BIN=.../gw_test_host WEB_ROOT=.../clients/web CONFIG_DIR=.../config
//   ARTIFACTS=.../dir node --test
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import { mkdtempSync, rmSync, mkdirSync, readFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { chromium } from 'playwright-core';

function startHost() {
  const cfg = JSON.stringify({ port: 0, web_root: process.env.WEB_ROOT });
  const proc = spawn(process.env.HOST_BIN, ['--config', cfg, '--timeout', '330'], { stdio: ['pipe', 'pipe', 'inherit'] });
  return new Promise((resolve, reject) => {
    let buf = '';
    proc.stdout.on('data', (d) => {
      buf += d;
      const m = buf.match(/PORT (\d+)/);
      if (m) resolve({ proc, port: Number(m[1]) });
    });
    proc.on('exit', (code) => reject(new Error('host exited ' + code)));
  });
}

// The test's own rendering of a mapping file's rows (an independent reading
// of the file: label, the two keys or the key, the SDL input named for people).
const KEY = (k) => ({ ' ': 'space', ArrowUp: '↑', ArrowDown: '↓', ArrowLeft: '←', ArrowRight: '→' }[k] ||
  (k.length === 1 ? k.toUpperCase() : k));
const STICK = { leftx: 'left stick ←→', lefty: 'left stick ↑↓', rightx: 'right stick ←→', righty: 'right stick ↑↓' };
const BUTTON = { a: 'A', b: 'B', x: 'X', y: 'Y', back: 'back / select', start: 'start',
  leftshoulder: 'left shoulder (LB)', rightshoulder: 'right shoulder (RB)' };
function expectedRows(file) {
  const rows = file.axes.map((a) => [a.label, `${KEY(a.keys[0])} / ${KEY(a.keys[1])}`,
    STICK[a.source] + (a.invert ? ' (inverted)' : '')]);
  for (const b of file.buttons) rows.push([`${b.label} (${b.kind || 'event'})`, KEY(b.key), BUTTON[b.button]]);
  return rows;
}

test('station: arming, blur, reconnect, gamepads and the mapping table', async (t) => {
  const { proc, port } = await startHost();
  const profile = mkdtempSync(join(tmpdir(), 'fs-chromium-'));
  let browser = null;
  try {
    // A fresh profile directory (playwright passes it as --user-data-dir).
    browser = await chromium.launchPersistentContext(profile, {
      executablePath: '/usr/bin/chromium',
      headless: true,
      viewport: { width: 1320, height: 760 },
      args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
        '--disable-background-networking', '--disable-component-update', '--disable-sync'],
    });
    const page = browser.pages()[0] || await browser.newPage();
    const errors = [];
    page.on('pageerror', (e) => errors.push(String(e)));
    // A stand-in USB gamepad (the Gamepad API reads whatever this returns)
    // and a record of every command the page puts on the wire.
    await page.addInitScript(() => {
      window.__pad = null;
      navigator.getGamepads = () => [window.__pad];
      window.__sent = [];
      const send = WebSocket.prototype.send;
      WebSocket.prototype.send = function (data) {
        try { const m = JSON.parse(data); if (m.op === 'command') window.__sent.push(m); } catch (e) { /* not JSON */ }
        return send.call(this, data);
      };
    });
    await page.goto(`http://127.0.0.1:${port}/`);
    await page.waitForFunction(() => document.getElementById('conn').textContent === 'connected');
    assert.match(await page.textContent('#role'), /admin/);

    const models = await page.$$eval('#model option', (os) => os.map((o) => o.value));
    assert.ok(models.includes('forwarder'), 'this test needs the forwarder model');
    await page.selectOption('#model', 'forwarder');
    await page.click('#create');
    await page.waitForFunction(() => /#\d+/.test(document.getElementById('attached').textContent));
    await page.waitForFunction(() => window.fieldsim.last !== null);
    await page.waitForSelector('#instances li.sel button');

    // The mapping table equals the mapping file (as read here from config/,
    // and byte for byte as the gateway serves it to the page).
    const file = JSON.parse(readFileSync(join(process.env.CONFIG_DIR, 'joystick-forwarder.json'), 'utf8'));
    const served = await page.evaluate(async () => (await fetch('/mappings/forwarder.json')).json());
    assert.deepEqual(served, file);
    const rows = await page.$$eval('#mapping tbody tr.binding', (trs) => trs.map((tr) => [...tr.cells].map((c) => c.textContent)));
    assert.deepEqual(rows, expectedRows(file));

    const ticks = () => page.evaluate(() => window.fieldsim.ticks);
    const waitTicks = async (n) => { const t0 = await ticks(); await page.waitForFunction((t) => window.fieldsim.ticks >= t, t0 + n); };
    const sent = () => page.evaluate(() => window.__sent.length);
    const q = () => page.evaluate(() => window.fieldsim.last.fields.q.slice(0, 3));

    // Take control: disarmed, and the page says so. With the stick pushed it
    // sends nothing at all for 30 command ticks; Enter with the stick held
    // over does not arm.
    await page.click('#take');
    await page.waitForFunction(() => /operator/.test(document.getElementById('attached').textContent));
    assert.equal(await page.textContent('#armed'), 'disarmed');
    assert.match(await page.textContent('#status'), /disarmed/);
    assert.equal(await page.getAttribute('#status', 'aria-live'), 'polite');
    const box = await page.locator('#stick-left').boundingBox();
    const cx = box.x + box.width / 2, cy = box.y + box.height / 2;
    const n0 = await sent();
    await page.mouse.move(cx, cy);
    await page.mouse.down();
    await page.mouse.move(cx + box.width * 0.45, cy - box.height * 0.45, { steps: 5 });
    await waitTicks(30);
    await page.focus('#sticks');
    await page.keyboard.press('Enter');
    await waitTicks(5);
    assert.equal(await sent(), n0, 'no command before arming');
    assert.equal(await page.textContent('#armed'), 'disarmed');
    assert.match(await page.textContent('#status'), /centre the sticks/);
    await page.mouse.up();

    // Centred + Enter: armed; the stick now drives the machine.
    await page.keyboard.press('Enter');
    await page.waitForFunction(() => document.getElementById('armed').textContent === 'armed');
    assert.match(await page.textContent('#status'), /armed/);
    const moved = (f0) => {
      const f = window.fieldsim.last.fields;
      return Math.abs(f.q[0] - f0[0]) > 0.01 || Math.abs(f.q[1] - f0[1]) > 0.01 || Math.abs(f.q[2] - f0[2]) > 0.01;
    };
    let q0 = await q();
    await page.mouse.move(cx, cy);
    await page.mouse.down();
    await page.mouse.move(cx + box.width * 0.45, cy - box.height * 0.45, { steps: 5 });
    await page.waitForFunction(moved, q0, { timeout: 15000 });
    await page.waitForFunction(() => /ms/.test(document.getElementById('latency').textContent));

    // Blur with the stick still held: one neutral command, disarmed, said.
    const nb = await sent();
    await page.evaluate(() => window.dispatchEvent(new Event('blur')));
    assert.equal(await page.textContent('#armed'), 'disarmed');
    assert.match(await page.textContent('#status'), /lost focus/);
    const after = await page.evaluate((k) => window.__sent.slice(k), nb);
    const last = after[after.length - 1];
    assert.ok(last, 'a neutral command on blur');
    assert.deepEqual(last.fields.axis, [0, 0, 0]);
    await waitTicks(30);
    assert.equal(await sent(), nb + after.length, 'nothing more after the blur');
    await page.mouse.up();

    // A reconnect (the link dropped under the page): resumed, lease back,
    // but disarmed until the operator arms again.
    await page.focus('#sticks');
    await page.keyboard.press('Enter');
    await page.waitForFunction(() => document.getElementById('armed').textContent === 'armed');
    await page.evaluate(() => window.fieldsimConn.ws.close());
    await page.waitForFunction(() => document.getElementById('conn').textContent === 'resumed');
    assert.equal(await page.textContent('#armed'), 'disarmed');
    assert.match(await page.textContent('#attached'), /operator/);
    await page.focus('#sticks');
    await page.keyboard.press('Enter');
    await page.waitForFunction(() => document.getElementById('armed').textContent === 'armed');

    // The keyboard, through the mapping file's keys (swing: a / d).
    q0 = await q();
    await page.keyboard.down('a');
    await page.waitForFunction((w) => document.getElementById('input-source').textContent.includes(w), 'keyboard');
    await page.waitForFunction(moved, q0, { timeout: 15000 });
    await page.keyboard.up('a');

    // A gamepad arriving: shown at once, disarmed; centred + start arms it;
    // its stick then drives.
    const pad = (axes, pressed = []) => ({ index: 0, id: 'test pad', mapping: 'standard', connected: true, axes,
      buttons: Array.from({ length: 17 }, (_, i) => ({ pressed: pressed.includes(i), value: pressed.includes(i) ? 1 : 0 })) });
    await page.evaluate((p) => {
      window.__pad = p;
      const e = new Event('gamepadconnected');
      e.gamepad = p;
      window.dispatchEvent(e);
    }, pad([0, 0, 0, 0]));
    assert.match(await page.textContent('#status'), /gamepad connected: test pad/);
    assert.equal(await page.textContent('#armed'), 'disarmed');
    await page.evaluate((p) => { window.__pad = p; }, pad([0, 0, 0, 0], [9]));
    await page.waitForFunction(() => document.getElementById('armed').textContent === 'armed');
    await page.evaluate((p) => { window.__pad = p; }, pad([0, 0, 0, 0]));
    q0 = await q();
    await page.evaluate((p) => { window.__pad = p; }, pad([0.9, -0.9, 0, 0]));
    await page.waitForFunction((w) => document.getElementById('input-source').textContent.includes(w), 'gamepad');
    await page.waitForFunction(moved, q0, { timeout: 15000 });
    // Pulled out while deflected: neutral, disarmed, said.
    await page.evaluate(() => { window.__pad = null; });
    await page.waitForFunction(() => /gamepad disconnected/.test(document.getElementById('status').textContent));
    assert.equal(await page.textContent('#armed'), 'disarmed');
    // A pad without the standard mapping is not used, and the page says so.
    await page.evaluate((p) => { window.__pad = { ...p, id: 'odd pad', mapping: '' }; }, pad([0, 0, 0, 0]));
    await page.waitForFunction(() => /no standard mapping/.test(document.getElementById('status').textContent));
    await page.evaluate(() => { window.__pad = null; });

    // Keyboard reach: the instance list entries and the buttons are buttons.
    assert.ok(await page.$$eval('#instances li button', (bs) => bs.length) >= 1);
    assert.equal(await page.getAttribute('#model', 'id'), 'model');
    assert.ok(await page.$('label[for="model"]'));

    // Set-point mode (forwarder): the sticks move the joint targets, which the
    // state echoes in `setpoint`, and the crane follows them. A new set-point
    // instance reaches from the ready pose for Table 6.2's qd (docs/models.md F2),
    // which sets the head down on the ground about 1.5 s (simulated) after it is
    // created; there the ground friction holds the swing against any target the
    // swing loop can press for (a test that watched the swing right after
    // creation passed or failed with how fast the page got there). So the boom
    // target is raised first until the head hangs clear and the arm is at rest,
    // and then the swing target is moved. Every wait is judged on the states'
    // simulated time `t`, never on the wall clock; the wall-clock timeouts are
    // only backstops for a machine that stops publishing.
    await page.check('#setpoint');
    await page.click('#create');
    await page.waitForFunction(() => window.fieldsim.last && window.fieldsim.last.fields.control === 0);
    await page.click('#take');
    await page.waitForFunction(() => /operator/.test(document.getElementById('attached').textContent));
    await page.keyboard.press('Enter');
    await page.waitForFunction(() => document.getElementById('armed').textContent === 'armed');
    const BACKSTOP = { timeout: 120000 };
    const state = () => page.evaluate(() => {
      const l = window.fieldsim.last;
      return { t: l.t, q: l.fields.q.slice(), setpoint: l.fields.setpoint.slice(), tool_force: l.fields.tool_force.slice() };
    });
    // The target has stopped moving: the page's last 10 commands are equal (a
    // released key ramps its axis down at the mapping's rate limit first) and
    // the echoed set-point has not changed for 0.3 s of simulated time. (The
    // echo, not the page's command, is the target: the model clamps it to the
    // joint's set-point limits.)
    const targetSettled = async () => {
      await page.waitForFunction(() => {
        const s = window.__sent.slice(-10).map((m) => m.fields.setpoint || []);
        const l = window.fieldsim.last, e = l.fields.setpoint;
        const w = window.__echo;
        if (!w || e.some((v, i) => v !== w.v[i])) window.__echo = { v: e.slice(), since: l.t };
        if (s.length < 10 || s.some((x) => x.length !== 3 || x.some((v, i) => v !== s[0][i]))) return false;
        return l.t - window.__echo.since > 0.3;
      }, null, BACKSTOP);
      return state();
    };
    // Holds `key` until the echoed target of joint i passes `goal`.
    const pushTarget = async (key, i, goal) => {
      await page.keyboard.down(key);
      await page.waitForFunction((a) => window.fieldsim.last.fields.setpoint[a.i] > a.goal, { i, goal }, BACKSTOP);
      await page.keyboard.up(key);
      return targetSettled();
    };
    // The keys that move the boom and swing targets up (+), from the mapping
    // file: keys = [key giving -1, key giving +1], before any inversion.
    const upKey = (label) => { const a = file.axes.find((x) => x.label === label); return a.keys[a.invert ? 0 : 1]; };
    assert.equal(upKey('swing'), 'a');
    // Boom target up past 0.9 rad (the stick's target stays at its limit):
    // the stick tip ~3.9 m up or more, the hanging head ~1.6 m or more clear
    // of level ground.
    const lifted = await pushTarget(upKey('boom'), 1, 0.9);
    // Clear and at rest: no ground force, every actuated joint slower than
    // 0.01 rad/s (the model's own rest speed, docs/models.md F6) for 0.5 s of
    // simulated time on end. The boom loop (0.34 Hz, critically damped)
    // settles in ~2 s; 30 s is the bound.
    const rest = await page.waitForFunction((a) => {
      const l = window.fieldsim.last, f = l.fields;
      const still = f.tool_force.every((x) => x === 0) && f.qd.slice(0, 3).every((w) => Math.abs(w) < 0.01);
      window.__still = still ? (window.__still ?? l.t) : null;
      if (l.t > a.t + 30) return { timedOut: true, t: l.t, q: f.q, qd: f.qd, tool_force: f.tool_force };
      return still && l.t - window.__still > 0.5 ? { t: l.t } : false;
    }, lifted, BACKSTOP).then((h) => h.jsonValue());
    assert.ok(!rest.timedOut, `the head hangs clear and the arm comes to rest under the raised boom target: ${JSON.stringify(rest)}`);
    // Swing target: at least 0.1 rad to the left of where the swing stands.
    const before = await state();
    const swung = await pushTarget(upKey('swing'), 0, before.q[0] + 0.1);
    const target = swung.setpoint[0], step = target - before.q[0];
    assert.ok(step >= 0.1, `swing target moved ${step} rad`);
    // The swing follows: it covers 80 % of the step within 20 s (simulated)
    // of the target coming to rest. The swing loop is critically damped at
    // 0.15 Hz (Table 6.2: e'' + 2 zeta w e' + w^2 e = 0, w = 0.94 rad/s), which
    // covers 80 % of a step in 3.2 s: 1 - (1 + w t) e^(-w t) = 0.8 at w t = 3.0.
    const followed = await page.waitForFunction((a) => {
      const l = window.fieldsim.last, q0 = l.fields.q[0];
      if (Math.abs(a.target - q0) <= 0.2 * a.step) return { ok: true, t: l.t - a.t, q0 };
      return l.t > a.t + 20 ? { ok: false, t: l.t - a.t, q0 } : false;
    }, { target, step, t: swung.t }, BACKSTOP).then((h) => h.jsonValue());
    assert.ok(followed.ok, `the swing follows its target ${target} rad from ${before.q[0]} rad: ` +
      `at ${followed.t.toFixed(1)} s it stands at ${followed.q0} rad`);
    t.diagnostic(`set-point: head clear and at rest at t = ${rest.t.toFixed(2)} s; swing target ` +
      `${before.q[0].toFixed(4)} -> ${target.toFixed(4)} rad, 80 % covered ${followed.t.toFixed(2)} s after it settled`);

    // The boom target held up against its limit: the model clamps it there
    // (limit_flags bit 1) and so must the page. The key stays down for 25
    // more of the page's command ticks after the first state that shows the
    // clamp (counted in ticks, not time); once released and settled, the
    // page's own target is the echoed limit itself. (It used to wind on past
    // the limit at the stick's rate for as long as the key was held, and the
    // boom did not come back down until the stick had unwound all of that.)
    await page.keyboard.down(upKey('boom'));
    const clampedAt = await page.waitForFunction(
      () => (window.fieldsim.last.fields.limit_flags & 2) !== 0 && window.fieldsim.ticks, null, BACKSTOP)
      .then((h) => h.jsonValue());
    await page.waitForFunction((k) => window.fieldsim.ticks >= k + 25, clampedAt, BACKSTOP);
    await page.keyboard.up(upKey('boom'));
    const limited = await targetSettled();
    const ownBoom = await page.evaluate(() => window.__sent.at(-1).fields.setpoint[1]);
    assert.ok(Math.abs(ownBoom - limited.setpoint[1]) < 1e-9,
      `the page's boom target ${ownBoom} rad went past the limit the model holds it at, ${limited.setpoint[1]} rad`);

    const dir = process.env.ARTIFACTS || '.';
    mkdirSync(dir, { recursive: true });
    await page.screenshot({ path: join(dir, 'station.png') });
    assert.deepEqual(errors, []);
  } finally {
    if (browser) await browser.close();
    rmSync(profile, { recursive: true, force: true });
    proc.stdin.end();
    await new Promise((r) => proc.on('exit', r));
  }
});
