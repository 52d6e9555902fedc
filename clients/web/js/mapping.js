// mapping.js — which stick moves which machine function, per machine. The
// table is shown on screen so the operator can see it.
// Input axes: 0 left x, 1 left y, 2 right x, 3 right y (all in [-1, 1]).
export const MAPPINGS = {
  forwarder: {
    axes: [
      { input: 0, name: 'swing (slew) — spool 1', target: 'swing', key: 'A / D', pad: 'left stick ←→' },
      { input: 1, name: 'boom lift — spool 2', target: 'boom', key: 'W / S', pad: 'left stick ↑↓' },
      { input: 3, name: 'stick (jib) — spool 3', target: 'stick', key: '↑ / ↓', pad: 'right stick ↑↓' },
    ],
    events: [{ name: 'reset', key: 'R', pad: 'start', what: 'restart the instance' }],
    // Set-point mode: sticks move the joint targets at this rate (rad/s).
    setpointRate: 0.4,
  },
  shovel: {
    axes: [
      { input: 0, name: 'swing', key: 'A / D', pad: 'left stick ←→' },
      { input: 1, name: 'hoist (rope)', key: 'W / S', pad: 'left stick ↑↓' },
      { input: 3, name: 'crowd (handle)', key: '↑ / ↓', pad: 'right stick ↑↓' },
    ],
    events: [{ name: 'trip', key: 'space', pad: 'A', what: 'trip the dipper door (dump)' }],
  },
  default: {
    axes: [{ input: 1, name: 'force (scaled ×50 N)', key: 'W / S', pad: 'left stick ↑↓' }],
    events: [],
  },
};

export function mappingFor(model) { return MAPPINGS[model] || MAPPINGS.default; }

// setpoint: the forwarder in set-point mode, where a stick moves a joint's
// target angle instead of a valve spool.
export function renderMapping(table, model, setpoint = false) {
  const m = mappingFor(model);
  const rows = [['function', 'keyboard', 'gamepad / screen']];
  for (const a of m.axes) rows.push([setpoint && a.target ? `${a.target} target angle` : a.name, a.key, a.pad]);
  for (const e of m.events) rows.push([e.name + ': ' + e.what, e.key, e.pad]);
  if (setpoint && m.setpointRate)
    rows.push([`set-point mode: full stick moves a target by ${(m.setpointRate * 180 / Math.PI).toFixed(0)}°/s`]);
  table.innerHTML = rows.map((r) => '<tr>' + r.map((c) => `<td${r.length === 1 ? ' colspan="3"' : ''}>${c}</td>`).join('') + '</tr>').join('');
}
