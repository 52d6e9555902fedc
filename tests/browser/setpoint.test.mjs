// setpoint.test.mjs — the station's set-point targets (clients/web/js/
// setpoint.js) against a model written here: a joint whose set-point is
// clamped to [LO, HI] and echoed with its limit flag a few ticks later (the
// command-to-state trip), as the forwarder does (fs_fw_clamp_setpoint). Held
// against a limit, the station's own target must stay within one trip's worth
// of the limit and come back off it as soon as the stick is reversed; a stuck
// joint's echo (no limit flag) must bound nothing.
//
//   WEB_ROOT=.../clients/web node --test setpoint.test.mjs
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';

// clients/web has no package.json saying "module", so the file is loaded as
// the ES module source it is.
const src = readFileSync(join(process.env.WEB_ROOT, 'js', 'setpoint.js'), 'utf8');
const { SetpointTarget } = await import('data:text/javascript,' + encodeURIComponent(src));

const RATE = 0.4, DT = 0.02, LO = [-1.0, -0.2, 0.1], HI = [1.0, 0.6, 1.3];
const TRIP = 3; // ticks from a command to the state that echoes it

// The model: takes the command of seq n, clamps it, echoes it TRIP ticks on.
function makeModel(stuck = null) {
  const inbox = [];
  let shown = null;
  return {
    command(seq, sp) { inbox.push({ due: seq + TRIP, seq, sp }); },
    tick(now) {
      while (inbox.length && inbox[0].due <= now) {
        const { seq, sp } = inbox.shift();
        let flags = 0;
        const e = sp.map((x, i) => {
          if (stuck && stuck[i] !== undefined) return stuck[i];
          if (x < LO[i]) { flags |= 1 << i; return LO[i]; }
          if (x > HI[i]) { flags |= 1 << i; return HI[i]; }
          return x;
        });
        shown = { seq, e, flags };
      }
      return shown;
    },
  };
}

// Drives `ticks` ticks of stick values from `start`; returns the targets sent.
function drive(target, model, start, values, ticks, seq0 = 0) {
  const sent = [];
  for (let k = 1; k <= ticks; k++) {
    const seq = seq0 + k;
    const sp = target.advance(start, values, DT);
    target.sentWith(seq, sp);
    model.command(seq, sp);
    sent.push(sp);
    const s = model.tick(seq);
    if (s) target.echoed(s.seq, s.e, s.flags);
  }
  return sent;
}

test('a stick held against a limit does not wind the target past it', () => {
  const t = new SetpointTarget(RATE), m = makeModel();
  const start = [0.9, 0.5, 0.5];
  // 5 s of full stick: swing up into HI (reached after 0.25 s), boom down
  // into LO (after 1.75 s), stick still.
  const sent = drive(t, m, start, [1, -1, 0], 250);
  // Before it reaches a limit the target moves at exactly RATE.
  assert.ok(Math.abs(sent[4][0] - (0.9 + 5 * RATE * DT)) < 1e-12);
  assert.ok(Math.abs(sent[4][1] - (0.5 - 5 * RATE * DT)) < 1e-12);
  // Past the limit by at most one trip plus a tick of stick, never more.
  const slack = (TRIP + 1) * RATE * DT + 1e-12;
  for (const sp of sent) {
    assert.ok(sp[0] <= HI[0] + slack, `swing target ${sp[0]} wound past ${HI[0]}`);
    assert.ok(sp[1] >= LO[1] - slack, `boom target ${sp[1]} wound past ${LO[1]}`);
    assert.equal(sp[2], 0.5);
  }
  // Reversed, the echo leaves the limit within a trip and a tick (it did
  // not have 5 s of wind-up to unwind first).
  const back = drive(t, m, start, [-1, 1, 0], 2 * TRIP + 2, 250);
  const s = m.tick(250 + 2 * TRIP + 2);
  assert.ok(s.e[0] < HI[0] && s.e[1] > LO[1], `echo still at the limits: ${JSON.stringify(s)}`);
  assert.ok(back.at(-1)[0] < HI[0]);
});

test('an echo without a limit flag bounds nothing (a stuck joint)', () => {
  const t = new SetpointTarget(RATE), m = makeModel({ 2: 0.5 });
  const sent = drive(t, m, [0, 0, 0.5], [0, 0, 1], 50);
  // The model holds joint 2 at 0.5 and says no limit: the target goes on.
  assert.ok(Math.abs(sent.at(-1)[2] - (0.5 + 50 * RATE * DT)) < 1e-12);
});

test('forget: a new attach starts from the machine again', () => {
  const t = new SetpointTarget(RATE), m = makeModel();
  drive(t, m, [0, 0, 0.5], [1, 0, 0], 10);
  t.forget();
  assert.deepEqual(t.advance([0.3, 0.2, 0.4, 9], [0, 0, 0], DT), [0.3, 0.2, 0.4]);
});
