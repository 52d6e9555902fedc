"""A closed-loop crane controller in Python, in lock-step: each cycle reads
the forwarder's boom angle, computes a proportional joystick command toward
a target angle and asks the server for the next 10 steps.

    python3 examples/crane_lockstep.py ws://127.0.0.1:8080/ [TOKEN]
"""
import asyncio
import sys

sys.path.insert(0, __import__("os").path.join(__import__("os").path.dirname(__file__), ".."))
import fieldsim  # noqa: E402

TARGET = 0.3  # rad, boom angle q[1]
GAIN = 2.0    # joystick per rad of error (DEFAULT for the example)


async def main(url, token):
    async with await fieldsim.connect(url, token) as sim:
        iid = await sim.create("forwarder", params={"control": "joystick"}, paused=True)
        await sim.take_control(iid)
        await sim.lockstep(iid, on=True, timeout=5)
        state = await sim.step(iid, 1)
        for cycle in range(200):
            err = TARGET - state.fields["q"][1]
            await sim.command(iid, axis=[0.0, max(-1.0, min(1.0, GAIN * err)), 0.0])
            state = await sim.step(iid, 10)
        print("boom angle %.4f rad after %d steps (target %.2f)" %
              (state.fields["q"][1], state.step, TARGET))
        await sim.destroy(iid)
        return state


if __name__ == "__main__":
    asyncio.run(main(sys.argv[1], sys.argv[2] if len(sys.argv) > 2 else None))
