// plot.js — a rolling strip chart of a few series, auto-scaled.
const COLORS = ['#6cf', '#fc6', '#f66', '#9f9'];

export class Strip {
  constructor(canvas, n = 300) {
    this.c = canvas;
    this.n = n;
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

  draw(labels = []) {
    const g = this.c.getContext('2d'), w = this.c.width, h = this.c.height;
    g.clearRect(0, 0, w, h);
    let lo = Infinity, hi = -Infinity;
    for (const s of this.series) for (const v of s) if (Number.isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
    if (!Number.isFinite(lo)) return;
    if (hi - lo < 1e-9) { hi += 1; lo -= 1; }
    const y = (v) => h - 14 - (v - lo) / (hi - lo) * (h - 28);
    g.strokeStyle = '#333'; g.beginPath(); g.moveTo(0, y(0)); g.lineTo(w, y(0)); g.stroke();
    this.series.forEach((s, i) => {
      g.strokeStyle = COLORS[i % COLORS.length];
      g.beginPath();
      s.forEach((v, k) => { const x = k / (this.n - 1) * w; k ? g.lineTo(x, y(v)) : g.moveTo(x, y(v)); });
      g.stroke();
      g.fillStyle = COLORS[i % COLORS.length];
      g.fillText(`${labels[i] || i}: ${s.length ? s[s.length - 1].toFixed(2) : ''}`, 6 + i * 110, 11);
    });
    g.fillStyle = '#889';
    g.fillText(hi.toPrecision(3), w - 50, 24);
    g.fillText(lo.toPrecision(3), w - 50, h - 2);
  }
}
