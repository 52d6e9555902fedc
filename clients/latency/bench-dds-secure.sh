#!/bin/sh
# bench-dds-secure.sh — what DDS Security costs on the command-to-state path
# (docs/benchmarks.md, "DDS Security"): the DDS latency rig against one
# fieldsimd on loopback, once on a plain domain and once with DDS Security
# (a PKI from scripts/make-pki.sh in a temporary directory; governance:
# discovery, liveliness, metadata and data encrypted). Same load, same
# machine, back to back; the instance publishes every step (1 kHz), so the
# figure is the DDS path plus at most one step; prints both summaries.
#   clients/latency/bench-dds-secure.sh BUILD_DIR [COMMANDS]
set -eu
B=${1:?usage: bench-dds-secure.sh BUILD_DIR [COMMANDS]}
N=${2:-2000}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
PLAIN="file://$ROOT/config/cyclonedds.xml"
SECURE="$PLAIN,file://$ROOT/config/cyclonedds-secure.xml"
PKI=$(mktemp -d /tmp/fieldsim-bench-pki-XXXXXX)
trap 'rm -rf "$PKI"' EXIT
sh "$ROOT/scripts/make-pki.sh" -d "$PKI" >/dev/null
DOM=$((100 + $$ % 50))

echo "== machine"; nproc; grep -m1 'model name' /proc/cpuinfo || true; uptime
run() { # label uri
    echo "== $1"
    CYCLONEDDS_URI=$2 FIELDSIM_PKI=$PKI FIELDSIM_IDENTITY=server \
        "$B/server/fieldsimd" --domain $DOM --no-boot --no-gateway >/dev/null 2>&1 &
    S=$!
    sleep 2
    CYCLONEDDS_URI=$2 FIELDSIM_PKI=$PKI FIELDSIM_IDENTITY=controller \
        "$B/clients/latency/fieldsim-latency" --dds --domain $DOM --clients 1 --publish-hz 1000 \
        --commands "$N" --timeout 60
    kill -INT $S; wait $S || true
    DOM=$((DOM + 1))
}
run "plain domain" "$PLAIN"
run "DDS Security (authenticated, access-controlled, encrypted)" "$SECURE"
