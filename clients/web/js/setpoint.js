// setpoint.js — the station's own joint targets in set-point mode (forwarder):
// the sticks move them from where the machine's set-point is, at `rate` rad/s
// for a full stick.
//
// The model clamps a commanded set-point to the joint's set-point limits and
// echoes what it took in the state's `setpoint`, with bit i of `limit_flags`
// set while joint i's target is held at a limit (docs/models.md). The limits
// themselves are instance parameters the protocol does not send, so the
// station takes the echo as its bound: when a state says joint i was held at
// a limit for a command whose target lay above (below) the echo, the own
// target comes back to the echo if it is above (below) it. Without that,
// holding a stick against a limit wound the station's target on past it,
// and the arm did not move back until the stick had unwound all of that.
// Nothing is remembered beyond the latest state: a limit the echo no longer
// shows (a fault that held the set-point there has been cleared) bounds
// nothing.
//
// Pure state, no DOM: stepped by main.js's command loop, tested by
// tests/browser/setpoint.test.mjs.
export class SetpointTarget {
  constructor(rate) {
    this.rate = rate; // rad/s at full stick
    this.forget();
  }

  // A new instance or a new attach: nothing known.
  forget() {
    this.v = null; // the targets, or null before the first command
    this.sent = new Map(); // seq -> the targets sent with it (the last 200)
  }

  // The targets for one tick: start from `from` (the echoed set-point, or
  // the pose) on the first; values[i] in [-1, 1] moves joint i by
  // values[i] * rate * dt.
  advance(from, values, dt) {
    if (!this.v) this.v = from.slice(0, 3);
    for (let i = 0; i < 3; i++) this.v[i] += (values[i] || 0) * this.rate * dt;
    return this.v.slice();
  }

  // The command with this seq carried `targets`.
  sentWith(seq, targets) {
    this.sent.set(seq, targets.slice(0, 3));
    if (this.sent.size > 200) this.sent.delete(this.sent.keys().next().value);
  }

  // A state: `seq` is the command in effect, `echo` its set-point as the
  // model took it, `flags` the model's limit_flags. A joint held at a limit
  // brings the own target back to the echo on the side the model cut off.
  echoed(seq, echo, flags) {
    const mine = this.sent.get(seq);
    if (!mine || !echo || !this.v) return;
    for (let i = 0; i < 3; i++) {
      if (!(flags & (1 << i))) continue;
      if (mine[i] > echo[i]) this.v[i] = Math.min(this.v[i], echo[i]);
      else if (mine[i] < echo[i]) this.v[i] = Math.max(this.v[i], echo[i]);
    }
  }
}
