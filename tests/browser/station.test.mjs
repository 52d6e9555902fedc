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
  const proc = spawn(process.env.HOST_BIN, ['--config', cfg, '--timeout', '170'], { stdio: ['pipe', 'pipe', 'inherit'] });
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

test('station: arming, blur, reconnect, gamepads and the mapping table', async () => {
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
    // state echoes in `setpoint`, and the crane follows them.
    await page.check('#setpoint');
    await page.click('#create');
    await page.waitForFunction(() => window.fieldsim.last && window.fieldsim.last.fields.control === 0);
    await page.click('#take');
    await page.waitForFunction(() => /operator/.test(document.getElementById('attached').textContent));
    await page.keyboard.press('Enter');
    await page.waitForFunction(() => document.getElementById('armed').textContent === 'armed');
    const sp0 = await page.evaluate(() => window.fieldsim.last.fields.setpoint.slice());
    await page.keyboard.down('a'); // swing left: the swing target grows
    await page.waitForFunction((s0) => window.fieldsim.last.fields.setpoint[0] > s0[0] + 0.05, sp0,
      { timeout: 15000 });
    await page.keyboard.up('a');
    const qs = await page.evaluate(() => window.fieldsim.last.fields.q[0]);
    await page.waitForFunction((x) => window.fieldsim.last.fields.q[0] > x + 0.02, qs, { timeout: 15000 });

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
