"""The h5py recipe of docs/hdf5.md, run as written: runs the settling scenario small into a
temporary folder (out/02_settle_box.h5, as the doc says), then every ```python block of the
doc's "Reading with Python" section, in order, in one namespace, from that folder.

  /usr/bin/python3 tests/io/hdf5_recipe.py --scree build/scree --source .
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--scree", required=True)
    ap.add_argument("--source", required=True)
    a = ap.parse_args()
    try:
        import h5py  # noqa: F401
    except ImportError:
        sys.exit("hdf5_recipe: FAIL: no h5py for %s: tools/setup.sh installs python3-h5py" % sys.executable)
    doc = open(os.path.join(a.source, "docs", "hdf5.md")).read()
    section = doc[doc.index("## Reading with Python"):]
    section = section[:section.index("\n## ", 1)]
    blocks = re.findall(r"```python\n(.*?)```", section, re.S)
    if len(blocks) < 3:
        sys.exit("hdf5_recipe: FAIL: expected the series, plot and frame blocks, found %d" % len(blocks))
    with tempfile.TemporaryDirectory(prefix="scree_h5py_") as d:
        run = subprocess.run([a.scree, "run", os.path.join(a.source, "scenarios", "02_settle_box.lua"), "--set", "small=1", "--quiet"],
                             cwd=d, capture_output=True, text=True)
        if run.returncode != 0:
            sys.exit("hdf5_recipe: FAIL: the scenario failed:\n" + run.stdout + run.stderr)
        os.chdir(d)
        scope = {}
        for i, code in enumerate(blocks):
            try:
                exec(compile(code, "docs/hdf5.md python block %d" % (i + 1), "exec"), scope)
            except Exception as e:  # the doc's code must run as written
                sys.exit("hdf5_recipe: FAIL: block %d: %s: %s" % (i + 1, type(e).__name__, e))
        if not os.path.getsize("out/settle_kinetic_h5py.png"):
            sys.exit("hdf5_recipe: FAIL: the plot was not written")
        if scope["pos"].shape[1] != 3 or len(scope["normals"]) != 5 or not scope["free"].all():
            sys.exit("hdf5_recipe: FAIL: the frame read back wrong: %s balls, %d planes" % (scope["pos"].shape, len(scope["normals"])))
    print("hdf5_recipe: OK: %d blocks of docs/hdf5.md ran; %d balls, %d planes" % (len(blocks), len(scope["pos"]), len(scope["normals"])))


if __name__ == "__main__":
    main()
