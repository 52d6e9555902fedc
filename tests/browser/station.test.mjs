// station.test.mjs — the web station in headless Chromium (Debian's package,
// driven by playwright-core): load the page, create an instance, take
// control, move the on-screen stick with the mouse, and see the machine's
// state change in the page. Saves a screenshot as a test artifact.
//
//   HOST_BIN=.../gw_test_host WEB_ROOT=.../clients/web ARTIFACTS=.../dir node --test
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import { mkdtempSync, rmSync, mkdirSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { chromium } from 'playwright-core';

function startHost() {
  const cfg = JSON.stringify({ port: 0, web_root: process.env.WEB_ROOT });
  const proc = spawn(process.env.HOST_BIN, ['--config', cfg, '--timeout', '120'], { stdio: ['pipe', 'pipe', 'inherit'] });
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

test('station: create, take control, stick moves the machine', async () => {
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
    // A stand-in USB gamepad: the Gamepad API reads whatever this returns.
    await page.addInitScript(() => {
      window.__pad = null;
      navigator.getGamepads = () => [window.__pad];
    });
    await page.goto(`http://127.0.0.1:${port}/`);
    await page.waitForFunction(() => document.getElementById('conn').textContent === 'connected');
    assert.match(await page.textContent('#role'), /admin/);

    const models = await page.$$eval('#model option', (os) => os.map((o) => o.value));
    const model = models.includes('forwarder') ? 'forwarder' : 'testcart';
    await page.selectOption('#model', model);
    await page.click('#create');
    await page.waitForFunction(() => /#\d+/.test(document.getElementById('attached').textContent));
    await page.waitForFunction(() => window.fieldsim.last !== null);
    // The new instance shows up in the list from the live directory.
    await page.waitForSelector('#instances li.sel');

    await page.click('#take');
    await page.waitForFunction(() => /operator/.test(document.getElementById('attached').textContent));
    const before = await page.evaluate(() => JSON.parse(JSON.stringify(window.fieldsim.last.fields)));
    const readoutBefore = await page.textContent('#readout');

    // Push the left stick up and to the right with the mouse, and hold it.
    const box = await page.locator('#stick-left').boundingBox();
    const cx = box.x + box.width / 2, cy = box.y + box.height / 2;
    await page.mouse.move(cx, cy);
    await page.mouse.down();
    await page.mouse.move(cx + box.width * 0.45, cy - box.height * 0.45, { steps: 5 });
    const moved = (f0) => {
      const f = window.fieldsim.last.fields;
      if (f.q) return Math.abs(f.q[0] - f0.q[0]) > 0.01 || Math.abs(f.q[1] - f0.q[1]) > 0.01;
      return f.x - f0.x > 0.05;
    };
    await page.waitForFunction(moved, before, { timeout: 15000 });
    // The command-to-state latency is measured and shown.
    await page.waitForFunction(() => /ms/.test(document.getElementById('latency').textContent));
    // Drop the connection under the page's feet: it reconnects by itself,
    // resumes its session (lease and subscription come back) and the stick
    // keeps driving the machine.
    const seqBefore = await page.evaluate(() => window.fieldsim.last.seq);
    await page.evaluate(() => window.fieldsimConn.ws.close());
    await page.waitForFunction(() => document.getElementById('conn').textContent === 'resumed');
    await page.waitForFunction((s0) => window.fieldsim.last.seq > s0 + 5, seqBefore);
    assert.match(await page.textContent('#attached'), /operator/);
    const readoutAfter = await page.textContent('#readout');
    assert.notEqual(readoutAfter, readoutBefore, 'the page shows the new state');
    await page.mouse.up();

    // The same through the keyboard and through a gamepad.
    const moves = async (what, act, undo) => {
      const f0 = await page.evaluate(() => JSON.parse(JSON.stringify(window.fieldsim.last.fields)));
      await act();
      await page.waitForFunction((w) => document.getElementById('input-source').textContent.includes(w), what);
      await page.waitForFunction(moved, f0, { timeout: 15000 });
      await undo();
    };
    await moves('keyboard', () => page.keyboard.down('w'), () => page.keyboard.up('w'));
    await moves('gamepad',
      () => page.evaluate(() => { window.__pad = { id: 'test pad', axes: [0.9, -0.9, 0, 0], buttons: [] }; }),
      () => page.evaluate(() => { window.__pad = null; }));
    // Set-point mode (forwarder): the sticks move the joint targets, which the
    // state echoes in `setpoint`, and the crane follows them.
    if (model === 'forwarder') {
      await page.check('#setpoint');
      await page.click('#create');
      await page.waitForFunction(() => window.fieldsim.last && window.fieldsim.last.fields.control === 0);
      await page.click('#take');
      await page.waitForFunction(() => /operator/.test(document.getElementById('attached').textContent));
      const sp0 = await page.evaluate(() => window.fieldsim.last.fields.setpoint.slice());
      await page.keyboard.down('d'); // swing target up
      await page.waitForFunction((s0) => window.fieldsim.last.fields.setpoint[0] > s0[0] + 0.05, sp0,
        { timeout: 15000 });
      await page.keyboard.up('d');
      const q0 = await page.evaluate(() => window.fieldsim.last.fields.q[0]);
      await page.waitForFunction((q) => window.fieldsim.last.fields.q[0] > q + 0.02, q0, { timeout: 15000 });
    }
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
