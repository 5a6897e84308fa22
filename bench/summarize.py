#!/usr/bin/env python3
"""Summarize the Scree / LIGGGHTS / LAMMPS runs of bench/peers_linear.sh (python3 stdlib only).

    python3 bench/summarize.py [RESULTS_DIR]       (default: bench/results next to this file)
    SCENE=settle python3 bench/summarize.py        (SCENE: linear (default), settle or drum;
                                                    or --scene NAME)

Reads RESULTS_DIR/CODE__SCENE__N__CORES__REP.log, where CODE is liggghts, lammps or scree, with
its .time file (/usr/bin/time -v of the whole command) and, for the peers under mpirun, the
.rankR.time files (/usr/bin/time -v of each rank).  From each log it takes:
  * the header lines the bench script writes: "# <date> load: <1 5 15 min>", "# host: nproc ..,
    cpu ..", "# scree: .." and the peers' banner line (versions);
  * "Loop time of <s> on <P> procs for <steps> steps with <N> atoms" (the timed quantity; the
    same line in all three codes);
  * the last thermo line, 8 numbers "step atoms ke rke zcom zmax coord cpu" (the drum: x_com in
    place of z_max), used for the physics check when its step equals the run's step count;
and from the .time files "Maximum resident set size".  Under mpirun, /usr/bin/time of the
whole command reports its largest descendant (the largest rank), not the sum; the per-rank files
give both the largest rank and the sum over the ranks.
Writes RESULTS_DIR/SCENE.csv (one row per run) and RESULTS_DIR/SCENE.md (medians over the
repetitions), and prints the markdown.
"""
import csv
import datetime
import glob
import math
import os
import platform
import re
import statistics
import sys

LOOP = re.compile(r"^\s*Loop time of\s+([0-9.eE+-]+)\s+on\s+(\d+)\s+procs?\s+for\s+(\d+)\s+steps"
                  r"\s+with\s+(\d+)\s+atoms")
HEAD = re.compile(r"^# (\S+) load: (\S+) (\S+) (\S+)")
BANNER = {"liggghts": re.compile(r"^LIGGGHTS \((.*?)(?:, compiled.*)?\)\s*$"),
          "lammps": re.compile(r"^LAMMPS \((.*)\)\s*$")}
CODES = ("liggghts", "lammps", "scree")
PEERS = ("liggghts", "lammps")
NAMES = {"liggghts": "LIGGGHTS", "lammps": "LAMMPS", "scree": "Scree"}
TITLES = {"linear": "scene `linear`, linear spring-dashpot",
          "settle": "scene `settle`, Hertz-Mindlin",
          "drum": "scene `drum`, Hertz-Mindlin in a rotating drum"}

# The peers' physics bands at the end of a full-length run (PEERS.md §6 note 7, with the §5.2
# medians where the note only says "about"): (scene, N) -> (steps, {figure: (lo, hi)}, source)
BANDS = {
    ("linear", 10000): (10000, dict(zcom=(0.0655, 0.0659), coord=(4.40, 4.43)), "§6 note 7"),
    ("linear", 50000): (10000, dict(zcom=(0.0646, 0.0648), coord=(4.48, 4.52)),
                        "§6 note 7; coord \"about 4.5\" taken as ±0.02 (§5.2: 4.49-4.50)"),
    ("settle", 10000): (10000, dict(zcom=(0.0655, 0.0658), coord=(4.49, 4.52)), "§6 note 7"),
    ("settle", 50000): (10000, dict(zcom=(0.0646, 0.0648), coord=(4.58, 4.62)),
                        "§6 note 7; coord \"about 4.6\" taken as ±0.02 (§5.2: 4.59-4.61)"),
    ("settle", 200000): (10000, dict(zcom=(0.06438, 0.06445), coord=(4.63, 4.64)),
                         "§5.2, LIGGGHTS and LAMMPS on 2 ranks"),
    ("drum", 9720): (25000, dict(zcom=(-0.06033, -0.05965), xcom=(-0.0474, -0.0470), coord=(2.78, 2.85)),
                     "§6 note 7 (x_com ≈ −0.047 m, z_com ≈ −0.060 m, coord about 2.8, KE ≈ 1.5 J); "
                     "bands = the §5.2 peer medians, 1 and 2 ranks"),
}
# PEERS.md §5.3: the 1-core, N = 10 000 reference series every 1000 steps, LIGGGHTS and LAMMPS
# (z_com m, coord).  Used for runs shorter than the full length (e.g. STEPS=2000 quick looks).
SERIES = {
    "settle": {1000: ((0.112919, 0.112919), (0.042, 0.042)), 2000: ((0.096591, 0.096568), (0.657, 0.639)),
               3000: ((0.076041, 0.075940), (1.967, 1.939)), 4000: ((0.067208, 0.066957), (3.011, 3.120)),
               5000: ((0.066016, 0.065923), (3.767, 3.811)), 6000: ((0.065818, 0.065738), (4.183, 4.184)),
               7000: ((0.065769, 0.065671), (4.329, 4.361)), 8000: ((0.065753, 0.065654), (4.426, 4.452)),
               9000: ((0.065744, 0.065644), (4.466, 4.507))},
    "linear": {1000: ((0.112922, 0.112922), (0.016, 0.016)), 2000: ((0.096696, 0.096681), (0.518, 0.511)),
               3000: ((0.076096, 0.076078), (1.769, 1.772)), 4000: ((0.067121, 0.067072), (2.772, 2.832)),
               5000: ((0.065833, 0.065930), (3.536, 3.508)), 6000: ((0.065638, 0.065724), (3.986, 4.006)),
               7000: ((0.065580, 0.065680), (4.198, 4.220)), 8000: ((0.065558, 0.065661), (4.313, 4.323)),
               9000: ((0.065549, 0.065654), (4.364, 4.378))},
}
SERIES_TOL = dict(zcom=0.005, coord=0.02, coord_abs=0.02)   # relative, relative, absolute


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


def read_time(path):
    """(peak RSS MB, elapsed s, exit status) from a /usr/bin/time -v file."""
    rss = elapsed = status = None
    with open(path, errors="replace") as f:
        for ln in f:
            ln = ln.strip()
            if ln.startswith("Maximum resident set size"):
                rss = int(ln.split(":")[1]) / 1024.0
            elif ln.startswith("Elapsed (wall clock)"):
                t = ln.rsplit(" ", 1)[1].split(":")
                elapsed = sum(float(x) * 60 ** i for i, x in enumerate(reversed(t)))
            elif ln.startswith("Exit status"):
                status = int(ln.split(":")[1])
    return rss, elapsed, status


def parse(path):
    base = os.path.basename(path)[:-4]
    parts = base.split("__")
    if len(parts) != 5:
        return None
    code, scene, n, cores, rep = parts
    try:
        row = dict(code=code, scene=scene, N=int(n), cores=int(cores), rep=int(rep))
    except ValueError:
        return None
    row.update(seconds=None, procs=None, steps=None, atoms=None, date=None, load=None, load5=None,
               load15=None, host=None, version=None, ke=None, rke=None, zcom=None, zmax=None,
               coord=None, last_step=None, rss_mb=None, rss_max_rank_mb=None, rss_sum_mb=None,
               ranks=None, elapsed=None, exit=None, file=os.path.basename(path))
    last = None
    with open(path, errors="replace") as f:
        for ln in f:
            if ln.startswith("# "):
                m = HEAD.match(ln)
                if m:
                    row["date"] = m.group(1)
                    try:
                        row["load"], row["load5"], row["load15"] = (float(m.group(i)) for i in (2, 3, 4))
                    except ValueError:
                        pass
                elif ln.startswith("# host: "):
                    row["host"] = ln[len("# host: "):].strip()
                elif ln.startswith("# scree: "):
                    row["version"] = ln[len("# scree: "):].strip()
                continue
            if code in BANNER and row["version"] is None:
                m = BANNER[code].match(ln)
                if m:
                    row["version"] = "%s (%s)" % (NAMES[code], m.group(1))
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
    if last is not None:
        row["last_step"] = int(last[0])
    if last is not None and row["steps"] is not None and int(last[0]) == row["steps"]:
        row.update(ke=last[2], rke=last[3], zcom=last[4], zmax=last[5], coord=last[6])
    tim = path[:-4] + ".time"
    if os.path.exists(tim):
        row["rss_mb"], row["elapsed"], row["exit"] = read_time(tim)
    ranks = [read_time(p)[0] for p in sorted(glob.glob(glob.escape(path[:-4]) + ".rank*.time"))]
    ranks = [r for r in ranks if r is not None]
    if ranks:
        row["ranks"] = len(ranks)
        row["rss_max_rank_mb"] = max(ranks)
        row["rss_sum_mb"] = sum(ranks)
    elif row["rss_mb"] is not None and (code == "scree" or row["cores"] == 1):
        # one process: its peak is the whole job's
        row["ranks"] = 1
        row["rss_max_rank_mb"] = row["rss_sum_mb"] = row["rss_mb"]
    elif row["rss_mb"] is not None:
        # mpirun without per-rank files (older logs): the largest descendant only
        row["rss_max_rank_mb"] = row["rss_mb"]
    return row


def med(vals):
    vals = [v for v in vals if v is not None]
    return statistics.median(vals) if vals else None


def fmt(v, f):
    return "–" if v is None else f % v


def ratio(a, b):
    return None if a is None or b is None or b == 0 else a / b


def stats(g):
    """Medians over the repetitions of one (code, N, cores)."""
    s = med([r["seconds"] for r in g])
    steps = g[0]["steps"]
    n = g[0]["N"]
    big = med([r["rss_max_rank_mb"] for r in g])
    tot = med([r["rss_sum_mb"] for r in g])
    return dict(reps=len(g), steps=steps, seconds=s,
                smin=min(r["seconds"] for r in g), smax=max(r["seconds"] for r in g),
                tp=n * steps / s / 1e6, rss=big, rss_sum=tot,
                bpp=None if tot is None else tot * 1048576.0 / n,
                zcom=med([r["zcom"] for r in g]), zmax=med([r["zmax"] for r in g]),
                coord=med([r["coord"] for r in g]), ke=med([r["ke"] for r in g]),
                load=med([r["load"] for r in g]))


def band_for(scene, n, steps):
    """{figure: (lo, hi)} and a description, or (None, reason)."""
    b = BANDS.get((scene, n))
    if b is not None and steps == b[0]:
        return b[1], "the peers' band %s, at step %d" % (b[2], b[0])
    ser = SERIES.get(scene, {}).get(steps) if n == 10000 else None
    if ser is not None:
        (z, c), t = ser, SERIES_TOL
        zl, zh = min(z) * (1 - t["zcom"]), max(z) * (1 + t["zcom"])
        cl = min(min(c) * (1 - t["coord"]), min(c) - t["coord_abs"])
        ch = max(max(c) * (1 + t["coord"]), max(c) + t["coord_abs"])
        return (dict(zcom=(zl, zh), coord=(max(cl, 0.0), ch)),
                "the peers' reference series at step %d (1 core): LIGGGHTS..LAMMPS z_com %.6f..%.6f ± 0.5 %%, "
                "coord %.3f..%.3f ± max(2 %%, 0.02)" % (steps, min(z), max(z), min(c), max(c)))
    full = "%d steps" % b[0] if b is not None else "no band for this N"
    return None, "no peer band at step %d (%s): compare with the peers' rows" % (steps, full)


def check(v, band, key, digits):
    """'value' plus ' ok' or ' **out** (+x %)' against band[key]."""
    if v is None:
        return "–"
    s = digits % v
    if band is None or key not in band:
        return s
    lo, hi = band[key]
    if lo <= v <= hi:
        return s + " ok"
    edge = lo if v < lo else hi
    return s + " **out** (%+.1f %%)" % (100.0 * (v - edge) / abs(edge))


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for ln in f:
                if ln.startswith("model name"):
                    return ln.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def header(rows, scene):
    out = ["# Scree, LIGGGHTS and LAMMPS: " + TITLES.get(scene, "scene `%s`" % scene), ""]
    dated = sorted((r for r in rows if r["date"]), key=lambda r: r["date"])
    if dated:
        a, b = dated[0], dated[-1]
        try:
            da = datetime.datetime.fromisoformat(a["date"])
            db = datetime.datetime.fromisoformat(b["date"])
            when = "%s to %s (UTC%s)" % (da.strftime("%Y-%m-%d %H:%M"), db.strftime(
                "%H:%M" if da.date() == db.date() else "%Y-%m-%d %H:%M"), da.strftime("%z") or "?")
        except ValueError:
            when = "%s to %s" % (a["date"], b["date"])
        out.append("* Run: %s, %d run%s (the start times of the first and last run in the logs)." % (
            when, len(rows), "" if len(rows) == 1 else "s"))
        hosts = sorted({r["host"] for r in rows if r["host"]})
        if hosts:
            out.append("* Machine: %s (from the logs)." % "; ".join(hosts))
        else:
            out.append("* Machine: nproc %d, cpu %s (the machine summarize.py ran on; the logs do not "
                       "record it)." % (os.cpu_count() or 0, cpu_model()))
        if a["load"] is not None:
            out.append("* Load average at the start: %.2f %.2f %.2f (1, 5, 15 min; each run's own is in "
                       "the table of every case)." % (a["load"], a["load5"] or 0, a["load15"] or 0))
    vers = []
    for c in CODES:
        v = sorted({r["version"] for r in rows if r["code"] == c and r["version"]})
        if v:
            vers.append("; ".join(v))
    if vers:
        out.append("* Codes: " + "; ".join(vers) + ".")
    return out + [""]


def main():
    args = sys.argv[1:]
    scene = os.environ.get("SCENE", "linear")
    if "--scene" in args:
        i = args.index("--scene")
        scene = args[i + 1]
        del args[i:i + 2]
    here = os.path.dirname(os.path.abspath(__file__))
    d = args[0] if args else os.path.join(here, "results")
    rows = [parse(p) for p in sorted(glob.glob(os.path.join(glob.escape(d), "*__%s__*.log" % scene)))]
    rows = [r for r in rows if r is not None and r["code"] in CODES and r["scene"] == scene]
    keys = ["code", "scene", "N", "cores", "rep", "steps", "seconds", "procs", "atoms", "elapsed",
            "rss_mb", "rss_max_rank_mb", "rss_sum_mb", "ranks", "ke", "rke", "zcom", "zmax", "coord",
            "date", "load", "exit", "file"]
    with open(os.path.join(d, scene + ".csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow(r)

    groups, failed = {}, []
    for r in rows:
        if r["seconds"] is None:
            failed.append(r["file"])
            continue
        # the same (N, cores) with a different step count is a different case
        groups.setdefault((r["N"], r["steps"], r["cores"]), {}).setdefault(r["code"], []).append(r)
    st = {k: {c: stats(g) for c, g in v.items()} for k, v in groups.items()}
    drum = scene == "drum"
    col6 = "x_com m" if drum else "z_max m"

    out = header(rows, scene)
    out += ["Medians over the repetitions. Mparticle-steps/s = N × steps / loop s / 1e6, with each "
            "code's own \"Loop time\" (setup excluded). The peers run on P MPI ranks "
            "(`mpirun -np P --bind-to core`), Scree as one process with P threads. A ratio is "
            "Scree / peer: above 1, Scree is faster; \"faster peer\" is the peer with the higher "
            "throughput in that row.", ""]

    out += ["## Throughput, Mparticle-steps/s", "",
            "| N | steps | cores | LIGGGHTS | LAMMPS | Scree | Scree/LIGGGHTS | Scree/LAMMPS | "
            "Scree/faster peer |",
            "|---|---|---|---|---|---|---|---|---|"]
    for key in sorted(st):
        g = st[key]
        tp = {c: g[c]["tp"] if c in g else None for c in CODES}
        have = [p for p in PEERS if tp[p] is not None]
        fast = max(have, key=lambda p: tp[p]) if have else None
        out.append("| %d | %d | %d | %s | %s | %s | %s | %s | %s |" % (
            key[0], key[1], key[2], fmt(tp["liggghts"], "%.2f"), fmt(tp["lammps"], "%.2f"),
            fmt(tp["scree"], "%.2f"), fmt(ratio(tp["scree"], tp["liggghts"]), "%.2f×"),
            fmt(ratio(tp["scree"], tp["lammps"]), "%.2f×"),
            "–" if fast is None or tp["scree"] is None else
            "**%.2f×** (%s)" % (tp["scree"] / tp[fast], NAMES[fast])))
    out.append("")

    out += ["## Peak memory, MB", "",
            "Peak RSS from `/usr/bin/time -v`. For an MPI run, `/usr/bin/time` of the whole `mpirun` "
            "sees only its largest descendant (one rank), so every rank also runs under its own "
            "`/usr/bin/time`: \"largest rank\" and \"all ranks\" (the sum; mpirun's own memory is not "
            "included) come from those. Scree is one process, so both are its peak. The ratios use "
            "all ranks: below 1, Scree uses less memory for the whole job.", "",
            "| N | steps | cores | LIGGGHTS largest rank | LIGGGHTS all ranks | LAMMPS largest rank | "
            "LAMMPS all ranks | Scree | Scree/LIGGGHTS | Scree/LAMMPS |",
            "|---|---|---|---|---|---|---|---|---|---|"]
    for key in sorted(st):
        g = st[key]
        big = {c: g[c]["rss"] if c in g else None for c in CODES}
        tot = {c: g[c]["rss_sum"] if c in g else None for c in CODES}
        out.append("| %d | %d | %d | %s | %s | %s | %s | %s | %s | %s |" % (
            key[0], key[1], key[2], fmt(big["liggghts"], "%.0f"), fmt(tot["liggghts"], "%.0f"),
            fmt(big["lammps"], "%.0f"), fmt(tot["lammps"], "%.0f"), fmt(tot["scree"], "%.0f"),
            fmt(ratio(tot["scree"], tot["liggghts"]), "%.2f×"),
            fmt(ratio(tot["scree"], tot["lammps"]), "%.2f×")))
    out.append("")

    out += ["## Physics check at the last step", ""]
    bands = {}
    for key in sorted(st):
        band, text = band_for(scene, key[0], key[1])
        bands[key] = band
        line = "* N = %d, %d steps: %s" % (key[0], key[1], text)
        if band:
            line += ": " + ", ".join("%s %s..%s" % (
                {"zcom": "z_com", "xcom": "x_com", "coord": "coord"}[k],
                ("%.5f" if k != "coord" else "%.2f") % lo, ("%.5f" if k != "coord" else "%.2f") % hi)
                for k, (lo, hi) in band.items())
        if line + "." not in out:
            out.append(line + ".")
    out += ["", "The trajectories are chaotic: runs of one code on 1 and 2 cores "
            "differ as much as different codes do. \"ok\" is inside the band, \"out\" gives the distance "
            "past its nearer edge.", ""]
    if drum:
        out += ["The COM angle is atan2(−x_com, −z_com): how far the bed's centre of mass is turned "
                "from straight below the axis (the peers at 1 s: about 38°).", ""]
    hdr = "| N | steps | cores | code | z_com m | coord | %s | KE J |%s" % (
        col6, " COM angle |" if drum else "")
    out += [hdr, "|" + "---|" * (hdr.count("|") - 1)]
    for key in sorted(st):
        for c in CODES:
            s = st[key].get(c)
            if s is None:
                continue
            band = bands[key]
            six = check(s["zmax"], band, "xcom", "%.5f") if drum else fmt(s["zmax"], "%.4f")
            ang = ""
            if drum:
                ang = " %s |" % ("–" if s["zcom"] is None or s["zmax"] is None else
                                  "%.1f°" % math.degrees(math.atan2(-s["zmax"], -s["zcom"])))
            out.append("| %d | %d | %d | %s | %s | %s | %s | %s |%s" % (
                key[0], key[1], key[2], NAMES[c], check(s["zcom"], band, "zcom", "%.5f"),
                check(s["coord"], band, "coord", "%.3f"), six, fmt(s["ke"], "%.2g"), ang))
    out.append("")

    out += ["## Every case", "",
            "B/particle = peak RSS of all ranks / N, so it includes the fixed process footprint. "
            "Load is the 1-minute load average when the run started (median).", "",
            "| code | N | steps | cores | reps | loop s (median) | min-max s | Mparticle-steps/s | "
            "RSS MB largest rank | RSS MB all ranks | B/particle | load |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for key in sorted(st):
        for c in CODES:
            s = st[key].get(c)
            if s is None:
                continue
            out.append("| %s | %d | %d | %d | %d | %.2f | %.2f-%.2f | %.2f | %s | %s | %s | %s |" % (
                NAMES[c], key[0], key[1], key[2], s["reps"], s["seconds"], s["smin"], s["smax"],
                s["tp"], fmt(s["rss"], "%.1f"), fmt(s["rss_sum"], "%.1f"), fmt(s["bpp"], "%.0f"),
                fmt(s["load"], "%.2f")))
    out.append("")

    # marginal memory per particle between the smallest and largest N (same cores)
    marg = []
    for c in CODES:
        for cores in sorted({k[2] for k in st}):
            pts = sorted((k[0], st[k][c]["rss_sum"]) for k in st
                         if k[2] == cores and c in st[k] and st[k][c]["rss_sum"] is not None)
            if len(pts) >= 2 and pts[-1][0] > pts[0][0]:
                (n0, r0), (n1, r1) = pts[0], pts[-1]
                marg.append("* %s, %d core%s: (RSS(%d) − RSS(%d)) / %d = %.0f B/particle" % (
                    NAMES[c], cores, "" if cores == 1 else "s", n1, n0, n1 - n0,
                    (r1 - r0) * 1048576.0 / (n1 - n0)))
    if marg:
        out += ["## Marginal memory per particle", "",
                "Growth of the peak RSS (all ranks) per added particle, which leaves out the fixed "
                "process footprint.", ""]
        out += marg + [""]
    if failed:
        out += ["## Runs without a loop time (failed or killed)", ""]
        out += ["* %s" % f for f in failed] + [""]
    text = "\n".join(out)
    with open(os.path.join(d, scene + ".md"), "w") as f:
        f.write(text)
    print(text)


if __name__ == "__main__":
    main()
