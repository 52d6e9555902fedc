#!/bin/sh
# test_install.sh BUILD_DIR SOURCE_DIR — the installed tree is self-contained.
#
# Installs BUILD_DIR into a temporary prefix (never the prefix it was
# configured for, so a compiled-in install path cannot be what makes it
# work: runtime files are found from the binaries' own location), and checks:
#   1. the controller example builds out of tree against it, once with
#      pkg-config (examples/Makefile) and once with find_package(fieldsim);
#   2. the installed fieldsimd, started from "/", serves the installed
#      station (byte-identical to clients/web/index.html) and /healthz;
#   3. both out-of-tree controllers drive an instance on that server over
#      DDS (one dig cycle, lock-step) and exit 0;
#   4. the installed fieldsim-model, run from "/", finds the shipped training
#      exercises by name (exercise list, check, and a scripted run recorded
#      and scored), byte-identical to exercises/ in the sources.
# Loopback only, a private DDS domain, port chosen by the server.
set -eu
BUILD=$(cd "$1" && pwd)
SRC=$(cd "$2" && pwd)
TMP=$(mktemp -d /tmp/fieldsim-install.XXXXXX)
SERVER_PID=""
cleanup() {
    if [ -n "$SERVER_PID" ]; then kill "$SERVER_PID" 2>/dev/null || true; wait "$SERVER_PID" 2>/dev/null || true; fi
    [ -n "${KEEP_TMP:-}" ] || rm -rf "$TMP"
}
trap cleanup EXIT INT TERM
fail() { echo "test_install: FAIL: $*" >&2; [ -f "$TMP/server.log" ] && sed 's/^/  server: /' "$TMP/server.log" >&2; exit 1; }

P="$TMP/prefix"
cmake --install "$BUILD" --prefix "$P" >/dev/null
PCDIR=$(dirname "$(find "$P" -name fieldsim-client.pc | head -n1)")
[ -n "$PCDIR" ] || fail "no fieldsim-client.pc installed"
LIBDIR=$(dirname "$PCDIR")

# 1a. pkg-config
mkdir "$TMP/pc" && cd "$TMP/pc"
PKG_CONFIG_PATH="$PCDIR" make -f "$P/share/fieldsim/examples/Makefile" shovel-cycle \
    CFLAGS="-O2 -Wall -Wextra -Werror" \
    LDFLAGS="-Wl,-rpath,$LIBDIR" \
    >"$TMP/pc.log" 2>&1 || { cat "$TMP/pc.log" >&2; fail "pkg-config build"; }
[ -x shovel-cycle ] || fail "pkg-config build made no shovel-cycle"
# 1b. find_package(fieldsim)
cmake -S "$P/share/fieldsim/examples" -B "$TMP/cm" -DCMAKE_PREFIX_PATH="$P" \
    -DCMAKE_C_FLAGS="-Werror" >"$TMP/cm.log" 2>&1 || { cat "$TMP/cm.log" >&2; fail "find_package configure"; }
cmake --build "$TMP/cm" --target shovel-cycle >>"$TMP/cm.log" 2>&1 || { cat "$TMP/cm.log" >&2; fail "find_package build"; }
# neither build may reach into the build or source tree
for exe in "$TMP/pc/shovel-cycle" "$TMP/cm/shovel-cycle"; do
    ldd "$exe" | grep -q "$P/" || fail "$exe does not use the installed libfieldsim-client"
    ! ldd "$exe" | grep -q "$BUILD" || fail "$exe links the build tree"
done

# 2. the installed server, from "/"
DOMAIN=$((100 + $$ % 100))
cd /
env -u CYCLONEDDS_URI -u FIELDSIM_DATADIR -u FIELDSIM_CONFDIR \
    "$P/bin/fieldsimd" --domain "$DOMAIN" --port 0 --workers 1 >"$TMP/server.log" 2>&1 &
SERVER_PID=$!
PORT=""
i=0
while [ -z "$PORT" ] && [ $i -lt 200 ]; do
    PORT=$(sed -n 's|.*gateway http://127\.0\.0\.1:\([0-9]*\)/.*|\1|p' "$TMP/server.log")
    kill -0 "$SERVER_PID" 2>/dev/null || fail "fieldsimd exited"
    [ -n "$PORT" ] || sleep 0.1
    i=$((i + 1))
done
[ -n "$PORT" ] || fail "fieldsimd did not report its port"
python3 - "$PORT" "$SRC/clients/web/index.html" <<'PY' || fail "station or /healthz not served"
import sys, urllib.request
port, index = sys.argv[1], sys.argv[2]
got = urllib.request.urlopen("http://127.0.0.1:%s/" % port, timeout=5).read()
want = open(index, "rb").read()
assert got == want, "GET / is not the installed index.html (%d vs %d bytes)" % (len(got), len(want))
h = urllib.request.urlopen("http://127.0.0.1:%s/healthz" % port, timeout=5)
assert h.status == 200, h.status
PY

# 3. the out-of-tree controllers against it
for exe in "$TMP/pc/shovel-cycle" "$TMP/cm/shovel-cycle"; do
    env -u CYCLONEDDS_URI "$exe" --domain "$DOMAIN" --cycles 1 >"$TMP/ctl.log" 2>&1 ||
        { cat "$TMP/ctl.log" >&2; fail "$exe against the installed server"; }
done
# 4. the installed exercises, by name, from "/"
for f in "$SRC"/exercises/*.json; do
    name=$(basename "$f" .json)
    cmp -s "$f" "$P/share/fieldsim/exercises/$name.json" || fail "exercise $name not installed as shipped"
    env -u FIELDSIM_DATADIR "$P/bin/fieldsim-model" exercise list >"$TMP/list.txt" 2>&1 ||
        { cat "$TMP/list.txt" >&2; fail "fieldsim-model exercise list"; }
    grep -q "^$name " "$TMP/list.txt" || fail "exercise list lacks $name: $(cat "$TMP/list.txt")"
    env -u FIELDSIM_DATADIR "$P/bin/fieldsim-model" exercise check "$name" >"$TMP/check.txt" 2>&1 ||
        { cat "$TMP/check.txt" >&2; fail "fieldsim-model exercise check $name"; }
done
env -u FIELDSIM_DATADIR "$P/bin/fieldsim-model" exercise run forwarder-setpoint --record "$TMP/ex.mcap" \
    >"$TMP/run.json" 2>"$TMP/run.log" || { cat "$TMP/run.log" >&2; fail "exercise run forwarder-setpoint"; }
python3 -c 'import json, sys; r = json.load(open(sys.argv[1])); assert "score" in r, r' "$TMP/run.json" ||
    fail "exercise run printed no score"
echo "test_install: ok (temporary prefix; built with pkg-config and find_package; served from /; exercises by name)"
