"""Benchmark of `phasefit cmc`'s default solver: one exact-mesh companion, time and accuracy.

Run:  python benchmarks/cmc_mesh.py [--edge-length 0.007 [0.01 ...]]

Targets: <= 10 s per companion on the 2-core machine; φ within 2e-5 and σ within 1e-5 relative
of the refined reference (tests/data/cmc_reference.csv: meshes 0.01, 0.005, 0.0025 a, h²
extrapolation). Printed per edge length (the finer of the two meshes; the coarser has twice
it), for H·a = −0.1, +0.1, +0.2 on both families' members of that file: the CPU time of
`discrete_cmc` as `phasefit cmc` calls it, the extrapolated φ and σ against the reference,
the finer mesh's own φ error and the Richardson estimate of it.
"""

import argparse
import csv
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import describe  # noqa: E402

from phasefit.cmc import COMPANION_EDGE_LENGTH, discrete_cmc  # noqa: E402

REFERENCE = Path(__file__).resolve().parent.parent / "tests" / "data" / "cmc_reference.csv"
MEMBERS = {"ht": 0.526452772191, "ss": 0.771393713348}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--edge-length", type=float, nargs="+", default=[COMPANION_EDGE_LENGTH])
    args = p.parse_args(argv)
    rows = csv.DictReader(ln for ln in REFERENCE.read_text().splitlines()
                          if not ln.startswith("#"))
    ref = {(r["family"], float(r["h_times_a"])): (float(r["phi"]), float(r["sigma"]))
           for r in rows}
    print(describe())
    print("targets: <= 10 s per companion; |Δφ| <= 2e-5, |Δσ|/σ <= 1e-5 against the reference")
    print("\nedge (a)  family  H·a     Δφ (extrap.)  Δφ (finer mesh)  estimate  Δσ/σ (extrap.)"
          "  CPU (s)")
    for edge in args.edge_length:
        worst_phi, worst_sigma, worst_time = 0.0, 0.0, 0.0
        for family, omega0 in MEMBERS.items():
            for h in (-0.1, 0.1, 0.2):
                t0 = time.process_time()
                c = discrete_cmc(family, omega0, h_times_a=h, edge_length=edge)
                cpu = time.process_time() - t0
                phi, sigma = ref[(family, h)]
                d_phi, d_sigma = c.phi_extrapolated - phi, (c.sigma_extrapolated - sigma) / sigma
                worst_phi, worst_sigma = max(worst_phi, abs(d_phi)), max(worst_sigma, abs(d_sigma))
                worst_time = max(worst_time, cpu)
                print(f"{edge:8.4f}  {family:6s}  {h:+.2f}  {d_phi:+12.1e}  {c.phi - phi:+15.1e}"
                      f"  {c.phi_error:8.1e}  {d_sigma:+14.1e}  {cpu:7.1f}", flush=True)
        print(f"edge {edge:g} a: worst |Δφ| {worst_phi:.1e} (target 2e-5), |Δσ|/σ "
              f"{worst_sigma:.1e} (target 1e-5), CPU {worst_time:.1f} s (target 10 s)\n")


if __name__ == "__main__":
    main()
