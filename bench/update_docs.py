#!/usr/bin/env python3
"""Copy the generated benchmark tables (bench/results/SCENE.md, made by bench/summarize.py;
SCENE = linear by default, or settle, phases, ab_linear, dragline_ab, size_ratio, unused,
wait_policy, cores)
into docs/benchmarks.md between its BEGIN/END markers, so that no number is typed by hand.

    python3 bench/summarize.py && python3 bench/update_docs.py
"""
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
DOC = os.path.join(HERE, "..", "docs", "benchmarks.md")
SCENE = os.environ.get("SCENE", "linear")
BEGIN, END = "<!-- BEGIN bench/results/%s.md -->" % SCENE, "<!-- END bench/results/%s.md -->" % SCENE


def main():
    src = os.path.join(sys.argv[1] if len(sys.argv) > 1 else os.path.join(HERE, "results"), SCENE + ".md")
    with open(src) as f:
        table = f.read().strip()
    with open(DOC) as f:
        doc = f.read()
    a, b = doc.index(BEGIN) + len(BEGIN), doc.index(END)
    with open(DOC, "w") as f:
        f.write(doc[:a] + "\n" + table + "\n" + doc[b:])
    print("updated", os.path.normpath(DOC))


if __name__ == "__main__":
    main()
