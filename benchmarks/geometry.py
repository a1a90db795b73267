"""Benchmark of the exact geometry: speed and accuracy.

Run:  python benchmarks/geometry.py [--mpmath]

Targets (2-core machine): one exact member (all quantities) <= 10 ms; both tables
(>= 400 members each, from scratch) <= 10 s; relative error <= 1e-10 over ω0 in
[0.01, 0.99] (here measured over the whole accurate range [1e-4, 0.9999]).
"""

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import describe  # noqa: E402

from phasefit import QUANTITIES, compute_member, get_family  # noqa: E402
from phasefit.minimal.crosscheck import area_piece_2d  # noqa: E402
from phasefit.minimal.tables import DEFAULT_NODES, build_table  # noqa: E402


def _values(family, w, order=20):
    m = compute_member(family, w, order=order)
    return np.array([getattr(m, k) for k in QUANTITIES]), m


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mpmath", action="store_true",
                        help="also compare with the 40-digit mpmath reference (~30 s)")
    args = parser.parse_args()
    print(describe())

    print("\n1. time per exact member (all quantities), default order 20")
    for family in ("ss", "ht"):
        ws = np.linspace(0.02, 0.98, 200)
        compute_member(family, 0.5)
        t0 = time.perf_counter()
        for w in ws:
            compute_member(family, w)
        per = (time.perf_counter() - t0) / len(ws) * 1e3
        print(f"   {get_family(family).name:7s} {per:6.2f} ms/member   (target <= 10 ms)")

    print(f"\n2. both tables from scratch ({DEFAULT_NODES} members each, each computed at "
          "orders 20 and 40 for the error estimate)")
    t0 = time.perf_counter()
    tables = [build_table(f) for f in ("ss", "ht")]
    dt = time.perf_counter() - t0
    print(f"   {dt:6.2f} s   (target <= 10 s)")

    print("\n3. accuracy: order 20 against order 40 over the accurate range")
    for t in tables:
        print(f"   {get_family(t.family).name:7s} worst relative change "
              f"{t.provenance['max_relative_error_estimate']:.1e} over {len(t.omega0)} members "
              "(target <= 1e-10)")

    print("\n4. independent routes (worst relative difference over 41 members in [1e-3, 0.999])")
    ws = 1 / (1 + np.exp(-np.linspace(np.log(1e-3 / 0.999), np.log(0.999 / 1e-3), 41)))
    for family in ("ss", "ht"):
        vol = max(abs(compute_member(family, w).phi_divergence / compute_member(family, w).phi - 1)
                  for w in ws)
        area = max(abs(area_piece_2d(family, w) / compute_member(family, w).area_piece - 1)
                   for w in ws[::4])
        print(f"   {get_family(family).name:7s} volume V1+V2 vs divergence theorem {vol:.1e}; "
              f"area boundary vs 2-D eq. 2.9 {area:.1e}")

    if args.mpmath:
        sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
        from reference_mpmath import reference_member

        print("\n5. against the 40-digit mpmath reference (tests/reference_mpmath.py)")
        for family, n in (("ss", 4), ("ht", 6)):
            for w in (1e-4, 0.01, 0.5, 0.99, 0.9999):
                ref = reference_member(n, w, dps=40)
                m = compute_member(family, w)
                err = max(abs(getattr(m, k) / v - 1) for k, v in ref.items())
                print(f"   {get_family(family).name:7s} omega0 = {w:<7g} worst relative "
                      f"difference {err:.1e}")


if __name__ == "__main__":
    main()
