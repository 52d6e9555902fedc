// conn.js — the fieldsim.v1 connection: requests with ids, replies matched
// back, reconnect with backoff and session resume (the gateway hands back
// subscriptions and the lease within its grace period).
//
// The token: typed into the page's login field (index.html, #login) and kept
// in this tab's sessionStorage only — never in the address bar, the history
// or a bookmark, gone when the tab closes — and sent only in hello. A token
// in the URL (?token=, as older links had) is taken out of the address bar
// and not used. A refused token is forgotten and the field shown again; no
// reconnect is tried with it (the gateway closes a connection after a few
// unknown tokens). Local mode (no tokens configured) needs no login.
const TOKEN_KEY = 'fieldsim.token';

function storage() {
  try { return window.sessionStorage; } catch (e) { return null; } // blocked storage
}

function scrubTokenFromAddressBar() {
  if (typeof location === 'undefined' || typeof history === 'undefined') return;
  const url = new URL(location.href);
  if (!url.searchParams.has('token')) return;
  url.searchParams.delete('token');
  history.replaceState(history.state, '', url.pathname + url.search + url.hash);
}

export class Connection {
  // The second argument (a token from the URL) is ignored: see above.
  constructor(url) {
    scrubTokenFromAddressBar();
    this.url = url;
    this.token = (storage() && storage().getItem(TOKEN_KEY)) || '';
    this.session = null;
    this.nextId = 1;
    this.pending = new Map();
    this.handlers = { state: [], directory: [], event: [], status: [], hello: [] };
    this.backoff = 250;
    this.awaitingLogin = false;
    this.bindLogin();
    this.open();
  }

  on(type, fn) { this.handlers[type].push(fn); }
  emit(type, arg) { for (const fn of this.handlers[type]) fn(arg); }

  bindLogin() {
    if (typeof document === 'undefined') return;
    const form = document.getElementById('login');
    const input = document.getElementById('login-token');
    const logout = document.getElementById('logout');
    if (form && input) {
      form.addEventListener('submit', (ev) => {
        ev.preventDefault();
        this.login(input.value.trim());
        input.value = '';
      });
    }
    if (logout) logout.addEventListener('click', () => this.logout());
  }

  showLogin(on, note) {
    if (typeof document === 'undefined') return;
    const form = document.getElementById('login');
    const logout = document.getElementById('logout');
    const msg = document.getElementById('login-note');
    if (form) form.hidden = !on;
    if (msg) msg.textContent = note || '';
    if (logout) logout.hidden = on || !this.token;
    if (on) {
      const input = document.getElementById('login-token');
      if (input) input.focus();
    }
  }

  // A new token from the login field: remember it for this tab and start a
  // fresh connection with it (a fresh session: the role may differ).
  login(token) {
    if (!token) return;
    this.token = token;
    if (storage()) storage().setItem(TOKEN_KEY, token);
    this.session = null;
    this.awaitingLogin = false;
    this.showLogin(false);
    this.reconnectNow();
  }

  logout() {
    this.token = '';
    if (storage()) storage().removeItem(TOKEN_KEY);
    this.session = null;
    this.reconnectNow();
  }

  reconnectNow() {
    this.backoff = 250;
    if (this.ws && this.ws.readyState <= WebSocket.OPEN) this.ws.close(1000, 'login');
    else this.open();
  }

  open() {
    this.emit('status', 'connecting');
    const ws = new WebSocket(this.url, 'fieldsim.v1');
    this.ws = ws;
    ws.onopen = async () => {
      this.backoff = 250;
      const hello = {};
      if (this.token) hello.token = this.token;
      if (this.session) hello.session = this.session;
      try {
        const r = await this.request('hello', hello);
        this.session = r.session;
        this.showLogin(false);
        this.emit('status', r.resumed ? 'resumed' : 'connected');
        this.emit('hello', r);
      } catch (e) {
        if (e.code === 'unauthenticated') {
          // Forget a token the gateway does not know; ask for one.
          this.token = '';
          if (storage()) storage().removeItem(TOKEN_KEY);
          this.session = null;
          this.awaitingLogin = true;
          this.showLogin(true, hello.token ? 'token refused' : '');
          this.emit('status', 'login needed');
          ws.close(1000, 'login needed');
        } else {
          this.emit('status', 'refused: ' + e.message);
        }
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
      if (this.ws !== ws) return; // replaced already
      if (this.awaitingLogin) return; // until the login field is used
      this.emit('status', 'disconnected');
      setTimeout(() => { if (this.ws === ws) this.open(); }, this.backoff);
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
