#!/bin/sh
# run.sh WORKDIR FIELDSIMD — the Foxglove WebSocket protocol of a real
# fieldsimd against @foxglove/ws-protocol (installed into WORKDIR with
# `npm ci` from the committed lock file when missing).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
work=$1
mkdir -p "$work"
cp "$here/package.json" "$here/package-lock.json" "$here/live.test.mjs" "$work/"
cd "$work"
if [ ! -d node_modules/@foxglove/ws-protocol ] || [ ! -d node_modules/ws ]; then
    npm ci --no-audit --no-fund --loglevel=error
fi
FIELDSIMD=$2 node --test live.test.mjs
