"""Benchmark of batch assessment: memory, local processes, a Dask cluster.

Run:  python benchmarks/batch.py                 # the full sizes (100 to 10,000 rows; long)
      python benchmarks/batch.py --quick         # a couple of minutes

Targets: (1) peak RSS flat from 100 to 10,000 rows (``--no-plots``, small ``--max-steps``);
(2) ``--jobs 2`` at least 1.7x faster than ``--jobs 1`` on 2 cores; (3) a Dask
``LocalCluster`` run gives byte-identical chains to a local run with the same seed.
"""

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import describe  # noqa: E402

HEADER = "sample,lattice,a,a_err,c,c_err,phi_apolar,phi_err"

# The child process: runs the CLI and reports its own peak RSS (kB) on the last line.
_CHILD = """
import json, resource, sys
from phasefit.cli.main import main
code = main(sys.argv[1:])
print(json.dumps({"code": code, "rss_kb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss}),
      file=sys.stderr)
"""


def write_rows(path, n):
    """n distinct realistic samples (S'-S'' and H'-T, spread over the c/a range)."""
    lines = [HEADER]
    for i in range(n):
        lattice = "tetragonal" if i % 2 == 0 else "hexagonal"
        c = 6.0 + 1.5 * ((i * 0.618) % 1.0)
        lines.append(f"R{i},{lattice},10.0,0.05,{c:.4f},0.05,{0.35 + 0.1 * ((i * 0.37) % 1):.4f},"
                     f"0.02")
    path.write_text("\n".join(lines) + "\n")


def run(csv, out, *extra):
    cmd = [sys.executable, "-c", _CHILD, "assess", str(csv), "--out", str(out), "--no-plots",
           *extra]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    wall = time.perf_counter() - t0
    info = json.loads(proc.stderr.strip().splitlines()[-1])
    if info["code"] != 0:
        raise SystemExit(f"assess failed: {proc.stderr[-2000:]}")
    return wall, info["rss_kb"] / 1024.0


def chains(folder):
    return {p.name: p.read_bytes() for p in sorted((folder / "chains").iterdir())}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small sizes (a few minutes)")
    parser.add_argument("--rows", type=int, nargs="+", help="batch sizes for the RSS test")
    parser.add_argument("--only", choices=["rss", "jobs", "dask"], help="run one part only")
    args = parser.parse_args()
    run_part = {part: args.only in (None, part) for part in ("rss", "jobs", "dask")}
    print(describe())
    sizes = args.rows or ([50, 200, 800] if args.quick else [100, 1000, 10000])
    fast = ["--max-steps", "20", "--walkers", "8"]
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        if run_part["rss"]:
            rss_part(tmp, sizes, fast)
        if run_part["jobs"]:
            jobs_part(tmp, args.quick)
        if run_part["dask"]:
            dask_part(tmp, args.quick, fast)


def rss_part(tmp, sizes, fast):
    print(f"\n1. peak RSS against the number of rows (--no-plots {' '.join(fast)}; "
          f"target: flat)")
    rss = []
    for n in sizes:
        csv = tmp / f"rows{n}.csv"
        write_rows(csv, n)
        wall, mb = run(csv, tmp / f"rss{n}", *fast)
        rss.append(mb)
        print(f"   {n:>6} rows: peak RSS {mb:7.1f} MB, {wall:7.1f} s "
              f"({wall / n * 1000:.0f} ms/row)")
    growth = rss[-1] / rss[0]
    print(f"   RSS {sizes[-1]} rows / {sizes[0]} rows = {growth:.2f} "
          f"({'flat' if growth < 1.25 else 'NOT flat'}: target < 1.25)")


def jobs_part(tmp, quick):
    n, steps = (8, "2000") if quick else (100, "20000")
    print(f"\n2. --jobs 2 against --jobs 1 ({n} rows, --max-steps {steps}; target >= 1.7x "
          f"on 2 cores)")
    csv = tmp / "speed.csv"
    write_rows(csv, n)
    t1, _ = run(csv, tmp / "jobs1", "--max-steps", steps)
    t2, _ = run(csv, tmp / "jobs2", "--max-steps", steps, "--jobs", "2")
    same = chains(tmp / "jobs1") == chains(tmp / "jobs2")
    print(f"   --jobs 1 {t1:.1f} s, --jobs 2 {t2:.1f} s: speed-up {t1 / t2:.2f}x "
          f"({'meets' if t1 / t2 >= 1.7 else 'below'} the 1.7x target); chains "
          f"{'byte-identical' if same else 'DIFFER'}")


def dask_part(tmp, quick, fast):
    print("\n3. Dask LocalCluster (2 workers x 1 thread) against a local run")
    try:
        from distributed import LocalCluster
    except ImportError:
        print("   skipped: pip install 'phasefit[dask]'")
        return
    n = 8 if quick else 100
    csv = tmp / "dask.csv"
    write_rows(csv, n)
    t_local, _ = run(csv, tmp / "local", *fast, "--seed", "11")
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster:
        t_dask, _ = run(csv, tmp / "dask", *fast, "--seed", "11", "--scheduler",
                        cluster.scheduler_address)
    a, b = chains(tmp / "local"), chains(tmp / "dask")
    print(f"   {n} rows: local {t_local:.1f} s, Dask {t_dask:.1f} s; {len(a)} chain files "
          f"{'byte-identical' if a == b else 'DIFFER'}")


if __name__ == "__main__":
    main()
