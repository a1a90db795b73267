"""CPU time of the CMC model's exact grid posterior and of its Bayes factor.

    python benchmarks/cmc_model.py [--samples 20]

Per family: samples drawn from the CMC companions (ω0, H·a uniform over the tabled region,
either assignment, a = 10 nm, a and c errors 0.5 %, φ error 0.01), and for each the CPU time
(time.process_time) of ``CMCFamilyModel(...).grid_posterior()`` (target ≤ 50 ms per sample
and family), of its ``summary()`` (mode probabilities, H·a and radius quantiles, curvature
words) and of ``bayes_factor_cmc_vs_minimal`` (three CMC grids: the H prior and its half and
double width, and the minimal model over the same ω0 range). The first call per family, which
tabulates the first-pass grid, is timed apart.
"""

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import describe  # noqa: E402

from phasefit.cmc import cmc_table  # noqa: E402
from phasefit.inference.cmc_model import CMCFamilyModel, bayes_factor_cmc_vs_minimal  # noqa: E402
from phasefit.inference.likelihood import Observation  # noqa: E402

TARGET_S = 0.050


def _draw(family, rng):
    table = cmc_table(family)
    omega0 = rng.uniform(table.omega0_min, table.omega0_max)
    lo, hi = table.fold_h_times_a(omega0)
    phi = table.phi(omega0, rng.uniform(lo, hi))
    phi_ap = phi if rng.integers(2) else 1.0 - phi
    a, c = 10.0, 10.0 * table.c_over_a_at(omega0)
    return Observation(a=a * (1 + 0.005 * rng.standard_normal()), a_err=0.005 * a,
                       c=c * (1 + 0.005 * rng.standard_normal()), c_err=0.005 * c, ac_corr=0.0,
                       phi_apolar=phi_ap + 0.01 * rng.standard_normal(), phi_err=0.01)


def _cpu(fn):
    t0 = time.process_time()
    out = fn()
    return time.process_time() - t0, out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=20)
    args = parser.parse_args(argv)
    rng = np.random.default_rng(0)
    print(f"target: grid posterior <= {TARGET_S * 1e3:.0f} ms of CPU per sample and family")
    for family in ("ss", "ht"):
        first, _ = _cpu(lambda: CMCFamilyModel(family, _draw(family, rng)).grid_posterior())
        grid_t, summary_t, bf_t = [], [], []
        for _ in range(args.samples):
            obs = _draw(family, rng)
            t, grid = _cpu(lambda: CMCFamilyModel(family, obs).grid_posterior())
            grid_t.append(t)
            summary_t.append(_cpu(grid.summary)[0])
            bf_t.append(_cpu(lambda: bayes_factor_cmc_vs_minimal(family, obs))[0])
        ms = 1e3 * np.array([grid_t, summary_t, bf_t])
        print(f"{family}: first call {first * 1e3:.0f} ms; over {args.samples} samples "
              f"(median, max) grid posterior {np.median(ms[0]):.1f}, {ms[0].max():.1f} ms; "
              f"summary {np.median(ms[1]):.1f}, {ms[1].max():.1f} ms; Bayes factor with its "
              f"sensitivity {np.median(ms[2]):.1f}, {ms[2].max():.1f} ms")
    print(describe())


if __name__ == "__main__":
    main()
