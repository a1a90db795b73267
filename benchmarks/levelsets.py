"""Benchmark of the paper's §3: level surfaces, topology diagram, curvature, series.

Run:  python benchmarks/levelsets.py [--quick]

Targets (2-core machine): the topology diagram (figure 8, drawn and saved) <= 10 s.
Accuracy printed: every region and both sides of every boundary classified by the voxel/mesh
route at a fine grid against the Morse classification; area and φ convergence of the level
surface tools; the single extra P4/mmm star giving the S'-S'' topology; the Fourier error
table of the exact surfaces.
"""

import argparse
import itertools
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import describe  # noqa: E402

import matplotlib  # noqa: E402

matplotlib.use("Agg")

from phasefit.levelsets import (  # noqa: E402
    EXACT_EDGE_PATTERN,
    FourierSeries,
    analyse_surface,
    boundary_lines,
    classify,
    cosine_basis,
    edge_pattern,
    plot_diagram,
    representative_points,
    series_errors,
    three_term_series,
)
from phasefit.minimal import compute_member  # noqa: E402


def diagram_timing():
    print("\n1. topology diagram: classify, draw and save (target <= 10 s)")
    for g in ("p6mmm", "p4mmm"):
        t0 = time.perf_counter()
        with tempfile.TemporaryDirectory() as tmp:
            fig = plot_diagram(g)
            fig.savefig(Path(tmp) / "d.png", dpi=120)
        print(f"   {g}: {time.perf_counter() - t0:.2f} s")


def regions_and_boundaries(spacing):
    print(f"\n2. Morse classification vs voxel/mesh route (grid spacing {spacing} a, c/a = 0.8)")
    for g in ("p6mmm", "p4mmm"):
        bad = 0
        checked = 0
        for lab, (a, b) in representative_points(g).items():
            c = classify(g, a, b)
            s = three_term_series(g, a, b, 0.8)
            v = analyse_surface(s, s.lattice(), spacing=spacing)
            ok = v.consistent and v.chi_mesh == c.chi_per_cell and \
                (v.plus_dim, v.minus_dim) == (c.side_plus_dim, c.side_minus_dim)
            bad += not ok
            checked += 1
            print(f"   {g} {lab:3s} alpha {a:5.2f} beta {b:6.2f}: Morse chi {c.chi_per_cell:3d} dims "
                  f"{c.side_plus_dim}/{c.side_minus_dim}; voxel chi {v.chi_mesh} "
                  f"({v.chi_plus}/{v.chi_minus}) dims {v.plus_dim}/{v.minus_dim}; phi+ "
                  f"{v.phi_plus:.4f}; sigma {v.sigma:.4f}  {'ok' if ok else 'DIFFERENT'}")
        lines = boundary_lines(g)
        for (t, sgn), a in itertools.product(lines, np.linspace(0.1, 3.9, 39)):
            b = t + sgn * a
            if min(abs(b - (t2 + s2 * a)) for t2, s2 in lines if (t2, s2) != (t, sgn)) < 0.15:
                continue
            for beta in (b - 0.06, b + 0.06):
                c = classify(g, a, beta)
                s = three_term_series(g, a, beta, 0.8)
                v = analyse_surface(s, s.lattice(), spacing=spacing, mesh=False)
                if c.label == "none":
                    ok = not v.exists
                else:
                    ok = v.chi_plus == v.chi_minus == c.chi_per_cell and \
                        (v.plus_dim, v.minus_dim) == (c.side_plus_dim, c.side_minus_dim)
                bad += not ok
                checked += 1
        print(f"   {g}: {checked} surfaces (regions + 0.06 either side of the boundaries), "
              f"{bad} disagreements")


def convergence():
    print("\n3. area and phi of a level surface against the grid spacing (H'-T-type B, "
          "alpha 1.5, beta 0.3)")
    s = three_term_series("p6mmm", 1.5, 0.3, 0.8)
    for h in (0.04, 0.02, 0.01, 0.007):
        t0 = time.perf_counter()
        v = analyse_surface(s, s.lattice(), spacing=h)
        print(f"   h = {h:5.3f} a: area {v.area:.6f} a^2, phi+ {v.phi_plus:.6f}, chi {v.chi_mesh}"
              f"  ({time.perf_counter() - t0:.2f} s)")


def ss_extra_star():
    print("\n4. P4/mmm: the three-term diagram has no genus-4 region (Morse chi per region: "
          + ", ".join(f"{lab} {classify('p4mmm', *p).chi_per_cell}"
                      for lab, p in representative_points("p4mmm").items()) + ")")
    ca = 0.7
    terms = cosine_basis("p4mmm", ca, n_terms=8)
    t1 = terms[0]
    t2 = next(t for t in terms if np.allclose(t.k[:, :2], 0))
    extras = [t for t in terms if t is not t1 and t is not t2][:5]
    print(f"   one extra star at a time (c/a = {ca}), coefficients alpha, gamma in [-2, 2] "
          "(step 0.5), beta in [-3, 3] (step 0.5):")
    for ex in extras:
        found = []
        for al, ga, be in itertools.product(np.linspace(-2, 2, 9), np.linspace(-2, 2, 9),
                                            np.linspace(-3, 3, 13)):
            f = FourierSeries("p4mmm", ca, [t1, t2, ex], [1.0, al, ga], -be)
            if edge_pattern(f, "p4mmm", ca, n=101) != EXACT_EDGE_PATTERN:
                continue
            v = analyse_surface(f, f.lattice(), spacing=0.05, mesh=False)
            if v.chi_plus == v.chi_minus == -6 and (v.plus_dim, v.minus_dim) == (3, 3):
                found.append((al, ga, be))
        print(f"   + star {ex.hkl}: {len(found)} grid points with the S'-S'' topology and "
              f"prism-edge pattern" + (f", e.g. alpha {found[0][0]}, gamma {found[0][1]}, "
                                        f"beta {found[0][2]}" if found else ""))


def series_table(quick):
    print("\n5. Fourier series of the exact surfaces: distance of exact points from f = 0")
    terms = (3, 8, 16, 24) if quick else (2, 3, 4, 8, 12, 16, 24, 32, 48)
    for family, omega0 in (("ht", 0.5), ("ss", 0.6)):
        exact = compute_member(family, omega0)
        t0 = time.perf_counter()
        rows = series_errors(family, omega0, terms=terms, edge_length=0.01)
        print(f"   {family} omega0 = {omega0} (c/a = {exact.c_over_a:.4f}, exact phi "
              f"{exact.phi:.4f}, sigma {exact.sigma:.4f}); {time.perf_counter() - t0:.1f} s")
        print("     N   |k|max*a   largest (a)   RMS (a)")
        for r in rows:
            print(f"   {r.n_terms:3d}   {r.k_max:7.2f}   {r.max_distance:10.2e}   "
                  f"{r.rms_distance:9.2e}")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--quick", action="store_true", help="coarser grids, fewer series terms")
    args = p.parse_args()
    print(describe())
    diagram_timing()
    regions_and_boundaries(0.03 if args.quick else 0.015)
    convergence()
    ss_extra_star()
    series_table(args.quick)


if __name__ == "__main__":
    main()
