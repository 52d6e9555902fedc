// input.js — three sources of the same raw inputs, in SDL's names (leftx
// lefty rightx righty in −1..1, a stick's y growing towards the operator;
// lefttrigger righttrigger in 0..1; buttons a b x y back start ...): a USB
// gamepad (Gamepad API, "standard" mapping only), the keyboard (keys from
// the mapping file) and the on-screen sticks (mouse / touch). The strongest
// deflection wins. Gamepads arriving, leaving or lacking the standard
// mapping are reported through onPad(kind, pad) at once.

// The W3C "standard" gamepad layout -> SDL button names.
const STD_BUTTONS = ['a', 'b', 'x', 'y', 'leftshoulder', 'rightshoulder', null, null, 'back', 'start',
  'leftstick', 'rightstick', 'dpup', 'dpdown', 'dpleft', 'dpright', 'guide'];
const ZERO = () => ({ leftx: 0, lefty: 0, rightx: 0, righty: 0, lefttrigger: 0, righttrigger: 0 });
// The key and pad button that arm the station: the mapping file's "arm"
// (the same for fieldsim-joy); these when a mapping names none.
export const ARM_KEY = 'Enter';
export const ARM_BUTTON = 'start';
export const armKey = (mapping) => mapping?.arm?.key ?? ARM_KEY;
export const armButton = (mapping) => mapping?.arm?.button ?? ARM_BUTTON;

const isTextTarget = (t) => t && (t.tagName === 'INPUT' || t.tagName === 'SELECT' || t.tagName === 'TEXTAREA');
const isButtonTarget = (t) => t && (t.tagName === 'BUTTON' || t.getAttribute?.('role') === 'button');

export class Input {
  constructor(leftCanvas, rightCanvas, onPad) {
    this.keys = new Set();
    this.tapped = new Set(); // pressed since the last read: a short tap is not lost between ticks
    this.screen = ZERO();
    this.source = 'on-screen sticks';
    this.onPad = onPad || (() => {});
    this.mapping = { axes: [], buttons: [] };
    this.pads = new Map(); // index -> id, as last seen
    this.sticks = [this.stick(leftCanvas, 'leftx', 'lefty'), this.stick(rightCanvas, 'rightx', 'righty')];
    addEventListener('keydown', (e) => {
      if (isTextTarget(e.target)) return;
      if ((e.key === ' ' || e.key === 'Enter') && isButtonTarget(e.target)) return; // activates the button
      const k = e.key.length === 1 ? e.key.toLowerCase() : e.key;
      this.keys.add(k);
      this.tapped.add(k);
      if (e.key.startsWith('Arrow') || e.key === ' ') e.preventDefault(); // no scrolling while driving
    });
    addEventListener('keyup', (e) => { this.keys.delete(e.key.length === 1 ? e.key.toLowerCase() : e.key); });
    addEventListener('gamepadconnected', (e) => this.padSeen(e.gamepad));
    addEventListener('gamepaddisconnected', (e) => this.padGone(e.gamepad.index));
  }

  // Forget every held key and screen stick (focus lost: no key-up will come).
  release() {
    this.keys.clear();
    this.tapped.clear();
    for (const s of this.sticks) { s.active = false; s.x = s.y = 0; }
    this.screen = ZERO();
  }

  padSeen(p) {
    if (this.pads.get(p.index) === p.id) return;
    this.pads.set(p.index, p.id);
    this.onPad(p.mapping === 'standard' ? 'connected' : 'nonstandard', p);
  }

  padGone(index) {
    if (!this.pads.has(index)) return;
    const id = this.pads.get(index);
    this.pads.delete(index);
    this.onPad('disconnected', { index, id });
  }

  stick(canvas, ax, ay) {
    const s = { canvas, x: 0, y: 0, active: false };
    const at = (e) => {
      const r = canvas.getBoundingClientRect();
      let x = (e.clientX - r.left) / r.width * 2 - 1;
      let y = -((e.clientY - r.top) / r.height * 2 - 1);
      const n = Math.hypot(x, y);
      if (n > 1) { x /= n; y /= n; }
      s.x = x; s.y = y;
      this.screen[ax] = x; this.screen[ay] = -y; // SDL: y grows towards the operator
    };
    canvas.addEventListener('pointerdown', (e) => { s.active = true; canvas.setPointerCapture(e.pointerId); at(e); });
    canvas.addEventListener('pointermove', (e) => { if (s.active) at(e); });
    const end = () => { s.active = false; s.x = s.y = 0; this.screen[ax] = this.screen[ay] = 0; };
    canvas.addEventListener('pointerup', end);
    canvas.addEventListener('pointercancel', end);
    return s;
  }

  keyInputs() {
    const raw = ZERO(), pressed = {};
    const norm = (k) => (k.length === 1 ? k.toLowerCase() : k);
    const down = (k) => this.keys.has(norm(k));
    const hit = (k) => down(k) || this.tapped.has(norm(k));
    for (const a of this.mapping.axes || []) {
      if (!a.keys) continue;
      raw[a.source] = (down(a.keys[1]) ? 1 : 0) - (down(a.keys[0]) ? 1 : 0);
    }
    for (const b of this.mapping.buttons || []) if (b.key && hit(b.key)) pressed[b.button] = true;
    if (hit(armKey(this.mapping))) pressed.arm = true;
    this.tapped.clear();
    return { raw, pressed };
  }

  // The first standard-mapped pad, or null. Pads that appear or vanish
  // without an event (some browsers, the test's stand-in) are noticed here.
  padInputs() {
    const list = navigator.getGamepads ? [...navigator.getGamepads()] : [];
    const present = new Set();
    let use = null;
    for (const p of list) {
      if (!p) continue;
      present.add(p.index ?? 0);
      this.padSeen({ index: p.index ?? 0, id: p.id, mapping: p.mapping });
      if (!use && p.mapping === 'standard') use = p;
    }
    for (const i of [...this.pads.keys()]) if (!present.has(i)) this.padGone(i);
    if (!use) return null;
    const ax = (i) => (Number.isFinite(use.axes[i]) ? use.axes[i] : 0);
    const bv = (i) => (use.buttons[i] ? use.buttons[i].value ?? (use.buttons[i].pressed ? 1 : 0) : 0);
    const raw = { leftx: ax(0), lefty: ax(1), rightx: ax(2), righty: ax(3), lefttrigger: bv(6), righttrigger: bv(7) };
    const pressed = {};
    STD_BUTTONS.forEach((name, i) => { if (name && use.buttons[i] && use.buttons[i].pressed) pressed[name] = true; });
    if (pressed[armButton(this.mapping)]) pressed.arm = true;
    this.padName = use.id;
    return { raw, pressed };
  }

  // The raw inputs now ({raw, pressed}), and which source gave the axes.
  // Buttons of every source count.
  read() {
    const k = this.keyInputs();
    const sources = [['on-screen sticks', this.screen], ['keyboard', k.raw]];
    const pad = this.padInputs();
    if (pad) sources.push(['gamepad ' + this.padName, pad.raw]);
    const mag = (r) => Math.max(...Object.values(r).map(Math.abs));
    let best = sources[0];
    for (const s of sources) if (mag(s[1]) > mag(best[1])) best = s;
    this.source = best[0];
    return { raw: best[1], pressed: { ...k.pressed, ...(pad ? pad.pressed : {}) },
      // centred: every source at rest, not only the strongest
      all: sources.map((s) => s[1]) };
  }

  drawSticks() {
    for (const s of this.sticks) {
      const c = s.canvas.getContext('2d'), w = s.canvas.width, h = s.canvas.height;
      c.clearRect(0, 0, w, h);
      c.strokeStyle = '#446';
      c.beginPath(); c.arc(w / 2, h / 2, w / 2 - 4, 0, 2 * Math.PI); c.stroke();
      c.fillStyle = s.active ? '#6af' : '#357';
      c.beginPath(); c.arc(w / 2 + s.x * (w / 2 - 20), h / 2 - s.y * (h / 2 - 20), 16, 0, 2 * Math.PI); c.fill();
    }
  }
}
