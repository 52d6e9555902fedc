#!/bin/sh
# install-deps.sh [run|test|bench] — install what fieldsim needs from
# Debian's packages (run: build and run; test, the default: and the tests;
# bench: and the plots).
# Idempotent and quiet when everything is present; runs apt-get update only
# when something is missing. Needs root (or sudo) to install.
set -eu

# What to install: "run" builds and runs fieldsim (make run, the container's
# build stage); "test" adds what the tests use (make test, the default);
# "bench" adds the plotting of make bench.
SET=${1:-test}
RUN_PACKAGES="
cmake gcc make pkg-config
cyclonedds-dev cyclonedds-tools
libwebsockets-dev libjansson-dev
libzstd-dev zlib1g-dev
libgsl-dev libfftw3-dev
libmujoco-dev libsdl2-dev
openssl
"
# the test runner's needs: unit tests, protocol tests against independent
# implementations, the fuzzer (clang), the browser test (chromium), the
# package test (debootstrap, lintian, help2man for the manual pages), the
# metrics parser
TEST_PACKAGES="
libcmocka-dev
python3 python3-numpy python3-websockets python3-prometheus-client
python3-matplotlib python3-zstandard python3-pyflakes
clang libclang-rt-14-dev
chromium
debootstrap lintian help2man
"
BENCH_PACKAGES="
gnuplot-nox
"
case "$SET" in
run) PACKAGES="$RUN_PACKAGES" ;;
test) PACKAGES="$RUN_PACKAGES $TEST_PACKAGES" ;;
bench) PACKAGES="$RUN_PACKAGES $TEST_PACKAGES $BENCH_PACKAGES" ;;
*)
    echo "usage: install-deps.sh [run|test|bench]" >&2
    exit 2
    ;;
esac

missing=""
for p in $PACKAGES; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "ok installed"; then
        missing="$missing $p"
    fi
done
[ -z "$missing" ] && exit 0

echo "install-deps: installing:$missing"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
    SUDO="sudo"
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
# shellcheck disable=SC2086
$SUDO apt-get install -y -qq --no-install-recommends $missing >/dev/null
echo "install-deps: done"
