#!/bin/sh
# bench-dds.sh — the DDS figures of docs/benchmarks.md ("Server capacity and
# DDS latency"): Cyclone's own ddsperf ping/pong round trip, fieldsimd's
# command-to-state latency at 1 kHz with N instances running, memory per
# instance and idle CPU. Prints figures; takes about a minute.
#   clients/latency/bench-dds.sh BUILD_DIR [N_INSTANCES]
# BENCH_RT=P runs fieldsimd, the latency client and ddsperf SCHED_FIFO at
# priority P (chrt; needs root/CAP_SYS_NICE), which keeps other load on a
# shared host from delaying them.
set -eu
B=${1:?usage: bench-dds.sh BUILD_DIR [N]}
N=${2:-100}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
export CYCLONEDDS_URI="file://$ROOT/config/cyclonedds.xml"
DOM=$((150 + $$ % 50))
RT=""
[ -n "${BENCH_RT:-}" ] && RT="chrt -f $BENCH_RT"
D="$RT $B/server/fieldsimd"
CTL="$B/clients/ctl/fieldsim-ctl --domain $DOM"
LAT="$RT $B/clients/latency/fieldsim-latency --dds --domain $DOM --publish-hz 1000"

echo "== machine"; nproc; grep -m1 'model name' /proc/cpuinfo || true; uptime
echo "== ddsperf ping/pong (loopback config, 1 kHz pings, 10 s)"
$RT ddsperf -D 11 -i $DOM pong >/dev/null 2>&1 &
PONG=$!
sleep 1
$RT ddsperf -D 10 -i $DOM ping 1000Hz 2>&1 | grep 'size 12' | tail -1
wait $PONG || true

cpu_ticks() { awk '{print $14 + $15}' /proc/$1/stat; }
rss_kb() { awk '/VmRSS/ {print $2}' /proc/$1/status; }

echo "== fieldsimd idle (no instances, 10 s)"
$D --domain $DOM --no-boot --no-gateway >/dev/null 2>&1 &
S=$!
sleep 2
t0=$(cpu_ticks $S); r0=$(rss_kb $S)
sleep 10
t1=$(cpu_ticks $S)
echo "idle CPU: $(( (t1 - t0) * 100 / $(getconf CLK_TCK) / 10 ))% of one core (ticks $((t1 - t0)) in 10 s); RSS ${r0} kB"

echo "== latency at 1 kHz with $N instances (the target + $((N - 1)) others: half forwarders, half shovels, 50 Hz state)"
$LAT --commands 2000 --hz 500 --load $((N - 1))
echo "== latency, shovel target, same load"
$LAT --machine shovel --commands 2000 --hz 500 --load $((N - 1))

$CTL servers
kill -INT $S; wait $S || true

echo "== memory per instance: fieldsimd with $N forwarders + $N shovels vs with none"
CFG=$(mktemp /tmp/fieldsim-bench-XXXXXX.json)
printf '{"dds": {"domain": %d}, "instances": [{"machine": "forwarder", "count": %d}, {"machine": "shovel", "count": %d}]}\n' $((DOM + 1)) $N $N > $CFG
$D --config $CFG --no-gateway >/dev/null 2>&1 &
S=$!
sleep 4
r1=$(rss_kb $S)
echo "RSS idle ${r0} kB, with $((2 * N)) instances ${r1} kB: $(( (r1 - r0) / (2 * N) )) kB per instance (mixed)"
kill -INT $S; wait $S || true
rm -f $CFG
