"""Benchmark of indexing: per-profile cost, a 1000-profile series on 2 processes, accuracy.

Run:  python benchmarks/index.py [--profiles 20] [--series 1000] [--draws 10] [--skip-series]
      python benchmarks/index.py --memory-only [--memory-profiles 30 300]

Targets: peak fitting + indexing against all twelve candidates <= 0.2 s per clean synthetic
profile on one core, and <= 1 s per measured-like profile of <= 5000 points (power-law
background, a bilayer hump, beamstop noise and spikes, masked bins); a 1000-profile series
with `phasefit index DIR --jobs 2` <= 2 min on 2 cores. The measured public profiles of
tests/data/real/ are timed and their answers printed beside their known phases. Also
printed: for synthetic peak lists of every candidate (10 lines, one dropped,
one unrelated peak, q_err = 0.002 1/nm) how often the true lattice ranks first, how often
the verdict is decided, and how often the lengths lie within 3 reported errors; and for
peak sets of 6 random positions (no lattice) how often a lattice is (wrongly) decided.
All data are synthetic, made with phasefit.scattering.synthetic (seeded).

Memory (``--memory``, or ``--memory-only``): the peak RSS (``ru_maxrss`` of the child, the
figure ``/usr/bin/time -v`` prints) of `phasefit index --lattice tetragonal --json` on
synthetic tetragonal peak lists of 200 and 2,000 samples and on series of 1000-point profiles
(default 30 and 300), and of reading a 20 MB peak list (20,000 samples of 35 peaks) alone.
Target: flat in the number of samples, i.e. the larger run within 10 % (+10 MB) of the
smaller, since `index` checks every input first and then holds one sample at a time; a
peak list read costs at most 5 times its size above the interpreter's.
"""

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _machine import describe  # noqa: E402

from phasefit.scattering import (  # noqa: E402
    LATTICE_NAMES, Task, analyse, get_lattice, index_peaks, lines, measured_like_profile,
    read_profile, synthetic_peaks, synthetic_profile,
)
from phasefit.scattering.lattices import q_of  # noqa: E402

CELLS = {"tetragonal": (10.0, 13.0), "hexagonal": (10.0, 8.0), "lamellar": (5.0,),
         "hex2d": (6.0,), "rect2d": (8.0, 5.0), "cubic-Ia3d": (12.0,), "cubic-Pn3m": (9.0,),
         "cubic-Im3m": (11.0,), "cubic-Pm3n": (10.0,), "cubic-Fd3m": (15.0,),
         "rhombohedral": (9.0, 20.0), "tetragonal-I": (9.0, 12.0)}
Q = np.linspace(0.3, 2.2, 1000)


def profile(rng, a):
    lat = get_lattice("tetragonal")
    L = np.array([a, 1.3 * a])
    hkl, X = lines(lat, 6)
    ql = np.sort(q_of(X, 1 / L ** 2))
    ql = ql[(ql > 0.35) & (ql < 2.1)][:9]
    return synthetic_profile(Q, ql, 2.0 * np.exp(-ql), np.full(len(ql), 0.012), 0.5,
                             (0.5, 2.0), 0.02, rng)


def per_profile(n):
    rng = np.random.default_rng(1)
    tasks = []
    for i in range(n):
        I, s = profile(rng, 10 + 0.01 * i)
        tasks.append(Task(f"p{i}", Q, I=I, sigma=s))
    analyse(tasks[0], LATTICE_NAMES)                      # warm the line tables
    t0 = time.perf_counter()
    right = sum(analyse(t, LATTICE_NAMES).indexing.best.lattice.name == "tetragonal"
                for t in tasks)
    dt = (time.perf_counter() - t0) / n
    print(f"per profile (fit + index, 12 candidates, 1 core): {dt:.3f} s  [target <= 0.2 s]; "
          f"tetragonal first in {right}/{n}")


def measured_like(n):
    """Per-profile cost and answers on measured-like synthetic profiles of 5000 points."""
    q = np.linspace(0.3, 3.0, 5000)
    cases = [("lamellar", 6.0), ("cubic-Pn3m", 9.0), ("hex2d", 5.0), ("cubic-Ia3d", 14.0)]
    tasks = []
    for i in range(n):
        name, length = cases[i % len(cases)]
        _, X = lines(get_lattice(name), 6)
        ql = np.unique(np.round(q_of(X, np.array([1 / length ** 2])), 9))
        ql = ql[(ql > 0.5) & (ql < 2.9)][:8]
        I, s = measured_like_profile(q, ql, 8 * np.exp(-ql), np.full(len(ql), 0.02), rng=i)
        ok = np.isfinite(I)
        tasks.append((name, Task(f"m{i}", q[ok], I=I[ok], sigma=s[ok])))
    analyse(tasks[0][1], LATTICE_NAMES)
    times, right = [], 0
    for name, task in tasks:
        t0 = time.perf_counter()
        res = analyse(task, LATTICE_NAMES)
        times.append(time.perf_counter() - t0)
        right += res.indexing.best is not None and res.indexing.best.lattice.name == name
    print(f"measured-like profiles, 5000 points: median {np.median(times):.3f} s, max "
          f"{max(times):.3f} s per profile  [target <= 1 s]; true lattice first in "
          f"{right}/{n}")


REAL = [("FAIRsaxs_CholPal_20220214.pdh", None, "00l, d = 5.383 nm on raw q"),
        ("FAIRsaxs_OTAC_070wtp_T025.pdh", None, "H1 (hex2d), a = 2.882 nm raw"),
        ("FAIRsaxs_OTAC_094wtp_T068.pdh", None, "L-alpha, d = 2.339 nm raw"),
        ("075774_treated_xye.csv", "A^-1", "lipid cubic, not stated")]


def real_profiles():
    folder = Path(__file__).resolve().parents[1] / "tests" / "data" / "real"
    print("measured public profiles (tests/data/real/):")
    for name, unit, known in REAL:
        p = read_profile(folder / name, unit)
        t0 = time.perf_counter()
        res = analyse(Task(p.sample, p.q, I=p.I, sigma=p.sigma), LATTICE_NAMES)
        dt = time.perf_counter() - t0
        b = res.indexing.best
        lengths = "" if b is None else ", ".join(f"{x:.4g}" for x in b.lengths)
        cell = "none" if b is None else f"{b.lattice.name} {lengths} nm"
        print(f"  {name:32s} {len(p.q):5d} points {dt:.3f} s; known: {known}; best: {cell}; "
              f"{'decided' if res.indexing.decided else 'undecided'}")


def series(n):
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "series"
        folder.mkdir()
        rng = np.random.default_rng(2)
        for i in range(n):
            I, s = profile(rng, 10 + 2.0 * i / n)
            body = "\n".join(f"{x:.6f} {y:.6g} {z:.4g}" for x, y, z in zip(Q, I, s))
            (folder / f"t{i:04d}.dat").write_text("# q_nm^-1 I sigma\n" + body + "\n")
        r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "phasefit", "index", str(folder), "--jobs", "2",
                        "--json"], check=True, stdout=subprocess.DEVNULL)
        dt = time.perf_counter() - t0
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    print(f"series of {n} profiles, --jobs 2 (whole command): {dt:.1f} s wall, {cpu:.1f} CPU s "
          f"(all processes; on an idle 2-core machine the wall time is about CPU / 2); "
          f"load average {os.getloadavg()[0]:.1f}  [target <= 120 s wall for 1000]")


def accuracy(draws):
    print(f"synthetic peak lists, {draws} draws per lattice:")
    for name, L in CELLS.items():
        first = decided = within = 0
        for seed in range(draws):
            q, e, _, _ = synthetic_peaks(get_lattice(name), L, 10, 0.002,
                                         np.random.default_rng(1000 + seed), 1, 1, 0.01)
            res = index_peaks(q, e)
            ok = res.best.lattice.name == name
            first += ok
            decided += ok and res.decided
            if ok:
                err = np.sqrt(np.diag(res.best.cov))
                within += bool(np.all(np.abs(res.best.lengths - L) < 3 * err))
        print(f"  {name:13s} first {first}/{draws}, decided {decided}/{draws}, "
              f"lengths within 3 errors {within}/{draws}")
    wrong = 0
    for seed in range(draws * 2):
        rng = np.random.default_rng(5000 + seed)
        res = index_peaks(np.sort(rng.uniform(0.5, 2.0, 6)), np.full(6, 0.002))
        wrong += res.decided
    print(f"  random 6-peak sets decided (false decisions): {wrong}/{draws * 2}")


def _peak_list(path, n, rng, per_sample=10):
    """A peak-list CSV of ``n`` tetragonal samples (one line dropped, one unrelated peak)."""
    lat = get_lattice("tetragonal")
    with open(path, "w") as fh:
        fh.write("sample,q,q_err,unit\n")
        for k in range(n):
            a = 9 + 3 * rng.random()
            q, qe, _, _ = synthetic_peaks(lat, (a, 1.3 * a), per_sample, 0.002, rng, 1, 1)
            fh.writelines(f"s{k:05d},{x:.6f},{e:.4g},nm^-1\n" for x, e in zip(q, qe))


#: Run by a child Python: the module or script in argv[1] with the rest as its arguments,
#: then its own peak RSS (kB) on stderr's last line. RUSAGE_CHILDREN would give the largest
#: of all children so far, not this one's.
_RSS_RUNNER = """import resource, runpy, sys
target, sys.argv = sys.argv[1], sys.argv[1:]
try:
    if target.endswith(".py"):
        runpy.run_path(target, run_name="__main__")
    else:
        runpy.run_module(target, run_name="__main__", alter_sys=True)
except SystemExit:
    pass
print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, file=sys.stderr)
"""


def _peak_rss(argv):
    """(peak RSS in MB, CPU s) of a child Python running ``argv`` (a module name or a .py
    file, then its arguments); its output discarded."""
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    done = subprocess.run([sys.executable, "-c", _RSS_RUNNER, *argv],
                          stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if done.returncode:
        raise SystemExit(f"{' '.join(argv)} failed:\n{done.stderr}")
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    return int(done.stderr.strip().splitlines()[-1]) / 1024, cpu


def memory(profile_counts):
    """Peak RSS of whole `index` runs: flat in the number of samples."""
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        rng = np.random.default_rng(1)
        base, _ = _peak_rss(["phasefit", "--version"])
        print(f"peak RSS of `phasefit --version` (the interpreter and numpy): {base:.0f} MB")
        sizes = {}
        for n in (200, 2000):
            path = tmp / f"peaks{n}.csv"
            _peak_list(path, n, rng)
            sizes[n], cpu = _peak_rss(["phasefit", "index", "--lattice", "tetragonal",
                                       "--json", str(path)])
            print(f"index --lattice tetragonal --json, peak list of {n} samples: peak RSS "
                  f"{sizes[n]:.0f} MB, {cpu:.1f} CPU s")
        print(f"  per sample kept: {(sizes[2000] - sizes[200]) / 1800 * 1024:.1f} kB "
              f"[target: flat, 2000 within 10 % + 10 MB of 200]")
        series_rss = {}
        for n in profile_counts:
            folder = tmp / f"series{n}"
            folder.mkdir()
            prng = np.random.default_rng(2)
            for i in range(n):
                I, s = profile(prng, 10 + 2.0 * i / n)
                body = "\n".join(f"{x:.6f} {y:.6g} {z:.4g}" for x, y, z in zip(Q, I, s))
                (folder / f"t{i:04d}.dat").write_text("# q_nm^-1 I sigma\n" + body + "\n")
            series_rss[n], cpu = _peak_rss(["phasefit", "index", "--lattice", "tetragonal",
                                            "--json", str(folder)])
            print(f"index --lattice tetragonal --json, series of {n} profiles of {len(Q)} "
                  f"points: peak RSS {series_rss[n]:.0f} MB, {cpu:.1f} CPU s")
        lo, hi = min(profile_counts), max(profile_counts)
        if hi > lo:
            print(f"  per profile kept: {(series_rss[hi] - series_rss[lo]) / (hi - lo) * 1024:.1f}"
                  f" kB [target: flat]")
        big = tmp / "big.csv"
        with open(big, "w") as fh:
            fh.write("sample,q,q_err,unit\n")
            for k in range(20000):
                # one peak in each of 35 bins of 0.08 1/nm: never the same q twice
                qs = 0.1 + 0.08 * (np.arange(35) + rng.uniform(0.05, 0.95, 35))
                fh.writelines(f"s{k:05d},{q:.7f},0.002,nm^-1\n" for q in qs)
        mb = big.stat().st_size / 1e6
        script = tmp / "read.py"
        script.write_text("import sys\nfrom phasefit.scattering import read_peak_list\n"
                          "read_peak_list(sys.argv[1])\n")
        rss, cpu = _peak_rss([str(script), str(big)])
        print(f"read_peak_list of a {mb:.0f} MB peak list (20000 samples x 35 peaks): peak RSS "
              f"{rss:.0f} MB, {cpu:.1f} CPU s [target: <= 5 x the file above the "
              f"interpreter's {base:.0f} MB]")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--profiles", type=int, default=20)
    ap.add_argument("--series", type=int, default=1000)
    ap.add_argument("--draws", type=int, default=10)
    ap.add_argument("--skip-series", action="store_true")
    ap.add_argument("--memory", action="store_true", help="also the peak-RSS section")
    ap.add_argument("--memory-only", action="store_true", help="only the peak-RSS section")
    ap.add_argument("--memory-profiles", type=int, nargs="+", default=[30, 300])
    args = ap.parse_args()
    print(describe())
    if args.memory_only:
        memory(args.memory_profiles)
        return
    per_profile(args.profiles)
    measured_like(args.profiles)
    real_profiles()
    accuracy(args.draws)
    if not args.skip_series:
        series(args.series)
    if args.memory:
        memory(args.memory_profiles)


if __name__ == "__main__":
    main()
