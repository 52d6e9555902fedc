#!/bin/sh
# install-deps.sh — install what fieldsim needs from Debian's packages.
# Idempotent and quiet when everything is present; runs apt-get update only
# when something is missing. Needs root (or sudo) to install.
set -eu

PACKAGES="
cmake gcc make pkg-config
cyclonedds-dev cyclonedds-tools
libwebsockets-dev libjansson-dev libcmocka-dev
libzstd-dev zlib1g-dev
libgsl-dev libfftw3-dev
libmujoco-dev libsdl2-dev
python3 python3-numpy python3-websockets
clang libclang-rt-14-dev
chromium
openssl
gnuplot-nox
"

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
