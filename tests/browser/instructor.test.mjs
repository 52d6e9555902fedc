// instructor.test.mjs — the instructor view (clients/web/instructor.html) in
// headless Chromium against a real fieldsimd: an admin starts an exercise
// for station bay-1 (the station page is logged in as bay-1), its live
// score appears in the exercise table, Freeze holds the machine (its step
// stops; the station is told), a fault is injected (the station is told),
// the run is stopped, its report opens (naming the fault) and the recorded
// run replays with seek in the same drawing. Saves screenshots of the
// station, the instructor view and the report into ARTIFACTS (docs/img when
// run by scripts/screenshots.sh). Tokens are made up here.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import { mkdirSync, mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { chromium } from 'playwright-core';

const ADMIN = 'instructor-token-7d2e91c04b5a';
const TRAINEE = 'bay-1-token-3a8f60d2c19e';

function startServer(dir) {
  const cfg = {
    dds: { enabled: false },
    gateway: {
      port: 0, web_root: process.env.WEB_ROOT,
      tokens: [{ token: ADMIN, role: 'admin', name: 'instructor' },
        { token: TRAINEE, role: 'operator', name: 'bay-1' }],
    },
    record: { dir },
  };
  const path = join(dir, 'fieldsimd.json');
  writeFileSync(path, JSON.stringify(cfg));
  const proc = spawn(process.env.FIELDSIMD, ['--config', path, '--no-dds', '--workers', '1'],
    { stdio: ['ignore', 'ignore', 'pipe'] });
  return new Promise((resolve, reject) => {
    let buf = '';
    proc.stderr.on('data', (d) => {
      buf += d;
      const m = buf.match(/gateway http:\/\/127\.0\.0\.1:(\d+)\//);
      if (m) resolve({ proc, port: Number(m[1]) });
    });
    proc.on('exit', (code) => reject(new Error('fieldsimd exited ' + code + '\n' + buf)));
  });
}

async function login(page, url, token) {
  await page.goto(url);
  await page.waitForFunction(() => document.getElementById('conn').textContent === 'login needed');
  await page.fill('#login-token', token);
  await page.keyboard.press('Enter');
  await page.waitForFunction(() => document.getElementById('conn').textContent === 'connected');
}

test('instructor view: live score, freeze, fault, report, replay with seek', async () => {
  const dir = mkdtempSync(join(tmpdir(), 'fs-instructor-'));
  const out = process.env.ARTIFACTS || join(dir, 'artifacts');
  mkdirSync(out, { recursive: true });
  const { proc, port } = await startServer(dir);
  const profile = mkdtempSync(join(tmpdir(), 'fs-chromium-'));
  let browser = null;
  try {
    browser = await chromium.launchPersistentContext(profile, {
      executablePath: '/usr/bin/chromium', headless: true, viewport: { width: 1500, height: 820 },
      args: ['--headless', '--no-sandbox', '--disable-gpu', '--no-first-run',
        '--disable-background-networking', '--disable-component-update', '--disable-sync'],
    });
    const errors = [];
    const station = browser.pages()[0] || await browser.newPage();
    station.on('pageerror', (e) => errors.push(String(e)));
    const base = `http://127.0.0.1:${port}/`;
    await login(station, base, TRAINEE);

    // The instructor's page, in a second tab (its own sessionStorage key is
    // per tab), reached by keyboard only: the token, then the start form.
    const ins = await browser.newPage();
    ins.on('pageerror', (e) => errors.push(String(e)));
    await login(ins, base + 'instructor.html', ADMIN);
    await ins.waitForFunction(() => /instructor/.test(document.getElementById('status').textContent));
    await ins.fill('#start-station', 'bay-1');
    await ins.focus('#start-exercise');
    await ins.keyboard.press('Enter');
    await ins.waitForFunction(() => window.fieldsimInstructor.runs.length === 1);
    const inst = await ins.evaluate(() => window.fieldsimInstructor.runs[0].instance);

    // The live score appears (exercise_score events, once a second).
    await ins.waitForFunction(() => {
      const c = document.querySelector('#runs tbody tr td.score');
      return c && /^-?\d+$/.test(c.textContent);
    }, null, { timeout: 15000 });
    await ins.waitForFunction(() => window.fieldsimInstructor.last !== null);

    // The station drives it: it holds the lease the exercise handed over.
    await station.waitForFunction((i) => window.fieldsim.instances.some((x) => x.id === i), inst);
    await station.click(`#instances li[data-id="${inst}"] button`);
    await station.click('#take');
    await station.waitForFunction(() => /operator/.test(document.getElementById('attached').textContent));
    await station.waitForFunction(() => window.fieldsim.last !== null);

    // Freeze: the row says so, the station is told, the step stands still.
    await ins.click(`#runs tr[data-instance="${inst}"] button[aria-label^="freeze"]`);
    await ins.waitForFunction(() => /frozen/.test(document.querySelector('#runs tbody tr').textContent));
    await station.waitForFunction(() => /frozen by the instructor/.test(document.getElementById('status').textContent));
    const s0 = await ins.evaluate(() => window.fieldsimInstructor.last.step);
    await ins.waitForTimeout(600);
    assert.equal(await ins.evaluate(() => window.fieldsimInstructor.last.step), s0);

    // A fault, chosen from the machine's fault table.
    await ins.selectOption('#fault-kind', 'stuck_spool');
    await ins.selectOption('#fault-target', 'boom');
    await ins.click('#fault-inject');
    await station.waitForFunction(() => /fault injected: stuck_spool \(boom\)/.test(document.getElementById('status').textContent));
    await ins.waitForFunction(() => /stuck_spool/.test(document.getElementById('events').textContent));
    await ins.screenshot({ path: join(out, 'training-instructor.png') });

    await ins.click(`#runs tr[data-instance="${inst}"] button[aria-label^="unfreeze"]`);
    await station.waitForFunction(() => /unfrozen/.test(document.getElementById('status').textContent));
    await ins.waitForFunction((s) => window.fieldsimInstructor.last.step > s + 100, s0);
    await station.screenshot({ path: join(out, 'training-station.png') });

    // Stop, then the report opens and names the fault.
    await ins.click(`#runs tr[data-instance="${inst}"] button[aria-label^="stop"]`);
    await ins.waitForFunction(() => /ended/.test(document.querySelector('#runs tbody tr').textContent));
    await ins.click(`#runs tr[data-instance="${inst}"] button[aria-label^="report"]`);
    await ins.waitForFunction(() => /Faults/.test(document.getElementById('report').srcdoc || ''),
      null, { timeout: 30000 });
    const html = await ins.evaluate(() => document.getElementById('report').srcdoc);
    assert.match(html, /stuck_spool/);
    assert.match(html, /<h2>Breakdown<\/h2>/);
    const rep = await browser.newPage();
    await rep.setContent(html);
    await rep.screenshot({ path: join(out, 'training-instructor-report.png'), fullPage: true });
    await rep.close();

    // Replay the recorded run, drawn like a live one, and seek in it.
    await ins.click(`#runs tr[data-instance="${inst}"] button[aria-label^="replay"]`);
    await ins.waitForFunction((i) => window.fieldsimInstructor.watch && window.fieldsimInstructor.watch !== i
      && window.fieldsimInstructor.last !== null, inst);
    assert.equal(await ins.isVisible('#seek'), true);
    const target = await ins.evaluate(() => Math.floor(Number(document.getElementById('seek').max) * 0.8));
    await ins.evaluate((t) => {
      const s = document.getElementById('seek');
      s.value = String(t);
      s.dispatchEvent(new Event('change'));
    }, target);
    await ins.waitForFunction((t) => window.fieldsimInstructor.last.step >= t, target, { timeout: 15000 });
    assert.deepEqual(errors, []);
  } finally {
    if (browser) await browser.close();
    proc.kill('SIGTERM');
    rmSync(profile, { recursive: true, force: true });
    rmSync(dir, { recursive: true, force: true });
  }
});
