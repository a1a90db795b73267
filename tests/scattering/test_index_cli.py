"""The ``phasefit index`` command, in-process: inputs, JSON contract, outputs, bad input.

The inputs are synthetic (known cells, ``synthetic_peaks``/``synthetic_profile``) so that
the expected lattice and constants are known; tolerances are the reported errors.
"""

import csv
import json

import numpy as np
import pytest

from phasefit.cli.main import main
from phasefit.inference import read_samples
from phasefit.scattering import get_lattice, lines, synthetic_peaks, synthetic_profile
from phasefit.scattering.lattices import q_of

SOLUTION_KEYS = {"lattice", "a", "a_err", "c", "c_err", "ac_corr", "chi2", "dof",
                 "figure_of_merit", "peaks", "unindexed"}


def peak_csv(tmp_path, specs, name="peaks.csv", unit="nm^-1", seed=0):
    rng = np.random.default_rng(seed)
    path = tmp_path / name
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["sample", "q", "q_err", "unit"])
        for sample, lat, L, n in specs:
            q, e, _, _ = synthetic_peaks(get_lattice(lat), L, n, 0.002, rng, min_separation=0.01)
            scale = 10.0 if unit == "A^-1" else 1.0
            for qi, ei in zip(q, e):
                w.writerow([sample, f"{qi / scale:.7f}", f"{ei / scale:.7f}", unit])
    return path


def run(capsys, *argv):
    code = main(["index", *map(str, argv)])
    out = capsys.readouterr()
    return code, out.out, out.err


SPECS = [("T", "tetragonal", (10.0, 13.0), 10), ("H", "hexagonal", (9.0, 7.0), 9),
         ("G", "cubic-Ia3d", (14.0,), 8), ("U", "tetragonal", (10.0, 13.0), 3)]


def test_json_contract(capsys, tmp_path):
    path = peak_csv(tmp_path, SPECS, unit="A^-1")
    code, out, err = run(capsys, path, "--json")
    assert code == 0, err
    doc = json.loads(out)
    assert doc["unit"] == "nm"
    by = {s["sample"]: s for s in doc["samples"]}
    assert list(by) == ["T", "H", "G", "U"]
    for s in doc["samples"]:
        assert isinstance(s["decided"], bool)
        for sol in s["solutions"]:
            assert SOLUTION_KEYS <= set(sol)
            for p in sol["peaks"]:
                assert set(p) >= {"q", "hkl", "q_calc"} and len(p["hkl"]) == 3
        scores = [sol["score"] for sol in s["solutions"]]
        assert scores == sorted(scores)                       # best solution first
    for name, lat, L, _ in SPECS[:3]:
        best = by[name]["solutions"][0]
        assert by[name]["decided"] and best["lattice"] == lat
        assert abs(best["a"] - L[0]) < 3.5 * best["a_err"]     # lengths in nm, from A^-1 input
        if len(L) > 1:
            assert abs(best["c"] - L[1]) < 3.5 * best["c_err"]
            assert -1 < best["ac_corr"] < 1
        else:
            assert best["c"] is None and best["ac_corr"] is None
    assert by["U"]["decided"] is False


def test_d_spacings_in_angstrom(capsys, tmp_path):
    q, e, _, _ = synthetic_peaks(get_lattice("hexagonal"), (9.0, 7.0), 9, 0.002,
                                 np.random.default_rng(4), min_separation=0.01)
    rows = ["sample,d,d_err,unit"] + [f"H,{20 * np.pi / qi:.5f},{20 * np.pi * ei / qi ** 2:.5f},Å"
                                      for qi, ei in zip(q, e)]
    path = tmp_path / "d.csv"
    path.write_text("\n".join(rows) + "\n", encoding="utf-8")
    code, out, err = run(capsys, path, "--json", "--lattice", "hexagonal,tetragonal")
    assert code == 0, err
    best = json.loads(out)["samples"][0]["solutions"][0]
    assert best["lattice"] == "hexagonal" and abs(best["a"] - 9.0) < 3.5 * best["a_err"]


def test_to_assess_rows_read_by_assess(capsys, tmp_path):
    path = peak_csv(tmp_path, SPECS)
    rows_path = tmp_path / "rows.csv"
    code, out, err = run(capsys, path, "--to-assess", rows_path)
    assert code == 0, err
    text = rows_path.read_text()
    rows = list(csv.DictReader(text.splitlines()))
    by = {r["sample"]: r for r in rows}
    assert by["T"]["lattice"] == "tetragonal" and by["H"]["lattice"] == "hexagonal"
    # Decided Ia-3d: a row with a only (a cubic cell has one length), judged against G.
    assert by["G"]["lattice"] == "cubic-Ia3d" and by["G"]["c"] == by["G"]["c_err"] == ""
    assert "UNDECIDED" not in by["T"]["notes"]
    assert "UNDECIDED" in by["U"]["notes"] and by["U"]["a"] == ""     # see the next test
    # The user fills in the volume fraction; assess then reads a, c and their correlation.
    filled = text.replace(",nm,,,", ",nm,0.45,0.02,")
    (tmp_path / "filled.csv").write_text(filled)
    samples, errors = read_samples(tmp_path / "filled.csv", cell_from_peaks=True)
    assert not errors
    assert next(s for s in samples if s.sample == "G").surfaces == ("g",)
    t = next(s for s in samples if s.sample == "T")
    assert abs(t.a - 10.0) < 3.5 * t.a_err and abs(t.c - 13.0) < 3.5 * t.c_err
    assert t.ac_corr != 0


def test_profiles_folder_report_and_jobs(capsys, tmp_path):
    folder = tmp_path / "series"
    folder.mkdir()
    lat = get_lattice("tetragonal")
    q = np.linspace(0.3, 2.0, 1400)
    rng = np.random.default_rng(2)
    for i, a in enumerate((10.0, 10.3)):
        L = np.array([a, 13.0])
        hkl, X = lines(lat, 6)
        ql = np.sort(q_of(X, 1 / L ** 2))
        ql = ql[(ql > 0.35) & (ql < 1.9)][:8]
        I, s = synthetic_profile(q, ql, 2.0 * np.exp(-ql), np.full(len(ql), 0.012), 0.5,
                                 (0.5, 2.0), 0.02, rng)
        body = "\n".join(f"{x:.6f} {y:.6g} {z:.4g}" for x, y, z in zip(q * 0.1, I, s))
        (folder / f"run_{i}.dat").write_text("# pyFAI-like\n# q_A^-1 I sigma\n" + body + "\n")
    out = tmp_path / "report"
    code, text, err = run(capsys, folder, "--json", "--out", out, "--jobs", "2")
    assert code == 0, err
    doc = json.loads(text)
    assert [s["sample"] for s in doc["samples"]] == ["run_0", "run_1"]
    for s, a in zip(doc["samples"], (10.0, 10.3)):
        best = s["solutions"][0]
        assert best["lattice"] == "tetragonal"
        assert abs(best["a"] - a) < 3.5 * best["a_err"]
        assert s["fitted_peaks"] and "fwhm" in s["fitted_peaks"][0]
    for f in ("index.json", "peaks.csv", "fitted_peaks.csv", "series.png", "run_0_indexing.png",
              "run_0_profile.png"):
        assert (out / f).stat().st_size > 0
    # Same answer on one process; an existing report is not overwritten without --force.
    code, text1, err = run(capsys, folder, "--json")
    assert json.loads(text1)["samples"] == doc["samples"]
    code, _, err = run(capsys, folder, "--out", out)
    assert code == 2 and "already exists" in err


@pytest.mark.parametrize("body, fragments", [
    ("sample,q,q_err,unit\nA,abc,0.01,nm^-1\n", ["line 2", "'q'", "expected a number"]),
    ("sample,q,q_err,unit\nA,0.5,0.01,nm\n", ["line 2", "'unit'", "unit of d"]),
    ("sample,q,q_err,unit\nA,0.5,-1,nm^-1\n", ["line 2", "'q_err'", "> 0"]),
    ("sample,q,unit\nA,0.5,nm^-1\n", ["line 1", "'q_err'"]),
    ("sample,q,d,q_err,unit\nA,0.5,3,0.01,nm^-1\n", ["exactly one of"]),
    ("sample,q,q_err,unit,hkl\nA,0.5,0.01,nm^-1,1 0 1 1\n", ["line 2", "'hkl'", "three"]),
    ("sample,q,q_err,unit\nA,0.5,0.01,nm^-1\nA,0.7\n", ["line 3", "expected 4 fields"]),
])
def test_bad_peak_list(capsys, tmp_path, body, fragments):
    path = tmp_path / "bad.csv"
    path.write_text(body)
    out = tmp_path / "report"
    code, text, err = run(capsys, path, "--out", out, "--to-assess", tmp_path / "r.csv")
    assert code == 2
    assert err.count("\n") == 1 and str(path) in err
    for frag in fragments:
        assert frag in err
    assert not out.exists() and not (tmp_path / "r.csv").exists()     # nothing written


@pytest.mark.parametrize("body, extra, fragments", [
    ("# q_nm^-1 I sigma\n0.1 1 0.1\n0.2 x 0.1\n", [], ["line 3", "'I'", "expected a number"]),
    ("# q_nm^-1 I sigma\n0.1 1 0.1\n0.2 1\n", [], ["line 3", "three columns"]),
    ("# q I sigma\n0.1 1 0.1\n", [], ["q unit", "--q-unit"]),
    ("# q_nm^-1 I sigma\n0.1 1 0.1\n", ["--q-unit", "A^-1"], ["differs"]),
    # sigma 0 is a masked bin, skipped: here none is left.
    ("# q_nm^-1 I sigma\n0.1 1 0\n", [], ["0 usable points of 1", "1 masked bins", "at least 10"]),
])
def test_bad_profile(capsys, tmp_path, body, extra, fragments):
    path = tmp_path / "bad.dat"
    path.write_text(body)
    code, text, err = run(capsys, path, *extra)
    assert code == 2 and err.count("\n") == 1
    for frag in fragments:
        assert frag in err


def test_unknown_lattice_and_missing_file(capsys, tmp_path):
    path = peak_csv(tmp_path, SPECS[:1])
    code, _, err = run(capsys, path, "--lattice", "cubic-Xyz")
    assert code == 2 and "unknown lattice" in err
    code, _, err = run(capsys, tmp_path / "nope.csv")
    assert code == 2 and "no such file" in err


def test_undecided_indexing_goes_to_assess_without_a_cell(capsys, tmp_path):
    # U: three lines of a tetragonal cell (a = 10, c = 13 nm), which every two-length cell
    # indexes: undecided between tetragonal and hexagonal, whose cells differ (the index
    # JSON of the same peaks is the reference). The row must not carry one of them as the
    # sample's cell: it has none, lattice unknown, a note with both cells, and assess judges
    # it only with --peaks, each family on its own lattice's cell.
    path = peak_csv(tmp_path, [SPECS[3]])
    code, out, err = run(capsys, path, "--json")
    sols = {s["lattice"]: s for s in json.loads(out)["samples"][0]["solutions"]}
    assert {"tetragonal", "hexagonal"} <= set(sols)
    assert abs(sols["tetragonal"]["a"] - sols["hexagonal"]["a"]) > 1.0        # nm
    rows_path = tmp_path / "rows.csv"
    code, out, err = run(capsys, path, "--to-assess", rows_path)
    assert code == 0, err
    assert "1 undecided (U) without a cell" in out and f"--peaks {path}" in out
    (row,) = list(csv.DictReader(rows_path.read_text().splitlines()))
    assert row["lattice"] == "unknown"
    assert [row[k] for k in ("a", "a_err", "c", "c_err", "ac_corr")] == [""] * 5
    for lat in ("tetragonal", "hexagonal"):
        assert f"{lat} a = {sols[lat]['a']:.6g} nm" in row["notes"]
    filled = tmp_path / "filled.csv"
    filled.write_text(rows_path.read_text().replace(",nm,,,", ",nm,0.45,0.02,"))
    report = tmp_path / "rep"
    code = main(["assess", str(filled), "--out", str(report), "--no-plots"])
    err = capsys.readouterr().err
    assert code == 2 and "no cell given" in err and "--peaks" in err and not report.exists()
    code = main(["assess", str(filled), "--peaks", str(path), "--out", str(report), "--json",
                 "--no-plots", "--walkers", "8", "--max-steps", "20", "--calibration-sims", "20"])
    assert code == 0
    (sample,) = json.loads(capsys.readouterr().out)["samples"]
    used = {r["family"]: r["cell_from_peaks"] for r in sample["results"]}
    assert used["ss"]["lattice"] == "tetragonal" and used["ht"]["lattice"] == "hexagonal"
    for fam, lat in (("ss", "tetragonal"), ("ht", "hexagonal")):
        assert used[fam]["a"] == pytest.approx(sols[lat]["a"], rel=1e-9)
    # The doubt stays visible: the best lattice's cell line says it was not decided.
    md = (report / "summary.md").read_text(encoding="utf-8")
    assert "the best lattice of the peaks, but not decided" in md
