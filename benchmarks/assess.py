"""Benchmark of `phasefit assess`: speed, and calibration of the MCMC intervals.

Run:  python benchmarks/assess.py [--calibration N] [--p-values N]

Targets (2-core machine, idle): per sample and family, with --no-plots, converged and including
the p-value calibration (1000 bootstrap simulations), <= 0.3 s; a batch of 100 samples <= 2 min.
The per-sample figure is given as wall and as CPU time (the CPU time is less sensitive to other
jobs on the machine; the load average is printed with the machine).
Calibration: over draws from the prior, the 68 % and 95 % MCMC intervals of ω0 cover the
truth at their nominal rates within sampling error. p-values: under data simulated
from the model (300 per family, ω0 uniform in [0.02, 0.98] and, separately, c/a within 0.01
of the maximum; errors 0.1 nm and 0.02) the calibrated p falls below 0.05 / 0.2 / 0.5 at
those rates (binomial 3 sigma at N = 300: 0.038 / 0.069 / 0.087); the chi2_1 p beside it.
"""

import argparse
import contextlib
import io
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import describe  # noqa: E402

from phasefit import compute_member  # noqa: E402
from phasefit.inference.assess import AssessOptions, assess_sample  # noqa: E402
from phasefit.cli.main import main as cli_main  # noqa: E402
from phasefit.inference.samples_csv import Sample  # noqa: E402


def draw(rng, family=None):
    """A synthetic sample drawn from the prior (a = 10 nm, 0.5 % errors, phi_err 0.02)."""
    family = family or ("ss" if rng.uniform() < 0.5 else "ht")
    omega0 = rng.uniform(1e-4, 0.9999)
    second = rng.uniform() < 0.5
    m = compute_member(family, omega0)
    phi = m.phi if second else 1 - m.phi
    a, c = 10 + 0.05 * rng.standard_normal(), 10 * m.c_over_a + 0.05 * rng.standard_normal()
    phi_obs = phi + 0.02 * rng.standard_normal()
    sample = Sample(sample="b", line=2, lattice=family, families=(family,), a=a, a_err=0.05,
                    c=c, c_err=0.05, ac_corr=0.0, phi_apolar=phi_obs, phi_err=0.02,
                    phi_given="phi_apolar")
    return sample, omega0


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calibration", type=int, default=0, metavar="N",
                        help="also run N prior draws through the MCMC and report coverage")
    parser.add_argument("--p-values", type=int, default=0, metavar="N", dest="p_values",
                        help="also check the calibrated p-value on N null draws per family "
                             "and case (1000 bootstrap simulations each)")
    args = parser.parse_args()
    print(describe())
    rng = np.random.default_rng(1)

    print("\n1. per-sample time (API, one family, converged, no plots, p-value calibration "
          "with 1000 simulations included)")
    times, cpu, conv = [], [], 0
    assess_sample(draw(rng)[0], AssessOptions(seed=0))     # start-up (tables, landmarks) once
    for i in range(20):
        sample, _ = draw(rng)
        t0, c0 = time.perf_counter(), time.process_time()
        res = assess_sample(sample, AssessOptions(seed=i))
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
        conv += res.results[0].diagnostics["converged"]
    print(f"   median {np.median(times):.3f} s wall ({np.median(cpu):.3f} s CPU), max "
          f"{np.max(times):.3f} s over 20 samples ({conv}/20 converged)   (target <= 0.3 s)")

    print("\n2. batch of 100 samples through the CLI (--no-plots, --json to a buffer)")
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "batch.csv"
        lines = ["sample,lattice,a,a_err,c,c_err,phi_apolar,phi_err"]
        for i in range(100):
            s, _ = draw(rng)
            lines.append(f"B{i},{s.families[0]},{s.a},{s.a_err},{s.c},{s.c_err},"
                         f"{min(max(s.phi_apolar, 0.01), 0.99)},{s.phi_err}")
        path.write_text("\n".join(lines) + "\n")
        t0 = time.perf_counter()
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            code = cli_main(["assess", str(path), "--no-plots", "--json", "--out",
                             str(Path(tmp) / "rep")])
        dt = time.perf_counter() - t0
    print(f"   {dt:.1f} s for 100 samples (exit status {code})   (target <= 120 s)")

    if args.calibration:
        n = args.calibration
        print(f"\n3. calibration of the MCMC intervals over {n} prior draws")
        hit68 = hit95 = 0
        worst = 0.0
        for i in range(n):
            sample, truth = draw(rng)
            r = assess_sample(sample, AssessOptions(seed=100 + i)).results[0]
            q = np.percentile(r.draws["omega0"], [2.5, 16, 84, 97.5])
            hit68 += q[1] <= truth <= q[2]
            hit95 += q[0] <= truth <= q[3]
            worst = max(worst, r.diagnostics["grid_max_abs_diff"])
        se68, se95 = np.sqrt(0.68 * 0.32 / n), np.sqrt(0.95 * 0.05 / n)
        print(f"   68 % interval coverage {hit68 / n:.3f} (nominal 0.68 +/- {se68:.3f})")
        print(f"   95 % interval coverage {hit95 / n:.3f} (nominal 0.95 +/- {se95:.3f})")
        print(f"   largest MCMC-grid difference over the draws: {worst:.3f}")

    if args.p_values:
        n = args.p_values
        print(f"\n4. calibrated p-values under the null, {n} draws per family and case "
              f"(rates of p < 0.05 / 0.2 / 0.5; binomial 3 sigma "
              f"{3 * np.sqrt(0.05 * 0.95 / n):.3f} / {3 * np.sqrt(0.16 / n):.3f} / "
              f"{3 * np.sqrt(0.25 / n):.3f})")
        p_value_rates(n, rng)


def p_value_rates(n, rng):
    """Rejection rates of the calibrated and the chi2_1 p-values under the null."""
    from phasefit.inference import bootstrap_p_value
    from phasefit.inference.likelihood import FamilyModel, Observation
    from phasefit.minimal import landmarks, load_table

    levels = (0.05, 0.2, 0.5)
    for family in ("ss", "ht"):
        table = load_table(family)
        ratio, phi = table.spline("c_over_a"), table.spline("phi")
        grid = np.linspace(1e-4, 0.9999, 100001)
        near = grid[ratio(grid) >= landmarks(family).c_over_a_max.value - 0.01]
        for case in ("prior", "c/a max - 0.01"):
            cal, asy = [], []
            t0 = time.perf_counter()
            for _ in range(n):
                w = rng.uniform(0.02, 0.98) if case == "prior" else rng.choice(near)
                ph = phi(w) if rng.integers(2) else 1 - phi(w)
                obs = Observation(10 + 0.1 * rng.standard_normal(), 0.1,
                                  10 * ratio(w) + 0.1 * rng.standard_normal(), 0.1, 0.0,
                                  ph + 0.02 * rng.standard_normal(), 0.02)
                model = FamilyModel(family, obs)
                fit = model.best_fit()
                cal.append(bootstrap_p_value(model, fit, 1000, rng)["p_value"])
                asy.append(fit["p_value"])
            dt = (time.perf_counter() - t0) / n
            rates = lambda p: " / ".join(f"{np.mean(np.array(p) < x):.3f}" for x in levels)  # noqa: E731
            print(f"   {family} {case:>15}: calibrated {rates(cal)}   chi2_1 {rates(asy)}   "
                  f"(nominal 0.050 / 0.200 / 0.500; {dt * 1e3:.0f} ms per fit + calibration)")


if __name__ == "__main__":
    main()
