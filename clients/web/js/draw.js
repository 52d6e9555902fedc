// draw.js — the machine drawn from its state record, side view (x right,
// z up, metres). Everything comes from the state: no geometry is duplicated
// here beyond drawing sizes (tire radius, chassis box, dipper box).

function view(canvas, xmin, xmax, zmin, zmax) {
  const g = canvas.getContext('2d'), w = canvas.width, h = canvas.height;
  const s = Math.min(w / (xmax - xmin), h / (zmax - zmin));
  return { g, w, h, X: (x) => (x - xmin) * s, Z: (z) => h - (z - zmin) * s, s };
}

// A view that holds the fixed box and grows (never shrinks below it) to keep
// every point on the canvas.
function fitView(canvas, box, pts, margin = 0.5) {
  let [xmin, xmax, zmin, zmax] = box;
  for (const [x, z] of pts) {
    xmin = Math.min(xmin, x - margin); xmax = Math.max(xmax, x + margin);
    zmin = Math.min(zmin, z - margin); zmax = Math.max(zmax, z + margin);
  }
  return view(canvas, xmin, xmax, zmin, zmax);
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

// Ground below z0 (filled) and a 1 m scale bar in the lower left corner.
function ground(v, z0, color = '#2a2520') {
  v.g.fillStyle = color;
  v.g.fillRect(0, v.Z(z0), v.w, v.h - v.Z(z0));
  line(v, [[-1e3, z0], [1e3, z0]], '#6a5a48', 1);
}

function scaleBar(v) {
  const g = v.g, x0 = 10, y0 = v.h - 12;
  g.strokeStyle = '#aab'; g.lineWidth = 2;
  g.beginPath(); g.moveTo(x0, y0 - 4); g.lineTo(x0, y0); g.lineTo(x0 + v.s, y0); g.lineTo(x0 + v.s, y0 - 4); g.stroke();
  g.fillStyle = '#aab'; g.fillText('1 m', x0 + v.s + 6, y0 + 3);
}

function label(v, text, x, y, color = '#aab') {
  v.g.fillStyle = color; v.g.fillText(text, x, y);
}

// Forwarder drawing sizes (not model parameters, drawing only): height of the base
// COM (frame 0) above the ground with undeflected tires (the model's default
// wheel_depth, docs/models.md F13), tire radius, and the chassis box around frame 0.
// Tire positions are the model's spacings l_pitch = 3.048 m, l_roll = 3.124 m
// (Sec 4.3), the per-tire stiffness k_z/4 = 482 946 N/m (Table 4.2) turns a
// published wheel load into its deflection.
const FW = {
  comHeight: 1.2, tireR: 0.7, halfPitch: 3.048 / 2, halfRoll: 3.124 / 2,
  box: [-3.2, 3.2, -0.3, 0.5], kTire: 482946,
};
const DEFLECTION_GAIN = 3; // tire squash drawn 3x so centimetres show
const STABILITY_WARN = 0.15; // rad, the model's default stability_warn (F15)

export function drawForwarder(canvas, f) {
  const [bz, roll, pitch] = f.base || [0, 0, 0];
  const loads = f.wheel_load || [0, 0, 0, 0]; // FL, RL, RR, FR
  const contact = f.wheel_contact ?? 15;
  // The crane in its own vertical plane (radial distance from the swing
  // axis, height): reach and height are true whatever the swing angle.
  const fr = f.frames || [];
  const pts = [];
  for (let i = 0; i + 2 < fr.length; i += 3) pts.push([Math.hypot(fr[i], fr[i + 1]) * Math.sign(fr[i] || 1), fr[i + 2]]);
  const zg0 = -FW.comHeight; // level ground under the machine's home (world z; z = 0 is frame 0 at home)
  const v = fitView(canvas, [-4.5, 11, zg0 - 0.6, 7], pts);
  v.g.clearRect(0, 0, v.w, v.h);
  // Chassis: frame 0 lifted by the bounce and pitched (Rw0 = Ry(qy) Rx(qx),
  // side view: x' = x cos + z sin, z' = -x sin + z cos).
  const c = Math.cos(pitch), s = Math.sin(pitch);
  const P = (x, z) => [x * c + z * s, -x * s + z * c + bz];
  // The ground: the line through the wheels' contact points (each wheel's
  // bottom point less its deflection load/k), front and rear pairs averaged;
  // a pair with no loaded wheel keeps level ground there. This shows slopes
  // and the terrain under the machine as the model sees it.
  const gz = (front) => {
    const ids = front ? [0, 3] : [1, 2];
    let sum = 0, n = 0;
    for (const i of ids) if (contact & (1 << i)) { sum += loads[i] / FW.kTire; n++; }
    const [, zb] = P(front ? FW.halfPitch : -FW.halfPitch, -FW.comHeight);
    return n ? zb + sum / n : null;
  };
  const [xf] = P(FW.halfPitch, -FW.comHeight), [xr] = P(-FW.halfPitch, -FW.comHeight);
  let zf = gz(true), zr = gz(false);
  if (zf === null && zr === null) zf = zr = zg0;
  else if (zf === null) zf = zr;
  else if (zr === null) zr = zf;
  const slope = (zf - zr) / (xf - xr || 1);
  const zAt = (x) => zr + slope * (x - xr);
  v.g.fillStyle = '#2a2520';
  v.g.beginPath();
  v.g.moveTo(v.X(-1e3), v.Z(zAt(-1e3))); v.g.lineTo(v.X(1e3), v.Z(zAt(1e3)));
  v.g.lineTo(v.X(1e3), v.h + 1e4); v.g.lineTo(v.X(-1e3), v.h + 1e4); v.g.closePath(); v.g.fill();
  line(v, [[-1e3, zAt(-1e3)], [1e3, zAt(1e3)]], '#6a5a48', 1);
  const [x0, x1, z0, z1] = FW.box;
  line(v, [P(x0, z0), P(x1, z0), P(x1, z1), P(x0, z1), P(x0, z0)], '#8a8', 2);
  // Tires: hub fixed to the chassis at wheel height; squashed by the wheel
  // pair's deflection (drawn DEFLECTION_GAIN times), red when lifted.
  const defl = [];
  for (const front of [true, false]) {
    const xt = front ? FW.halfPitch : -FW.halfPitch, ids = front ? [0, 3] : [1, 2];
    const [hx, hz] = P(xt, -FW.comHeight + FW.tireR);
    const d = ids.reduce((a, i) => a + loads[i], 0) / 2 / FW.kTire;
    defl.push(d);
    const lifted = ids.every((i) => !(contact & (1 << i)));
    const hzDrawn = hz + d - DEFLECTION_GAIN * d;
    v.g.save();
    v.g.beginPath(); v.g.rect(0, 0, v.w, v.Z(zAt(hx))); v.g.clip();
    v.g.fillStyle = lifted ? '#5a2020' : '#30343a'; v.g.strokeStyle = lifted ? '#f66' : '#999';
    v.g.lineWidth = 2;
    v.g.beginPath(); v.g.arc(v.X(hx), v.Z(hzDrawn), FW.tireR * v.s, 0, 2 * Math.PI); v.g.fill(); v.g.stroke();
    v.g.restore();
    dot(v, hx, hzDrawn, 2, '#999');
  }
  if (pts.length) {
    line(v, pts, '#fc6', 4);
    pts.forEach(([x, z]) => dot(v, x, z, 3, '#fff'));
    const [hx, hz] = pts[pts.length - 1];
    const tf = f.tool_force || [0, 0, 0];
    dot(v, hx, hz, 7, tf[2] > 0 ? '#f44' : '#f84'); // the grapple, red while on the ground
  }
  // Top view inset: the wheel rectangle (loaded wheels filled, lifted ones
  // hollow red), the centre of mass of machine plus load, and the swing.
  const q = f.q || [];
  const cx = v.w - 80, cy = 48, k = 9;
  const wheelXY = [[1, 1], [-1, 1], [-1, -1], [1, -1]];
  v.g.strokeStyle = '#8a8'; v.g.lineWidth = 1;
  v.g.strokeRect(cx - FW.halfPitch * k, cy - FW.halfRoll * k, 2 * FW.halfPitch * k, 2 * FW.halfRoll * k);
  wheelXY.forEach(([sx, sy], i) => {
    const on = contact & (1 << i), X = cx + sx * FW.halfPitch * k, Y = cy - sy * FW.halfRoll * k;
    v.g.beginPath(); v.g.arc(X, Y, 4, 0, 2 * Math.PI);
    if (on) { v.g.fillStyle = '#999'; v.g.fill(); } else { v.g.strokeStyle = '#f66'; v.g.stroke(); }
    v.g.textAlign = sx > 0 ? 'left' : 'right';
    label(v, `${(loads[i] / 1000).toFixed(0)} kN`, X + sx * 7, Y + (sy > 0 ? -4 : 10));
  });
  if (f.com) {
    v.g.fillStyle = '#6cf'; v.g.beginPath();
    v.g.arc(cx + f.com[0] * k, cy - f.com[1] * k, 3, 0, 2 * Math.PI); v.g.fill();
  }
  if (q.length) {
    v.g.strokeStyle = '#fc6'; v.g.lineWidth = 2;
    v.g.beginPath(); v.g.moveTo(cx, cy); v.g.lineTo(cx + 24 * Math.cos(q[0]), cy - 24 * Math.sin(q[0])); v.g.stroke();
  }
  v.g.textAlign = 'center';
  label(v, `top view · swing ${((q[0] || 0) * 180 / Math.PI).toFixed(1)}° · COM`, cx, cy + FW.halfRoll * k + 26);
  v.g.textAlign = 'left';
  label(v, 'side view in the crane plane', 8, 14);
  label(v, `base: roll ${(roll * 180 / Math.PI).toFixed(2)}°  pitch ${(pitch * 180 / Math.PI).toFixed(2)}°  ` +
    `bounce ${(bz * 1000).toFixed(1)} mm`, 8, 30);
  label(v, `tire deflection: front ${(defl[0] * 1000).toFixed(0)} mm, rear ${(defl[1] * 1000).toFixed(0)} mm ` +
    `(drawn ×${DEFLECTION_GAIN})`, 8, 46);
  // Stability: the force-angle margin (docs/models.md F15) as a bar, amber
  // below the warning margin, and the overturned end state.
  if (typeof f.stability === 'number') {
    const th = f.stability, full = 1.0, bw = 120, x = 8, y = 56;
    const frac = Math.max(0, Math.min(1, th / full));
    v.g.strokeStyle = '#667'; v.g.strokeRect(x, y, bw, 8);
    v.g.fillStyle = th < 0 ? '#f44' : th < STABILITY_WARN ? '#fb3' : '#6c6';
    v.g.fillRect(x, y, bw * frac, 8);
    label(v, `tip-over margin ${(th * 180 / Math.PI).toFixed(1)}°` +
      (f.stability_warnings ? `  (warnings ${f.stability_warnings})` : ''), x + bw + 8, y + 8);
  }
  if (f.overturned) {
    v.g.save();
    v.g.fillStyle = '#f44'; v.g.font = 'bold 20px sans-serif';
    v.g.fillText('OVERTURNED — reset to continue', 8, 96);
    v.g.restore();
  }
  scaleBar(v);
}

const SHOVEL_PHASES = ['empty', 'digging', 'loaded', 'dumping']; // obs "phase" (shovel.c)

export function drawShovel(canvas, f) {
  const xz = (p) => (p ? [p[0], p[2]] : [0, 0]);
  const foot = xz(f.boom_foot), sheave = xz(f.sheave), saddle = xz(f.saddle);
  const axis = xz(f.handle_axis), bucket = xz(f.bucket);
  // The floor is the work-site origin (pile toe) when the state has one.
  const floor = f.pile_toe ? f.pile_toe[2] : 0;
  const v = fitView(canvas, [-8, 26, floor - 1, 17], [foot, sheave, saddle, axis, bucket], 2);
  v.g.clearRect(0, 0, v.w, v.h);
  ground(v, floor);
  // Pile: from the toe, the face at the angle of repose up to the bench height.
  if (f.pile_toe) {
    const [tx, tz] = xz(f.pile_toe);
    const hgt = f.pile_height || 10, b = f.pile_beta || 0.7;
    const top = tx + hgt / Math.tan(b);
    v.g.fillStyle = '#5a4632';
    v.g.beginPath();
    v.g.moveTo(v.X(tx), v.Z(tz)); v.g.lineTo(v.X(top), v.Z(tz + hgt)); v.g.lineTo(v.w, v.Z(tz + hgt));
    v.g.lineTo(v.w, v.Z(tz)); v.g.closePath(); v.g.fill();
  }
  // House and crawlers: drawing sizes only (the model has none).
  line(v, [[-6, floor], [4, floor], [4, floor + 1.5], [-6, floor + 1.5], [-6, floor]], '#777', 2);
  line(v, [[-5, floor + 1.5], [3, floor + 1.5], [3, 5], [-5, 5], [-5, floor + 1.5]], '#8a8', 2);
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
  const phase = SHOVEL_PHASES[f.phase] ?? (f.phase ?? '–');
  label(v, 'side view: boom (yellow), handle (blue), hoist rope, dipper', 8, 14);
  label(v, `payload ${((f.payload || 0) / 1000).toFixed(1)} t · fill ${(fill * 100).toFixed(0)} % · ${phase}`, 8, 30);
  scaleBar(v);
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

// Which series the two plots show, per machine:
// [title, field, scale, series labels, unit of each series after scaling].
export const PLOTS = {
  forwarder: [['actuator pressure difference dp', 'dp', 1e-6, ['swing', 'boom', 'stick'], ['MPa', 'MPa', 'MPa']],
              ['actuator force', 'actuator_force', 1e-3, ['swing', 'boom', 'stick'], ['kN·m', 'kN', 'kN']]],
  shovel: [['armature current', 'current', 1e-3, ['swing', 'hoist', 'crowd'], ['kA', 'kA', 'kA']],
           ['bucket force', 'bucket_force', 1e-3, ['Fx5 cutting', 'Fz5 handle'], ['kN', 'kN']]],
  default: [['position x', 'x', 1, ['x'], ['m']], ['velocity v', 'v', 1, ['v'], ['m/s']]],
};
