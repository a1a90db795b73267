"""Benchmark of the constant-mean-curvature companions (issue #12 item 7).

Run:  python benchmarks/cmc.py [--terms 24] [--branch] [--reference REF.csv]

Targets (issue #12): one CMC step at 24 terms <= 30 s on 2 cores; at H = 0 the solver
returns the exact member's φ and σ to <= 1e-3; the companions agree with an independent
computation to <= 5e-4 in φ and <= 2e-4 relative in σ for |H a| <= 0.2; dA/dV = 2H to
<= 1 % along the branch.

Printed: the machine; the H = 0 solve against the exact member (boundary integrals) with
its time; the time of one arclength step; with --branch the H'-T right-branch companions at
c/a = 0.80 with their folds against the issue's statements (φ max φ0 + 0.001 at
H a = −0.061, H a >= −0.151, φ min at H a = +0.35) and the dA/dV identity; with
--reference a CSV of independent reference points (columns family, omega0, h_times_a, phi,
sigma) compared at matching H a.
"""

import argparse
import csv
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import describe  # noqa: E402

import phasefit  # noqa: E402
from phasefit.levelsets import (S_H, S_PHI, branch_folds, cmc_branch, identity_errors,  # noqa: E402
                                solve_cmc, starting_series)

HT_RIGHT_080 = 0.526452772191          # `phasefit omega0 ht --c-over-a 0.8`, right branch


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--terms", type=int, default=24)
    p.add_argument("--branch", action="store_true", help="also follow the branch (minutes)")
    p.add_argument("--steps", type=int, default=10)
    p.add_argument("--reference", help="CSV of independent reference points")
    args = p.parse_args()
    print(describe())
    print(f"targets: one CMC step at 24 terms <= 30 s; H = 0: |dphi|, |dsigma| <= 1e-3; "
          f"vs independent: 5e-4 (phi), 2e-4 relative (sigma); dA/dV = 2H to 1 %")
    exact = phasefit.compute_member("ht", HT_RIGHT_080)
    series = starting_series("ht", HT_RIGHT_080, args.terms)
    t = time.perf_counter()
    zero = solve_cmc(series, h_times_a=0.0)
    t_zero = time.perf_counter() - t
    print(f"\nH'-T omega0 = {HT_RIGHT_080} (c/a = {series.c_over_a:.6f}), {args.terms} terms")
    print(f"  H = 0 solve from the series fit: {t_zero:.1f} s, {zero.iterations} iterations, "
          f"std(H)·a = {zero.h_std_times_a:.2e}")
    print(f"  phi   {zero.phi:.10f}  exact {exact.phi:.10f}  diff {zero.phi - exact.phi:+.1e}")
    print(f"  sigma {zero.sigma:.10f}  exact {exact.sigma:.10f}  rel diff "
          f"{zero.sigma / exact.sigma - 1:+.1e}")
    t = time.perf_counter()
    first = solve_cmc(zero.series, h_times_a=-0.02)
    t_first = time.perf_counter() - t
    tangent = np.array([(first.phi - zero.phi) / S_PHI, (first.h_times_a - zero.h_times_a) / S_H])
    gap = np.linalg.norm(tangent)
    coef = lambda s: np.concatenate([[s.series.constant], s.series.coefficients])  # noqa: E731
    guess = coef(first) + (coef(first) - coef(zero)) * 0.5 / gap
    from phasefit.levelsets.cmc import _with_coefficients
    t = time.perf_counter()
    step = solve_cmc(_with_coefficients(first.series, guess),
                     arclength=(first.phi, first.h_times_a, *(tangent / gap), S_PHI, S_H, 0.5))
    t_step = time.perf_counter() - t
    print(f"  fixed-H step to H a = -0.02: {t_first:.1f} s; one arclength step (ds = 0.5): "
          f"{t_step:.1f} s, {step.iterations} iterations -> H a = {step.h_times_a:+.4f}, "
          f"phi = {step.phi:.6f}, spread {step.h_spread:.1e}  [target <= 30 s]")
    if args.branch:
        t = time.perf_counter()
        points = cmc_branch(series, -0.2, 0.4, steps=args.steps,
                            progress=lambda pt: print(
                                f"    H a {pt.state.h_times_a:+.4f} phi {pt.state.phi:.7f} "
                                f"sigma {pt.state.sigma:.7f} spread {pt.state.h_spread:.1e} "
                                f"{pt.label}", flush=True))
        print(f"  branch: {len(points)} points in {time.perf_counter() - t:.0f} s")
        for f in branch_folds(points):
            print(f"  fold: {f.quantity} {f.kind} at H a = {f.h_times_a:+.4f}, phi = {f.phi:.6f}"
                  f" (phi0 {f.phi - exact.phi:+.5f})")
        print("  issue: phi max phi0 + 0.001 at H a = -0.061; H a >= -0.151; phi min at +0.35")
        errors = identity_errors(points)
        if errors:
            print(f"  dA/dV = 2H: largest relative error {max(e for _, e in errors):.2e} "
                  f"[target 1e-2]")
        if args.reference:
            compare(points, args.reference)


def compare(points, path):
    rows = [r for r in csv.DictReader(open(path)) if r["family"] == "ht"
            and abs(float(r["omega0"]) - HT_RIGHT_080) < 1e-9]
    h = np.array([pt.state.h_times_a for pt in points])
    for r in rows:
        href = float(r["h_times_a"])
        i = int(np.argmin(np.abs(h - href)))
        if abs(h[i] - href) > 0.01:
            continue
        pt = points[i].state
        print(f"  ref H a {href:+.4f}: ours H a {h[i]:+.4f} phi {pt.phi - float(r['phi']):+.1e}"
              f" sigma rel {pt.sigma / float(r['sigma']) - 1:+.1e} (nearest step, not "
              "interpolated)")


if __name__ == "__main__":
    main()
