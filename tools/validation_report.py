#!/usr/bin/env python3
"""Run the validation tests and write docs/validation.md (expected vs measured, tolerances).

    python3 tools/validation_report.py [--build build] [--check]

The tests record each key check when SCREE_VALIDATION_LOG names a file (tests/checks.hpp):
`case,quantity,expected,measured,tolerance,pass`. This script runs build/tests/scree_tests
"[physics],[bodies],[bonds]" with it set, and fills the {{MEASURED}} marker of tools/validation_template.md.
With --check it only reports whether docs/validation.md matches a fresh run.
Never type numbers into docs/validation.md: rerun this.
"""
import csv
import os
import subprocess
import sys
import tempfile

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
TEMPLATE = os.path.join(ROOT, "tools", "validation_template.md")
OUT = os.path.join(ROOT, "docs", "validation.md")

# sections of the Measured part: (title, test of the case name)
SECTIONS = [
    ("Chung & Ooi T1-T3 and the Hertz-Mindlin restitution", lambda c: c.split(" ")[0] in ("T1", "T2", "T3", "hertz_mindlin", "Rayleigh")),
    ("Chung & Ooi T4: oblique impact, varying angle", lambda c: c.startswith("T4 ")),
    ("Chung & Ooi T5: oblique impact, varying tangential speed", lambda c: c.startswith("T5 ")),
    ("Chung & Ooi T6: spinning sphere on a plane (and the T6/T7 elastic references)", lambda c: c.startswith("T6 ")),
    ("Chung & Ooi T7: opposite and equal spins", lambda c: c.startswith("T7 ")),
    ("Chung & Ooi T8: a bigger, denser partner", lambda c: c.startswith("T8 ")),
    ("Walton-Braun", lambda c: c.startswith("WB ")),
    ("Rigid bodies: torque-free motion (tests/test_bodies.cpp)", lambda c: c.startswith("body ")),
    ("Bodies on walls: w:body_contact (tests/test_body_walls.cpp)", lambda c: c.startswith("box ") or c.startswith("body-wall")),
    ("Clumps: unions of spheres (tests/test_clumps.cpp)", lambda c: c.startswith("clump ")),
    ("Bonds: bonded spheres (tests/test_bonds.cpp)", lambda c: c.startswith("bond")),
    ("Linear model, damping, integration, energy (tests/test_contact_linear.cpp, tests/test_integration.cpp)", lambda c: True),
]


def fmt(x):
    x = float(x)
    if x == 0:
        return "0"
    return "%.6g" % x


def run(build):
    exe = os.path.join(ROOT, build, "tests", "scree_tests")
    if not os.path.exists(exe):
        sys.exit("no %s: build first (cmake --build %s)" % (exe, build))
    with tempfile.TemporaryDirectory() as d:
        log = os.path.join(d, "checks.csv")
        env = dict(os.environ, SCREE_VALIDATION_LOG=log, OMP_NUM_THREADS=os.environ.get("OMP_NUM_THREADS", "2"))
        r = subprocess.run([exe, "[physics],[bodies],[bonds]", "--order", "decl"], env=env, cwd=os.path.join(ROOT, build, "tests"),
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        rows = list(csv.reader(open(log))) if os.path.exists(log) else []
    summary = r.stdout.strip().splitlines()[-1] if r.stdout.strip() else ""
    return r.returncode, summary, rows


def render(code, summary, rows):
    out = []
    npass = sum(1 for row in rows if row[5] == "1")
    out.append("## Measured\n")
    out.append("%d recorded checks, %d pass. The test run ended with: `%s` (exit code %d).\n"
               % (len(rows), npass, summary, code))
    out.append("Tolerance `abs t`: |measured − expected| ≤ t; `rel t`: ≤ t·|expected|; `below`: measured "
               "< the number in the expected column.\n")
    left = list(rows)
    for title, test in SECTIONS:
        mine = [row for row in left if test(row[0])]
        left = [row for row in left if not test(row[0])]
        if not mine:
            continue
        out.append("### %s\n" % title)
        out.append("| case | quantity | expected | measured | tolerance | pass |")
        out.append("|---|---|---|---|---|---|")
        for case, qty, exp, meas, tol, ok in mine:
            exp_txt = ("< " + fmt(exp)) if tol == "below" else fmt(exp)
            case, qty = case.replace("|", "\\|"), qty.replace("|", "\\|")
            out.append("| %s | %s | %s | %s | %s | %s |" % (case, qty, exp_txt, fmt(meas), tol, "yes" if ok == "1" else "**NO**"))
        out.append("")
    return "\n".join(out).rstrip() + "\n"


def main(argv):
    build = "build"
    if "--build" in argv:
        build = argv[argv.index("--build") + 1]
    code, summary, rows = run(build)
    if not rows:
        sys.exit("the tests recorded no checks (exit code %d): %s" % (code, summary))
    text = open(TEMPLATE).read().replace("{{MEASURED}}", render(code, summary, rows).rstrip())
    if "--check" in argv:
        same = os.path.exists(OUT) and open(OUT).read() == text
        print("docs/validation.md is " + ("up to date" if same else "stale: rerun tools/validation_report.py"))
        return 0 if same else 1
    with open(OUT, "w") as f:
        f.write(text)
    print("wrote docs/validation.md: %d checks, %s" % (len(rows), summary))
    return 0 if code == 0 else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
