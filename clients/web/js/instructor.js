// instructor.js — the instructor view (instructor.html): every running
// exercise across stations with its live score (exercise_list, refreshed
// every 2 s, and the exercise_score / exercise_rule / exercise_end events
// between), freeze / unfreeze a trainee's instance, inject or clear a fault
// the machine's model represents (the fault table list_models gives),
// watch any instance in the station's own drawing (draw.js), open a run's
// report, and replay a recorded run with seek (replay, replay_seek: the
// replay is an instance like any other, drawn the same way).
//
// Login as on the station (conn.js: the token field, sessionStorage only);
// every op here needs the admin role, and the page says so otherwise.
import { Connection } from './conn.js';
import { drawMachine } from './draw.js';

const $ = (id) => document.getElementById(id);
const scheme = location.protocol === 'https:' ? 'wss' : 'ws';
const conn = new Connection(`${scheme}://${location.host}/`);
const LIST_PERIOD_MS = 2000;
const WATCH_HZ = 20;
const DT_S = 0.001; // exercises run at dt 1 ms (docs/protocol.md, Exercises)

const st = {
  role: null, models: {}, runs: [], frozen: new Set(), faults: new Map(),
  watch: null, watchModel: null, last: null, replay: null, events: [], reportName: null,
};
window.fieldsimInstructor = st; // for the browser test

function say(msg) { $('status').textContent = msg; }

function note(text) {
  st.events.push(text);
  const li = document.createElement('li');
  li.textContent = text;
  $('events').prepend(li);
  while ($('events').children.length > 100) $('events').lastChild.remove();
}

const base = (path) => (path || '').split('/').pop();
const fmt = (x, d = 1) => (typeof x === 'number' ? x.toFixed(d) : '–');

function button(label, aria, fn) {
  const b = document.createElement('button');
  b.type = 'button';
  b.textContent = label;
  b.setAttribute('aria-label', aria);
  b.addEventListener('click', fn);
  return b;
}

function render() {
  const body = $('runs').tBodies[0];
  body.textContent = '';
  for (const r of st.runs) {
    const tr = document.createElement('tr');
    tr.dataset.instance = r.instance;
    if (r.instance === st.watch) tr.className = 'sel';
    const frozen = st.frozen.has(r.instance);
    const state = r.state === 'ended' ? `ended (${r.reason})` : (frozen ? 'frozen' : r.state);
    const cells = [r.instance, r.station || '–', r.exercise, state,
      `${fmt(r.elapsed_s)} / ${fmt(r.time_limit_s, 0)} s`, fmt(r.score, 0)];
    for (const c of cells) {
      const td = document.createElement('td');
      td.textContent = c;
      tr.append(td);
    }
    tr.cells[5].className = 'score';
    const td = document.createElement('td');
    const what = `${r.exercise} on instance ${r.instance}`;
    if (r.state !== 'ended') {
      td.append(button('Watch', `watch ${what}`, () => watch(r.instance, r.machine, null)));
      td.append(frozen
        ? button('Unfreeze', `unfreeze ${what}`, () => freeze(r.instance, false))
        : button('Freeze', `freeze ${what}`, () => freeze(r.instance, true)));
      td.append(button('Stop', `stop ${what}`, () => stop(r.instance)));
    } else if (r.recording) {
      td.append(button('Report', `report of ${what}`, () => report(r)));
      td.append(button('Replay', `replay ${what}`, () => replay(r)));
    }
    tr.append(td);
    body.append(tr);
  }
}

async function refresh() {
  if (!conn.ready || st.role !== 'admin') return;
  try {
    const r = await conn.request('exercise_list');
    st.runs = r.exercises;
    render();
  } catch (e) { say(`exercise_list: ${e.message}`); }
}
setInterval(refresh, LIST_PERIOD_MS);

// ---- watching one instance (live or replay) in the station's drawing ----

async function watch(instance, machine, replayInfo) {
  if (st.watch && st.watch !== instance) {
    conn.request('unsubscribe', { instance: st.watch }).catch(() => {});
  }
  st.watch = instance;
  st.watchModel = machine;
  st.last = null;
  st.replay = replayInfo;
  $('watching').textContent = `#${instance} ${machine}${replayInfo ? ` (replay of ${replayInfo.name})` : ''}`;
  $('replay-bar').hidden = !replayInfo;
  if (replayInfo) {
    $('seek').max = String(replayInfo.steps);
    $('seek').value = '0';
  }
  faultForm();
  render();
  try {
    await conn.request('subscribe', { instance, rate_hz: WATCH_HZ });
  } catch (e) { say(`subscribe: ${e.message}`); }
}

conn.on('state', (s) => {
  if (s.instance !== st.watch) return;
  st.last = s;
  if (st.replay && document.activeElement !== $('seek')) {
    $('seek').value = String(s.step);
    $('seek-value').textContent = String(s.step);
  }
});

function frame() {
  if (st.last) {
    drawMachine($('machine'), st.watchModel, st.last.fields);
    const f = st.last.fields;
    const faults = [...(st.faults.get(st.watch) || new Map()).values()];
    $('readout').textContent = `step ${st.last.step}  t ${st.last.t.toFixed(2)} s\n` +
      (faults.length ? `faults: ${faults.join(', ')}` : 'no faults') +
      (f.stability !== undefined ? `\nstability ${f.stability.toFixed(3)} rad` : '');
  }
  requestAnimationFrame(frame);
}
requestAnimationFrame(frame);

// ---- freeze, stop, start ----

async function freeze(instance, on) {
  try {
    await conn.request(on ? 'freeze' : 'unfreeze', { instance });
    if (on) st.frozen.add(instance); else st.frozen.delete(instance);
    say(`instance ${instance} ${on ? 'frozen' : 'unfrozen'}`);
    render();
  } catch (e) { say(`${on ? 'freeze' : 'unfreeze'}: ${e.message}`); }
}

async function stop(instance) {
  try {
    const r = await conn.request('exercise_stop', { instance });
    say(`exercise on ${instance} stopped: score ${fmt(r.result && r.result.score, 0)}`);
    refresh();
  } catch (e) { say(`exercise_stop: ${e.message}`); }
}

$('start').addEventListener('submit', async (ev) => {
  ev.preventDefault();
  const fields = { exercise: $('start-exercise').value.trim() };
  const station = $('start-station').value.trim();
  if (station) fields.station = station;
  try {
    const r = await conn.request('exercise_start', fields);
    say(`started ${r.exercise} on instance ${r.instance}${r.station ? ` for ${r.station}` : ''}`);
    await refresh();
    watch(r.instance, r.machine, null);
  } catch (e) { say(`exercise_start: ${e.message}`); }
});

// ---- faults ----

function faultKinds() {
  const m = st.models[st.watchModel];
  return (m && m.faults) || [];
}

function faultForm() {
  const kinds = faultKinds();
  const sel = $('fault-kind');
  sel.textContent = '';
  for (const k of kinds) sel.append(new Option(k.name, k.name));
  targets();
  const live = st.watch && !st.replay && kinds.length > 0;
  $('fault-inject').disabled = !live;
  $('fault-clear').disabled = !live;
}

function targets() {
  const k = faultKinds().find((x) => x.name === $('fault-kind').value);
  const sel = $('fault-target');
  sel.textContent = '';
  if (!k) { $('fault-doc').textContent = ''; return; }
  for (const t of k.targets) sel.append(new Option(t, t));
  const v = $('fault-value');
  v.disabled = k.min === k.max;
  v.min = String(k.min);
  v.max = String(k.max);
  $('fault-doc').textContent = k.doc + (k.min === k.max ? '' : ` (value ${k.min} … ${k.max})`);
}
$('fault-kind').addEventListener('change', targets);

async function fault(action) {
  const fields = { instance: st.watch, fault: $('fault-kind').value, target: $('fault-target').value, action };
  const k = faultKinds().find((x) => x.name === fields.fault);
  if (action === 'inject' && k && k.min !== k.max) fields.value = Number($('fault-value').value);
  try {
    const r = await conn.request('fault', fields);
    say(`${r.action} ${r.fault} (${r.target}) on instance ${r.instance}`);
  } catch (e) { say(`fault: ${e.message}`); }
}
$('fault').addEventListener('submit', (ev) => { ev.preventDefault(); fault('inject'); });
$('fault-clear').addEventListener('click', () => fault('clear'));

// ---- report and replay ----

async function report(run) {
  const name = base(run.recording);
  say(`scoring ${name} …`);
  try {
    const r = await conn.request('report', { name });
    $('report').srcdoc = r.html;
    const link = $('report-open');
    if (link.href.startsWith('blob:')) URL.revokeObjectURL(link.href);
    link.href = URL.createObjectURL(new Blob([r.html], { type: 'text/html' }));
    link.hidden = false;
    st.reportName = name;
    say(`report of ${name}: score ${fmt(r.score, 0)}`);
  } catch (e) { say(`report: ${e.message}`); }
}

async function replay(run) {
  const name = base(run.recording);
  try {
    const r = await conn.request('replay', { name, rtf: 1 });
    const steps = Math.max(1, Math.round((run.elapsed_s || 0) / DT_S));
    say(`replaying ${name} as instance ${r.instance}`);
    await watch(r.instance, run.machine, { name, steps });
  } catch (e) { say(`replay: ${e.message}`); }
}

$('seek').addEventListener('change', async () => {
  const step = Number($('seek').value);
  $('seek-value').textContent = String(step);
  try {
    await conn.request('replay_seek', { instance: st.watch, step });
  } catch (e) { say(`seek: ${e.message}`); }
});

// ---- connection and events ----

conn.on('status', (s) => {
  $('conn').textContent = s;
  $('conn').className = 'badge ' + (s === 'connected' || s === 'resumed' ? 'on' : 'off');
});

conn.on('hello', async (r) => {
  st.role = r.role;
  $('role').textContent = `${r.name} (${r.role})`;
  if (r.role !== 'admin') {
    say('the instructor view needs an admin token');
    return;
  }
  const m = await conn.request('list_models');
  st.models = Object.fromEntries(m.models.map((x) => [x.name, x]));
  say('connected as instructor');
  await refresh();
  if (st.watch) watch(st.watch, st.watchModel, st.replay);
});

conn.on('event', (e) => {
  const run = st.runs.find((r) => r.instance === e.instance);
  switch (e.event) {
    case 'exercise_score':
      if (run) { run.score = e.score; run.elapsed_s = e.t; render(); }
      break;
    case 'exercise_rule':
      note(`#${e.instance} ${fmt(e.t)} s: ${e.message} (${e.points > 0 ? '+' : ''}${e.points})`);
      if (run) { run.score = e.score; render(); }
      break;
    case 'exercise_started':
    case 'exercise_end':
      note(`#${e.instance} ${e.exercise}: ${e.event === 'exercise_end' ? `ended (${e.reason}), score ${fmt(e.score, 0)}` : 'started'}`);
      refresh();
      break;
    case 'fault': {
      const m = st.faults.get(e.instance) || new Map();
      const key = `${e.fault}:${e.target}`;
      if (e.action === 'clear') m.delete(key);
      else m.set(key, `${e.fault} ${e.target}${e.fault === 'stuck_spool' ? '' : ` ${e.value}`}`);
      st.faults.set(e.instance, m);
      note(`#${e.instance} fault ${e.action}: ${e.fault} (${e.target})`);
      break;
    }
    case 'frozen':
    case 'unfrozen':
      if (e.event === 'frozen') st.frozen.add(e.instance); else st.frozen.delete(e.instance);
      note(`#${e.instance} ${e.event} by ${e.by}`);
      render();
      break;
    case 'instance_gone':
      if (e.instance === st.watch) { st.watch = null; $('watching').textContent = 'none'; faultForm(); }
      break;
    default:
      break;
  }
});
