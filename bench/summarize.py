#!/usr/bin/env python3
"""Summarize the Scree vs LIGGGHTS "linear" runs of bench/peers_linear.sh (python3 stdlib only).

    python3 bench/summarize.py [RESULTS_DIR]       (default: bench/results next to this file)

Reads RESULTS_DIR/CODE__linear__N__CORES__REP.log (+ .time from /usr/bin/time -v), where
CODE is liggghts or scree.  From each log it takes:
  * "Loop time of <s> on <P> procs for <steps> steps with <N> atoms" (the timed quantity);
  * the last thermo line "step atoms ke rke zcom zmax coord cpu" (8 numbers), used for
    the sanity figures when its step equals the run's step count;
and from the .time file "Maximum resident set size" (peak RSS; the largest rank under mpirun).
Writes RESULTS_DIR/linear.csv (one row per run) and RESULTS_DIR/linear.md (medians over
repetitions), and prints the markdown.
"""
import csv
import glob
import os
import re
import statistics
import sys

LOOP = re.compile(r"^\s*Loop time of\s+([0-9.eE+-]+)\s+on\s+(\d+)\s+procs?\s+for\s+(\d+)\s+steps"
                  r"\s+with\s+(\d+)\s+atoms")
CODES = ("liggghts", "scree")
NAMES = {"liggghts": "LIGGGHTS", "scree": "Scree"}
# PEERS.md section 6 note 7: bands that every implementation of the linear scene lands in
SCENE = os.environ.get("SCENE", "linear")
TITLES = {"linear": "scene `linear` (../shared/peers/PEERS.md §2.4)",
          "settle": "scene `settle`, Hertz-Mindlin (../shared/peers/PEERS.md §2.3)"}
SETTLE_BANDS = {10000: "z_com 0.0655-0.0658 m, coord 4.49-4.52", 50000: "z_com 0.0646-0.0648 m, coord about 4.6"}
BANDS = {10000: "z_com 0.0655-0.0659 m, coord 4.40-4.43",
         50000: "z_com 0.0646-0.0648 m, coord about 4.5"}


def as_int(s):
    try:
        v = float(s)
    except ValueError:
        return None
    return int(v) if v.is_integer() else None


def thermo(words):
    """8 whitespace-separated numbers, the first two integral (step, atoms)."""
    if len(words) != 8:
        return None
    try:
        vals = [float(w) for w in words]
    except ValueError:
        return None
    if as_int(words[0]) is None or as_int(words[1]) is None:
        return None
    return vals


def parse(path):
    base = os.path.basename(path)[:-4]
    parts = base.split("__")
    if len(parts) != 5:
        return None
    code, scene, n, cores, rep = parts
    row = dict(code=code, scene=scene, N=int(n), cores=int(cores), rep=int(rep),
               seconds=None, procs=None, steps=None, atoms=None, load=None,
               ke=None, rke=None, zcom=None, zmax=None, coord=None,
               rss_mb=None, elapsed=None, exit=None, file=os.path.basename(path))
    last = None
    with open(path, errors="replace") as f:
        for ln in f:
            if ln.startswith("# ") and "load:" in ln:
                try:
                    row["load"] = float(ln.split("load:")[1].split()[0])
                except (IndexError, ValueError):
                    pass
                continue
            m = LOOP.match(ln)
            if m:
                row["seconds"] = float(m.group(1))
                row["procs"] = int(m.group(2))
                row["steps"] = int(m.group(3))
                row["atoms"] = int(m.group(4))
                continue
            t = thermo(ln.split())
            if t is not None:
                last = t
    if last is not None and row["steps"] is not None and int(last[0]) == row["steps"]:
        row.update(ke=last[2], rke=last[3], zcom=last[4], zmax=last[5], coord=last[6])
    tim = path[:-4] + ".time"
    if os.path.exists(tim):
        with open(tim, errors="replace") as f:
            for ln in f:
                ln = ln.strip()
                if ln.startswith("Maximum resident set size"):
                    row["rss_mb"] = int(ln.split(":")[1]) / 1024.0
                elif ln.startswith("Elapsed (wall clock)"):
                    t = ln.rsplit(" ", 1)[1].split(":")
                    row["elapsed"] = sum(float(x) * 60 ** i for i, x in enumerate(reversed(t)))
                elif ln.startswith("Exit status"):
                    row["exit"] = int(ln.split(":")[1])
    return row


def med(vals):
    vals = [v for v in vals if v is not None]
    return statistics.median(vals) if vals else None


def fmt(v, f):
    return "–" if v is None else f % v


def stats(g):
    """Medians over the repetitions of one (code, N, cores)."""
    s = med([r["seconds"] for r in g])
    steps = g[0]["steps"]
    n = g[0]["N"]
    rss = med([r["rss_mb"] for r in g])
    return dict(reps=len(g), steps=steps, seconds=s,
                smin=min(r["seconds"] for r in g), smax=max(r["seconds"] for r in g),
                tp=n * steps / s / 1e6, rss=rss,
                bpp=None if rss is None else rss * 1048576.0 / n,
                zcom=med([r["zcom"] for r in g]), zmax=med([r["zmax"] for r in g]),
                coord=med([r["coord"] for r in g]), ke=med([r["ke"] for r in g]),
                load=med([r["load"] for r in g]))


def ratio(a, b):
    return None if a is None or b is None or b == 0 else a / b


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    d = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "results")
    rows = [parse(p) for p in sorted(glob.glob(os.path.join(d, "*__%s__*.log" % SCENE)))]
    rows = [r for r in rows if r is not None and r["code"] in CODES]
    keys = ["code", "scene", "N", "cores", "rep", "steps", "seconds", "procs", "atoms",
            "elapsed", "rss_mb", "ke", "rke", "zcom", "zmax", "coord", "load", "exit", "file"]
    with open(os.path.join(d, SCENE + ".csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow(r)

    groups, failed = {}, []
    for r in rows:
        if r["seconds"] is None:
            failed.append(r["file"])
            continue
        groups.setdefault((r["N"], r["cores"]), {}).setdefault(r["code"], []).append(r)
    st = {k: {c: stats(g) for c, g in v.items()} for k, v in groups.items()}

    out = ["# Scree vs LIGGGHTS: " + TITLES[SCENE], "",
           "Medians over repetitions. Loop s is each code's own loop timer (setup excluded); "
           "Mparticle-steps/s = N × steps / loop s / 1e6. Peak RSS is from `/usr/bin/time -v` "
           "(under mpirun: the largest rank). B/particle = peak RSS / N, so it includes the fixed "
           "process footprint. Sanity figures (z_com, z_max, coord, KE) are at the last step. "
           "Ratios are Scree / LIGGGHTS: throughput > 1 means Scree is faster, memory < 1 means "
           "Scree uses less.", ""]

    # overview
    out += ["## Overview", "",
            "| N | cores | LIGGGHTS Mps/s | Scree Mps/s | throughput Scree/LIGGGHTS | "
            "LIGGGHTS RSS MB | Scree RSS MB | memory Scree/LIGGGHTS |",
            "|---|---|---|---|---|---|---|---|"]
    for key in sorted(st):
        L, S = st[key].get("liggghts"), st[key].get("scree")
        out.append("| %d | %d | %s | %s | %s | %s | %s | %s |" % (
            key[0], key[1],
            fmt(L and L["tp"], "%.2f"), fmt(S and S["tp"], "%.2f"),
            fmt(ratio(S and S["tp"], L and L["tp"]), "%.2f×"),
            fmt(L and L["rss"], "%.0f"), fmt(S and S["rss"], "%.0f"),
            fmt(ratio(S and S["rss"], L and L["rss"]), "%.2f×")))
    out.append("")

    # one table per (N, cores)
    for key in sorted(st):
        n, cores = key
        out += ["## N = %d, %d core%s" % (n, cores, "" if cores == 1 else "s"), ""]
        bands = SETTLE_BANDS if SCENE == "settle" else BANDS
        if n in bands:
            out += ["Peer band at the last step (PEERS.md §6 note 7): %s." % bands[n], ""]
        out += ["| code | reps | steps | loop s (median) | min-max s | Mparticle-steps/s | "
                "peak RSS MB | B/particle | z_com m | z_max m | coord | KE J | load |",
                "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for c in CODES:
            s = st[key].get(c)
            if s is None:
                out.append("| %s | 0 | | | | | | | | | | | |" % NAMES[c])
                continue
            out.append("| %s | %d | %d | %.2f | %.2f-%.2f | %.2f | %s | %s | %s | %s | %s | %s | %s |" % (
                NAMES[c], s["reps"], s["steps"], s["seconds"], s["smin"], s["smax"], s["tp"],
                fmt(s["rss"], "%.1f"), fmt(s["bpp"], "%.0f"), fmt(s["zcom"], "%.5f"),
                fmt(s["zmax"], "%.4f"), fmt(s["coord"], "%.3f"), fmt(s["ke"], "%.2g"),
                fmt(s["load"], "%.2f")))
        L, S = st[key].get("liggghts"), st[key].get("scree")
        if L and S:
            out.append("| **Scree/LIGGGHTS** | | | %s | | **%s** | **%s** | %s | %s | | %s | | |" % (
                fmt(ratio(S["seconds"], L["seconds"]), "%.2f×"),
                fmt(ratio(S["tp"], L["tp"]), "%.2f×"), fmt(ratio(S["rss"], L["rss"]), "%.2f×"),
                fmt(ratio(S["bpp"], L["bpp"]), "%.2f×"),
                fmt(ratio(S["zcom"], L["zcom"]), "%.4f"), fmt(ratio(S["coord"], L["coord"]), "%.3f")))
        out.append("")

    # marginal memory per particle between the smallest and largest N (same cores)
    marg = []
    for c in CODES:
        for cores in sorted({k[1] for k in st}):
            pts = sorted((k[0], st[k][c]["rss"]) for k in st
                         if k[1] == cores and c in st[k] and st[k][c]["rss"] is not None)
            if len(pts) >= 2 and pts[-1][0] > pts[0][0]:
                (n0, r0), (n1, r1) = pts[0], pts[-1]
                marg.append("* %s, %d core%s: (RSS(%d) − RSS(%d)) / %d = %.0f B/particle" % (
                    NAMES[c], cores, "" if cores == 1 else "s", n1, n0, n1 - n0,
                    (r1 - r0) * 1048576.0 / (n1 - n0)))
    if marg:
        out += ["## Marginal memory per particle", "",
                "Peak RSS growth per added particle, which leaves out the fixed process footprint "
                "(under mpirun it is per rank, so each rank holds about half the particles).", ""]
        out += marg + [""]
    if failed:
        out += ["## Runs without a loop time (failed or killed)", ""]
        out += ["* %s" % f for f in failed] + [""]
    text = "\n".join(out)
    with open(os.path.join(d, SCENE + ".md"), "w") as f:
        f.write(text)
    print(text)


if __name__ == "__main__":
    main()
