// container_station.mjs — the station of a running container, as an operator
// uses it: headless Chromium (Debian's, through playwright-core) opens the
// gateway's https page (a self-signed certificate), logs in with the token
// in the login field, creates a forwarder, takes control, arms with centred
// sticks and moves it from the keyboard until its joint state changes.
//   URL=https://127.0.0.1:PORT/ TOKEN=... node container_station.mjs
import { chromium } from 'playwright-core';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';

const profile = mkdtempSync(join(tmpdir(), 'fs-ct-chromium-'));
let browser = null;
try {
  browser = await chromium.launchPersistentContext(profile, {
    executablePath: '/usr/bin/chromium', headless: true, ignoreHTTPSErrors: true,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
  const page = browser.pages()[0] || await browser.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  await page.goto(process.env.URL);
  await page.waitForFunction(() => document.getElementById('conn').textContent === 'login needed');
  await page.fill('#login-token', process.env.TOKEN);
  await page.click('#login button[type=submit]');
  await page.waitForFunction(() => document.getElementById('conn').textContent === 'connected');
  const role = await page.textContent('#role');
  await page.selectOption('#model', 'forwarder');
  await page.click('#create');
  await page.waitForFunction(() => /#\d+/.test(document.getElementById('attached').textContent));
  await page.waitForFunction(() => window.fieldsim.last !== null, null, { timeout: 20000 });
  await page.click('#take');
  await page.waitForFunction(() => /operator|admin/.test(document.getElementById('attached').textContent));
  await page.focus('#sticks');
  await page.keyboard.press('Enter');
  await page.waitForFunction(() => document.getElementById('armed').textContent === 'armed');
  const q0 = await page.evaluate(() => window.fieldsim.last.fields.q.slice(0, 3));
  await page.keyboard.down('a');
  await page.waitForFunction((f0) => {
    const f = window.fieldsim.last.fields;
    return Math.abs(f.q[0] - f0[0]) > 0.01 || Math.abs(f.q[1] - f0[1]) > 0.01 || Math.abs(f.q[2] - f0[2]) > 0.01;
  }, q0, { timeout: 20000 });
  await page.keyboard.up('a');
  if (errors.length) throw new Error('page errors: ' + errors.join('; '));
  console.log(`station: logged in (${role.trim()}), created, took control, armed and moved a forwarder`);
} finally {
  if (browser) await browser.close();
  rmSync(profile, { recursive: true, force: true });
}
