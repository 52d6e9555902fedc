#!/bin/sh
# run.sh SAMPLES_BIN WORKDIR — write the sample MCAP files with the C writer,
# then read them with @mcap/core (installed into WORKDIR with `npm ci` from
# the committed lock file when missing).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
work=$2
mkdir -p "$work/samples"
cp "$here/package.json" "$here/package-lock.json" "$here/read_samples.test.mjs" "$work/"
cd "$work"
if [ ! -d node_modules/@mcap/core ] || [ ! -d node_modules/@foxglove/wasm-zstd ]; then
    npm ci --no-audit --no-fund --loglevel=error
fi
rm -f samples/*
"$1" "$work/samples"
SAMPLES="$work/samples" node --test read_samples.test.mjs
