// mapping.js — which stick moves which machine function. The table comes
// from the machine's mapping file (config/joystick-<machine>.json), served
// by the gateway at /mappings/<machine>.json: the same file fieldsim-joy
// reads, so both stations put each function on the same lever. The shaping
// (dead band, expo, scale, invert, rate limit) and the button kinds follow
// fieldsim-joy's joy_map_step() (clients/joystick/joy_map.c) line by line.
//
// Inputs use SDL's names: leftx lefty rightx righty (−1..1, a stick's y
// grows towards the operator) and lefttrigger righttrigger (0..1).

// A machine without a mapping file (test models): one axis, no events.
const FALLBACK = {
  machine: 'default',
  axes: [{ label: 'force (×50 N)', field: 'force', index: 0, source: 'lefty', invert: true,
    scale: 50, deadband: 0.08, keys: ['w', 's'] }],
  buttons: [],
};

const cache = new Map();

// The mapping of a machine: the file from the gateway, or FALLBACK.
export async function loadMapping(machine) {
  if (cache.has(machine)) return cache.get(machine);
  let m = FALLBACK;
  try {
    const r = await fetch(`/mappings/${encodeURIComponent(machine)}.json`, { cache: 'no-store' });
    if (r.ok) m = await r.json();
  } catch (e) { /* no file: the fallback */ }
  cache.set(machine, m);
  return m;
}

const clamp = (x, lo, hi) => (x < lo ? lo : x > hi ? hi : x);

// joy_shape(): dead band rescaled so the output starts at 0 at its edge and
// still reaches 1; then y = (1 − e)·u + e·u³.
export function shape(x, deadband, expo) {
  if (!Number.isFinite(x)) return 0;
  x = clamp(x, -1, 1);
  const a = Math.abs(x);
  if (a <= deadband) return 0;
  let y = (a - deadband) / (1 - deadband);
  y = (1 - expo) * y + expo * y * y * y;
  return x < 0 ? -y : y;
}

const axisDefaults = (b) => ({ deadband: 0.08, expo: 0, scale: 1, invert: false, rate_limit: 0,
  neutral: 0, index: 0, ...b });

// The mapper: raw inputs -> { fields, events } for one machine. State
// (rate limiter, previous buttons, toggles) is kept here, as in joy_map_state.
export class Mapper {
  constructor(mapping) {
    this.m = mapping;
    this.axes = (mapping.axes || []).map(axisDefaults);
    this.buttons = (mapping.buttons || []).map((b) => ({ kind: 'event', ...b }));
    this.last = this.axes.map((a) => a.neutral);
    this.toggle = this.buttons.map(() => 0);
    this.prevButton = {};
    this.primed = false;
  }

  // Is every mapped axis inside its dead band (the stick centred)?
  centred(raw) {
    return this.axes.every((a) => shape((raw[a.source] || 0) - (a.minus ? raw[a.minus] || 0 : 0),
      a.deadband, a.expo) === 0);
  }

  // joy_map_step(): axis values and button outputs for this tick.
  step(raw, pressed, dt) {
    const values = this.axes.map((a, i) => {
      let x = raw[a.source] || 0;
      if (a.minus) x -= raw[a.minus] || 0;
      let y = shape(x, a.deadband, a.expo) * a.scale;
      if (a.invert) y = -y;
      y += a.neutral;
      if (a.rate_limit > 0 && this.primed && dt > 0) {
        const s = a.rate_limit * dt;
        y = clamp(y, this.last[i] - s, this.last[i] + s);
      }
      this.last[i] = y;
      return y;
    });
    const events = [], levels = [];
    this.buttons.forEach((b, i) => {
      const down = !!pressed[b.button];
      const edge = this.primed && down && !this.prevButton[b.button];
      if (b.kind === 'event' && edge) events.push(b.field);
      if (b.kind === 'toggle') {
        if (edge) this.toggle[i] ^= 1;
        levels.push([b.field, this.toggle[i]]);
      }
      if (b.kind === 'hold') levels.push([b.field, down ? 1 : 0]);
    });
    this.prevButton = { ...pressed };
    this.primed = true;
    return { values, events, levels };
  }

  // joy_map_neutral(): every axis at its neutral, the limiter restarted from
  // there, and a button still held later is not a new press.
  neutral() {
    this.last = this.axes.map((a) => a.neutral);
    for (const b of this.buttons) this.prevButton[b.button] = true;
    this.primed = true;
    const levels = [];
    this.buttons.forEach((b, i) => { if (b.kind === 'toggle') levels.push([b.field, this.toggle[i]]); });
    return { values: this.last.slice(), events: [], levels };
  }

  // values -> command fields ({field: [..]} for arrays, numbers otherwise),
  // given each field's element count from list_models.
  fields(out, counts) {
    const f = {};
    this.axes.forEach((a, i) => {
      const n = counts[a.field] || 1;
      if (n === 1) { f[a.field] = out.values[i]; return; }
      if (!f[a.field]) f[a.field] = new Array(n).fill(0);
      f[a.field][a.index] = out.values[i];
    });
    for (const [field, v] of out.levels) f[field] = v;
    return f;
  }
}

// Human names of SDL's inputs on a standard pad and on screen.
const PAD_NAMES = {
  leftx: 'left stick ←→', lefty: 'left stick ↑↓', rightx: 'right stick ←→', righty: 'right stick ↑↓',
  lefttrigger: 'left trigger', righttrigger: 'right trigger', a: 'A', b: 'B', x: 'X', y: 'Y',
  back: 'back / select', start: 'start', guide: 'guide', leftshoulder: 'left shoulder (LB)',
  rightshoulder: 'right shoulder (RB)', leftstick: 'left stick press', rightstick: 'right stick press',
  dpup: 'pad ↑', dpdown: 'pad ↓', dpleft: 'pad ←', dpright: 'pad →',
};
export const padName = (s) => PAD_NAMES[s] || s;
const KEY_NAMES = { ' ': 'space', ArrowUp: '↑', ArrowDown: '↓', ArrowLeft: '←', ArrowRight: '→' };
export const keyName = (k) => KEY_NAMES[k] || (k.length === 1 ? k.toUpperCase() : k);

// One row per binding: [function, keyboard, gamepad / screen]. The test
// compares these rows with the mapping file itself.
export function mappingRows(m, setpoint = false) {
  const rows = [];
  for (const a of m.axes || []) {
    const fn = setpoint && a.field === 'axis' ? `${a.label} target angle` : a.label;
    const keys = a.keys ? `${keyName(a.keys[0])} / ${keyName(a.keys[1])}` : '–';
    rows.push([fn, keys, padName(a.source) + (a.invert ? ' (inverted)' : '')]);
  }
  for (const b of m.buttons || []) rows.push([`${b.label} (${b.kind || 'event'})`, b.key ? keyName(b.key) : '–', padName(b.button)]);
  return rows;
}

export function renderMapping(table, m, setpoint = false, setpointRate = 0) {
  table.replaceChildren();
  const cap = table.createCaption();
  cap.textContent = `${m.machine} controls`;
  const head = table.createTHead().insertRow();
  for (const h of ['function', 'keyboard', 'gamepad / screen']) {
    const th = document.createElement('th');
    th.scope = 'col';
    th.textContent = h;
    head.appendChild(th);
  }
  const body = table.createTBody();
  for (const r of mappingRows(m, setpoint)) {
    const tr = body.insertRow();
    tr.className = 'binding';
    for (const c of r) tr.insertCell().textContent = c;
  }
  if (setpoint && setpointRate) {
    const td = body.insertRow().insertCell();
    td.colSpan = 3;
    td.textContent = `set-point mode: full stick moves a target by ${(setpointRate * 180 / Math.PI).toFixed(0)}°/s`;
  }
}
