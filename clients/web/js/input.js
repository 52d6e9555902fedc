// input.js — three sources of the same four axes (left x/y, right x/y, each
// in [-1, 1]) and a few buttons: a USB gamepad (Gamepad API), the keyboard,
// and the on-screen sticks (mouse / touch). The strongest deflection wins.
export class Input {
  constructor(leftCanvas, rightCanvas) {
    this.keys = new Set();
    this.screen = [0, 0, 0, 0];
    this.source = 'on-screen sticks';
    this.buttons = { trip: false, reset: false };
    this.sticks = [this.stick(leftCanvas, 0), this.stick(rightCanvas, 2)];
    addEventListener('keydown', (e) => { this.keys.add(e.key.toLowerCase()); });
    addEventListener('keyup', (e) => { this.keys.delete(e.key.toLowerCase()); });
  }

  stick(canvas, base) {
    const s = { canvas, x: 0, y: 0, active: false };
    const at = (e) => {
      const r = canvas.getBoundingClientRect();
      let x = (e.clientX - r.left) / r.width * 2 - 1;
      let y = -((e.clientY - r.top) / r.height * 2 - 1);
      const n = Math.hypot(x, y);
      if (n > 1) { x /= n; y /= n; }
      s.x = x; s.y = y;
      this.screen[base] = x; this.screen[base + 1] = y;
    };
    canvas.addEventListener('pointerdown', (e) => { s.active = true; canvas.setPointerCapture(e.pointerId); at(e); });
    canvas.addEventListener('pointermove', (e) => { if (s.active) at(e); });
    const end = () => { s.active = false; s.x = s.y = 0; this.screen[base] = this.screen[base + 1] = 0; };
    canvas.addEventListener('pointerup', end);
    canvas.addEventListener('pointercancel', end);
    return s;
  }

  keyAxes() {
    const k = (a, b) => (this.keys.has(a) ? 1 : 0) - (this.keys.has(b) ? 1 : 0);
    return [k('d', 'a'), k('w', 's'), k('arrowright', 'arrowleft'), k('arrowup', 'arrowdown')];
  }

  padAxes() {
    const pads = navigator.getGamepads ? navigator.getGamepads() : [];
    for (const p of pads) {
      if (!p || p.axes.length < 4) continue;
      const dz = (v) => (Math.abs(v) < 0.08 ? 0 : v); // dead zone
      this.padName = p.id;
      this.buttons.trip = !!(p.buttons[0] && p.buttons[0].pressed);
      this.buttons.reset = !!(p.buttons[9] && p.buttons[9].pressed);
      return [dz(p.axes[0]), -dz(p.axes[1]), dz(p.axes[2]), -dz(p.axes[3])];
    }
    return null;
  }

  // The four axes now, and which source produced them.
  read() {
    const sources = [['on-screen sticks', this.screen], ['keyboard', this.keyAxes()]];
    const pad = this.padAxes();
    if (pad) sources.push(['gamepad ' + this.padName, pad]);
    let best = sources[0];
    for (const s of sources) {
      if (Math.max(...s[1].map(Math.abs)) > Math.max(...best[1].map(Math.abs))) best = s;
    }
    if (this.keys.has(' ')) this.buttons.trip = true;
    this.source = best[0];
    return best[1];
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
