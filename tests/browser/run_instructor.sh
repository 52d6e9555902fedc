#!/bin/sh
# run_instructor.sh FIELDSIMD WEB_ROOT WORKDIR [ARTIFACTS] — the instructor
# view's browser test (instructor.test.mjs) from WORKDIR, with playwright-core
# installed there from the committed lock file (as run.sh does).
# Screenshots go to ARTIFACTS (default WORKDIR/artifacts).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
work=$3
mkdir -p "$work"
cp "$here/package.json" "$here/package-lock.json" "$here/instructor.test.mjs" "$work/"
cd "$work"
if [ ! -d node_modules/playwright-core ]; then
    npm ci --no-audit --no-fund --loglevel=error
fi
FIELDSIMD=$1 WEB_ROOT=$2 ARTIFACTS=${4:-$work/artifacts} node --test instructor.test.mjs
