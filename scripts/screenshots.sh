#!/bin/sh
# scripts/screenshots.sh [BUILD_DIR] — regenerate docs/img/training-station.png,
# training-instructor.png and training-instructor-report.png with the instructor view's
# browser test (tests/browser/instructor.test.mjs: headless Debian chromium
# through playwright-core, a real fieldsimd, an exercise with a freeze, a
# fault and its report). Needs a build (default build/dev) with fieldsimd.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build/dev}
exec sh "$root/tests/browser/run_instructor.sh" "$build/server/fieldsimd" "$root/clients/web" \
    "$build/tests/browser/instructor" "$root/docs/img"
