#!/usr/bin/env python3
"""Summarise bench/models.sh's CSV: median throughput per code, and ratios (stdout: markdown)."""
import csv
import statistics
import sys

NAMES = {"scree:linear": "Scree linear", "scree:hertz_mindlin": "Scree hertz_mindlin", "scree:walton_braun": "Scree walton_braun",
         "liggghts": "LIGGGHTS 3.8 Hertz (in.settle)", "lammps": "LAMMPS 2022 granular Hertz-Mindlin (in.settle)"}


def main(path):
    rows = list(csv.DictReader(open(path)))
    if not rows:
        sys.exit("no rows in " + path)
    by = {}
    for r in rows:
        by.setdefault(r["code"], []).append(float(r["mps"]))
    med = {c: statistics.median(v) for c, v in by.items()}
    n, cores = rows[0]["n"], rows[0]["cores"]
    base = med.get("scree:linear")
    hm = med.get("scree:hertz_mindlin")
    print("# Contact-model cost: the settle scene, N = %s, %s core(s), %d repetitions (interleaved)\n" % (n, cores, max(len(v) for v in by.values())))
    print("| code | median Mparticle-steps/s | runs | relative to Scree linear | Scree hertz_mindlin / this |")
    print("|---|---|---|---|---|")
    for c in ["scree:linear", "scree:hertz_mindlin", "scree:walton_braun", "liggghts", "lammps"]:
        if c not in med:
            continue
        rel = "%.2f" % (med[c] / base) if base else "-"
        vs = "%.2f×" % (hm / med[c]) if hm and not c.startswith("scree") else "-"
        print("| %s | %.3f | %s | %s | %s |" % (NAMES[c], med[c], " ".join("%.2f" % v for v in by[c]), rel, vs))
    print("\nRaw rows: `%s`. Loads at the start of each run are in its `load` column." % path.split("/")[-1])


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "bench/results/models.csv")
