// draw.js — the machine drawn from its state record, side view (x right,
// z up, metres). Everything comes from the state: no geometry is duplicated
// here beyond drawing sizes (tire radius, chassis box, dipper box).

function view(canvas, xmin, xmax, zmin, zmax) {
  const g = canvas.getContext('2d'), w = canvas.width, h = canvas.height;
  const s = Math.min(w / (xmax - xmin), h / (zmax - zmin));
  return { g, w, h, X: (x) => (x - xmin) * s, Z: (z) => h - (z - zmin) * s, s };
}

function line(v, pts, color, width = 3) {
  const { g, X, Z } = v;
  g.strokeStyle = color; g.lineWidth = width;
  g.beginPath();
  pts.forEach(([x, z], i) => (i ? g.lineTo(X(x), Z(z)) : g.moveTo(X(x), Z(z))));
  g.stroke();
}

function dot(v, x, z, r, color) {
  v.g.fillStyle = color; v.g.beginPath(); v.g.arc(v.X(x), v.Z(z), r, 0, 2 * Math.PI); v.g.fill();
}

export function drawForwarder(canvas, f) {
  const v = view(canvas, -4, 12, -4, 8);
  v.g.clearRect(0, 0, v.w, v.h);
  const [bz, roll, pitch] = f.base || [0, 0, 0];
  // Chassis tilted by the base pitch, lifted by the bounce; the tires' drawn
  // squash shows deflection (exaggerated x10 so millimetres are visible).
  const c = Math.cos(pitch), s = Math.sin(pitch);
  const P = (x, z) => [x * c - z * s, x * s + z * c + bz];
  line(v, [P(-3, 0.2), P(3, 0.2), P(3, 1.0), P(-3, 1.0), P(-3, 0.2)], '#8a8', 2);
  for (const xt of [-2.2, 2.2]) {
    const [x, z] = P(xt, 0);
    const squash = Math.max(0.2, 0.7 - 10 * Math.abs(bz + xt * s));
    v.g.strokeStyle = '#777'; v.g.lineWidth = 2;
    v.g.beginPath(); v.g.ellipse(v.X(x), v.Z(z - 0.0), 0.7 * v.s, squash * v.s, 0, 0, 2 * Math.PI); v.g.stroke();
  }
  line(v, [[-4, -0.7], [10, -0.7]], '#543', 1);
  const fr = f.frames || [];
  const pts = [];
  for (let i = 0; i + 2 < fr.length; i += 3) pts.push([Math.hypot(fr[i], fr[i + 1]) * Math.sign(fr[i] || 1), fr[i + 2]]);
  if (pts.length) {
    line(v, pts, '#fc6', 4);
    pts.forEach(([x, z]) => dot(v, x, z, 3, '#fff'));
    const [hx, hz] = pts[pts.length - 1];
    dot(v, hx, hz, 7, '#f84'); // the head
  }
  v.g.fillStyle = '#aab';
  v.g.fillText(`roll ${(roll * 57.3).toFixed(2)}°  pitch ${(pitch * 57.3).toFixed(2)}°  bounce ${(bz * 1000).toFixed(1)} mm`, 8, 14);
}

export function drawShovel(canvas, f) {
  const v = view(canvas, -5, 30, -8, 22);
  v.g.clearRect(0, 0, v.w, v.h);
  const xz = (p) => (p ? [p[0], p[2]] : [0, 0]);
  // Pile: toe, face at the angle of repose up to the bench height.
  if (f.pile_toe) {
    const [tx, tz] = xz(f.pile_toe);
    const hgt = f.pile_height || 10, b = f.pile_beta || 0.7;
    const top = tx + hgt / Math.tan(b);
    v.g.fillStyle = '#5a4632';
    v.g.beginPath();
    v.g.moveTo(v.X(tx), v.Z(tz)); v.g.lineTo(v.X(top), v.Z(tz + hgt)); v.g.lineTo(v.X(30), v.Z(tz + hgt));
    v.g.lineTo(v.X(30), v.Z(tz)); v.g.closePath(); v.g.fill();
  }
  line(v, [[-5, -0.5], [30, -0.5]], '#543', 1);
  line(v, [[-4, 0], [4, 0], [4, 3], [-4, 3], [-4, 0]], '#8a8', 2); // house
  const foot = xz(f.boom_foot), sheave = xz(f.sheave), saddle = xz(f.saddle);
  const axis = xz(f.handle_axis), bucket = xz(f.bucket);
  line(v, [foot, sheave], '#fc6', 5); // boom
  line(v, [sheave, bucket], '#ccc', 1); // hoist rope
  line(v, [axis, bucket], '#6cf', 4); // handle
  dot(v, saddle[0], saddle[1], 4, '#fff');
  // Dipper: a box at the bucket along the cutting direction, filled by payload.
  const a = f.cut_angle || 0, L = 3, H = 2.4;
  const ca = Math.cos(a), sa = Math.sin(a);
  const corner = (u, w) => [bucket[0] + u * ca - w * sa, bucket[1] + u * sa + w * ca];
  line(v, [corner(0, -H / 2), corner(L, -H / 2), corner(L, H / 2), corner(0, H / 2), corner(0, -H / 2)], '#f84', 3);
  const fill = Math.max(0, Math.min(1, f.fill || 0));
  if (fill > 0) {
    v.g.fillStyle = '#a87'; v.g.beginPath();
    const p = [corner(0, -H / 2), corner(L * fill, -H / 2), corner(L * fill, H / 2), corner(0, H / 2)];
    p.forEach(([x, z], i) => (i ? v.g.lineTo(v.X(x), v.Z(z)) : v.g.moveTo(v.X(x), v.Z(z))));
    v.g.fill();
  }
  v.g.fillStyle = '#aab';
  v.g.fillText(`payload ${((f.payload || 0) / 1000).toFixed(1)} t  fill ${(fill * 100).toFixed(0)} %  phase ${f.phase ?? '-'}`, 8, 14);
}

export function drawGeneric(canvas, f) {
  const v = view(canvas, -10, 10, -3, 3);
  v.g.clearRect(0, 0, v.w, v.h);
  const x = typeof f.x === 'number' ? Math.max(-9, Math.min(9, f.x)) : 0;
  line(v, [[-10, 0], [10, 0]], '#543', 1);
  line(v, [[x - 1, 0], [x + 1, 0], [x + 1, 1], [x - 1, 1], [x - 1, 0]], '#fc6', 3);
}

export function drawMachine(canvas, model, fields) {
  if (model === 'forwarder') drawForwarder(canvas, fields);
  else if (model === 'shovel') drawShovel(canvas, fields);
  else drawGeneric(canvas, fields);
}

// Which series the two plots show, per machine: [title, field, scale, labels].
export const PLOTS = {
  forwarder: [['pressure difference dp [MPa]', 'dp', 1e-6, ['swing', 'boom', 'stick']],
              ['actuator force [kN m, kN]', 'actuator_force', 1e-3, ['swing', 'boom', 'stick']]],
  shovel: [['armature current [kA]', 'current', 1e-3, ['swing', 'hoist', 'crowd']],
           ['bucket force [kN]', 'bucket_force', 1e-3, ['Fx5', 'Fz5']]],
  default: [['position x [m]', 'x', 1, ['x']], ['velocity v [m/s]', 'v', 1, ['v']]],
};
