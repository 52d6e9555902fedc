"""fieldsim — a Python client of the fieldsim.v1 WebSocket protocol
(docs/protocol.md), on Debian's python3-websockets.

    import asyncio, fieldsim

    async def main():
        async with await fieldsim.connect("ws://127.0.0.1:8080/", token=None) as sim:
            iid = await sim.create("forwarder", params={"control": "joystick"})
            await sim.take_control(iid)
            await sim.command(iid, axis=[0.5, 0, 0])
            async for state in sim.subscribe(iid, rate=10):
                print(state.step, state.fields["q"])
                break

Errors from the server raise FieldsimError subclasses named after the
protocol's codes (Forbidden, NotFound, BadRequest, LeaseHeld, NoLease, ...),
with .code and .message.
"""
import asyncio
import itertools
import json

import websockets

__all__ = ["connect", "Client", "State", "FieldsimError", "SUBPROTOCOL"]
SUBPROTOCOL = "fieldsim.v1"


class FieldsimError(Exception):
    """An error reply: .code (the protocol's code), .message, .op."""

    code = "internal"

    def __init__(self, message, code=None, op=None):
        super().__init__(message)
        self.message = message
        self.op = op
        if code:
            self.code = code


def _error_class(code):
    name = "".join(p.capitalize() for p in code.split("_"))
    return type(name, (FieldsimError,), {"code": code})


# One class per code of docs/protocol.md "Errors".
_CODES = ["bad_json", "bad_request", "unknown_op", "unauthenticated", "forbidden", "not_found",
          "no_lease", "lease_held", "bad_field", "rate_limited", "limit", "unsupported",
          "backend", "internal"]
_ERRORS = {c: _error_class(c) for c in _CODES}
globals().update({cls.__name__: cls for cls in _ERRORS.values()})
__all__ += [cls.__name__ for cls in _ERRORS.values()]


def _raise(reply):
    cls = _ERRORS.get(reply.get("code"), FieldsimError)
    raise cls(reply.get("message", ""), reply.get("code"), reply.get("op"))


class State:
    """One state of an instance: .instance, .step, .t (s), .seq and .fields
    (every subscribed field by name; numpy arrays with numpy=True)."""

    __slots__ = ("instance", "step", "t", "seq", "fields")

    def __init__(self, msg, numpy=False):
        self.instance = msg.get("instance")
        self.step = msg.get("step")
        self.t = msg.get("t")
        self.seq = msg.get("seq")
        f = msg.get("fields", {})
        if numpy:
            import numpy as np  # optional
            f = {k: np.asarray(v) if isinstance(v, list) else v for k, v in f.items()}
        self.fields = f

    def __repr__(self):
        return "State(instance=%r, step=%r, t=%r)" % (self.instance, self.step, self.t)


class Client:
    """A connection (use connect()). Every method is a coroutine; replies are
    matched to requests by id; states go to the subscribers' queues."""

    def __init__(self, ws):
        self._ws = ws
        self._ids = itertools.count(1)
        self._pending = {}
        self._subs = {}
        self._seq = itertools.count(1)
        self._step_q = {}
        self._last_step = {}
        self.hello = None
        self._reader = asyncio.get_event_loop().create_task(self._read())

    async def _read(self):
        try:
            async for text in self._ws:
                m = json.loads(text)
                if m.get("type") == "state":
                    for q in self._subs.get(m.get("instance"), ()):
                        q.put_nowait(m)
                elif "id" in m and m["id"] in self._pending:
                    self._pending.pop(m["id"]).set_result(m)
        except websockets.ConnectionClosed:
            pass
        finally:
            for fut in self._pending.values():
                if not fut.done():
                    fut.set_exception(ConnectionError("connection closed"))
            for qs in self._subs.values():
                for q in qs:
                    q.put_nowait(None)

    async def call(self, op, timeout=10.0, **fields):
        """Send one request and return its reply (a dict); raise on an error."""
        rid = next(self._ids)
        msg = {"op": op, "id": rid}
        msg.update({k: v for k, v in fields.items() if v is not None})
        fut = asyncio.get_event_loop().create_future()
        self._pending[rid] = fut
        await self._ws.send(json.dumps(msg))
        reply = await asyncio.wait_for(fut, timeout)
        if reply.get("type") == "error":
            _raise(reply)
        return reply

    # directory
    async def list_instances(self):
        return (await self.call("list_instances"))["instances"]

    async def list_models(self):
        return (await self.call("list_models"))["models"]

    async def list_servers(self):
        return (await self.call("list_servers"))["servers"]

    # lifecycle and time control (admin)
    async def create(self, model, params=None, **options):
        return (await self.call("create", model=model, params=params,
                                options=options or None))["instance"]

    async def destroy(self, instance):
        await self.call("destroy", instance=instance)

    async def pause(self, instance):
        await self.call("pause", instance=instance)

    async def resume(self, instance):
        await self.call("resume", instance=instance)

    async def reset(self, instance):
        await self.call("reset", instance=instance)

    async def set_rtf(self, instance, rtf):
        await self.call("set_rtf", instance=instance, rtf=rtf)

    async def lockstep(self, instance, on=True, timeout=None):
        await self.call("lockstep", instance=instance, on=on, timeout=timeout)

    # control
    async def take_control(self, instance, force=False):
        await self.call("take_control", instance=instance, force=force or None)

    async def release_control(self, instance):
        await self.call("release_control", instance=instance)

    async def command(self, instance, events=None, **fields):
        """Command fields by name (the rest keep their values)."""
        await self.call("command", instance=instance, seq=next(self._seq), fields=fields,
                        events=events)

    async def step(self, instance, n=1, timeout=10.0):
        """Lock-step (or paused): advance n steps and return the state at the
        end of the batch, which the server always publishes. The first call
        subscribes this client to every publication of the instance."""
        q = self._step_q.get(instance)
        if q is None:
            q = self._step_q[instance] = asyncio.Queue()
            self._subs.setdefault(instance, []).append(q)
            await self.call("subscribe", instance=instance, rate=0)
        last = self._last_step.get(instance)
        if last is None:
            last = next((i.get("step") for i in await self.list_instances()
                         if str(i.get("id")) == str(instance)), 0)
        while not q.empty():
            m = q.get_nowait()
            if m is not None:
                last = max(last, m.get("step", 0))
        await self.call("step", instance=instance, n=n)
        while True:
            m = await asyncio.wait_for(q.get(), timeout)
            if m is None:
                raise ConnectionError("connection closed")
            if m.get("step", 0) >= last + n:
                self._last_step[instance] = m["step"]
                return State(m)

    async def subscribe(self, instance, rate=30, fields=None, numpy=False):
        """Async iterator of State; ends when the connection closes."""
        q = asyncio.Queue()
        self._subs.setdefault(instance, []).append(q)
        await self.call("subscribe", instance=instance, rate=rate, fields=fields)
        try:
            while True:
                m = await q.get()
                if m is None:
                    return
                yield State(m, numpy=numpy)
        finally:
            self._subs[instance].remove(q)

    # recording (admin; docs/recording.md)
    async def record(self, instance, action="start", name=None, state_hz=None):
        return await self.call("record", instance=instance, action=action, name=name,
                               state_hz=state_hz)

    async def replay(self, name, rtf=1.0, source=None):
        return (await self.call("replay", name=name, rtf=rtf, source=source))["instance"]

    async def close(self):
        await self._ws.close()
        await self._reader

    async def __aenter__(self):
        return self

    async def __aexit__(self, *exc):
        await self.close()


async def connect(url, token=None, session=None):
    """Open a connection and say hello (token: the role's token, or None in
    the server's local mode). Returns a Client."""
    ws = await websockets.connect(url, subprotocols=[SUBPROTOCOL], max_size=2 ** 22)
    c = Client(ws)
    c.hello = await c.call("hello", token=token, session=session)
    return c
