#!/usr/bin/env python3
"""The container deployment, built and run for real (docker/).

Needs root and a Docker engine: installs docker.io and docker-compose when
missing, starts dockerd when none runs (networks on 198.19.0.0/16, the
benchmark range) and stops what it started, by pid. Without root it says so
and exits 77 (ctest: skipped).

  1. the base image (scripts/docker-base.sh, cached) and the image
     (docker/Dockerfile; build time and size printed as figures);
  2. one container with a tokens file and a self-signed certificate as
     mounted secrets: /healthz, Docker's health status "healthy", a
     WebSocket client logs in with its token over wss and drives an
     instance, and so does an operator in headless Chromium through the
     station's login field; it refuses to start with no tokens or with an
     example token;
  3. docker/compose.yaml: a client drives an instance on each sim host
     through the gateway; `docker kill` of one sim host: its instances leave
     the directory within a bound, the other host's keep running; `down`
     leaves no container, network or volume of the project.
"""
import asyncio
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
SRC = os.path.abspath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, os.path.join(HERE, "..", "gateway"))
DOCKER = "/usr/bin/docker"  # Debian's docker.io client
GONE_BOUND_S = 30.0  # Cyclone's 10 s lease + directory period + gateway poll, generously
TAG = "fieldsim-test-%d" % os.getpid()


def sh(*cmd, check=True, timeout=900, **kw):
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                       timeout=timeout, **kw)
    if check and r.returncode != 0:
        raise AssertionError("%s failed (%d):\n%s" % (" ".join(cmd), r.returncode, r.stdout[-3000:]))
    return r


def engine():
    """A running Docker engine; returns the dockerd Popen this test started, or None."""
    if not os.path.exists(DOCKER) or not shutil.which("docker-compose"):
        print("container: installing docker.io docker-compose")
        sh("apt-get", "install", "-y", "-qq", "--no-install-recommends", "docker.io",
           "docker-compose", env=dict(os.environ, DEBIAN_FRONTEND="noninteractive"))
    if sh(DOCKER, "info", check=False, timeout=30).returncode == 0:
        return None
    log = open("/tmp/%s-dockerd.log" % TAG, "w")
    d = subprocess.Popen(["/usr/sbin/dockerd", "--bip", "198.19.255.1/24",
                          "--default-address-pool", "base=198.19.0.0/17,size=24",
                          "--pidfile", "/run/%s-dockerd.pid" % TAG], stdout=log, stderr=log)
    deadline = time.monotonic() + 60
    while sh(DOCKER, "info", check=False, timeout=30).returncode != 0:
        if d.poll() is not None or time.monotonic() > deadline:
            raise RuntimeError("dockerd did not start (see %s)" % log.name)
        time.sleep(0.5)
    return d


def secrets(d, tokens):
    json.dump(tokens, open(os.path.join(d, "tokens.json"), "w"))
    sh("sh", os.path.join(SRC, "scripts", "make-selfsigned.sh"), d)
    for f in os.listdir(d):  # the image runs as its own user
        os.chmod(os.path.join(d, f), 0o644)
    os.chmod(d, 0o755)


def mounts(d):
    return ["-v", "%s/tokens.json:/run/secrets/fieldsim_tokens:ro" % d,
            "-v", "%s/cert.pem:/run/secrets/fieldsim_tls_cert:ro" % d,
            "-v", "%s/key.pem:/run/secrets/fieldsim_tls_key:ro" % d]


def published(name, port):
    out = sh(DOCKER, "port", name, "%d/tcp" % port).stdout
    return int(re.search(r"127\.0\.0\.1:(\d+)", out).group(1))


def wait_healthy(name, timeout=90):
    deadline = time.monotonic() + timeout
    while True:
        st = sh(DOCKER, "inspect", "-f", "{{.State.Health.Status}}", name).stdout.strip()
        if st == "healthy":
            return
        assert st in ("starting", "healthy"), "%s is %s:\n%s" % (
            name, st, sh(DOCKER, "logs", name, check=False).stdout[-2000:])
        assert time.monotonic() < deadline, "%s not healthy in %d s" % (name, timeout)
        time.sleep(0.5)


async def connect(port, token):
    from gwclient import Client

    class H:
        scheme = "wss"
        url = "wss://127.0.0.1:%d/" % port
    c = await Client.connect(H, token=token)
    assert c.hello["type"] == "reply", c.hello
    return c


async def drive(c, server=None, what=""):
    opts = {"server": server} if server else {}
    iid = (await c.ok("create", model="forwarder", params={"control": "joystick"},
                      options=opts))["instance"]
    await c.ok("subscribe", instance=iid, rate=50, fields=["q"])
    await c.ok("take_control", instance=iid)
    first = await c.wait_state(lambda s: s["instance"] == iid, timeout=20, what="a state " + what)
    deadline = time.monotonic() + 20
    seq = 0
    while True:
        seq += 1
        await c.ok("command", instance=iid, seq=seq, fields={"axis": [0.8, 0, 0]})
        s = c.states[-1]
        if s["instance"] == iid and s["seq"] >= 1 and abs(s["fields"]["q"][0] - first["fields"]["q"][0]) > 0.01:
            await c.ok("command", instance=iid, seq=seq + 1, fields={"axis": [0, 0, 0]})
            return iid
        assert time.monotonic() < deadline, "the swing did not move " + what
        await asyncio.sleep(0.05)


def browser_step(port, token):
    """Log in through the station in headless Chromium and drive an instance
    (container_station.mjs; playwright-core from the browser test's lock file)."""
    node, npm = shutil.which("node"), shutil.which("npm")
    if not node or not npm or not os.path.exists("/usr/bin/chromium"):
        print("container: browser step SKIPPED: needs node, npm and /usr/bin/chromium")
        return
    work = os.path.join(os.getcwd(), "station-browser")
    os.makedirs(work, exist_ok=True)
    for f in ("package.json", "package-lock.json"):
        shutil.copy(os.path.join(SRC, "tests", "browser", f), work)
    shutil.copy(os.path.join(HERE, "container_station.mjs"), work)
    if not os.path.isdir(os.path.join(work, "node_modules", "playwright-core")):
        sh(npm, "ci", "--no-audit", "--no-fund", "--loglevel=error", cwd=work)
    r = sh(node, "container_station.mjs", cwd=work, timeout=180,
           env=dict(os.environ, URL="https://127.0.0.1:%d/" % port, TOKEN=token))
    print("container: " + r.stdout.strip().splitlines()[-1])


async def single(image, d, admin):
    name = TAG + "-one"
    sh(DOCKER, "run", "-d", "--name", name, "-p", "127.0.0.1::8080", *mounts(d), image)
    try:
        wait_healthy(name)
        print("container: health status healthy")
        port = published(name, 8080)
        import ssl
        import urllib.request
        ctx = ssl.create_default_context()
        ctx.check_hostname, ctx.verify_mode = False, ssl.CERT_NONE
        with urllib.request.urlopen("https://127.0.0.1:%d/healthz" % port, context=ctx,
                                    timeout=10) as r:
            assert r.read() == b"ok\n"
        c = await connect(port, admin)
        iid = await drive(c, what="in the single container")
        print("container: logged in over wss with the mounted token, drove instance %s" % iid)
        await c.close()
        browser_step(port, admin)
    finally:
        sh(DOCKER, "rm", "-f", name, check=False)
    # refusals: no tokens, an example token
    r = sh(DOCKER, "run", "--rm", image, check=False, timeout=60)
    assert r.returncode != 0 and "tokens" in r.stdout, "started without tokens:\n" + r.stdout
    ex = tempfile.mkdtemp(prefix="fs-ex-")
    secrets(ex, [{"token": "example-admin-token", "role": "admin", "name": "x"}])
    r = sh(DOCKER, "run", "--rm", *mounts(ex), image, check=False, timeout=60)
    shutil.rmtree(ex)
    assert r.returncode != 0 and "example" in r.stdout, "started with an example token:\n" + r.stdout
    print("container: refuses to start without tokens and with an example token")


async def compose(image, d, admin):
    proj = TAG.replace("-", "")
    env = dict(os.environ, FIELDSIM_IMAGE=image, FIELDSIM_SECRETS=d, FIELDSIM_PORT="127.0.0.1:0",
               FIELDSIM_SUBNET="198.19.%d.0/24" % (200 + os.getpid() % 50))
    dc = ["docker-compose", "-p", proj, "-f", os.path.join(SRC, "docker", "compose.yaml")]
    sh(*dc, "up", "-d", env=env)
    try:
        names = {s: "%s_%s_1" % (proj, s) for s in ("sim-a", "sim-b", "gateway")}
        for n in names.values():
            wait_healthy(n)
        c = await connect(published(names["gateway"], 8080), admin)
        deadline = time.monotonic() + 40
        while len((await c.ok("list_servers"))["servers"]) < 2:
            assert time.monotonic() < deadline, "the gateway does not see both sim hosts"
            await asyncio.sleep(0.5)
        servers = sorted(s["name"] for s in (await c.ok("list_servers"))["servers"])
        own = {s: await drive(c, s, "on server " + s) for s in servers}
        print("container: compose: drove an instance on each sim host through the gateway: %s" % own)
        sh(DOCKER, "kill", names["sim-a"])
        t0 = time.monotonic()
        killed = next(s for s, i in own.items() if (int(i) >> 32) == 1)
        while True:
            ids = [i["id"] for i in (await c.ok("list_instances"))["instances"]]
            if all((int(i) >> 32) != 1 for i in ids):
                break
            assert time.monotonic() - t0 < GONE_BOUND_S, "sim-a's instances still listed"
            await asyncio.sleep(0.25)
        other = [i for s, i in own.items() if s != killed][0]
        assert other in ids, "sim-b's instance went too"
        n0 = len([s for s in c.states if s["instance"] == other])
        await asyncio.sleep(1.0)
        assert len([s for s in c.states if s["instance"] == other]) > n0, "sim-b stopped"
        print("container: docker kill sim-a: its instances left in %.1f s (bound %.0f s); "
              "sim-b keeps running" % (time.monotonic() - t0, GONE_BOUND_S))
        await c.close()
    finally:
        sh(*dc, "down", "-v", "--remove-orphans", env=env, check=False)
    left = [sh(DOCKER, kind, "ls", "-q", "--filter", "label=com.docker.compose.project=" + proj).stdout.strip()
            for kind in ("container", "network", "volume")]
    assert left == ["", "", ""], "down left: %s" % left
    assert not sh(DOCKER, "ps", "-aq", "--filter", "name=" + proj).stdout.strip()
    print("container: compose down left no container, network or volume")


def main():
    if os.geteuid() != 0:
        print("test_container: SKIPPED: Docker needs root here")
        return 77
    d = None
    try:
        d = engine()
    except Exception as e:  # an engine that cannot run here is a skip, said loudly
        print("test_container: SKIPPED: no Docker engine can run here: %s" % e)
        return 77
    image = "fieldsim:test"
    tmp = tempfile.mkdtemp(prefix="fs-ct-")
    try:
        t = time.monotonic()
        sh("sh", os.path.join(SRC, "scripts", "docker-base.sh"))
        t_base = time.monotonic() - t
        t = time.monotonic()
        sh(DOCKER, "build", "-f", os.path.join(SRC, "docker", "Dockerfile"), "-t", image, SRC)
        t_build = time.monotonic() - t
        size = int(sh(DOCKER, "image", "inspect", "-f", "{{.Size}}", image).stdout.strip())
        print("container: FIGURE base image %.0f s (cached after the first run), image build "
              "%.0f s (layer cache as found), image size %.1f MB" % (t_base, t_build, size / 1e6))
        admin = os.urandom(24).hex()
        secrets(tmp, [{"token": admin, "role": "admin", "name": "instructor"}])
        asyncio.run(single(image, tmp, admin))
        asyncio.run(compose(image, tmp, admin))
        return 0
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
        if d is not None:
            d.send_signal(signal.SIGTERM)
            d.wait(timeout=60)


if __name__ == "__main__":
    sys.exit(main())
