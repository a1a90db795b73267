"""Benchmark of the cubic P, D, G geometry: speed and accuracy.

Run:  python benchmarks/cubic.py

Targets (2-core machine): all three surfaces <= 10 ms CPU; relative error <= 1e-10 against
40-digit closed forms; the triangulated-patch route converging as h² to the same A₀.
"""

import sys
import time
from pathlib import Path

import mpmath

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import describe  # noqa: E402

from phasefit.minimal import cubic_geometry, sheet_area  # noqa: E402
from phasefit.minimal import cubic_checks as checks  # noqa: E402


def main():
    print(describe())
    with mpmath.workdps(40):
        k1, k3 = mpmath.ellipk(mpmath.mpf(1) / 4), mpmath.ellipk(mpmath.mpf(3) / 4)
        closed = {"p": 3 * k1 / k3, "d": mpmath.mpf(3) / 2 * k3 / k1,
                  "g": mpmath.mpf(3) / 2 * (k1 / k3 + k3 / k1)}

    start = time.process_time()
    repeats = 20
    for _ in range(repeats):
        results = {key: cubic_geometry(key) for key in "pdg"}
    cpu_ms = (time.process_time() - start) / repeats * 1e3
    print(f"P, D, G together: {cpu_ms:.2f} ms CPU (target <= 10 ms)")

    print("surface  A0 (phasefit)       closed form (40 digits)  rel. error   chi  genus")
    worst = 0.0
    for key, g in results.items():
        err = abs(g.area_over_a2 / float(closed[key]) - 1)
        worst = max(worst, err)
        print(f"  {g.name}      {g.area_over_a2:.15f}   {mpmath.nstr(closed[key], 18):<22}"
              f"   {err:.1e}    {g.euler_characteristic:3d}  {g.genus}")
    print(f"worst relative error {worst:.1e} (target 1e-10)")
    print(f"gyroid angle {results['g'].bonnet_angle_deg:.12f} deg")

    exact = sheet_area()
    print("triangulated Weierstrass patch (16 x patch area vs S1; Richardson of n/2, n):")
    for key in "pdg":
        areas = {}
        for n in (16, 32, 64, 128):
            areas[n] = 16 * checks.mesh_area(*checks.patch_mesh(key, n, n)[:2])
        line = "  ".join(f"n={n}: {areas[n] / exact - 1:+.2e}" for n in areas)
        rich = (4 * areas[128] - areas[64]) / 3 / exact - 1
        print(f"  {key}: {line}; Richardson(64, 128) {rich:+.1e}")


if __name__ == "__main__":
    main()
