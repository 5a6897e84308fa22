#!/usr/bin/env python3
"""Reference values for the contact-model tests, computed from the formulas alone.

    tools/reference_values.py --regenerate   # write tests/data/reference_values.csv
    tools/reference_values.py --check        # exit 1 if the file is missing or stale

Plain Python 3, no numpy. Nothing here reads Scree's output: every number comes from a closed
form (VALIDATION.md §0/§1, thesis eq. 2.3.13) or from an RK4 solution of the dimensionless
single-contact equation of motion, which is independent of the engine's integrator.

Tables (table,key,value):
  hertz_tau       e -> |tensile impulse| / net normal impulse of the Hertz + nonlinear-dashpot
                       impact that ends at zero overlap (the dashpot pulls at the end)
  hertz_lever     e -> force-weighted mean overlap over the compressive part / elastic delta_max
  clipped_e       e -> restitution when the normal force is clipped at zero (Hertz + dashpot)
  clipped_e_linear e -> the same for the linear spring-dashpot (Schwager & Poeschel 2007)
  clipped_tc_linear e -> its contact time (to zero force) in units of sqrt(m*/k)
  hertz_elastic   <case> -> delta_max, F_max, t_c of the Chung & Ooi elastic references
  wb_curve_g<gamma> s/s* -> F/(mu Fn) on the Walton-Braun loading curve from F = 0
"""
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "..", "tests", "data", "reference_values.csv")


def rk4(f, y, h):
    k1 = f(y)
    k2 = f([a + h / 2 * b for a, b in zip(y, k1)])
    k3 = f([a + h / 2 * b for a, b in zip(y, k2)])
    k4 = f([a + h * b for a, b in zip(y, k3)])
    return [a + h / 6 * (p + 2 * q + 2 * r + s) for a, p, q, r, s in zip(y, k1, k2, k3, k4)]


def beta(e):
    """|beta| = -ln e / sqrt(ln^2 e + pi^2) (VALIDATION §0); 0 when elastic."""
    if e >= 1:
        return 0.0
    le = math.log(e)
    return -le / math.sqrt(le * le + math.pi ** 2)


def hertz_impact(e, clip, n=20000):
    """m = 1, K = 1 (F = d^1.5), approach speed 1. Returns (e_out, tau, lever)."""
    b = beta(e)
    dmax_el = 1.25 ** 0.4  # (15 m v^2 / (16 E* sqrt(R)))^(2/5) with (4/3) E* sqrt(R) = 1
    h = 2.9432 * dmax_el / n

    def force(d, v):  # repulsive force; v = d' (> 0 closing)
        if d <= 0:
            return 0.0
        fr = d ** 1.5 + 2 * math.sqrt(5.0 / 6.0) * b * math.sqrt(1.5 * math.sqrt(d)) * v
        return max(fr, 0.0) if clip else fr

    y = [0.0, 1.0]
    t = j = jp = jpd = 0.0
    while True:
        # integrals sampled at the RK4 midpoint of each step
        k1 = [y[1], -force(y[0], y[1])]
        dm, vm = y[0] + h / 2 * k1[0], y[1] + h / 2 * k1[1]
        fm = force(dm, vm)
        j += fm * h
        jp += max(fm, 0.0) * h
        jpd += max(fm, 0.0) * dm * h
        y = rk4(lambda s: [s[1], -force(s[0], s[1])], y, h)
        t += h
        if t > 10 * h and (y[0] <= 0 or (clip and y[1] < 0 and force(y[0], y[1]) == 0)):
            break
    return -y[1], jp / j - 1, jpd / jp / dmax_el


def linear_clipped(e, n=20000):
    """m = k = 1; returns (e_out, t_c) with the contact ending at zero force."""
    z = beta(e)

    def f(y):
        return [y[1], -max(0.0, y[0] + 2 * z * y[1])]

    h = math.pi / n
    y = [0.0, 1.0]
    t = 0.0
    while True:
        yn = rk4(f, y, h)
        if t > 10 * h and yn[0] + 2 * z * yn[1] <= 0:
            lo, hi = 0.0, h  # bisect the zero of the force inside the step
            for _ in range(60):
                mid = (lo + hi) / 2
                ym = rk4(f, y, mid)
                if ym[0] + 2 * z * ym[1] > 0:
                    lo = mid
                else:
                    hi = mid
            ym = rk4(f, y, lo)
            return -ym[1], t + lo
        y = yn
        t += h


def hertz_elastic(m_eff, r_eff, e_star, v):
    """Classical elastic Hertz impact (VALIDATION §0)."""
    dmax = (15 * m_eff * v * v / (16 * e_star * math.sqrt(r_eff))) ** 0.4
    return dmax, 4.0 / 3.0 * e_star * math.sqrt(r_eff) * dmax ** 1.5, 2.9432 * dmax / v


def sphere_mass(r, rho):
    return 4.0 / 3.0 * math.pi * r ** 3 * rho


def elastic_cases():
    """The Chung & Ooi elastic references of VALIDATION §1 (closed form, SI units)."""
    def wall(name, E, nu, rho, r, v):
        return name, hertz_elastic(sphere_mass(r, rho), r, E / (1 - nu * nu), v)

    def pair(name, E, nu, rho, r, v):
        return name, hertz_elastic(sphere_mass(r, rho) / 2, r / 2, E / (2 * (1 - nu * nu)), v)

    return [
        pair("T1_glass", 4.8e10, 0.20, 2800, 0.010, 20.0),
        pair("T1_limestone", 2.0e10, 0.25, 2500, 0.010, 20.0),
        wall("T2_al_alloy", 7.0e10, 0.30, 2699, 0.10, 0.2),
        wall("T2_mg_alloy", 4.0e10, 0.35, 1800, 0.10, 0.2),
        wall("T3_al_oxide", 3.8e11, 0.23, 4000, 0.0025, 3.9),
        wall("T3_cast_iron", 1.0e11, 0.25, 7000, 0.0025, 3.9),
        wall("T6_al_alloy", 7.0e10, 0.33, 2700, 0.10, 0.2),
        wall("T6_nylon", 2.5e9, 0.40, 1000, 0.10, 0.2),
        pair("T7_al_alloy", 7.0e10, 0.33, 2700, 0.10, 0.4),
        pair("T7_copper", 1.2e11, 0.35, 8900, 0.10, 0.4),
    ]


def wb_curve(gamma, x):
    """F/(mu Fn) at s = x s*, s* = mu Fn / ((1 - gamma) ks0), loading from F = 0 (eq. 2.3.13)."""
    return 1 - max(0.0, 1 - x) ** (1 / (1 - gamma))


def rows():
    out = []
    for e in (1.0, 0.98, 0.5):
        _, tau, lever = hertz_impact(e, False, n=100000)
        out.append(("hertz_tau", e, tau))
        out.append(("hertz_lever", e, lever))
    for e in (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.98):
        out.append(("clipped_e", e, hertz_impact(e, True)[0]))
        el, tc = linear_clipped(e)
        out.append(("clipped_e_linear", e, el))
        out.append(("clipped_tc_linear", e, tc))
    for name, (dmax, fmax, tc) in elastic_cases():
        out.append(("hertz_elastic_dmax", name, dmax))
        out.append(("hertz_elastic_fmax", name, fmax))
        out.append(("hertz_elastic_tc", name, tc))
    for gamma, tag in ((1.0 / 3.0, "g0.333"), (0.5, "g0.5")):
        for k in range(1, 21):
            out.append(("wb_curve_" + tag, k / 20, wb_curve(gamma, k / 20)))
    return out


def text():
    lines = ["# generated by tools/reference_values.py --regenerate; do not edit (the tests read it)",
             "table,key,value"]
    for table, key, value in rows():
        lines.append("%s,%s,%.7g" % (table, key if isinstance(key, str) else "%g" % key, value))
    return "\n".join(lines) + "\n"


def main(argv):
    if len(argv) != 2 or argv[1] not in ("--regenerate", "--check"):
        print(__doc__)
        return 2
    new = text()
    if argv[1] == "--regenerate":
        os.makedirs(os.path.dirname(OUT), exist_ok=True)
        with open(OUT, "w") as f:
            f.write(new)
        print("wrote", os.path.normpath(OUT))
        return 0
    if not os.path.exists(OUT):
        print("missing:", os.path.normpath(OUT), "- run tools/reference_values.py --regenerate")
        return 1
    with open(OUT) as f:
        old = f.read()
    if old != new:
        print("stale:", os.path.normpath(OUT), "- run tools/reference_values.py --regenerate")
        return 1
    print("up to date:", os.path.normpath(OUT))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
