#!/bin/sh
# test_programs_cli.sh VERSION PROGRAM... — every program answers --help on
# stdout with status 0 (a "usage:" line, nothing on stderr), --version with
# "NAME (fieldsim) VERSION" and status 0 (VERSION: the CMake project
# version, given by CMake), and an unknown option with status 2 and nothing
# on stdout.
set -u
VERSION=$1
shift
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
bad=0
for p in "$@"; do
    name=$(basename "$p")
    timeout 10 "$p" --help >"$T/out" 2>"$T/err"
    rc=$?
    if [ $rc -ne 0 ] || ! grep -q "^usage: $name" "$T/out" || [ -s "$T/err" ]; then
        echo "FAIL: $name --help: status $rc, stdout: $(head -c 80 "$T/out"), stderr: $(head -c 80 "$T/err")"
        bad=1
    fi
    out=$(timeout 10 "$p" --version 2>/dev/null)
    rc=$?
    if [ $rc -ne 0 ] || [ "$out" != "$name (fieldsim) $VERSION" ]; then
        echo "FAIL: $name --version: status $rc, \"$out\""
        bad=1
    fi
    timeout 10 "$p" --no-such-option-here >"$T/out" 2>"$T/err" </dev/null
    rc=$?
    if [ $rc -ne 2 ] || [ -s "$T/out" ]; then
        echo "FAIL: $name --no-such-option-here: status $rc (want 2), stdout: $(head -c 80 "$T/out")"
        bad=1
    fi
    [ $bad -eq 0 ] && echo "ok: $name"
done
exit $bad
