"""Independent CMC reference (the exact-mesh solver): discrete area at fixed volume, refined meshes.

Run:  python benchmarks/cmc_reference.py [reference.csv] [--quick] [--force]

(about 10 minutes on 2 cores; --quick uses meshes twice as coarse, about 2 minutes)

Prints the machine, the two fixed-c/a branches (H'-T right branch at c/a = 0.80, S'-S''
right branch at c/a = 0.70: H·a, φ, σ per step on the finest mesh), the positions of the
extrema of φ and H·a on every mesh with their h² extrapolation against the values of an
independent minimiser, the check dA/dV_T = 2H, the cotangent mean curvature of a solved mesh, the
refinement study (H = 0 limit; φ, σ at fixed H·a on each mesh) and the timings. With a CSV
path it writes the reference points for |H·a| <= 0.2 on both branches (before the first fold
in H on each side) that the Fourier solver is compared against.

Targets: the Fourier solver must agree with this reference to <= 5e-4 in φ and <= 2e-4
relative in σ, so the reference's own error should be well below (aim 1e-5).
"""

import argparse
import csv
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import describe  # noqa: E402

from phasefit.cmc import discrete_branch, discrete_cmc, reference_points  # noqa: E402
from phasefit.minimal import compute_member  # noqa: E402

CASES = [
    # family, omega0, c/a, an independent minimiser's values {extremum kind: H·a}; "H·a ends at −0.444"
    # of S'-S'' is read as the branch's minimum of H·a (a fold in H: beyond it H·a rises again)
    ("ht", 0.526452772191, 0.80, {"phi_max": -0.061, "h_min": -0.151, "phi_min": +0.35}),
    ("ss", 0.771393713348, 0.70, {"phi_min": +0.106, "h_min": -0.444}),
]
H_GRID = np.round(np.arange(-0.20, 0.2001, 0.02), 2) + 0.0      # + 0.0: no "-0.00"


def _richardson(coarse, fine, ratio=4.0):
    return fine + (fine - coarse) / (ratio - 1.0)


def branch_report(family, omega0, c_over_a, statements, edges):
    print(f"\n=== {family} right branch, omega0 = {omega0}, c/a = {c_over_a} ===")
    exact = compute_member(family, omega0)
    print(f"exact member: phi0 = {exact.phi:.9f}, sigma0 = {exact.sigma:.9f}, "
          f"c/a = {exact.c_over_a:.9f}")
    branches = {}
    for h in edges:
        t = time.perf_counter()
        b = discrete_branch(family, omega0, edge_length=h, h_limit=0.6, s_limit=3.0)
        branches[h] = b
        print(f"h = {h:<6g} a: {len(b.points)} steps in {time.perf_counter() - t:.1f} s; "
              f"H·a range [{b.h_times_a.min():+.4f}, {b.h_times_a.max():+.4f}]; ends: "
              + "; ".join(f"{k}: {v}" for k, v in b.end_reasons.items()))
        print("    rebases (s, H·a, jump of H·a): "
              + (", ".join(f"({s:+.2f}, {hh:+.3f}, {j:+.1e})" for s, hh, j in b.rebases)
                 or "none"))
        for e in b.extrema:
            print(f"    {e.kind:8s} s = {e.s:+.5f}  H·a = {e.h_times_a:+.6f}  "
                  f"phi = {e.phi:.7f} (phi - phi0 = {e.phi - exact.phi:+.6f})  "
                  f"sigma = {e.sigma:.7f}")
    print("extrema vs the reference (h² extrapolation from the two finest meshes; "
          "error estimate = |extrapolated - finest|):")
    h1, h2 = edges[-2], edges[-1]
    for kind, stated in statements.items():
        found = []
        for h in (h1, h2):
            ex = [e for e in branches[h].extrema if e.kind == kind]
            found.append(ex[0] if ex else None)
        if None in found:
            print(f"    {kind:10s} reference {stated:+.3f}   ours: not reached on both finest "
                  "meshes")
            continue
        hx = _richardson(found[0].h_times_a, found[1].h_times_a, (h1 / h2) ** 2)
        dphi = _richardson(found[0].phi, found[1].phi, (h1 / h2) ** 2) - exact.phi
        print(f"    {kind:10s} reference H·a = {stated:+.3f}   ours H·a = {hx:+.5f} "
              f"(± {abs(hx - found[1].h_times_a):.1e}), phi - phi0 = {dphi:+.6f}")
    fine = branches[edges[-1]]
    print(f"branch on the finest mesh (h = {edges[-1]} a): s, H·a, phi, sigma")
    for p in fine.points:
        print(f"    {p.s:+8.4f} {p.h_times_a:+9.5f} {p.phi:.7f} {p.sigma:.7f}")
    # dA/dV_T = 2H, i.e. ΔA = ∫ λ dV_T along the branch (DiscreteBranch.identity_errors)
    rel = fine.identity_errors()
    if rel:
        print(f"dA/dV_T = 2H (ΔA = ∫ λ dV_T over {len(rel)} pairs of steps, Gauss on quadratic "
              f"interpolants): relative discrepancy largest {max(rel):.1e}, median "
              f"{np.median(rel):.1e}")
    return branches


def refinement_report(family, omega0, edges):
    print(f"\n--- refinement, {family} omega0 = {omega0} ---")
    exact = compute_member(family, omega0)
    print("H = 0 limit (discrete minimal surface at phi0): raw mesh phi, sigma vs exact")
    for h in edges:
        r = discrete_cmc(family, omega0, edge_length=h, refine=False)
        print(f"    h = {h:<6g} H·a = {r.h_times_a:+.2e}  raw phi - exact = "
              f"{r.phi_mesh - exact.phi:+.2e}  raw sigma rel. err = "
              f"{(r.sigma_mesh - exact.sigma) / exact.sigma:+.2e}  (by differences: "
              f"sigma rel. err {(r.sigma - exact.sigma) / exact.sigma:+.2e})")
    r = discrete_cmc(family, omega0, h_times_a=0.1, edge_length=edges[-1], refine=False)
    lo, med, hi = r.curvature_spread
    print(f"cotangent mean curvature of the solved mesh at H·a = 0.1 (h = {edges[-1]}): "
          f"median {med:+.6f}, 5-95 % [{lo:+.5f}, {hi:+.5f}]")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("csv", nargs="?", help="write the reference points to this CSV file")
    parser.add_argument("--quick", action="store_true",
                        help="coarser meshes (0.04, 0.02, 0.01 a) for a fast look")
    parser.add_argument("--force", action="store_true", help="overwrite the CSV file")
    parser.add_argument("--points-only", action="store_true",
                        help="only the reference points (and the CSV), no branch reports")
    args = parser.parse_args(argv)
    if args.csv and Path(args.csv).exists() and not args.force:
        parser.error(f"{args.csv} exists (use --force to overwrite)")
    edges = (0.04, 0.02, 0.01) if args.quick else (0.02, 0.01, 0.005)
    ref_edges = (0.02, 0.01, 0.005) if args.quick else (0.01, 0.005, 0.0025)
    print(describe())
    print(f"edge lengths (units of a): branches {edges}, reference points {ref_edges}")
    t0 = time.perf_counter()
    for family, omega0, c_over_a, statements in ([] if args.points_only else CASES):
        t = time.perf_counter()
        branch_report(family, omega0, c_over_a, statements, edges)
        refinement_report(family, omega0, edges)
        print(f"time for {family}: {time.perf_counter() - t:.1f} s")
    rows = []
    print("\n--- reference points at fixed H·a (Richardson from the two finest meshes) ---")
    for family, omega0, c_over_a, _ in CASES:
        t = time.perf_counter()
        pts = reference_points(family, omega0, H_GRID, edge_lengths=ref_edges)
        print(f"{family}: {len(pts)} points in {time.perf_counter() - t:.1f} s")
        print("    H·a      phi          err      sigma        rel.err   phi per mesh")
        for p in pts:
            print(f"    {p.h_times_a:+.2f}  {p.phi:.8f}  {p.phi_error:.1e}  {p.sigma:.8f}  "
                  f"{p.sigma_error / p.sigma:.1e}  "
                  + " ".join(f"{v:.7f}" for v in p.phi_by_mesh))
            rows.append(p)
        worst_phi = max(p.phi_error for p in pts)
        worst_sigma = max(p.sigma_error / p.sigma for p in pts)
        print(f"    largest estimated error: phi {worst_phi:.1e}, sigma {worst_sigma:.1e} "
              "relative")
    print(f"\ntotal time {time.perf_counter() - t0:.1f} s")
    if args.csv:
        import datetime

        import phasefit

        stamp = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
        with open(args.csv, "w", newline="") as fh:
            fh.write(
                "# Independent discrete CMC reference points (exact-mesh solver), written by\n"
                f"# benchmarks/cmc_reference.py, phasefit {phasefit.__version__}, {stamp}.\n"
                "# Method: area at fixed second-labyrinth volume on the exact piece mesh\n"
                "# (phasefit.cmc.reference_points: Newton with exact sparse Hessians, one\n"
                "# Newton solve at fixed H per mesh), phi and sigma by differences from the exact\n"
                "# member, Richardson in h^2 from the two finest meshes (edge_lengths, units of\n"
                "# a); phi_error, sigma_error: the larger of the change of the extrapolation\n"
                "# between the mesh pairs and the finest mesh's distance to it (absolute).\n"
                "# Units: all columns dimensionless; h_times_a = H a, positive when the\n"
                "# mean-curvature vector points into the second-listed labyrinth (S'' / T).\n"
                "# Only points before the first fold in H on each side of the branch.\n")
            writer = csv.writer(fh)
            writer.writerow(["family", "omega0", "c_over_a", "h_times_a", "phi", "sigma",
                             "phi_error", "sigma_error", "edge_lengths"])
            for p in rows:
                writer.writerow([p.family, repr(p.omega0), f"{p.c_over_a:.12g}",
                                 f"{p.h_times_a:.2f}", f"{p.phi:.10f}", f"{p.sigma:.10f}",
                                 f"{p.phi_error:.2e}", f"{p.sigma_error:.2e}",
                                 ";".join(f"{h:g}" for h in p.edge_lengths)])
        print(f"wrote {len(rows)} reference points to {args.csv}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
