"""Start-up time of the fast commands: `phasefit --help`, `phasefit family`.

Run:  python benchmarks/startup.py [--runs 9]

Target: these commands load only what they need; matplotlib, corner, trimesh, Triangle, emcee
and pandas are imported lazily, inside the commands that use them. Each figure is the median
wall time of a fresh interpreter running the command (interpreter start-up included).
Reference before the layout work (flat package, commit 64c0a25, same 2-core Xeon): 0.45 s for
both commands, with scipy.optimize and scipy.interpolate loaded by `import phasefit`.
"""

import argparse
import statistics
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import describe  # noqa: E402

HEAVY = ["matplotlib", "corner", "trimesh", "triangle", "emcee", "pandas", "scipy.optimize",
         "scipy.interpolate", "xarray", "arviz"]
COMMANDS = {"phasefit --help": ["--help"], "phasefit family ss --omega0 0.5":
            ["family", "ss", "--omega0", "0.5"]}

_PROBE = """
import contextlib, io, sys
from phasefit.cli import main
with contextlib.redirect_stdout(io.StringIO()):
    try:
        main({argv!r})
    except SystemExit:
        pass
print(",".join(m for m in {heavy!r} if m in sys.modules))
"""


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=9)
    runs = parser.parse_args().runs
    print(describe())
    print(f"median wall time of a fresh `python -c` running the command, {runs} runs")
    for label, argv in COMMANDS.items():
        code = _PROBE.format(argv=argv, heavy=HEAVY)
        times, loaded = [], ""
        for _ in range(runs):
            t0 = time.perf_counter()
            out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                 check=True)
            times.append(time.perf_counter() - t0)
            loaded = out.stdout.strip()
        print(f"  {label:<34} {statistics.median(times):.3f} s (min {min(times):.3f}); "
              f"heavy modules loaded: {loaded or 'none'}")
    print("reference before the layout (commit 64c0a25): 0.48 s for both, scipy.optimize and "
          "scipy.interpolate loaded")


if __name__ == "__main__":
    main()
