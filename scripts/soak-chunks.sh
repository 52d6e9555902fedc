#!/bin/sh
# soak-chunks.sh — a long soak in chunks that continue one heap series.
#
#   scripts/soak-chunks.sh BUILD start        start a fieldsimd of its own, in the background
#                                             (DDS domain $SOAK_DOMAIN, default from the pid)
#   scripts/soak-chunks.sh BUILD chunk SECS   one fieldsim-soak chunk against it (repeatable)
#   scripts/soak-chunks.sh BUILD stop         stop that fieldsimd
#
# The server outlives the chunks (it is started with setsid, not as a rig's
# child), so a 24-hour soak can be run as many short commands, across
# sessions, while the machine stays up. Every chunk appends to one series
# (BUILD/soak-chunks/series.csv, see clients/soak/soak_series.h) and judges
# the heap trend over the whole series, not only its own part. A chunk
# against a restarted server starts a new series (its pid names the server).
# Loopback and a private DDS domain only.
set -eu
B=${1:?build directory, e.g. build/release}
CMD=${2:?start, chunk SECS or stop}
D=$B/soak-chunks
ENV=$D/server.env
mkdir -p "$D"
case $CMD in
start)
    if [ -f "$ENV" ] && . "$ENV" && kill -0 "$PID" 2>/dev/null; then
        echo "soak-chunks: fieldsimd already running (pid $PID, port $PORT)"
        exit 0
    fi
    DOMAIN=${SOAK_DOMAIN:-$((100 + $$ % 120))} # SOAK_DOMAIN: a domain id of your own
    setsid "$B/server/fieldsimd" --no-boot --port 0 --domain "$DOMAIN" >"$D/server.log" 2>&1 &
    PID=$!
    PORT=
    for _ in $(seq 100); do
        PORT=$(sed -n 's|.*gateway http://127\.0\.0\.1:\([0-9]*\)/.*|\1|p' "$D/server.log" | head -1)
        [ -n "$PORT" ] && break
        kill -0 "$PID" 2>/dev/null || { cat "$D/server.log"; exit 1; }
        sleep 0.2
    done
    [ -n "$PORT" ] || { echo "soak-chunks: no port in $D/server.log"; kill "$PID"; exit 1; }
    printf 'PID=%s\nPORT=%s\nDOMAIN=%s\n' "$PID" "$PORT" "$DOMAIN" >"$ENV"
    echo "soak-chunks: fieldsimd pid $PID on port $PORT, DDS domain $DOMAIN; log $D/server.log"
    ;;
chunk)
    SECS=${3:?seconds}
    [ -f "$ENV" ] || { echo "soak-chunks: not started ($0 $B start)"; exit 2; }
    . "$ENV"
    kill -0 "$PID" 2>/dev/null || { echo "soak-chunks: fieldsimd $PID is gone; start again"; exit 1; }
    exec "$B/clients/soak/fieldsim-soak" --port "$PORT" --domain "$DOMAIN" --pid "$PID" \
        --duration "$SECS" --report 60 --series "$D/series.csv" --csv "$D/chunk-$(date +%s).csv"
    ;;
stop)
    [ -f "$ENV" ] && . "$ENV" && kill "$PID" 2>/dev/null && echo "soak-chunks: stopped $PID"
    rm -f "$ENV"
    ;;
*)
    echo "usage: $0 BUILD start|chunk SECS|stop" >&2
    exit 2
    ;;
esac
