"""Benchmark of `phasefit assess` on cubic rows: CPU time per sample and surface.

Run:  python benchmarks/cubic_assess.py [--samples N]

Target (2-core machine): one cubic surface (monolayer and film, both film assignments,
the L quantiles and packing) <= 0.2 s CPU per sample, so that an `unknown` row's three
surfaces add well under a second to the genus-4 families' time. CPU time
(time.process_time), since the machine is shared.
"""

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import describe  # noqa: E402

from phasefit.inference.cubic_model import assess_cubic  # noqa: E402
from phasefit.inference.samples_csv import Sample  # noqa: E402

TARGET_S = 0.2


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=30)
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    print(describe())
    assess_cubic(_sample(rng, "g"), "g")         # geometry constants computed once
    for surface in ("p", "d", "g"):
        samples = [_sample(rng, surface) for _ in range(args.samples)]
        start = time.process_time()
        for s in samples:
            assess_cubic(s, surface)
        per = (time.process_time() - start) / len(samples)
        print(f"{surface}: {per * 1e3:.1f} ms CPU per sample ({len(samples)} samples; target "
              f"<= {TARGET_S * 1e3:.0f} ms): {'ok' if per <= TARGET_S else 'SLOWER'}")


def _sample(rng, surface):
    return Sample(sample="B", line=2, lattice=surface, families=(), a=rng.uniform(8, 16),
                  a_err=0.1, c=None, c_err=None, ac_corr=0.0,
                  phi_apolar=rng.uniform(0.1, 0.9), phi_err=0.02, phi_given="phi_apolar",
                  surfaces=(surface,), chain_volume=0.35, chain_length=1.67,
                  chain_source="chain_carbons = 12 (Tanford)")


if __name__ == "__main__":
    main()
