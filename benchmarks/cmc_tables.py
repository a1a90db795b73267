"""Build time and held-out accuracy of the CMC tables (phasefit/cmc/data/*_cmc.csv).

    python benchmarks/cmc_tables.py                     # the shipped tables' figures
    python benchmarks/cmc_tables.py --cache DIR         # (re)build through DIR, then the figures

Prints per family: the ω0 range and nodes, how each side ends (folds in H, ends of the
exact-mesh continuation), the build's CPU time (branches and held-out solves, from the
table's provenance and, with --cache, this run's own), the held-out accuracy against the
targets (|Δφ| ≤ 2e-5, |Δσ|/σ ≤ 1e-5: the table against fresh branches at the logit-midpoint
of every ω0 gap, at their own nodes), H = 0 against the exact minimal member,
the table against the refined reference points (tests/data/cmc_reference.csv, meshes 0.01,
0.005, 0.0025 a), the lookup speed, and the machine. The shipped tables took 8.3 (S'-S'') and
5.4 (H'-T) min of CPU; with a complete cache a build takes seconds.
"""

import argparse
import csv
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import describe  # noqa: E402

from phasefit.cmc import build_cmc_table, cmc_table  # noqa: E402
from phasefit.cmc import TABLE_PHI_TARGET, TABLE_SIGMA_REL_TARGET  # noqa: E402
from phasefit.minimal import compute_member  # noqa: E402

REFERENCE = Path(__file__).resolve().parents[1] / "tests" / "data" / "cmc_reference.csv"
MEMBERS = {"ht": 0.526452772191, "ss": 0.771393713348}


def _report(family, table, records=None, run_cpu=None):
    p = table.provenance
    print(f"\n== {family}: omega0 in [{table.omega0_min:g}, {table.omega0_max:g}], "
          f"{len(table.omega0)} omega0 nodes x {len(table.xi)} xi nodes x 2 sides; meshes "
          f"{p['edge_lengths']} a")
    for s in ("lo", "hi"):
        kinds = table.edge_kinds[s]
        e = table.edges[s]
        print(f"  side {s}: edge H·a from {e.min():+.4f} to {e.max():+.4f}; "
              + ", ".join(f"{k} at {sum(x == k for x in kinds)} nodes"
                          for k in ("fold", "end", "limit") if k in kinds))
        for w, edge, k in zip(table.omega0, e, kinds):
            print(f"    omega0 {w:.4f}  c/a {table.c_over_a_at(w):.4f}  edge {edge:+.5f} ({k})")
    print(f"  build CPU: {p['build_cpu_seconds'] / 60:.1f} min (all branches, held-out ones "
          f"included)" + (f"; this run {run_cpu / 60:.1f} min" if run_cpu is not None else ""))
    print(f"  held-out accuracy: phi {p['phi_accuracy']:.2e} (target {TABLE_PHI_TARGET:.0e}), "
          f"sigma {p['sigma_rel_accuracy']:.2e} relative (target "
          f"{TABLE_SIGMA_REL_TARGET:.0e}), edges beyond the held-out ones by up to "
          f"{p['edge_overreach_max']:+.1e} in H·a; "
          f"{p['accuracy_method']}")
    print(f"  Richardson estimate of the finer mesh's own error (largest over the nodes): phi "
          f"{p['richardson_phi_error_max']:.1e}, sigma {p['richardson_sigma_rel_error_max']:.1e}"
          f" relative")
    for w, dphi, dsig, dedge in p.get("heldout", ()):
        print(f"    held-out omega0 {w:.4f}: phi {dphi:.1e}, sigma {dsig:.1e}, ends {dedge:.1e} "
              f"in H·a")
    for w, why in p.get("heldout_unsolved", ()):
        print(f"    held-out omega0 {w:.4f}: not solved ({why})")
    omegas = np.linspace(table.omega0_min, table.omega0_max, 25)
    exact = [compute_member(family, w) for w in omegas]
    print(f"  H = 0 against the exact member (25 omega0): phi "
          f"{np.max(np.abs(table.phi(omegas, 0.0) - [m.phi for m in exact])):.1e}, sigma "
          f"{np.max(np.abs(table.sigma(omegas, 0.0) / [m.sigma for m in exact] - 1)):.1e} "
          f"relative (target 1e-8)")
    rows = [r for r in csv.DictReader(ln for ln in REFERENCE.read_text().splitlines()
                                      if not ln.startswith("#")) if r["family"] == family]
    lo, hi = table.fold_h_times_a(MEMBERS[family])
    rows = [r for r in rows if lo <= float(r["h_times_a"]) <= hi]
    h = np.array([float(r["h_times_a"]) for r in rows])
    dphi = table.phi(MEMBERS[family], h) - [float(r["phi"]) for r in rows]
    dsig = table.sigma(MEMBERS[family], h) / [float(r["sigma"]) for r in rows] - 1
    print(f"  against the refined reference at omega0 = {MEMBERS[family]} ({len(rows)} points, "
          f"H·a {h.min():+.2f} to {h.max():+.2f}; tabled H·a [{lo:+.4f}, {hi:+.4f}]): phi "
          f"within {np.max(np.abs(dphi)):.1e}, sigma within {np.max(np.abs(dsig)):.1e} "
          f"relative (the reference's own error up to "
          f"{max(float(r['phi_error']) for r in rows):.1e} in phi)")
    rng = np.random.default_rng(0)
    w = rng.uniform(table.omega0_min, table.omega0_max, 100000)
    lo, hi = table.fold_h_times_a(w)
    hh = lo + (hi - lo) * rng.uniform(0, 1, w.size)
    t0 = time.process_time()
    table.phi(w, hh)
    table.sigma(w, hh)
    print(f"  lookup: {(time.process_time() - t0) / (2 * w.size) * 1e6:.2f} µs CPU per value "
          f"(10^5 random points)")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cache", help="build through this cache folder (resumable) instead of "
                    "reporting the shipped tables")
    args = ap.parse_args()
    print(describe())
    for family in ("ss", "ht"):
        if args.cache:
            t0 = time.process_time()
            table, records = build_cmc_table(family, Path(args.cache) / family)
            _report(family, table, records, time.process_time() - t0)
        else:
            _report(family, cmc_table(family))


if __name__ == "__main__":
    main()
