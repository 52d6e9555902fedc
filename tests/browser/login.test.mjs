// login.test.mjs — the station's login field in headless Chromium: with
// tokens configured the page asks for one, keeps it in the tab's
// sessionStorage only (not in the address bar or the history), forgets a
// refused one, survives a reload, ignores and removes a ?token= in the URL,
// and logs out. Expectations are the rules of docs/protocol.md ("The
// station"); the tokens are made up here.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { chromium } from 'playwright-core';

const OPERATOR = 'station-token-5f1c9e27b04a';
const OBSERVER = 'wall-token-0c3d8a61f7e2';

function startHost() {
  const cfg = JSON.stringify({
    port: 0, web_root: process.env.WEB_ROOT,
    tokens: [{ token: OPERATOR, role: 'operator', name: 'station-1' },
      { token: OBSERVER, role: 'observer', name: 'wall' }],
  });
  const proc = spawn(process.env.HOST_BIN, ['--config', cfg, '--timeout', '120'],
    { stdio: ['pipe', 'pipe', 'inherit'] });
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

const status = (page) => page.textContent('#conn');
const stored = (page) => page.evaluate(() => sessionStorage.getItem('fieldsim.token'));

test('station: login field, sessionStorage, no token in the URL', async () => {
  const { proc, port } = await startHost();
  const profile = mkdtempSync(join(tmpdir(), 'fs-chromium-'));
  let browser = null;
  try {
    browser = await chromium.launchPersistentContext(profile, {
      executablePath: '/usr/bin/chromium', headless: true,
      args: ['--headless', '--no-sandbox', '--disable-gpu', '--no-first-run',
        '--disable-background-networking', '--disable-component-update', '--disable-sync'],
    });
    const page = browser.pages()[0] || await browser.newPage();
    const errors = [];
    page.on('pageerror', (e) => errors.push(String(e)));
    const base = `http://127.0.0.1:${port}/`;

    // No token yet: the login field, nothing stored.
    await page.goto(base);
    await page.waitForFunction(() => document.getElementById('conn').textContent === 'login needed');
    assert.equal(await page.isVisible('#login'), true);
    assert.equal(await stored(page), null);

    // A wrong token: refused, forgotten, the field again.
    await page.fill('#login-token', 'not-a-token-000000');
    await page.click('#login button[type=submit]');
    await page.waitForFunction(() => document.getElementById('login-note').textContent === 'token refused');
    assert.equal(await page.isVisible('#login'), true);
    assert.equal(await stored(page), null);

    // The right one: connected as its role; kept in sessionStorage only.
    await page.fill('#login-token', OPERATOR);
    await page.click('#login button[type=submit]');
    await page.waitForFunction(() => document.getElementById('conn').textContent === 'connected');
    assert.match(await page.textContent('#role'), /operator/);
    assert.equal(await page.isVisible('#login'), false);
    assert.equal(await page.inputValue('#login-token'), '');
    assert.equal(await stored(page), OPERATOR);
    assert.ok(!page.url().includes(OPERATOR));
    assert.equal(await page.evaluate(() => localStorage.length), 0);

    // A reload in the same tab keeps it.
    await page.reload();
    await page.waitForFunction(() => document.getElementById('conn').textContent === 'connected');
    assert.match(await page.textContent('#role'), /operator/);

    // A token in the URL is taken out of the address bar and not used.
    await page.goto(`${base}?token=${OBSERVER}`);
    await page.waitForFunction(() => document.getElementById('conn').textContent === 'connected');
    assert.ok(!page.url().includes(OBSERVER), page.url());
    assert.match(await page.textContent('#role'), /operator/); // the stored one, not the URL's

    // Log out: forgotten, the field again.
    await page.click('#logout');
    await page.waitForFunction(() => document.getElementById('conn').textContent === 'login needed');
    assert.equal(await stored(page), null);
    assert.equal(await page.isVisible('#login'), true);

    // A new tab starts without it (sessionStorage is per tab).
    await page.fill('#login-token', OBSERVER);
    await page.click('#login button[type=submit]');
    await page.waitForFunction(() => document.getElementById('conn').textContent === 'connected');
    const tab2 = await browser.newPage();
    await tab2.goto(base);
    await tab2.waitForFunction(() => document.getElementById('conn').textContent === 'login needed');
    assert.equal(await stored(tab2), null);
    assert.deepEqual(errors, []);
  } finally {
    if (browser) await browser.close();
    proc.stdin.end();
    await new Promise((r) => proc.on('exit', r));
    rmSync(profile, { recursive: true, force: true });
  }
});
