"""Regenerate the SYNTHETIC example scattering data from known cells.

Run:  python data/examples/scattering/make_scattering.py

Writes ``peaks.csv`` (peak lists of five samples), ``truth.csv`` (the cells behind them) and
``profiles/series_t*.dat`` (three pyFAI-style 1D profiles of a tetragonal phase whose a grows
along the series). Seed 20261215. None of these are measurements.
"""

import csv
from pathlib import Path

import numpy as np

from phasefit.scattering import get_lattice, lines, synthetic_peaks, synthetic_profile
from phasefit.scattering.lattices import q_of

HERE = Path(__file__).resolve().parent
rng = np.random.default_rng(20261215)

# sample, lattice, lengths (nm), peaks, missing, spurious, how the positions are written
SPECS = [
    # c/a = 0.75 lies on S'-S'' (below its maximum 0.783): assess can find its members
    ("T1", "tetragonal", (10.0, 7.5), 10, 1, 1, "q nm^-1"),
    ("H1", "hexagonal", (9.0, 7.0), 9, 1, 0, "d A"),
    ("G1", "cubic-Ia3d", (14.0,), 8, 0, 0, "q A^-1"),
    ("D1", "cubic-Pn3m", (9.5,), 8, 1, 0, "q nm^-1"),
    ("U1", "tetragonal", (10.0, 7.5), 3, 0, 0, "q nm^-1"),    # too few peaks: undecided
]


def write_peaks():
    with open(HERE / "peaks.csv", "w", newline="") as fh, \
            open(HERE / "truth.csv", "w", newline="") as th:
        w, t = csv.writer(fh), csv.writer(th)
        w.writerow(["sample", "q", "q_err", "unit", "intensity"])
        t.writerow(["sample", "lattice", "a_nm", "c_nm", "note"])
        d_rows = []
        for name, lat, L, n, miss, spur, how in SPECS:
            q, e, hkl, qt = synthetic_peaks(get_lattice(lat), L, n, 0.002, rng, miss, spur,
                                            min_separation=0.01)
            t.writerow([name, lat, L[0], L[1] if len(L) > 1 else "",
                        f"{n} lines, {miss} dropped, {spur} spurious, q_err 0.002 nm^-1"])
            kind, unit = how.split()
            for qi, ei in zip(q, e):
                inten = f"{100 * np.exp(-qi):.3g}"
                if kind == "d":
                    d_rows.append((name, 10 * 2 * np.pi / qi, 10 * 2 * np.pi * ei / qi ** 2))
                elif unit == "A^-1":
                    w.writerow([name, f"{qi / 10:.6f}", f"{ei / 10:.6f}", "A^-1", inten])
                else:
                    w.writerow([name, f"{qi:.5f}", f"{ei:.5f}", "nm^-1", inten])
    # A second file: a sample given as d-spacings in angstrom (the d/d_err form of the CSV).
    with open(HERE / "peaks_d.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["sample", "d", "d_err", "unit"])
        for name, d, de in d_rows:
            w.writerow([name, f"{d:.4f}", f"{de:.4f}", "A"])


def write_profiles():
    folder = HERE / "profiles"
    folder.mkdir(exist_ok=True)
    lat = get_lattice("tetragonal")
    q = np.linspace(0.25, 2.5, 1800)
    for i, a in enumerate((10.0, 10.2, 10.4)):
        L = np.array([a, 7.5])
        hkl, X = lines(lat, 6)
        ql = np.sort(q_of(X, 1 / L ** 2))
        ql = ql[(ql > 0.3) & (ql < 2.4)][:9]
        areas = 3.0 * np.exp(-1.5 * ql)
        I, s = synthetic_profile(q, ql, areas, np.full(len(ql), 0.012), eta=0.5,
                                 background=(0.5, 2.0), noise=0.3, rng=rng)
        with open(folder / f"series_t{i:03d}.dat", "w") as fh:
            fh.write("# SYNTHETIC profile made by make_scattering.py (not a measurement)\n")
            fh.write(f"# tetragonal P4/mmm a = {a} nm, c = 7.5 nm; pseudo-Voigt peaks, "
                     f"FWHM 0.012 nm^-1\n")
            fh.write("# q_nm^-1 I sigma\n")
            for row in zip(q, I, s):
                fh.write(f"{row[0]:.6f} {row[1]:.6g} {row[2]:.4g}\n")


if __name__ == "__main__":
    write_peaks()
    write_profiles()
