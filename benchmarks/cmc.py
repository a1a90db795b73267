"""Benchmark of the constant-mean-curvature companions (the Fourier level-set solver).

Run:  python benchmarks/cmc.py [--terms 24] [--ss-terms 36] [--compare] [--branch] [--path]
                                [--mesh] [--quick]
      python benchmarks/cmc.py --companions [--baseline DIR]

Targets: one CMC step at 24 terms <= 30 s on 2 cores; at H = 0 the solver
returns the exact member's φ and σ to <= 1e-3; the companions agree with an independent
computation to <= 5e-4 in φ and <= 2e-4 relative in σ for |H a| <= 0.2; dA/dV = 2H to
<= 1 % along the branch, through the folds.

Printed: the machine; the H = 0 solves (H'-T right branch at c/a = 0.80, 24 terms; S'-S''
right branch at c/a = 0.70, 36 terms) against the exact members (boundary integrals); the
time of one arclength
step; with --compare the fixed-H companions against the independent reference points of
tests/data/cmc_reference.csv (discrete area at fixed volume, benchmarks/cmc_reference.py);
with --branch both fixed-c/a branches with their folds against the reference values and
the dA/dV identity; with --path the c/a-free path at constant φ from H'-T, with c/a along
it; with --mesh figure 10: the fixed-c/a arc of the left-branch member ω0 = 0.3 across the
pinch of T's tube onto the triangular mesh M1, to H a = +0.9 (the paper's H = -0.9/a),
with the H spread (target: the 1 % bound) and the dA/dV identity on the M1 segment.

With --companions: the two `phasefit cmc ... --solver fourier` examples of docs/cmc.md, each
run as a command; printed are their CPU seconds (user + system of the child process: the
machine is shared, so wall time says little), the figures measured before the separable
evaluation (at 10f3edb, on the machine named there) and the target, 5x faster. With
--baseline DIR the "before" figures are measured again on this machine, with DIR's phasefit
package first on the Python path (e.g. DIR from `git archive 10f3edb phasefit | tar -x -C
DIR`).
"""

import argparse
import csv
import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import describe  # noqa: E402

from phasefit.cmc import (S_H, S_PHI, branch_folds, cmc_branch, companion,  # noqa: E402
                          crossings, identity_errors, solve_cmc, starting_series)
from phasefit.minimal import compute_member  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent

#: The examples of docs/cmc.md (arguments of `phasefit cmc`), and their CPU seconds (user +
#: system) before the separable evaluation: commit 10f3edb on an Intel Xeon (SkylakeX
#: OpenBLAS kernels), 2 cores shared with other jobs (load 5-12), default BLAS threads (2).
#: That S'-S'' run ended not converged (H spread 1.45 %); with OPENBLAS_NUM_THREADS=1 the same
#: code converged (0.469 %) in 337.9 s.
COMPANIONS = [
    (["ht", "--omega0", "0.526452772191", "--h-times-a", "-0.05", "--solver", "fourier"], 153.5),
    (["ss", "--omega0", "0.771393713348", "--h-times-a", "0.1", "--solver", "fourier"], 565.2),
]
SPEED_TARGET = 5.0


def command_cpu(args, pythonpath=None):
    """CPU seconds (user + system) of `python -m phasefit cmc ARGS --json`, and its JSON."""
    env = dict(os.environ)
    if pythonpath:
        env["PYTHONPATH"] = str(pythonpath) + os.pathsep + env.get("PYTHONPATH", "")
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    run = subprocess.run([sys.executable, "-m", "phasefit", "cmc", *args, "--json"], env=env,
                         capture_output=True, text=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if run.returncode not in (0, 1):          # 1: a companion that is reported not converged
        raise SystemExit(f"phasefit cmc {' '.join(args)} failed: {run.stderr.strip()}")
    out = run.stdout
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return cpu, json.loads(out)


def companions(baseline=None):
    """The docs' examples: CPU seconds now against before, beside the 5x target."""
    print(f"\nthe docs/cmc.md examples, CPU seconds per companion [target: {SPEED_TARGET:g}x "
          "faster than before]:")
    for args, stored in COMPANIONS:
        cpu, result = command_cpu(args)
        if baseline is not None:
            before, old = command_cpu(args, baseline)
            where = "measured now"
            drift = (f"; phi {result['phi'] - old['phi']:+.1e}, H spread "
                     f"{old['h_spread']:.2e} -> {result['h_spread']:.2e}")
        else:
            before, where, drift = stored, "stored, 10f3edb", ""
        ratio = f"{before / cpu:.1f}x" if before else "n/a"
        print(f"  phasefit cmc {' '.join(args)}: {cpu:.1f} s (before: "
              f"{'%.1f s' % before if before else 'not measured'}, {where}) -> {ratio} "
              f"[target {SPEED_TARGET:g}x]; phi {result['phi']:.7f}, H spread "
              f"{result['h_spread']:.2e}, {'converged' if result['converged'] else 'NOT'}"
              + drift, flush=True)
CASES = [  # family, omega0 (right branch), c/a, the reference values (an independent minimiser)
    ("ht", 0.526452772191, 0.80, "phi max phi0 + 0.001 at H a = -0.061; H a >= -0.151; "
     "phi min at H a = +0.35"),
    ("ss", 0.771393713348, 0.70, "phi min at H a = +0.106; H a ends at -0.444"),
]


def show(point, t0):
    s = point.state
    print(f"    {time.process_time() - t0:6.0f} s CPU  H a {s.h_times_a:+.4f}  "
          f"c/a {s.c_over_a:.5f}  "
          f"phi {s.phi:.7f}  sigma {s.sigma:.7f}  spread {s.h_spread:.1e}  "
          f"{'ok ' if s.converged else 'NOT'}  {point.label} (chi {point.chi_per_cell}, "
          f"dims {point.side_plus_dim}/{point.side_minus_dim})", flush=True)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--terms", type=int, default=24, help="Fourier terms for H'-T")
    p.add_argument("--ss-terms", type=int, default=36, help="Fourier terms for S'-S'' (24 "
                   "leave std(H) a = 4e-3 at H = 0, too much for the 1 %% bound below |H a| 0.4)")
    p.add_argument("--compare", action="store_true",
                   help="against the reference CSV (~30 min: 20 fixed-H solves per family)")
    p.add_argument("--branch", action="store_true",
                   help="fixed-c/a branches (~20 min for H'-T, an hour or more for S'-S'')")
    p.add_argument("--path", action="store_true", help="c/a-free path to H a = +-0.9 (~30 min)")
    p.add_argument("--mesh", action="store_true", help="figure 10: across the pinch to M1 at "
                   "H a = +0.9 (~15 min at 24 terms)")
    p.add_argument("--quick", action="store_true", help="H'-T only")
    p.add_argument("--companions", action="store_true", help="only the docs' two examples, "
                   "CPU seconds before and after (~1 min now, ~3 min and more before)")
    p.add_argument("--baseline", type=Path, default=None, help="with --companions: measure "
                   "'before' with the phasefit package in this folder")
    args = p.parse_args()
    print(describe())
    if args.companions:
        companions(args.baseline)
        return
    print("targets: one CMC step at 24 terms <= 30 s; H = 0: phi, sigma to 1e-3; vs the "
          "independent reference: 5e-4 (phi), 2e-4 relative (sigma) for |H a| <= 0.2; "
          "dA/dV = 2H to 1 %")
    cases = CASES[:1] if args.quick else CASES
    zeros = {}
    terms = {"ht": args.terms, "ss": args.ss_terms}
    for fam, omega0, c_over_a, _ in cases:
        exact = compute_member(fam, omega0)
        series = starting_series(fam, omega0, terms[fam])
        t = time.process_time()
        zero = solve_cmc(series, h_times_a=0.0)
        zeros[fam] = zero
        print(f"\n{fam} omega0 = {omega0} (c/a = {series.c_over_a:.6f}), {terms[fam]} terms: "
              f"H = 0 from the series fit in {time.process_time() - t:.1f} s "
              f"({zero.iterations} iterations), std(H)·a = {zero.h_std_times_a:.1e}")
        print(f"  phi   {zero.phi:.10f}  exact {exact.phi:.10f}  diff {zero.phi - exact.phi:+.1e}")
        print(f"  sigma {zero.sigma:.10f}  exact {exact.sigma:.10f}  rel diff "
              f"{zero.sigma / exact.sigma - 1:+.1e}")
    zero = zeros["ht"]
    first = solve_cmc(zero.series, h_times_a=-0.02)
    t = np.array([(first.phi - zero.phi) / S_PHI, (first.h_times_a - zero.h_times_a) / S_H])
    gap = np.linalg.norm(t)
    coef = np.concatenate([[first.series.constant], first.series.coefficients])
    coef0 = np.concatenate([[zero.series.constant], zero.series.coefficients])
    from phasefit.cmc import with_coefficients
    guess = with_coefficients(first.series, coef + (coef - coef0) * 0.5 / gap)
    t0 = time.process_time()
    step = solve_cmc(guess, arclength=(first.phi, first.h_times_a, *(t / gap), S_PHI, S_H, 0.5))
    print(f"\none arclength step (H'-T, ds = 0.5 from H a = -0.02): "
          f"{time.process_time() - t0:.1f} s, {step.iterations} iterations -> H a = "
          f"{step.h_times_a:+.4f}, spread {step.h_spread:.1e}  [target <= 30 s]")
    if args.compare:
        compare(cases, zeros)
    if args.branch:
        for fam, omega0, c_over_a, statement in cases:
            t0 = time.process_time()
            print(f"\n{fam} branch at c/a = {c_over_a} ({terms[fam]} terms):")
            points = cmc_branch(zeros[fam].series, -0.5, 0.45, steps=30,
                                progress=lambda pt: show(pt, t0))
            for f in branch_folds(points):
                print(f"  fold: {f.quantity} {f.kind} at H a = {f.h_times_a:+.4f}, "
                      f"phi = {f.phi:.6f} (phi - phi0 = {f.phi - zeros[fam].phi:+.5f})")
            print(f"  reference: {statement}")
            errors = identity_errors(points)
            if errors:
                print(f"  dA/dV = 2H: largest relative error {max(e for _, e in errors):.2e} "
                      f"over {len(errors)} steps [target 1e-2]")
    if args.path:
        t0 = time.process_time()
        print(f"\nH'-T c/a-free path at constant phi = {zero.phi:.6f} ({args.terms} terms):")
        points = cmc_branch(zero.series, -0.95, 0.95, steps=30, ds=1.0, cell="constant_phi",
                            progress=lambda pt: show(pt, t0))
        errors = identity_errors(points)
        print(f"  {len(points)} points; topologies along it: "
              f"{' -> '.join(dict.fromkeys(pt.label for pt in points))}")
    if args.mesh:
        mesh_figure(args.terms)


def mesh_figure(terms):
    """Figure 10: from the minimal member ω0 = 0.3 across the pinch to M1 at H a = +0.9."""
    t0 = time.process_time()
    series = starting_series("ht", 0.3, terms)
    print(f"\nfigure 10: H'-T omega0 = 0.3, c/a = {series.c_over_a:.5f} fixed, {terms} terms; "
          "the arc from the minimal member across pinches until M1 reaches H a = +0.9:")
    state, path = companion(series, 0.9, "M1", progress=lambda pt: show(pt, t0))
    for a, b in crossings(path):
        print(f"  pinch crossed at H a = {a.state.h_times_a:+.4f}: {a.label} (phi "
              f"{a.state.phi:.5f}) -> {b.label} (phi {b.state.phi:.5f})")
    print(f"  M1 at H a = {state.h_times_a:+.5f}: phi(T) {state.phi:.6f}  sigma "
          f"{state.sigma:.6f}  H spread {state.h_spread:.2e} [bound 1e-2]  "
          f"{'converged' if state.converged else 'NOT converged'}  "
          f"({time.process_time() - t0:.0f} s in all)")
    errors = identity_errors([p for p in path if p.label == "M1"])
    if errors:
        print(f"  dA/dV = 2H on the M1 segment: largest relative error "
              f"{max(e for _, e in errors):.2e} over {len(errors)} steps [target 1e-2]")


def compare(cases, zeros):
    path = ROOT / "tests" / "data" / "cmc_reference.csv"
    lines = [ln for ln in path.read_text().splitlines() if not ln.startswith("#")]
    rows = list(csv.DictReader(lines))
    print(f"\nagainst the independent reference ({path.name}; fixed-H solves):")
    worst_phi = worst_sigma = 0.0
    for fam, _, _, _ in cases:
        for sign in (1, -1):
            last = zeros[fam]
            for r in sorted((r for r in rows if r["family"] == fam
                             and sign * float(r["h_times_a"]) > 0),
                            key=lambda r: abs(float(r["h_times_a"]))):
                h = float(r["h_times_a"])
                t = time.process_time()
                st = solve_cmc(last.series, h_times_a=h)
                last = st
                dphi, dsig = st.phi - float(r["phi"]), st.sigma / float(r["sigma"]) - 1
                worst_phi, worst_sigma = max(worst_phi, abs(dphi)), max(worst_sigma, abs(dsig))
                print(f"  {fam} ({len(st.series.coefficients)} terms) H a {h:+.2f}: dphi "
                      f"{dphi:+.1e} (reference's error {float(r['phi_error']):.0e}), "
                      f"dsigma/sigma {dsig:+.1e}, spread "
                      f"{st.h_spread:.1e} {'ok' if st.converged else 'NOT converged'} "
                      f"({time.process_time() - t:.0f} s)", flush=True)
    print(f"  largest |dphi| {worst_phi:.1e} [target 5e-4], |dsigma|/sigma {worst_sigma:.1e} "
          "[target 2e-4]")


if __name__ == "__main__":
    main()
