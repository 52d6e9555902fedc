// main.js — the station: instance list, create, attach as observer or take
// control, send the sticks at 50 Hz, draw the machine and plots from states,
// show the measured command-to-state latency and the connection state.
import { Connection } from './conn.js';
import { Input } from './input.js';
import { mappingFor, renderMapping } from './mapping.js';
import { drawMachine, PLOTS } from './draw.js';
import { Strip } from './plot.js';

const $ = (id) => document.getElementById(id);
const params = new URLSearchParams(location.search);
const scheme = location.protocol === 'https:' ? 'wss' : 'ws';
const conn = new Connection(`${scheme}://${location.host}/`, params.get('token') || '');
const input = new Input($('stick-left'), $('stick-right'));
const plots = [new Strip($('plot1')), new Strip($('plot2'))];

const st = {
  instances: [], selected: null, model: null, controlling: false,
  seq: 0, sent: new Map(), latencies: [], last: null, setpoint: null,
  events: { trip: 0, reset: 0 }, prevButtons: {}, units: {},
};
window.fieldsim = st; // for the browser test and for curious operators
window.fieldsimConn = conn;

function log(msg) { $('log').textContent = msg; }

conn.on('status', (s) => {
  $('conn').textContent = s;
  $('conn').className = 'badge ' + (s === 'connected' || s === 'resumed' ? 'on' : 'off');
});

conn.on('hello', async (h) => {
  $('role').textContent = h.role + (h.local_mode ? ' (local mode)' : '');
  const models = (await conn.request('list_models')).models;
  // Units of every state field, from the model's own table (readout).
  for (const m of models) st.units[m.name] = Object.fromEntries(m.state_fields.map((f) => [f.name, f.unit]));
  const sel = $('model');
  if (!sel.options.length) {
    for (const m of models) sel.add(new Option(m.name, m.name));
  }
  await conn.request('watch', { on: true });
  if (h.resumed && h.leases.includes(st.selected)) st.controlling = true;
  else if (!h.resumed && st.selected) await attach(st.selected, st.controlling);
  refreshButtons();
});

conn.on('directory', (d) => { st.instances = d.instances; renderList(); });

conn.on('event', (e) => {
  if (e.event === 'instance_gone' && e.instance === st.selected) {
    st.selected = null; st.controlling = false; $('attached').textContent = 'none'; refreshButtons();
  }
});

conn.on('state', (s) => {
  if (s.instance !== st.selected) return;
  st.last = s;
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
  ul.innerHTML = '';
  for (const i of st.instances) {
    const li = document.createElement('li');
    const where = i.server && i.server !== 'local' ? ` @${i.server}` : '';
    li.textContent = `#${i.id} ${i.model}${where} · ${i.status}${i.leased ? ' · leased' : ''}`;
    li.dataset.id = i.id;
    if (i.id === st.selected) li.className = 'sel';
    li.onclick = () => { st.pick = i.id; for (const x of ul.children) x.className = x === li ? 'sel' : ''; refreshButtons(); };
    ul.appendChild(li);
  }
}

function refreshButtons() {
  const pick = st.pick || st.selected;
  $('observe').disabled = !pick;
  $('take').disabled = !pick;
  $('release').disabled = !st.controlling;
  for (const b of ['pause', 'resume', 'reset']) $(b).disabled = !st.selected;
}

async function attach(id, control) {
  if (st.selected && st.selected !== id) {
    if (st.controlling) await conn.request('release_control', { instance: st.selected }).catch(() => {});
    await conn.request('unsubscribe', { instance: st.selected }).catch(() => {});
  }
  const info = st.instances.find((i) => i.id === id);
  const sub = await conn.request('subscribe', { instance: id, rate: 50 });
  st.selected = id;
  st.model = sub.model || (info && info.model);
  st.controlling = false;
  st.setpoint = null;
  plots.forEach((p) => { p.series = []; });
  const [p1, p2] = PLOTS[st.model] || PLOTS.default;
  $('plot1-title').textContent = p1[0];
  $('plot2-title').textContent = p2[0];
  renderMapping($('mapping'), st.model, setpointMode());
  if (control) {
    await conn.request('take_control', { instance: id });
    st.controlling = true;
  }
  $('attached').textContent = `#${id} ${st.model} as ${st.controlling ? 'operator' : 'observer'}`;
  renderList();
  refreshButtons();
}

const guard = (fn) => async () => { try { await fn(); log(''); } catch (e) { log(`${e.code || 'error'}: ${e.message}`); } };

$('create').onclick = guard(async () => {
  const model = $('model').value;
  const params = model === 'forwarder' ? { control: $('setpoint').checked ? 'setpoint' : 'joystick' } : {};
  const r = await conn.request('create', { model, params });
  st.pick = r.instance;
  await attach(r.instance, false);
});
$('observe').onclick = guard(() => attach(st.pick || st.selected, false));
$('take').onclick = guard(() => attach(st.pick || st.selected, true));
$('release').onclick = guard(async () => {
  await conn.request('release_control', { instance: st.selected });
  st.controlling = false;
  $('attached').textContent = `#${st.selected} ${st.model} as observer`;
  refreshButtons();
});
for (const op of ['pause', 'resume', 'reset']) $(op).onclick = guard(() => conn.request(op, { instance: st.selected }));

// A forwarder created with control "setpoint" reports control = 0.
function setpointMode() {
  return st.model === 'forwarder' && st.last && st.last.fields.control === 0;
}
let shownSetpoint = null;

// The command loop: 50 Hz while holding the lease.
function commandFields(axes, dt) {
  const m = mappingFor(st.model);
  const f = st.last ? st.last.fields : {};
  if (st.model === 'forwarder' && f.control === 0) {
    // Set-point mode: the sticks move the joint targets.
    if (!st.setpoint) st.setpoint = (f.setpoint || f.q || [0, 0, 0]).slice(0, 3);
    m.axes.forEach((a, i) => { st.setpoint[i] += axes[a.input] * m.setpointRate * dt; });
    return { setpoint: st.setpoint };
  }
  if (st.model === 'forwarder' || st.model === 'shovel') return { axis: m.axes.map((a) => axes[a.input]) };
  return { force: 50 * axes[1] };
}

let lastTick = performance.now();
setInterval(() => {
  const now = performance.now(), dt = (now - lastTick) / 1000;
  lastTick = now;
  const axes = input.read();
  $('input-source').textContent = 'input: ' + input.source;
  if (!st.controlling || !conn.ready) return;
  const cmd = { op: 'command', instance: st.selected, seq: ++st.seq, fields: commandFields(axes, dt) };
  const ev = [];
  const b = input.buttons;
  if (st.model === 'shovel' && b.trip && !st.prevButtons.trip) ev.push('trip');
  if (st.model === 'forwarder' && (b.reset || input.keys.has('r')) && !st.prevButtons.reset) ev.push('reset');
  st.prevButtons = { trip: b.trip, reset: b.reset || input.keys.has('r') };
  b.trip = false;
  if (ev.length) cmd.events = ev;
  st.sent.set(cmd.seq, now);
  if (st.sent.size > 200) st.sent.delete(st.sent.keys().next().value);
  conn.send('command', cmd);
}, 20);

function frame() {
  input.drawSticks();
  if (st.last) {
    drawMachine($('machine'), st.model, st.last.fields);
    const [p1, p2] = PLOTS[st.model] || PLOTS.default;
    plots[0].draw(p1[3], p1[4]);
    plots[1].draw(p2[3], p2[4]);
    if (setpointMode() !== shownSetpoint) { // the mode is known from the first state
      shownSetpoint = setpointMode();
      renderMapping($('mapping'), st.model, shownSetpoint);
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
