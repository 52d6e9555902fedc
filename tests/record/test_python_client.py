"""The Python client (clients/python/fieldsim) against a real fieldsimd:
directory, create/destroy, lease, commands, subscribe as an async iterator,
typed errors with the protocol's codes, lock-step step(), record().

Usage: test_python_client.py --fieldsimd BIN --model BIN
"""
import argparse
import asyncio
import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "clients", "python"))
sys.path.insert(0, HERE)
import fieldsim  # noqa: E402
import test_record_ws as rw  # noqa: E402  (start_server and the tokens)


class PythonClient(unittest.TestCase):
    def test_client(self):
        with tempfile.TemporaryDirectory() as tmp:
            srv = rw.start_server(rw.config(tmp, {"state_hz": 50}), tmp)
            try:
                asyncio.run(self.session(srv, tmp))
            finally:
                srv.stop()
            out = subprocess.run([rw.MODEL, "replay", os.path.join(tmp, "py.mcap"), "--check"],
                                 capture_output=True, text=True, timeout=120)
            self.assertEqual(out.returncode, 0, out.stdout + out.stderr)

    async def session(self, srv, tmp):
        adm = await fieldsim.connect(srv.url, rw.ADMIN)
        obs = await fieldsim.connect(srv.url, rw.OBSERVER)
        self.assertEqual(adm.hello["role"], "admin")
        names = {m["name"] for m in await adm.list_models()}
        self.assertTrue({"forwarder", "shovel"} <= names, names)
        with self.assertRaises(fieldsim.Forbidden) as cm:
            await obs.create("shovel")
        self.assertEqual(cm.exception.code, "forbidden")
        with self.assertRaises(fieldsim.NotFound):
            await adm.destroy("999999")
        iid = await adm.create("forwarder", params={"control": "joystick"})
        self.assertIn(iid, [i["id"] for i in await adm.list_instances()])
        await adm.take_control(iid)
        with self.assertRaises(fieldsim.LeaseHeld):
            other = await fieldsim.connect(srv.url, rw.ADMIN)
            try:
                await other.take_control(iid)
            finally:
                await other.close()
        with self.assertRaises(fieldsim.BadField):
            await adm.command(iid, no_such_field=1.0)
        await adm.command(iid, axis=[0.0, 0.4, 0.0])
        n = 0
        async for st in obs.subscribe(iid, rate=20):
            self.assertEqual(len(st.fields["q"]), 5)
            n += 1
            if n == 3:
                break
        r = await adm.record(iid, "start", name="py.mcap")
        self.assertEqual(r["path"], os.path.join(tmp, "py.mcap"))
        await asyncio.sleep(0.5)
        r = await adm.record(iid, "stop")
        self.assertGreater(r["messages"], 5)

        # Lock-step: a proportional boom controller in Python; every step()
        # returns the state at the end of its batch, exactly n steps on.
        ls = await adm.create("forwarder", params={"control": "joystick"}, paused=True)
        await adm.take_control(ls)
        await adm.lockstep(ls, on=True, timeout=5)
        st = await adm.step(ls, 1)
        target = st.fields["q"][1] + 0.2
        err0 = abs(target - st.fields["q"][1])
        for _ in range(150):
            prev = st.step
            err = target - st.fields["q"][1]
            await adm.command(ls, axis=[0.0, max(-1.0, min(1.0, 3.0 * err)), 0.0])
            st = await adm.step(ls, 10)
            self.assertEqual(st.step, prev + 10)
        err1 = abs(target - st.fields["q"][1])
        print("lock-step boom: error %.4f -> %.4f rad in %d steps" % (err0, err1, st.step))
        self.assertLess(err1, 0.5 * err0)
        await adm.destroy(ls)
        await adm.destroy(iid)
        await obs.close()
        await adm.close()


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--fieldsimd", required=True)
    ap.add_argument("--model", required=True)
    args, rest = ap.parse_known_args()
    rw.FIELDSIMD, rw.MODEL = args.fieldsimd, args.model
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)
