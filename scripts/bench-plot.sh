#!/bin/sh
# bench-plot.sh — the PNG plots of docs/benchmarks.md, with gnuplot.
#   scripts/bench-plot.sh latency SAMPLES.csv OUT_DIR
#       SAMPLES.csv: transport,clients,latency_us (fieldsim-latency --samples)
#       -> OUT_DIR/latency-cdf.png, OUT_DIR/latency-hist.png
#   scripts/bench-plot.sh compare SAMPLES.csv OUT_DIR
#       SAMPLES.csv: transport,clients,latency_us with transport ws-before,
#       ws-after, dds-before, dds-after (bench.sh's latency-compare block)
#       -> OUT_DIR/latency-cdf-before-after.png: WebSocket and DDS side by
#          side, before dashed, after solid, one colour per client count
#   scripts/bench-plot.sh soak SOAK.csv OUT_DIR
#       SOAK.csv: the time series of fieldsim-soak --csv
#       -> OUT_DIR/soak-timeseries.png
# Plots only what the files hold; prints what it wrote. Exit 1 without gnuplot.
set -eu
what=${1:?usage: bench-plot.sh latency|soak CSV OUT_DIR}
csv=${2:?}
out=${3:?}
command -v gnuplot >/dev/null 2>&1 || { echo "bench-plot: gnuplot not installed (gnuplot-nox)"; exit 1; }
mkdir -p "$out"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

case $what in
latency)
    # One file per (transport, clients) group, latency in ms.
    awk -F, -v d="$tmp" 'NR > 1 { f = d "/" $1 "_" $2 ".dat"; print $3 / 1000.0 > f }' "$csv"
    groups=$(cd "$tmp" && ls *.dat 2>/dev/null | sort -t_ -k1,1 -k2,2n | sed 's/\.dat$//')
    [ -n "$groups" ] || { echo "bench-plot: no samples in $csv"; exit 0; }
    cdf="" hist=""
    for g in $groups; do
        f="$tmp/$g.dat"
        n=$(wc -l < "$f")
        sort -g "$f" | awk -v n="$n" '{ print $1, NR / n }' > "$tmp/$g.cdf"
        # Histogram on a log axis: bins of 0.05 decade, as the fraction of samples.
        awk -v n="$n" '$1 > 0 { b = int(log($1) / log(10) / 0.05 + 1000) - 1000; c[b]++ }
            END { for (b in c) print 10 ^ ((b + 0.5) * 0.05), c[b] / n }' "$f" | sort -g > "$tmp/$g.hist"
        case $g in dds_*) dt=2 ;; *) dt=1 ;; esac # DDS dashed, WebSocket solid
        label=$(echo "$g" | awk -F_ '{ printf "%s, %s client%s", toupper($1), $2, ($2 == 1 ? "" : "s") }')
        cdf="$cdf${cdf:+, }'$tmp/$g.cdf' using 1:2 with lines lw 2 dt $dt title '$label (n=$n)'"
        hist="$hist${hist:+, }'$tmp/$g.hist' using 1:2 with linespoints lw 2 dt $dt pt 7 ps 0.5 title '$label'"
    done
    gnuplot <<GP
set terminal pngcairo size 1000,600 font ",11"
set datafile separator whitespace
set grid
set logscale x
set xlabel "command-to-state latency [ms] (log scale)"
set key bottom right
set output "$out/latency-cdf.png"
set title "Command-to-state latency, cumulative distribution"
set ylabel "fraction of commands <= x"
set yrange [0:1.02]
plot $cdf
set output "$out/latency-hist.png"
set title "Command-to-state latency, histogram (bins of 0.05 decade)"
set ylabel "fraction of commands per bin"
set autoscale y
set key top right
plot $hist
GP
    echo "$out/latency-cdf.png"
    echo "$out/latency-hist.png"
    ;;
compare)
    awk -F, -v d="$tmp" 'NR > 1 { f = d "/" $1 "_" $2 ".dat"; print $3 / 1000.0 > f }' "$csv"
    ws="" dds=""
    for f in $(cd "$tmp" && ls *.dat 2>/dev/null | sort -t_ -k2,2n); do
        g=${f%.dat}
        n=$(wc -l < "$tmp/$f")
        sort -g "$tmp/$f" | awk -v n="$n" '{ print $1, NR / n }' > "$tmp/$g.cdf"
        tr=${g%_*} k=${g##*_}
        case $k in 1) lc=1 ;; 10) lc=2 ;; 100) lc=3 ;; *) lc=4 ;; esac
        case $tr in *-before) dt=2 when=before ;; *) dt=1 when=after ;; esac
        s=s; [ "$k" = 1 ] && s=
        line="'$tmp/$g.cdf' using 1:2 with lines lw 2 lc $lc dt $dt title '$k client$s, $when (n=$n)'"
        case $tr in ws-*) ws="$ws${ws:+, }$line" ;; dds-*) dds="$dds${dds:+, }$line" ;; esac
    done
    [ -n "$ws$dds" ] || { echo "bench-plot: no samples in $csv"; exit 0; }
    [ -n "$ws" ] || ws="2 notitle"
    [ -n "$dds" ] || dds="2 notitle"
    gnuplot <<GP
set terminal pngcairo size 1400,600 font ",11"
set output "$out/latency-cdf-before-after.png"
set grid
set logscale x
set xlabel "command-to-state latency [ms] (log scale)"
set ylabel "fraction of commands <= x"
set yrange [0:1.02]
set key bottom right
set multiplot layout 1,2 title "Command-to-state latency before (dashed) and after (solid)"
set title "WebSocket"
plot $ws
set title "DDS"
plot $dds
unset multiplot
GP
    echo "$out/latency-cdf-before-after.png"
    ;;
soak)
    [ "$(wc -l < "$csv")" -gt 2 ] || { echo "bench-plot: no samples in $csv"; exit 0; }
    # Head room above the largest instance count (gnuplot's autoscale puts it on the frame).
    imax=$(awk -F, 'NR > 1 && $5 + 0 > m { m = $5 + 0 } END { print m + 2 }' "$csv")
    gnuplot <<GP
set terminal pngcairo size 1000,900 font ",11"
set output "$out/soak-timeseries.png"
set datafile separator ","
set datafile missing "nan"
set grid
set key outside right top box opaque
set lmargin 10
set rmargin 28
set multiplot layout 3,1 title "fieldsim-soak: the server over time"
set ylabel "memory [MB]"
set y2label "instances"
set yrange [0:*]
set y2range [0:$imax]
set ytics nomirror
set y2tics
plot "$csv" using 1:2 every ::1 with lines lw 2 title "fieldsimd RSS", \
     "" using 1:13 every ::1 with lines lw 2 title "heap (allocated)", \
     "" using 1:5 every ::1 axes x1y2 with steps lw 1 title "instances"
unset y2tics
unset y2label
set ytics mirror
set ylabel "CPU [% of one core]"
plot "$csv" using 1:3 every ::1 with lines lw 2 title "fieldsimd CPU"
set ylabel "latency [ms]"
set xlabel "time since start [s]"
set logscale y
set yrange [*:*]
plot "$csv" using 1:9 every ::1 with lines lw 2 title "WebSocket p50", \
     "" using 1:10 every ::1 with lines lw 1 title "WebSocket p99", \
     "" using 1:11 every ::1 with lines lw 2 title "DDS p50", \
     "" using 1:12 every ::1 with lines lw 1 title "DDS p99"
unset multiplot
GP
    echo "$out/soak-timeseries.png"
    ;;
*) echo "bench-plot: unknown plot $what" >&2; exit 2 ;;
esac
