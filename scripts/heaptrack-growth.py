#!/usr/bin/env python3
"""heaptrack-growth.py — live bytes per allocation site at several times of one
heaptrack recording (heaptrack_print reports only the end and the peak).

usage: scripts/heaptrack-growth.py [--depth N] [--top N] FILE.zst T1_S T2_S [T3_S ...]

Reads heaptrack's interpreted stream (zstdcat), replays + / - events and
reports, per call stack (--depth frames, default 6, skipping malloc
wrappers), the live bytes at each time (seconds since the recording began),
largest growth from the first time to the last first (the --top stacks,
default 25). With three or more times it
says whether a stack grew in every interval ("grows"), which a pool that
fills once and then holds does not, nor the in-flight noise of a busy
server. Frames of a library without symbols are printed as the module's
name and the address; subtract the module's base from /proc/PID/maps of
the recorded run to get an offset that objdump can place.

Allocations made before heaptrack was attached are invisible (as are their
frees): with Cyclone's free lists a mid-run attach shows entries that
merely replaced invisible ones as growth, so record from the start
(heaptrack fieldsimd ...) to compare times. Pure Python over `zstdcat`
output (heaptrack 1.4's interpreted format: 's' strings, 'i' instruction
pointers, 't' trace nodes, 'a' size+trace, '+'/'-' allocation and free by
allocation-info index, 'c' time in ms); a few minutes for a 30-minute
recording of fieldsimd under a soak. A recording still being written can
be read: the replay stops at the last complete line.
"""
import argparse
import collections
import subprocess

ap = argparse.ArgumentParser(description="live bytes per allocation site at several times "
                             "of one heaptrack recording")
ap.add_argument("--depth", type=int, default=6, help="frames per call stack (default 6)")
ap.add_argument("--top", type=int, default=25, help="stacks to print, largest growth first (default 25)")
ap.add_argument("file", help="heaptrack recording (.zst)")
ap.add_argument("times", type=float, nargs="+", help="times to compare, s since the recording began")
args = ap.parse_args()
times = sorted(t * 1000 for t in args.times)
depth = args.depth

strings = [None]
ips = [None]  # 1-based: (module, [func names], address)
traces = [(0, 0)]  # 1-based: (ip index, parent trace)
allocinfo = []  # (size, trace)
live = []  # allocinfo index -> live count
snaps = []  # (time ms, copy of live)
t = 0
p = subprocess.Popen(["zstdcat", args.file], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
for line in p.stdout:
    c = line[0]
    if c == 43:  # '+'
        live[int(line[2:], 16)] += 1
    elif c == 45:  # '-'
        live[int(line[2:], 16)] -= 1
    elif not line.endswith(b"\n"):
        break
    elif c == 99:  # 'c'
        t = int(line[2:], 16)
        while len(snaps) < len(times) and t >= times[len(snaps)]:
            snaps.append((t, list(live)))
    elif c == 97:  # 'a'
        s, tr = line[2:].split()
        allocinfo.append((int(s, 16), int(tr, 16)))
        live.append(0)
    elif c == 116:  # 't'
        ip, parent = line[2:].split()
        traces.append((int(ip, 16), int(parent, 16)))
    elif c == 105:  # 'i'
        f = line[2:].split()
        mod = int(f[1], 16)
        funcs = [int(f[k], 16) for k in range(2, len(f), 3)]
        ips.append((mod, funcs, f[0].decode()))
    elif c == 115:  # 's'
        rest = line[2:].rstrip(b"\n").decode(errors="replace")
        strings.append(rest.split(" ", 1)[1] if " " in rest else "")
p.kill()
end_t = t
while len(snaps) < len(times):
    snaps.append((t, list(live)))

SKIP = {"ddsrt_malloc", "ddsrt_realloc", "ddsrt_calloc", "ddsrt_malloc_s", "dds_alloc",
        "ddsrt_strdup", "jsonp_malloc", "jsonp_strdup", "jsonp_strndup", "lws_realloc",
        "_realloc", "lws_zalloc", "malloc", "calloc", "realloc", "strdup"}


def frame_name(ipi):
    mod, funcs, addr = ips[ipi]
    if funcs and funcs[0] < len(strings) and strings[funcs[0]]:
        return strings[funcs[0]]
    lib = strings[mod] if 0 < mod < len(strings) and strings[mod] else "?"
    return "%s@%s" % (addr, lib.rsplit("/", 1)[-1])


def stack(tr):
    out = []
    while tr and len(out) < depth:
        ipi, tr = traces[tr]
        n = frame_name(ipi)
        if not out and n in SKIP:
            continue
        out.append(n)
    return " < ".join(out)


def per_site(counts):
    by, blocks = collections.Counter(), collections.Counter()
    for ai, n in enumerate(counts):
        if n:
            size, tr = allocinfo[ai]
            k = stack(tr)
            by[k] += n * size
            blocks[k] += n
    return by, blocks


sites = [per_site(c) for _, c in snaps]
total = [sum(b.values()) for b, _ in sites]
print("recording %.0f s; live MB at %s" % (end_t / 1000, ", ".join(
    "%.0f s: %.3f" % (ts / 1000, tot / 1e6) for (ts, _), tot in zip(snaps, total))))
keys = set().union(*(b.keys() for b, _ in sites))
first, last = sites[0][0], sites[-1][0]
rows = sorted(((last[k] - first[k], k) for k in keys), reverse=True)


def show(d, k):
    series = [b[k] for b, _ in sites]
    grows = len(series) > 2 and all(y > x for x, y in zip(series, series[1:]))
    print("%+10.1f KB %+7d blocks %s [%s]  %s" % (
        d / 1e3, sites[-1][1][k] - sites[0][1][k], "grows" if grows else "     ",
        " ".join("%.1f" % (v / 1e3) for v in series), k))


for d, k in rows[:args.top]:
    show(d, k)
print("...")
for d, k in rows[-8:]:
    show(d, k)
