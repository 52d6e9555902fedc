#!/bin/sh
# run_python_mcap.sh WORKDIR FIELDSIM_MODEL RECORD_SHOVEL_RUN — the Python
# MCAP reader test (test_python_mcap.py) with @mcap/core installed into
# WORKDIR (npm ci from the committed lock file when missing).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
work=$1
mkdir -p "$work"
cp "$here/package.json" "$here/package-lock.json" "$here/dump_mcap.mjs" "$work/"
cd "$work"
if [ ! -d node_modules/@mcap/core ] || [ ! -d node_modules/@foxglove/wasm-zstd ]; then
    npm ci --no-audit --no-fund --loglevel=error
fi
exec /usr/bin/python3 "$here/test_python_mcap.py" --model "$2" --shovel-run "$3" --node-dir "$work"
