// conn.js — the fieldsim.v1 connection: requests with ids, replies matched
// back, reconnect with backoff and session resume (the gateway hands back
// subscriptions and the lease within its grace period).
export class Connection {
  constructor(url, token) {
    this.url = url;
    this.token = token;
    this.session = null;
    this.nextId = 1;
    this.pending = new Map();
    this.handlers = { state: [], directory: [], event: [], status: [], hello: [] };
    this.backoff = 250;
    this.open();
  }

  on(type, fn) { this.handlers[type].push(fn); }
  emit(type, arg) { for (const fn of this.handlers[type]) fn(arg); }

  open() {
    this.emit('status', 'connecting');
    const ws = new WebSocket(this.url, 'fieldsim.v1');
    this.ws = ws;
    ws.onopen = async () => {
      this.backoff = 250;
      const hello = { token: this.token };
      if (this.session) hello.session = this.session;
      try {
        const r = await this.request('hello', hello);
        this.session = r.session;
        this.emit('status', r.resumed ? 'resumed' : 'connected');
        this.emit('hello', r);
      } catch (e) {
        this.emit('status', 'refused: ' + e.message);
      }
    };
    ws.onmessage = (ev) => {
      const m = JSON.parse(ev.data);
      if (m.type === 'state') return this.emit('state', m);
      if (m.type === 'directory') return this.emit('directory', m);
      if (m.type === 'event') return this.emit('event', m);
      const p = this.pending.get(m.id);
      if (!p) return;
      this.pending.delete(m.id);
      if (m.type === 'error') p.reject(Object.assign(new Error(m.message), { code: m.code }));
      else p.resolve(m);
    };
    ws.onclose = () => {
      for (const p of this.pending.values()) p.reject(new Error('disconnected'));
      this.pending.clear();
      this.emit('status', 'disconnected');
      setTimeout(() => this.open(), this.backoff);
      this.backoff = Math.min(this.backoff * 2, 4000);
    };
  }

  get ready() { return this.ws && this.ws.readyState === WebSocket.OPEN; }

  request(op, fields = {}) {
    const id = this.nextId++;
    return new Promise((resolve, reject) => {
      if (!this.ready) return reject(new Error('not connected'));
      this.pending.set(id, { resolve, reject });
      this.ws.send(JSON.stringify({ op, id, ...fields }));
    });
  }

  // Commands are fire-and-forget (no id): the state's seq acknowledges them.
  send(op, fields = {}) {
    if (this.ready) this.ws.send(JSON.stringify({ op, ...fields }));
  }
}
