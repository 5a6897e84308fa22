#!/usr/bin/env python3
"""Copy a generated markdown file into docs/benchmarks.md between its BEGIN/END markers:
    python3 bench/insert_md.py MARKER FILE     (marker: the text after BEGIN, e.g. bench/results/ab_linear.md)
"""
import os
import sys

DOC = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "docs", "benchmarks.md")
marker, src = sys.argv[1], sys.argv[2]
begin, end = "<!-- BEGIN %s -->" % marker, "<!-- END %s -->" % marker
doc = open(DOC).read()
a, b = doc.index(begin) + len(begin), doc.index(end)
open(DOC, "w").write(doc[:a] + "\n" + open(src).read().strip() + "\n" + doc[b:])
print("updated", os.path.normpath(DOC), "with", src)
