// main.js — the station: instance list, create, attach as observer or take
// control, send the sticks at 50 Hz, draw the machine and plots from states,
// show the measured command-to-state latency and the connection state.
//
// Arming (docs/rigs.md): the station never commands a machine it has not
// been armed for. After take-control, after a reconnect and after a gamepad
// connects it is disarmed; it arms when every stick is centred AND the
// operator presses Enter, the Arm button or the pad's start button. Losing
// focus or visibility, a gamepad leaving, or a pad without the standard
// mapping send one neutral command and disarm, and the status line (an
// aria-live region) says why.
import { Connection } from './conn.js';
import { armButton, armKey, Input } from './input.js';
import { loadMapping, Mapper, renderMapping } from './mapping.js';
import { drawMachine, PLOTS } from './draw.js';
import { SetpointTarget } from './setpoint.js';
import { Strip } from './plot.js';

const $ = (id) => document.getElementById(id);
const params = new URLSearchParams(location.search);
const scheme = location.protocol === 'https:' ? 'wss' : 'ws';
const conn = new Connection(`${scheme}://${location.host}/`, params.get('token') || '');
const plots = [new Strip($('plot1')), new Strip($('plot2'))];
// Set-point mode (forwarder): full stick moves a joint target this fast.
const SETPOINT_RATE = 0.4; // rad/s, DEFAULT [P]

const st = {
  instances: [], selected: null, model: null, controlling: false,
  seq: 0, sent: new Map(), latencies: [], last: null, setpoint: new SetpointTarget(SETPOINT_RATE),
  units: {}, counts: {}, mapping: null, mapper: null,
  armed: false, armPrev: false, status: '',
};
window.fieldsim = st; // for the browser test and for curious operators
window.fieldsimConn = conn;

function log(msg) { $('log').textContent = msg; }

// The aria-live status line: connection, arming and hold messages.
function say(msg) {
  st.status = msg;
  $('status').textContent = msg;
}

function showArmed() {
  const b = $('armed');
  b.textContent = st.armed ? 'armed' : 'disarmed';
  b.className = 'badge ' + (st.armed ? 'on' : 'off');
  $('arm').disabled = !st.controlling || st.armed;
}

// Stop commanding: one neutral command if we were driving, then nothing
// until the operator arms again.
function disarm(why) {
  const was = st.armed;
  st.armed = false;
  input.release();
  if (st.mapper) {
    const out = st.mapper.neutral();
    if (was && st.controlling) sendCommand(out, 0);
  }
  showArmed();
  if (st.controlling) say(`${why} — disarmed: centre the sticks and press ${armKey(st.mapping)}, Arm or the pad's ${armButton(st.mapping)} to drive`);
  else say(why);
}

function tryArm(all) {
  if (!st.controlling || !st.mapper) return;
  if (!all.every((raw) => st.mapper.centred(raw))) {
    say('centre the sticks (and release the keys) before arming');
    return;
  }
  st.mapper.neutral(); // buttons held now are not presses
  st.armed = true;
  showArmed();
  say(`armed: driving #${st.selected} ${st.model}`);
}

const input = new Input($('stick-left'), $('stick-right'), (kind, pad) => {
  if (kind === 'connected') disarm(`gamepad connected: ${pad.id}`);
  else if (kind === 'nonstandard') disarm(`gamepad "${pad.id}" has no standard mapping: not used`);
  else disarm(`gamepad disconnected: ${pad.id}`);
});

addEventListener('blur', () => disarm('the page lost focus'));
document.addEventListener('visibilitychange', () => { if (document.hidden) disarm('the page is hidden'); });

conn.on('status', (s) => {
  $('conn').textContent = s;
  $('conn').className = 'badge ' + (s === 'connected' || s === 'resumed' ? 'on' : 'off');
  if (s === 'disconnected') disarm('link lost: the server holds the machine');
  else if (s === 'connected' || s === 'resumed') disarm(`link ${s}`);
  else say(s);
});

conn.on('hello', async (h) => {
  $('role').textContent = h.role + (h.local_mode ? ' (local mode)' : '');
  const models = (await conn.request('list_models')).models;
  // Units of every state field and element counts of every command field,
  // from the model's own tables.
  for (const m of models) {
    st.units[m.name] = Object.fromEntries(m.state_fields.map((f) => [f.name, f.unit]));
    st.counts[m.name] = Object.fromEntries(m.command_fields.map((f) => [f.name, f.count]));
  }
  const sel = $('model');
  if (!sel.options.length) {
    for (const m of models) sel.add(new Option(m.name, m.name));
  }
  await conn.request('watch', { on: true });
  if (h.resumed && h.leases.includes(st.selected)) st.controlling = true;
  else if (!h.resumed && st.selected) await attach(st.selected, st.controlling);
  showArmed();
  refreshButtons();
});

conn.on('directory', (d) => {
  st.instances = d.instances;
  const mine = d.instances.find((i) => i.id === st.selected);
  if (mine && mine.hold_reason && mine.hold_reason !== st.holdShown) say(`#${mine.id} held: ${mine.hold_reason}`);
  st.holdShown = mine ? mine.hold_reason : null;
  renderList();
});

conn.on('event', (e) => {
  // An instructor froze, unfroze or put a fault on the machine: say so.
  if (e.instance === st.selected && (e.event === 'frozen' || e.event === 'unfrozen')) {
    say(e.event === 'frozen' ? `frozen by the instructor (${e.by}): the machine holds still`
      : `unfrozen by the instructor (${e.by})`);
  }
  if (e.instance === st.selected && e.event === 'fault') {
    say(`instructor: fault ${e.action === 'clear' ? 'cleared' : 'injected'}: ${e.fault} (${e.target})`);
  }
  if (e.event === 'instance_gone' && e.instance === st.selected) {
    st.selected = null; st.controlling = false; $('attached').textContent = 'none';
    disarm('the instance is gone');
    refreshButtons();
  }
});

conn.on('state', (s) => {
  if (s.instance !== st.selected) return;
  st.last = s;
  if (setpointMode()) st.setpoint.echoed(s.seq, s.fields.setpoint, s.fields.limit_flags || 0);
  const t0 = st.sent.get(s.seq);
  if (t0 !== undefined) {
    st.latencies.push(performance.now() - t0);
    if (st.latencies.length > 50) st.latencies.shift();
    for (const k of st.sent.keys()) if (k <= s.seq) st.sent.delete(k);
    const sorted = [...st.latencies].sort((a, b) => a - b);
    $('latency').textContent = `${sorted[sorted.length >> 1].toFixed(1)} ms (p50 of ${sorted.length})`;
  }
  $('step').textContent = s.step;
  $('simtime').textContent = s.t.toFixed(2);
  $('seq').textContent = s.seq;
  const [p1, p2] = PLOTS[st.model] || PLOTS.default;
  for (const [plot, [, field, scale]] of [[plots[0], p1], [plots[1], p2]]) {
    const v = s.fields[field];
    if (v !== undefined) plot.push((Array.isArray(v) ? v : [v]).map((x) => x * scale));
  }
});

function renderList() {
  const ul = $('instances');
  ul.replaceChildren();
  for (const i of st.instances) {
    const li = document.createElement('li');
    const b = document.createElement('button');
    const where = i.server && i.server !== 'local' ? ` @${i.server}` : '';
    const held = i.hold_reason ? ` · held (${i.hold_reason})` : '';
    b.textContent = `#${i.id} ${i.model}${where} · ${i.status}${i.leased ? ' · leased' : ''}${held}`;
    b.setAttribute('aria-pressed', String(i.id === (st.pick || st.selected)));
    li.dataset.id = i.id;
    if (i.id === st.selected) li.className = 'sel';
    b.onclick = () => {
      st.pick = i.id;
      for (const x of ul.children) {
        x.className = x === li ? 'sel' : '';
        x.firstChild.setAttribute('aria-pressed', String(x === li));
      }
      refreshButtons();
    };
    li.appendChild(b);
    ul.appendChild(li);
  }
}

function refreshButtons() {
  const pick = st.pick || st.selected;
  $('observe').disabled = !pick;
  $('take').disabled = !pick;
  $('release').disabled = !st.controlling;
  for (const b of ['pause', 'resume', 'reset']) $(b).disabled = !st.selected;
  showArmed();
}

// A forwarder created with control "setpoint" reports control = 0.
function setpointMode() {
  return st.model === 'forwarder' && st.last && st.last.fields.control === 0;
}
let shownSetpoint = null;

async function attach(id, control) {
  if (st.selected && st.selected !== id) {
    if (st.controlling) await conn.request('release_control', { instance: st.selected }).catch(() => {});
    await conn.request('unsubscribe', { instance: st.selected }).catch(() => {});
  }
  st.controlling = false;
  disarm(`attaching #${id}`);
  const info = st.instances.find((i) => i.id === id);
  const sub = await conn.request('subscribe', { instance: id, rate_hz: 50 });
  st.selected = id;
  st.model = sub.model || (info && info.model);
  st.setpoint.forget();
  st.mapping = await loadMapping(st.model);
  st.mapper = new Mapper(st.mapping);
  input.mapping = st.mapping;
  plots.forEach((p) => { p.series = []; });
  const [p1, p2] = PLOTS[st.model] || PLOTS.default;
  $('plot1-title').textContent = p1[0];
  $('plot2-title').textContent = p2[0];
  shownSetpoint = null;
  renderMapping($('mapping'), st.mapping, setpointMode(), SETPOINT_RATE);
  if (control) {
    await conn.request('take_control', { instance: id });
    st.controlling = true;
    disarm(`control of #${id} taken`);
    $('sticks').focus(); // Enter arms from here; keys drive from here
  }
  $('attached').textContent = `#${id} ${st.model} as ${st.controlling ? 'operator' : 'observer'}`;
  renderList();
  refreshButtons();
}

const guard = (fn) => async () => { try { await fn(); log(''); } catch (e) { log(`${e.code || 'error'}: ${e.message}`); } };

$('create').onclick = guard(async () => {
  const model = $('model').value;
  const p = model === 'forwarder' ? { control: $('setpoint').checked ? 'setpoint' : 'joystick' } : {};
  const r = await conn.request('create', { model, params: p });
  st.pick = r.instance;
  await attach(r.instance, false);
});
$('observe').onclick = guard(() => attach(st.pick || st.selected, false));
$('take').onclick = guard(() => attach(st.pick || st.selected, true));
$('release').onclick = guard(async () => {
  disarm('control released');
  await conn.request('release_control', { instance: st.selected });
  st.controlling = false;
  $('attached').textContent = `#${st.selected} ${st.model} as observer`;
  refreshButtons();
});
$('arm').onclick = () => { tryArm(input.read().all); $('sticks').focus(); };
for (const op of ['pause', 'resume', 'reset']) $(op).onclick = guard(() => conn.request(op, { instance: st.selected }));

// The command fields of one tick from the mapper's output.
function commandFields(out, dt) {
  const f = st.last ? st.last.fields : {};
  if (setpointMode()) {
    // Set-point mode: the sticks move the joint targets from where they are
    // (setpoint.js keeps them within the limits the model's echo shows).
    const values = [0, 0, 0];
    st.mapper.axes.forEach((a, i) => {
      if (a.field === 'axis' && a.index < 3) values[a.index] += out.values[i];
    });
    return { setpoint: st.setpoint.advance(f.setpoint || f.q || [0, 0, 0], values, dt) };
  }
  return st.mapper.fields(out, st.counts[st.model] || {});
}

function sendCommand(out, dt) {
  if (!st.controlling || !conn.ready) return;
  const cmd = { instance: st.selected, seq: ++st.seq, fields: commandFields(out, dt) };
  if (cmd.fields.setpoint) st.setpoint.sentWith(cmd.seq, cmd.fields.setpoint);
  if (out.events.length) cmd.events = out.events;
  st.sent.set(cmd.seq, performance.now());
  if (st.sent.size > 200) st.sent.delete(st.sent.keys().next().value);
  conn.send('command', cmd);
}

// The command loop: 50 Hz while holding the lease AND armed.
let lastTick = performance.now();
setInterval(() => {
  const now = performance.now(), dt = (now - lastTick) / 1000;
  lastTick = now;
  st.ticks = (st.ticks || 0) + 1; // the test counts ticks, never milliseconds
  const inp = input.read();
  $('input-source').textContent = 'input: ' + input.source;
  const armPress = !!inp.pressed.arm && !st.armPrev;
  st.armPrev = !!inp.pressed.arm;
  if (!st.controlling || !st.mapper) return;
  if (!st.armed) {
    if (armPress) tryArm(inp.all);
    return;
  }
  sendCommand(st.mapper.step(inp.raw, inp.pressed, dt), dt);
}, 20);

function frame() {
  input.drawSticks();
  if (st.last) {
    drawMachine($('machine'), st.model, st.last.fields);
    const [p1, p2] = PLOTS[st.model] || PLOTS.default;
    plots[0].draw(p1[3], p1[4]);
    plots[1].draw(p2[3], p2[4]);
    if (st.mapping && setpointMode() !== shownSetpoint) { // the mode is known from the first state
      shownSetpoint = setpointMode();
      renderMapping($('mapping'), st.mapping, shownSetpoint, SETPOINT_RATE);
    }
    const f = st.last.fields;
    const units = st.units[st.model] || {};
    // "name [unit]: values"; unit overrides the model's (after scaling).
    const show = (k, scale = 1, d = 3, unit = null) => {
      if (f[k] === undefined) return '';
      const u = unit || (units[k] || '').replace(/^(.+)(\|\1)+$/, '$1').replace(/\|/g, ', ');
      return `${k} [${u}]\n  ${[].concat(f[k]).map((x) => (x * scale).toFixed(d)).join('  ')}\n`;
    };
    $('readout').textContent = st.model === 'forwarder'
      ? show('q', 180 / Math.PI, 1, '°] [swing boom stick pin head') + show('tip', 1, 2, 'm] [x y z') +
        show('tip_speed', 1, 2) +
        (shownSetpoint ? show('setpoint', 180 / Math.PI, 1, '°] [swing boom stick')
          : f.control === 2 ? show('spool', 1, 2, '1] [swing boom stick') : '')
      : st.model === 'shovel'
        ? show('q', 1, 2, 'rad rad m] [swing saddle crowd') + show('bucket', 1, 2, 'm] [x y z') +
          show('payload', 1e-3, 2, 't')
        : show('x') + show('v');
  }
  requestAnimationFrame(frame);
}
requestAnimationFrame(frame);
