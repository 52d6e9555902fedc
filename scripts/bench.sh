#!/bin/sh
# bench.sh — `make bench`: run the benchmark set of every issue and rewrite
# docs/benchmarks.md with the figures, the machine and the commands.
#
#   scripts/bench.sh [BUILD_DIR]          (default build/release)
#
# Each benchmark's raw output goes into a generated block between
# <!-- bench:NAME begin --> / <!-- bench:NAME end --> markers in its section
# (scripts/bench_md.py); everything outside the markers — each engineer's
# own commentary and hand-measured tables — is kept. A benchmark whose
# binary is not built gets "not built" in its block, one that fails gets
# "failed" with its exit status: no figure is ever written that a command
# did not print. Plots (gnuplot) go to docs/img/.
#
# Environment:
#   BENCH_ONLY="machine latency soak"  run only these blocks (names below)
#   BENCH_DOC=docs/benchmarks.md       the document to update (plots go beside it, img/)
#   BENCH_SOAK_S=120                   soak duration for the summary
#   BENCH_LAT_CLIENTS=1,10,100         controller counts of the latency rig
#   BENCH_LAT_COMMANDS=300             commands per controller
#   BENCH_BEFORE_FSD=PATH              latency-compare: the "before" fieldsimd (a build of
#                                      an older commit); default: this build's fieldsimd
#                                      with FIELDSIM_DDS_STATE_WRITES=worker (state writes
#                                      on the workers, as before the publisher thread)
#   BENCH_BEFORE_WS_RIG="--thread-per-client"  latency-compare: the "before" WebSocket
#                                      rig's options (default: a thread per controller,
#                                      as the rig was before its event loop); "" = same
#   BENCH_RT=P                         latency blocks and dds: the rigs (and the servers
#                                      they spawn) SCHED_FIFO at P (chrt; root or
#                                      CAP_SYS_NICE): shields the figures from other load
#                                      on a shared host; say so beside the figures
#   BENCH_LAT_SERVER_ARGS="--io-rt-priority=20"  latency blocks: extra fieldsimd options
#                                      for every spawned server (default none)
# Blocks: machine forwarder shovel steps engine record capacity dds-cost dds ws-fanout dds-secure
#         latency latency-hops latency-compare soak.
set -u
ROOT=$(cd "$(dirname "$0")/.." && pwd)
B=${1:-$ROOT/build/release}
case $B in /*) ;; *) B=$ROOT/$B ;; esac
DOC=${BENCH_DOC:-$ROOT/docs/benchmarks.md}
IMG=$(dirname "$DOC")/img
OUT=$B/bench
mkdir -p "$OUT" "$IMG"
PY=/usr/bin/python3
[ -x $PY ] || PY=python3
ONLY=${BENCH_ONLY:-}
SOAK_S=${BENCH_SOAK_S:-120}
LAT_CLIENTS=${BENCH_LAT_CLIENTS:-1,10,100}
LAT_COMMANDS=${BENCH_LAT_COMMANDS:-300}
BEFORE_WS_RIG=${BENCH_BEFORE_WS_RIG---thread-per-client}
LAT_RT=
[ -n "${BENCH_RT:-}" ] && LAT_RT="$(command -v chrt) -f $BENCH_RT"
# --server-arg=OPT for each word of BENCH_LAT_SERVER_ARGS
LAT_SRV=
for a in ${BENCH_LAT_SERVER_ARGS:-}; do LAT_SRV="$LAT_SRV --server-arg=$a"; done
STAMP="$(date -u '+%Y-%m-%d %H:%M UTC'), commit $(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo '?')"

want() { [ -z "$ONLY" ] || echo " $ONLY " | grep -q " $1 "; }
rel() { echo "$1" | sed "s|$ROOT/||g"; }

# block NAME "SECTION" FILE: put FILE's markdown into the document.
block() { $PY "$ROOT/scripts/bench_md.py" "$DOC" "$2" "$1" < "$3"; }

# run NAME "SECTION" TIMEOUT_S BINARY ARGS...: run, capture, and write the
# block (intro text from $NAME.intro if present).
run() {
    name=$1 section=$2 limit=$3
    shift 3
    md=$OUT/$name.md
    log=$OUT/$name.txt
    {
        echo "**Latest \`make bench\` run** ($STAMP)."
        [ -f "$OUT/$name.intro" ] && cat "$OUT/$name.intro"
        echo
        echo "Command: \`$(rel "$*")\`"
        echo
    } > "$md"
    if [ ! -e "$1" ]; then
        echo "not built: \`$(rel "$1")\` does not exist in this build." >> "$md"
        echo "bench: $name: not built ($1)"
        block "$name" "$section" "$md"
        return 1
    fi
    echo "bench: $name: $(rel "$*")"
    (cd "$OUT" && timeout "$limit" "$@") > "$log" 2>&1
    rc=$?
    if [ $rc -ne 0 ]; then
        if [ $rc -eq 124 ]; then
            echo "**failed**: stopped after the ${limit} s time limit; output so far:" >> "$md"
        else
            echo "**failed** (exit status $rc); output:" >> "$md"
        fi
    fi
    { echo '```text'; tail -n 80 "$log"; echo '```'; } >> "$md"
    block "$name" "$section" "$md"
    return $rc
}

if want machine; then
    md=$OUT/machine.md
    {
        echo "**Latest \`make bench\` run** ($STAMP): the machine the generated blocks"
        echo "below were measured on (each block carries the time of its own run)."
        echo
        echo '```text'
        lscpu | grep -E '^(Model name|CPU\(s\)|Thread\(s\) per core|Core\(s\) per socket|CPU max MHz|L3 cache)' || true
        uname -srmo
        free -h | sed -n '1,2p'
        echo "load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"
        echo '```'
    } > "$md"
    block machine "Machine" "$md"
fi

MODEL=$B/server/modeltool/fieldsim-model
want forwarder && run forwarder "Forwarder model step" 600 "$MODEL" forwarder bench
want shovel && run shovel "Shovel model step" 600 "$MODEL" shovel bench
if want steps; then
    cat > "$OUT/steps.intro" <<EOF
Instructions per step under callgrind (\`scripts/step-instructions.sh\`): the step
cost that the machine's load does not move, per forwarder variant, control mode and
integrator and per shovel configuration, in the scenarios of the two \`bench\` verbs.
EOF
    run steps "Step cost in instructions" 1200 /bin/sh "$ROOT/scripts/step-instructions.sh" "$B"
fi

if want engine; then
    run engine "Engine" 300 "$B/tests/engine/fieldsim-bench-engine" --machines mixed \
        --instances 100 --seconds 4
fi

if want record; then
    cat > "$OUT/record.intro" <<EOF
The recorder's writer cost per recorded message in instructions (callgrind; the
machine's load does not move it), then 1000 mixed instances recorded at 50 Hz on
this machine as loaded as it is (the wall-clock part moves with the load).
EOF
    run record "Recording" 900 /bin/sh "$ROOT/scripts/record-instructions.sh" "$B" 1000
fi

if want capacity; then
    # Three consecutive runs at each capacity aim, all reported (not the best):
    # SCHED_FIFO workers (needs CAP_SYS_NICE) and normal scheduling.
    # BENCH_CAPACITY_ARGS: extra fieldsim-bench-engine flags for every run (e.g. --pin).
    cap=$OUT/capacity.md
    ENG=$B/tests/engine/fieldsim-bench-engine
    XARGS=${BENCH_CAPACITY_ARGS:-}
    {
        echo "**Latest \`make bench\` run** ($STAMP); load average at start: $(cut -d' ' -f1-3 /proc/loadavg)."
        echo
        echo "Command: \`$(rel "$ENG") --machines mixed --instances N --seconds 4 [--rt 10]${XARGS:+ $XARGS}\`"
        echo
        echo "Each run: N instances, half forwarder and half shovel, dt 1 ms at rtf 1 with 50 Hz"
        echo "publication to a copying listener, one worker per core; 1 s to settle, then 4 s"
        echo "measured. *Late steps*: instance-steps that started more than 1 ms after their"
        echo "deadline, over all of the run's instance-steps. *Host floor*: the same for a bare"
        echo "thread sleeping to 1 ms deadlines in the same interval (workers' class, one priority"
        echo "above). *Beyond the floor*: late steps minus host floor, what the aims are judged by"
        echo "(< 0.1 % for 2000 under SCHED_FIFO, < 0.5 % for 1000 under normal scheduling)."
        echo "*CPU*: the process's CPU time over the wall time (all threads), in cores."
        echo "*CPU per instance-step*: that CPU time over the steps taken (model, engine,"
        echo "publication, listener). *Step in the engine (alone)*: the engine's smoothed wall time"
        echo "of one step as the worker times it in place, and the same model stepped alone with"
        echo "its caches hot before the run (on the main thread, normal scheduling: on a busy"
        echo "host it carries the load, which the SCHED_FIFO workers do not), forwarder / shovel, in µs."
        echo
        echo "| run | instances | scheduling | late steps | host floor (bare 1 kHz thread) | beyond the floor | CPU (cores) | CPU per instance-step | step in the engine (alone), µs |"
        echo "|---|---|---|---|---|---|---|---|---|"
    } > "$cap"
    for spec in "2000 --rt 10" "1000"; do
        set -- $spec
        inst=$1
        shift
        sched=${*:-normal}
        for r in 1 2 3; do
            log=$OUT/capacity-$inst-$r.txt
            cpu="-" per="-" cost="-" net="-"
            if [ -x "$ENG" ]; then
                # shellcheck disable=SC2086 # XARGS is a list of flags
                timeout 120 "$ENG" --machines mixed --instances "$inst" --seconds 4 "$@" $XARGS > "$log" 2>&1
                late=$(sed -n 's/.* late \([0-9.]* %\).*host floor.*/\1/p' "$log" | head -n 1)
                floor=$(sed -n 's/.*host floor: bare 1 kHz thread late \([0-9.]* %\).*/\1/p' "$log" | head -n 1)
                cpu=$(sed -n 's/.*instances:.* CPU \([0-9.]*\) cores.*/\1/p' "$log" | head -n 1)
                per=$(sed -n 's/.*CPU per instance-step \([0-9]*\) ns.*/\1 ns/p' "$log" | head -n 1)
                fw=$(sed -n 's/.*forwarder step in the engine \([0-9.]*\) us (alone \([0-9.]*\) us).*/\1 (\2)/p' "$log" | head -n 1)
                sh=$(sed -n 's/.*shovel step in the engine \([0-9.]*\) us (alone \([0-9.]*\) us).*/\1 (\2)/p' "$log" | head -n 1)
                cost="${fw:--} / ${sh:--}"
                if [ -n "$late" ] && [ -n "$floor" ]; then
                    net=$(echo "${late% %} ${floor% %}" | awk '{printf "%.4f %%", $1 - $2}')
                fi
            else
                late="not built" floor="-"
            fi
            echo "| $r | $inst | $sched | ${late:-failed (see bench/capacity-$inst-$r.txt)} | ${floor:--} | $net | ${cpu:--} | ${per:--} | $cost |" >> "$cap"
        done
    done
    block capacity "Engine" "$cap"
fi

if want dds-cost; then
    # What DDS state writes cost the workers at 1000 instances (fieldsim-bench-engine
    # --dds-reader: the adapter as a listener, a state subscriber in another process):
    # with the publisher thread (the default) and with the writes on the workers.
    ENG=$B/tests/engine/fieldsim-bench-engine
    cost=$OUT/dds-cost.md
    {
        echo "**Latest \`make bench\` run** ($STAMP); load average at start: $(cut -d' ' -f1-3 /proc/loadavg)."
        echo
        echo "Command: \`$(rel "$ENG") --machines mixed --instances 1000 --seconds 4 --dds-reader\`,"
        echo "once as built (publisher thread) and once with \`FIELDSIM_DDS_STATE_WRITES=worker\`."
        echo
        echo '```text'
    } > "$cost"
    for how in thread worker; do
        log=$OUT/dds-cost-$how.txt
        if [ -x "$ENG" ]; then
            FIELDSIM_DDS_STATE_WRITES=$how timeout 120 "$ENG" --machines mixed --instances 1000 \
                --seconds 4 --dds-reader > "$log" 2>&1
            echo "== state writes: $how" >> "$cost"
            grep -E 'instances:|DDS state writes|worker [0-9]' "$log" >> "$cost" || tail -n 5 "$log" >> "$cost"
        else
            echo "not built: $(rel "$ENG")" >> "$cost"
        fi
    done
    echo '```' >> "$cost"
    block dds-cost "Server capacity and DDS latency" "$cost"
fi

if want dds; then
    # clients/latency/bench-dds.sh (ddsperf ping/pong, fieldsim-latency --dds under load, idle
    # CPU, memory per instance).
    run dds "Server capacity and DDS latency" 900 /bin/sh "$ROOT/clients/latency/bench-dds.sh" "$B" 100
fi

if want ws-fanout; then
    # tests/gateway/bench_gateway.py: WebSocket latency with 1/10/100 clients beside a plain
    # libwebsockets echo, and fan-out with the gateway host's CPU.
    run ws-fanout "WebSocket latency and fan-out" 900 $PY "$ROOT/tests/gateway/bench_gateway.py" \
        --bin "$B/tests/gateway"
fi

if want dds-secure; then
    # clients/latency/bench-dds-secure.sh: the DDS latency rig on a plain and on a
    # secure domain (authentication, access control, encryption), back to back.
    run dds-secure "DDS Security" 900 /bin/sh "$ROOT/clients/latency/bench-dds-secure.sh" "$B" 2000
fi

LATB=$B/clients/latency/fieldsim-latency
FSD=$B/server/fieldsimd
if want latency; then
    cat > "$OUT/latency-ws.intro" <<EOF
Each of N controllers opens its own connection, creates its own forwarder
(1 kHz steps, published every step), takes its lease and subscribes at 50 Hz;
all send $LAT_COMMANDS commands at 50 Hz (+ a random 0..1 ms). Latency:
command sent -> first state showing it applied (client clock). One rig thread
drives every controller (an event loop), so the rig adds one runnable thread,
not N, beside the server. A private fieldsimd (free port, private DDS domain)
per run.
EOF
    run latency-ws "Latency rig (fieldsim-latency)" 900 $LAT_RT "$LATB" --ws --spawn "$FSD" \
        --clients "$LAT_CLIENTS" --commands "$LAT_COMMANDS" --publish-hz 1000 --sub-rate 50 \
        $LAT_SRV --csv latency-ws.csv --samples latency-ws-samples.csv
    samples=$OUT/latency-ws-samples.csv
    cat > "$OUT/latency-echo.intro" <<EOF
The floor beside it, measured the same way: the same rig (\`fieldsim-latency
--echo\`: the same controllers, send schedule, event loop and command frames)
against a plain libwebsockets echo server (\`tests/gateway/lws_echo\`) at the same
client counts, each command timed to its own echo. Loopback, the rig's own wake-ups
and parsing, and the host's load are in both figures; what the gateway, the engine
and the wait for a step boundary (up to 1 ms) add is the difference.
EOF
    run latency-echo "Latency rig (fieldsim-latency)" 900 $LAT_RT /bin/sh \
        "$ROOT/clients/latency/bench-echo-floor.sh" "$B" "$LAT_CLIENTS" "$LAT_COMMANDS"
    cat > "$OUT/latency-dds.intro" <<EOF
The same over DDS: N controllers share one participant; each creates its own
forwarder (published every step), takes control and sends $LAT_COMMANDS commands at
50 Hz; latency is timed on the state callback's arrival.
EOF
    run latency-dds "Latency rig (fieldsim-latency)" 900 $LAT_RT "$LATB" --dds --spawn "$FSD" \
        --clients "$LAT_CLIENTS" --commands "$LAT_COMMANDS" --publish-hz 1000 \
        $LAT_SRV --csv latency-dds.csv --samples latency-dds-samples.csv
    if [ -f "$OUT/latency-dds-samples.csv" ]; then
        tail -n +2 "$OUT/latency-dds-samples.csv" | cat "$samples" - > "$OUT/latency-all.csv"
        samples=$OUT/latency-all.csv
    fi
    if [ -f "$samples" ] && sh "$ROOT/scripts/bench-plot.sh" latency "$samples" "$IMG" > "$OUT/plot-latency.txt" 2>&1; then
        {
            echo "Distributions of the runs above (\`scripts/bench-plot.sh latency\`):"
            echo
            echo "![command-to-state latency, CDF](img/latency-cdf.png)"
            echo "![command-to-state latency, histogram](img/latency-hist.png)"
        } > "$OUT/latency-plots.md"
    else
        echo "Plots not made: $(tail -n 1 "$OUT/plot-latency.txt" 2>/dev/null)" > "$OUT/latency-plots.md"
    fi
    block latency-plots "Latency rig (fieldsim-latency)" "$OUT/latency-plots.md"
fi

if want latency-hops; then
    cat > "$OUT/latency-hops.intro" <<EOF
The WebSocket latency rig with the server's per-hop trace (\`fieldsimd --trace-hops\`,
\`fieldsim-latency --hops\`): for each client count, where each command's time went,
hop by hop, and (last column) the mean of each hop over the slowest 1 % of commands.
EOF
    run latency-hops "Latency rig (fieldsim-latency)" 900 $LAT_RT "$LATB" --ws --spawn "$FSD" \
        --clients "$LAT_CLIENTS" --commands "$LAT_COMMANDS" --publish-hz 1000 --sub-rate 50 \
        $LAT_SRV --hops latency-hops-trace.csv
fi

if want latency-compare; then
    # The same rigs against the "before" server and this one, samples tagged
    # ws-before/ws-after/dds-before/dds-after, one CDF plot side by side.
    BEFORE=${BENCH_BEFORE_FSD:-}
    cmp=$OUT/latency-compare.md
    all=$OUT/latency-compare-samples.csv
    echo "transport,clients,latency_us" > "$all"
    {
        echo "**Latest \`make bench\` run** ($STAMP); load average at start: $(cut -d' ' -f1-3 /proc/loadavg)."
        echo
        if [ -n "$BEFORE" ]; then
            echo "Before: \`$(rel "$BEFORE")\`; after: \`$(rel "$FSD")\`."
        else
            echo "Before: \`$(rel "$FSD")\` with \`FIELDSIM_DDS_STATE_WRITES=worker\` (DDS state"
            echo "writes on the workers); after: the same build as it runs by default."
        fi
        [ -n "$LAT_RT" ] && echo "Every rig ran under \`chrt -f $BENCH_RT\` (SCHED_FIFO, servers too)."
        [ -n "$BEFORE_WS_RIG" ] && echo "WebSocket before: the rig with \`$BEFORE_WS_RIG\`; after: the rig's default (one event loop for every controller)."
        echo "Commands: \`$(rel "$LATB") --ws|--dds --spawn FIELDSIMD --clients $LAT_CLIENTS --commands $LAT_COMMANDS --publish-hz 1000 [--sub-rate 50]$LAT_SRV --samples S.csv\`"
        echo
        echo '```text'
    } > "$cmp"
    for when in before after; do
        for tr in ws dds; do
            fsd=$FSD envw=thread
            if [ $when = before ]; then
                if [ -n "$BEFORE" ]; then fsd=$BEFORE; else envw=worker; fi
            fi
            sub=
            [ $tr = ws ] && sub="--sub-rate 50"
            [ $tr = ws ] && [ $when = before ] && sub="$sub $BEFORE_WS_RIG"
            log=$OUT/latency-compare-$tr-$when.txt
            s=$OUT/latency-compare-$tr-$when.csv
            (cd "$OUT" && FIELDSIM_DDS_STATE_WRITES=$envw timeout 900 $LAT_RT "$LATB" --$tr \
                --spawn "$fsd" --clients "$LAT_CLIENTS" --commands "$LAT_COMMANDS" \
                --publish-hz 1000 $sub $LAT_SRV --samples "$s") > "$log" 2>&1
            echo "== $tr, $when" >> "$cmp"
            grep -v '^fieldsim-latency: server log' "$log" | tail -n 8 >> "$cmp"
            [ -f "$s" ] && tail -n +2 "$s" | sed "s/^$tr,/$tr-$when,/" >> "$all"
        done
    done
    echo '```' >> "$cmp"
    if sh "$ROOT/scripts/bench-plot.sh" compare "$all" "$IMG" > "$OUT/plot-compare.txt" 2>&1; then
        printf '\n%s\n' "![command-to-state latency before and after, CDF](img/latency-cdf-before-after.png)" >> "$cmp"
    else
        echo "Plot not made: $(tail -n 1 "$OUT/plot-compare.txt" 2>/dev/null)" >> "$cmp"
    fi
    block latency-compare "Latency rig (fieldsim-latency)" "$cmp"
fi

if want soak; then
    cat > "$OUT/soak.intro" <<EOF
A ${SOAK_S}-second fieldsim-soak against its own fieldsimd: 4 WebSocket operators,
2 DDS controllers and 4 observers kept alive (lives of 5–20 s), a fault every 4 s
in turn (SIGKILL of an actor, reconnect storm, malformed/oversized messages,
stalled reader, vanishing lock-step controller). \`make soak\` runs 30 minutes.
EOF
    run soak "Soak (fieldsim-soak)" $((SOAK_S + 300)) "$B/clients/soak/fieldsim-soak" \
        --spawn "$FSD" --duration "$SOAK_S" --report 30 --csv soak.csv
    if [ -f "$OUT/soak.csv" ] && sh "$ROOT/scripts/bench-plot.sh" soak "$OUT/soak.csv" "$IMG" > "$OUT/plot-soak.txt" 2>&1; then
        printf '%s\n\n%s\n' "Time series of that run (\`scripts/bench-plot.sh soak\`):" \
            "![soak: server RSS, CPU and latency over time](img/soak-timeseries.png)" > "$OUT/soak-plots.md"
    else
        echo "Plot not made: $(tail -n 1 "$OUT/plot-soak.txt" 2>/dev/null)" > "$OUT/soak-plots.md"
    fi
    block soak-plots "Soak (fieldsim-soak)" "$OUT/soak-plots.md"
fi
echo "bench: wrote $(rel "$DOC") (raw outputs in $(rel "$OUT"))"
