#!/usr/bin/env python3
"""heaptrack-growth.py — live bytes per allocation site at two times of one
heaptrack recording (heaptrack_print reports only the end and the peak).

usage: scripts/heaptrack-growth.py FILE.zst T1_S T2_S [DEPTH]

Reads heaptrack's interpreted stream (zstdcat), replays + / - events and
reports, per call stack (DEPTH frames, default 6, skipping malloc wrappers),
the live bytes at T1 and T2 (seconds since the recording began) and their
difference, largest growth first. Allocations made before heaptrack was
attached are invisible (as are their frees): with Cyclone's free lists a
mid-run attach shows entries that merely replaced invisible ones as growth,
so record from the start (heaptrack fieldsimd ...) to compare two times.
Pure Python over `zstdcat` output (heaptrack 1.4's interpreted format:
's' strings, 'i' instruction pointers, 't' trace nodes, 'a' size+trace,
'+'/'-' allocation and free by allocation index, 'c' time in ms); slow
(minutes for a 15-minute recording of fieldsimd under a soak).
"""
import collections
import subprocess
import sys

path, t1, t2 = sys.argv[1], float(sys.argv[2]) * 1000, float(sys.argv[3]) * 1000
depth = int(sys.argv[4]) if len(sys.argv) > 4 else 6

strings = [None]
ips = [None]  # 1-based: (module, [func names])
traces = [(0, 0)]  # 1-based: (ip index, parent trace)
allocinfo = []  # (size, trace)
live = collections.Counter()  # allocinfo index -> live count
snap = {}
t = 0.0
p = subprocess.Popen(["zstdcat", path], stdout=subprocess.PIPE, text=True, errors="replace")
for line in p.stdout:
    if len(line) < 3 or not line.endswith("\n"):
        continue
    c = line[0]
    if c == "+":
        live[int(line[2:], 16)] += 1
    elif c == "-":
        live[int(line[2:], 16)] -= 1
    elif c == "c":
        t = int(line[2:], 16)
        for name, at in (("t1", t1), ("t2", t2)):
            if name not in snap and t >= at:
                snap[name] = (t, collections.Counter(live))
    elif c == "a":
        s, tr = line[2:].split()
        allocinfo.append((int(s, 16), int(tr, 16)))
    elif c == "t":
        ip, parent = line[2:].split()
        traces.append((int(ip, 16), int(parent, 16)))
    elif c == "i":
        f = line[2:].split()
        mod = int(f[1], 16)
        funcs = [int(f[k], 16) for k in range(2, len(f), 3)]
        ips.append((mod, funcs, f[0]))
    elif c == "s":
        strings.append(line[2:].rstrip("\n").split(" ", 1)[1] if " " in line[2:] else "")
end_t = t
snap.setdefault("t1", (t, collections.Counter(live)))
snap.setdefault("t2", (t, collections.Counter(live)))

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


NCOUNT = collections.Counter()


def per_site(counter, tag):
    by = collections.Counter()
    for ai, n in counter.items():
        if n:
            size, tr = allocinfo[ai]
            k = stack(tr)
            by[k] += n * size
            NCOUNT[(tag, k)] += n
    return by


(ta, a), (tb, b) = snap["t1"], snap["t2"]
A, B = per_site(a, 'a'), per_site(b, 'b')
print("recording %.0f s; T1 %.0f s: %.3f MB live; T2 %.0f s: %.3f MB live; growth %+.1f KB"
      % (end_t / 1000, ta / 1000, sum(A.values()) / 1e6, tb / 1000, sum(B.values()) / 1e6,
         (sum(B.values()) - sum(A.values())) / 1e3))
diff = [(B[k] - A[k], k) for k in set(A) | set(B)]
diff.sort(reverse=True)
for d, k in diff[:25]:
    print("%+10.1f KB %+6d blocks (T1 %8.1f KB, T2 %8.1f KB)  %s" % (d / 1e3, NCOUNT[('b', k)] - NCOUNT[('a', k)], A[k] / 1e3, B[k] / 1e3, k))
print("...")
for d, k in diff[-8:]:
    print("%+10.1f KB  (T1 %8.1f KB, T2 %8.1f KB)  %s" % (d / 1e3, A[k] / 1e3, B[k] / 1e3, k))
