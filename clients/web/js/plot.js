// plot.js — a rolling strip chart of a few series, auto-scaled, with a
// legend (name, latest value, unit), the y range and the time span.
const COLORS = ['#6cf', '#fc6', '#f66', '#9f9'];

// Decimals that resolve about a hundredth of the plotted range.
const decimals = (range) => Math.max(0, Math.min(4, 2 - Math.floor(Math.log10(range))));
const fmt = (v, d) => {
  const t = v.toFixed(d);
  return /^-0(\.0*)?$/.test(t) ? t.slice(1) : t; // no "-0.0"
};

export class Strip {
  // n samples are kept; span_s is the time they cover (for the label).
  constructor(canvas, n = 300, span_s = 6) {
    this.c = canvas;
    this.n = n;
    this.span_s = span_s;
    this.series = [];
  }

  push(values) {
    values.forEach((v, i) => {
      if (!this.series[i]) this.series[i] = [];
      const s = this.series[i];
      s.push(v);
      if (s.length > this.n) s.shift();
    });
  }

  draw(labels = [], units = []) {
    const g = this.c.getContext('2d'), w = this.c.width, h = this.c.height;
    g.clearRect(0, 0, w, h);
    let lo = Infinity, hi = -Infinity;
    for (const s of this.series) for (const v of s) if (Number.isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
    if (!Number.isFinite(lo)) return;
    if (hi - lo < 1e-9) { hi += 1; lo -= 1; }
    const left = 50, top = 22, bottom = 16; // room for the y labels, legend and time axis
    const y = (v) => h - bottom - (v - lo) / (hi - lo) * (h - top - bottom);
    const x = (k) => left + k / (this.n - 1) * (w - left - 4);
    g.font = '11px system-ui, sans-serif';
    const d = decimals(hi - lo);
    // Axes: y range at the left, zero line when in range, time span below.
    g.strokeStyle = '#2a2f36'; g.lineWidth = 1;
    g.beginPath(); g.moveTo(left, y(hi)); g.lineTo(left, y(lo)); g.lineTo(w - 4, y(lo)); g.stroke();
    g.fillStyle = '#889';
    g.textAlign = 'right';
    g.fillText(fmt(hi, d), left - 4, y(hi) + 4);
    g.fillText(fmt(lo, d), left - 4, y(lo) + 4);
    if (lo < 0 && hi > 0) {
      g.strokeStyle = '#444'; g.beginPath(); g.moveTo(left, y(0)); g.lineTo(w - 4, y(0)); g.stroke();
      if (y(lo) - y(0) > 14 && y(0) - y(hi) > 14) g.fillText('0', left - 4, y(0) + 4);
    }
    g.textAlign = 'left';
    g.fillText(`← ${this.span_s} s`, left + 2, h - 3);
    g.textAlign = 'right';
    g.fillText('now', w - 4, h - 3);
    g.textAlign = 'left';
    let lx = left + 4; // legend entries side by side, as wide as their text
    this.series.forEach((s, i) => {
      const color = COLORS[i % COLORS.length];
      g.strokeStyle = color; g.lineWidth = 1.5;
      g.beginPath();
      const off = this.n - s.length; // newest sample at the right edge
      s.forEach((v, k) => (k ? g.lineTo(x(k + off), y(v)) : g.moveTo(x(k + off), y(v))));
      g.stroke();
      g.fillStyle = color;
      const last = s.length ? s[s.length - 1] : NaN;
      const text = `${labels[i] || i} ${Number.isFinite(last) ? fmt(last, d) : '–'} ${units[i] || ''}`;
      g.fillText(text, lx, 12);
      lx += g.measureText(text).width + 14;
    });
  }
}
