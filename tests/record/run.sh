#!/bin/sh
# run.sh WORKDIR WRITER... — run each WRITER program with WORKDIR/samples as
# its argument (each writes MCAP files and a manifest of what they hold),
# then read them all with @mcap/core (installed into WORKDIR with `npm ci`
# from the committed lock file when missing).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
work=$1
shift
mkdir -p "$work/samples"
cp "$here/package.json" "$here/package-lock.json" "$here/read_samples.test.mjs" "$work/"
cd "$work"
if [ ! -d node_modules/@mcap/core ] || [ ! -d node_modules/@foxglove/wasm-zstd ]; then
    npm ci --no-audit --no-fund --loglevel=error
fi
rm -f samples/*
for writer in "$@"; do
    "$writer" "$work/samples"
done
SAMPLES="$work/samples" node --test read_samples.test.mjs
