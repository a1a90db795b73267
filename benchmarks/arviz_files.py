"""Cost of the ArviZ posterior files of `phasefit assess`: CPU time and size per run.

Run:  python benchmarks/arviz_files.py [--samples 3]

Target: writing chains/<sample>_<family>.nc costs at most 10 % of an assessment's CPU time
(per run, including the one xarray import of each process) and is smaller than the chains
CSV beside it, so that it can be written by default whenever the phasefit[arviz] extra is
installed. Figures: CPU time (time.process_time) of the CSV and of the .nc for a chain of 64
walkers at 1000 kept steps and at the 20000-step cap, their sizes, the import of h5netcdf in
a fresh interpreter, and `phasefit assess --no-plots` on the first samples of the shipped
example with --no-arviz and with --arviz.
"""

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import describe  # noqa: E402

from phasefit.report import require_arviz, write_chain_csv, write_inference_data  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "data" / "examples" / "synthetic_samples.csv"


def cpu(fn, repeat=3):
    """Smallest CPU time of ``repeat`` calls (s)."""
    best = np.inf
    for _ in range(repeat):
        t = time.process_time()
        fn()
        best = min(best, time.process_time() - t)
    return best


def child_cpu(code):
    """CPU time (user + system, s) of a fresh interpreter running ``code``."""
    out = subprocess.run([sys.executable, "-c", "import os, time\n" + code +
                          "\nt = os.times(); print(t.user + t.system)"],
                         capture_output=True, text=True, check=True)
    return float(out.stdout.split()[-1])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=3,
                        help="rows of the shipped example assessed end to end (default 3)")
    args = parser.parse_args()
    require_arviz("benchmarks/arviz_files.py")
    print(describe())
    base = child_cpu("pass")
    imp = child_cpu("import h5netcdf") - base
    print(f"\n1. import h5netcdf (once per process): {imp:.2f} s CPU")
    rng = np.random.default_rng(0)
    print("\n2. one run's chain files (64 walkers; CPU s, MB)")
    print("   steps   CSV s   .nc s   CSV MB   .nc MB")
    with tempfile.TemporaryDirectory() as tmp:
        for steps in (1000, 20000):
            # A chain like the sampler's: stretch moves repeat a walker's position when
            # rejected (about half the steps), which compression sees.
            x = np.cumsum(0.002 * rng.standard_normal((steps, 64)) *
                          (rng.uniform(size=(steps, 64)) < 0.5), axis=0) + 0.8
            a = np.cumsum(0.01 * rng.standard_normal((steps, 64)), axis=0) + 12
            chain = np.stack([x, a], axis=-1)
            lp = -0.5 * (x - 0.8) ** 2
            csv, nc = Path(tmp) / "c.csv", Path(tmp) / "c.nc"
            t_csv = cpu(lambda: write_chain_csv(csv, chain))
            t_nc = cpu(lambda: write_inference_data(nc, chain, lp, {"family": "ss"}))
            print(f"   {steps:5d}   {t_csv:5.3f}   {t_nc:5.3f}   {csv.stat().st_size / 1e6:6.2f}"
                  f"   {nc.stat().st_size / 1e6:6.2f}")
        rows = EXAMPLE.read_text(encoding="utf-8").splitlines()[:1 + args.samples]
        inp = Path(tmp) / "rows.csv"
        inp.write_text("\n".join(rows) + "\n", encoding="utf-8")
        print(f"\n3. phasefit assess --no-plots, first {args.samples} rows of {EXAMPLE.name} "
              f"(CPU s of the whole command, interpreter included)")
        times = {}
        for flag in ("--no-arviz", "--arviz"):
            code = (f"import contextlib, io\nfrom phasefit.cli.main import main\n"
                    f"with contextlib.redirect_stdout(io.StringIO()), "
                    f"contextlib.redirect_stderr(io.StringIO()):\n"
                    f"    main(['assess', {str(inp)!r}, '--out', {str(Path(tmp) / flag)!r}, "
                    f"'--no-plots', {flag!r}])")
            times[flag] = child_cpu(code)
            print(f"   {flag:11s} {times[flag]:6.2f} s")
        extra = times["--arviz"] - times["--no-arviz"]
        print(f"   the .nc files cost {extra:+.2f} s CPU "
              f"({100 * extra / times['--no-arviz']:+.1f} %; target <= +10 %)")


if __name__ == "__main__":
    main()
