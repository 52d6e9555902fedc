#!/bin/sh
# bench-echo-floor.sh — the floor beside the WebSocket latency figures,
# measured the same way: fieldsim-latency --echo (the same controllers,
# schedule, event loop and command frames) against a plain libwebsockets echo
# server (tests/gateway/lws_echo) on a free loopback port, at the same client
# counts. Prints the rig's table.
#   clients/latency/bench-echo-floor.sh BUILD_DIR [CLIENTS [COMMANDS]]
set -eu
B=${1:?usage: bench-echo-floor.sh BUILD_DIR [CLIENTS [COMMANDS]]}
CLIENTS=${2:-1,10,100}
COMMANDS=${3:-300}
D=$(mktemp -d /tmp/fieldsim-echo-floor-XXXXXX)
trap 'rm -rf "$D"' EXIT
mkfifo "$D/stdin"
# lws_echo runs until its stdin closes: hold the fifo open for it
"$B/tests/gateway/lws_echo" < "$D/stdin" > "$D/port" 2>/dev/null &
ECHO=$!
exec 3> "$D/stdin"
i=0
while ! grep -q '^PORT ' "$D/port" 2>/dev/null; do
    i=$((i + 1))
    if [ $i -gt 100 ] || ! kill -0 $ECHO 2>/dev/null; then
        echo "bench-echo-floor: lws_echo did not start" >&2
        exit 2
    fi
    sleep 0.1
done
PORT=$(awk '/^PORT / {print $2}' "$D/port")
rc=0
"$B/clients/latency/fieldsim-latency" --echo --port "$PORT" --clients "$CLIENTS" \
    --commands "$COMMANDS" || rc=$?
exec 3>&-
wait $ECHO || true
exit $rc
