#!/bin/sh
# run.sh HOST_BIN WEB_ROOT WORKDIR CONFIG_DIR — run the browser test from WORKDIR (under
# build/), installing playwright-core there with `npm ci` from the committed
# lock file when it is missing. The screenshot lands in WORKDIR/artifacts.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
work=$3
mkdir -p "$work"
cp "$here/package.json" "$here/package-lock.json" "$here/station.test.mjs" \
    "$here/login.test.mjs" "$work/"
cd "$work"
if [ ! -d node_modules/playwright-core ]; then
    npm ci --no-audit --no-fund --loglevel=error
fi
HOST_BIN=$1 WEB_ROOT=$2 CONFIG_DIR=$4 ARTIFACTS="$work/artifacts" node --test station.test.mjs login.test.mjs
