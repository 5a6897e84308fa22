#!/usr/bin/env python3
"""Where Scree's time goes: the 'Phases:' line that bench/linear.lua prints (w:timers() as shares
of the loop time), from the Scree logs of bench/peers_linear.sh, as a markdown table
(bench/results/phases.md; bench/update_docs.py with SCENE=phases copies it into docs/benchmarks.md).

    python3 bench/phases.py [RESULTS_DIR]
"""
import glob
import os
import re
import statistics
import sys

HERE = os.path.dirname(os.path.abspath(__file__))


def main():
    res = sys.argv[1] if len(sys.argv) > 1 else os.path.join(HERE, "results")
    groups = {}
    for path in sorted(glob.glob(os.path.join(res, "scree__*__*__*__*.log"))):
        _, scene, n, cores, rep = os.path.basename(path)[:-4].split("__")
        text = open(path).read()
        m = re.search(r"^Phases: (.*)$", text, re.M)
        if not m:
            continue
        shares = {k: float(v) for k, v in re.findall(r"(\w+) (\d+)%", m.group(1))}
        groups.setdefault((scene, int(n), int(cores)), []).append(shares)
    if not groups:
        sys.exit("no Scree logs with a Phases line in " + res)
    phases = []
    for runs in groups.values():
        for s in runs:
            for k, v in s.items():
                if k not in phases and v > 0:
                    phases.append(k)
    out = ["Shares of Scree's loop time per phase of the step (medians over the repetitions; phases "
           "that took under 0.5 % everywhere are left out).", "",
           "| scene | N | threads | " + " | ".join(phases) + " |", "|---|---|---|" + "---|" * len(phases)]
    for (scene, n, cores), runs in sorted(groups.items()):
        med = [statistics.median(s.get(k, 0.0) for s in runs) for k in phases]
        out.append(f"| {scene} | {n} | {cores} | " + " | ".join(f"{v:.0f} %" for v in med) + " |")
    with open(os.path.join(res, "phases.md"), "w") as f:
        f.write("\n".join(out) + "\n")
    print("\n".join(out))


if __name__ == "__main__":
    main()
