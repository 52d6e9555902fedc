#!/bin/sh
# test_package.sh SOURCE_DIR WORK_DIR — the Debian packages install and run.
#
# Builds the packages (a Release build for prefix /usr, packaging/package.cmake),
# checks that the programs' manual pages are in them and that lintian reports
# only the tags docs/deploy.md names, checks the unit with `systemd-analyze
# verify` against the unpacked package, then installs fieldsim_*.deb with apt
# into a clean Debian 12 root
# (scripts/docker-base.sh's debootstrap minbase, cached) in a chroot, starts
# the installed fieldsimd there (systemd cannot run in a chroot: the command
# is the unit's ExecStart with a free port and a private DDS domain) and
# checks, from outside, that it serves the station and /healthz.
# Needs root (chroot, mounts) and the Debian mirror; without root it says so
# and exits 77 (ctest: skipped).
set -eu
SRC=$(cd "$1" && pwd)
WORK=$2
if [ "$(id -u)" -ne 0 ]; then
    echo "test_package: SKIPPED: needs root (chroot install)"
    exit 77
fi
mkdir -p "$WORK"
WORK=$(cd "$WORK" && pwd)
ROOT=""
PID=""
cleanup() {
    if [ -n "$PID" ]; then
        [ -s "$WORK/server.pid" ] && kill "$(cat "$WORK/server.pid")" 2>/dev/null
        wait "$PID" 2>/dev/null || true
    fi
    if [ -n "$ROOT" ]; then
        umount "$ROOT/var/cache/apt/archives" 2>/dev/null || true
        # never delete through a mount that is still there (the apt cache)
        if mountpoint -q "$ROOT/var/cache/apt/archives" 2>/dev/null; then
            echo "test_package: $ROOT left in place: a mount is still active" >&2
        else
            rm -rf "$ROOT"
        fi
    fi
}
trap cleanup EXIT INT TERM
fail() { echo "test_package: FAIL: $*" >&2; exit 1; }
step() { echo "test_package: $*"; }

# 1. the packages
step "building the packages in $WORK/pkg"
cmake -S "$SRC" -B "$WORK/pkg" -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX=/usr \
    -DFS_TESTS=OFF >"$WORK/pkg-configure.log" 2>&1 || { cat "$WORK/pkg-configure.log"; fail configure; }
nice cmake --build "$WORK/pkg" -j"$(nproc)" >"$WORK/pkg-build.log" 2>&1 || { tail -30 "$WORK/pkg-build.log"; fail build; }
rm -f "$WORK"/pkg/*.deb
(cd "$WORK/pkg" && cpack -G DEB) >"$WORK/cpack.log" 2>&1 || { cat "$WORK/cpack.log"; fail cpack; }
DEB=$(ls "$WORK"/pkg/fieldsim_*.deb)
[ -f "$DEB" ] || fail "no fieldsim_*.deb"
dpkg-deb -f "$DEB" Depends | grep -q libddsc || fail "Depends lacks the Cyclone library: $(dpkg-deb -f "$DEB" Depends)"
dpkg-deb -e "$DEB" "$WORK/control" 2>/dev/null || { rm -rf "$WORK/control"; dpkg-deb -e "$DEB" "$WORK/control"; }
grep -qx /etc/fieldsim/fieldsimd.json "$WORK/control/conffiles" || fail "fieldsimd.json is not a conffile"
# every program has its manual page, in the package that has the program
for pkg in fieldsim:fieldsimd fieldsim:fieldsim-ctl fieldsim-tools:fieldsim-model fieldsim-tools:fieldsim-joy; do
    deb=$(ls "$WORK"/pkg/"${pkg%%:*}"_*.deb)
    dpkg-deb -c "$deb" | grep -q "usr/share/man/man1/${pkg#*:}.1.gz" || fail "${pkg#*:}.1 not in $deb"
done

# 1b. lintian reports nothing beyond the two tags docs/deploy.md names
# (the placeholder maintainer address, the library inside fieldsim)
if command -v lintian >/dev/null; then
    lintian --tag-display-limit 0 "$WORK"/pkg/*.deb >"$WORK/lintian.log" 2>&1 || true
    left=$(grep -E '^[EW]: ' "$WORK/lintian.log" | awk '{ print $3 }' | sort -u |
        grep -vxE 'bogus-mail-host|bogus-mail-host-in-debian-changelog|package-name-doesnt-match-sonames' || true)
    [ -z "$left" ] || { cat "$WORK/lintian.log"; fail "lintian: $left"; }
    step "lintian: only $(grep -cE '^[EW]: ' "$WORK/lintian.log") known tag(s) (bogus-mail-host, package-name-doesnt-match-sonames)"
else
    step "lintian not installed: its check skipped (scripts/install-deps.sh test installs it)"
fi

# 2. the unit, against the unpacked package
ROOT=$(mktemp -d /tmp/fieldsim-pkgroot.XXXXXX)
dpkg-deb -x "$DEB" "$ROOT"
UNIT=lib/systemd/system/fieldsimd.service
[ -f "$ROOT/$UNIT" ] || fail "no $UNIT in the package"
for want in "AmbientCapabilities=CAP_SYS_NICE" "ExecStart=/usr/bin/fieldsimd --config /etc/fieldsim/fieldsimd.json"; do
    grep -qx "$want" "$ROOT/$UNIT" || fail "$UNIT lacks $want"
done
if command -v systemd-analyze >/dev/null; then
    # Against this machine's systemd, with the unit's program paths pointed
    # into the unpacked package (the host has no /usr/bin/fieldsimd); every
    # directive is checked as written.
    mkdir -p "$WORK/unit"
    sed "s|/usr/bin/fieldsimd|$ROOT/usr/bin/fieldsimd|" "$ROOT/$UNIT" >"$WORK/unit/fieldsimd.service"
    systemd-analyze verify "$WORK/unit/fieldsimd.service" >"$WORK/verify.log" 2>&1 ||
        { cat "$WORK/verify.log"; fail "systemd-analyze verify"; }
    [ ! -s "$WORK/verify.log" ] || { cat "$WORK/verify.log"; fail "systemd-analyze verify warned"; }
    step "systemd-analyze verify: clean"
else
    step "systemd-analyze not installed: unit not verified"
fi
rm -rf "$ROOT"

# 3. apt install into a clean Debian 12 root, and run it there
TAR=$(sh "$SRC/scripts/docker-base.sh" --rootfs-only)
ROOT=$(mktemp -d /tmp/fieldsim-pkgroot.XXXXXX)
tar -C "$ROOT" -xf "$TAR"
cp /etc/resolv.conf "$ROOT/etc/resolv.conf" 2>/dev/null || true
# downloaded packages are kept between runs
mkdir -p /var/cache/fieldsim/apt-archives/partial "$ROOT/var/cache/apt/archives"
mount --bind /var/cache/fieldsim/apt-archives "$ROOT/var/cache/apt/archives"
cp "$DEB" "$ROOT/tmp/fieldsim.deb"
step "apt-get install ./fieldsim.deb in a clean Debian 12 root"
chroot "$ROOT" sh -c 'export DEBIAN_FRONTEND=noninteractive;
    apt-get update -qq && apt-get install -y -qq --no-install-recommends /tmp/fieldsim.deb' \
    >"$WORK/apt.log" 2>&1 || { tail -30 "$WORK/apt.log"; fail "apt-get install"; }
[ -x "$ROOT/usr/bin/fieldsimd" ] || fail "fieldsimd not installed"
# only what the package declared was installed: no -dev, no build tools
! chroot "$ROOT" dpkg -l | grep -q -E '^ii +(gcc|cmake|cyclonedds-dev) ' || fail "build packages in the root"

umount "$ROOT/var/cache/apt/archives"

DOMAIN=$((100 + $$ % 100))
rm -f "$WORK/server.pid"
# a private mount namespace with its own /proc (fieldsimd reads /proc/self)
# (the inner shell writes its pid, which exec makes fieldsimd's: the server is
# stopped by that pid; unshare itself does not forward signals)
unshare --mount --fork sh -c "echo \$\$ >'$WORK/server.pid' && mount -t proc proc '$ROOT/proc' && exec chroot '$ROOT' \
    /usr/bin/fieldsimd --config /etc/fieldsim/fieldsimd.json --port 0 --domain $DOMAIN --workers 1" \
    >"$WORK/server.log" 2>&1 &
PID=$!
PORT=""
i=0
while [ -z "$PORT" ] && [ $i -lt 200 ]; do
    PORT=$(sed -n 's|.*gateway http://127\.0\.0\.1:\([0-9]*\)/.*|\1|p' "$WORK/server.log")
    kill -0 "$PID" 2>/dev/null || { cat "$WORK/server.log"; fail "fieldsimd exited in the root"; }
    [ -n "$PORT" ] || sleep 0.1
    i=$((i + 1))
done
[ -n "$PORT" ] || { cat "$WORK/server.log"; fail "no port reported"; }
python3 - "$PORT" "$SRC/clients/web/index.html" <<'PY' || fail "station or /healthz"
import sys, urllib.request
port, index = sys.argv[1], sys.argv[2]
got = urllib.request.urlopen("http://127.0.0.1:%s/" % port, timeout=5).read()
assert got == open(index, "rb").read(), "GET / is not the packaged station"
assert urllib.request.urlopen("http://127.0.0.1:%s/healthz" % port, timeout=5).status == 200
PY
step "ok: packaged fieldsimd serves the station from a clean root (port $PORT)"
