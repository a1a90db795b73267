"""``index`` streams its inputs: every input checked first, then one sample at a time.

References: the outputs are compared with the list path (:func:`read_tasks` then
:func:`analyse_all`, every result held, the payload made by ``json.dumps`` at once), which is
how ``index`` wrote them before it streamed; the freeing is observed with weak references to
a profile's arrays; the memory of reading a peak list with :mod:`tracemalloc`.
"""

import csv
import gc
import json
import tracemalloc
import weakref

import numpy as np

import phasefit.scattering as scattering
from phasefit.scattering import (CRITERION, analyse_all, analyse_stream, check_inputs,
                                 get_lattice, lines, read_peak_list, read_tasks, sample_record,
                                 summary_text, synthetic_profile)
from phasefit.scattering.lattices import q_of

from .test_index_cli import SPECS, peak_csv, run


def _profiles(folder, n, points=600):
    """``n`` small tetragonal profiles (a from 10 to 10.5 nm) in ``folder``."""
    folder.mkdir()
    lat = get_lattice("tetragonal")
    q = np.linspace(0.3, 2.0, points)
    rng = np.random.default_rng(4)
    for i in range(n):
        L = np.array([10.0 + 0.5 * i / max(n - 1, 1), 13.0])
        _, X = lines(lat, 6)
        ql = np.sort(q_of(X, 1 / L ** 2))
        ql = ql[(ql > 0.35) & (ql < 1.9)][:6]
        I, s = synthetic_profile(q, ql, 2.0 * np.exp(-ql), np.full(len(ql), 0.012), 0.5,
                                 (0.5, 2.0), 0.02, rng)
        body = "\n".join(f"{x:.6f} {y:.6g} {z:.4g}" for x, y, z in zip(q, I, s))
        (folder / f"p_{i}.dat").write_text("# q_nm^-1 I sigma\n" + body + "\n")
    return folder


def test_outputs_are_those_of_the_list_path(capsys, tmp_path):
    peaks = peak_csv(tmp_path, SPECS[:2])
    series = _profiles(tmp_path / "series", 2, points=400)
    names = ["tetragonal", "hexagonal"]
    tasks = read_tasks([peaks, series])
    results = analyse_all(tasks, names, progress=False)
    payload = {"unit": "nm", "q_unit": "1/nm", "criterion": CRITERION, "lattices": names,
               "q_rel_error": scattering.Q_REL_ERROR,
               "cell_range_nm": list(scattering.CELL_RANGE_NM), "coexistence": False,
               "samples": [sample_record(r) for r in results]}
    code, out, err = run(capsys, peaks, series, "--lattice", "tetragonal,hexagonal", "--json",
                         "--out", tmp_path / "r")
    assert code == 0, err
    assert out == json.dumps(payload, indent=2) + "\n"        # byte for byte
    index_json = (tmp_path / "r" / "index.json").read_text(encoding="utf-8")
    doc = json.loads(index_json)
    assert index_json == json.dumps(doc, indent=2)
    assert doc["samples"] == json.loads(json.dumps(payload["samples"]))
    assert set(doc["files"]) == {"T", "H", "p_0", "p_1"}
    # The terminal text too.
    code, text, err = run(capsys, peaks, series, "--lattice", "tetragonal,hexagonal")
    assert code == 0, err
    assert text == "".join(summary_text(r) + "\n" for r in results) + \
        "lengths in nm, q in 1/nm; " + CRITERION + "\n"


def test_no_samples_left_gives_an_empty_list(capsys, tmp_path):
    # json.dumps writes an empty list as "[]": the streamed document must too.
    from phasefit.cli.index import _write_json
    import io

    fh = io.StringIO()
    _write_json(fh, {"unit": "nm"}, io.StringIO(), 0, {"files": {}})
    assert fh.getvalue() == json.dumps({"unit": "nm", "samples": [], "files": {}}, indent=2)


def test_checking_keeps_no_profile_arrays(tmp_path):
    series = _profiles(tmp_path / "series", 3, points=100)
    checked = check_inputs([series])
    assert [c.sample for c in checked] == ["p_0", "p_1", "p_2"]
    assert all(c.is_profile and c.task is None for c in checked)
    assert checked[0].meta["masked_bins"] == 0


def _watch(result):
    """Weak references to the arrays of a result's profile and its fitted peaks."""
    t = result.task
    return [weakref.ref(x) for x in (t.q, t.I, t.sigma, result.fitted, result.fitted.q)]


def test_each_profile_is_freed_after_its_turn(tmp_path):
    series = _profiles(tmp_path / "series", 4, points=400)
    checked = check_inputs([series])
    watched = []
    for r in analyse_stream(checked, ["tetragonal"], progress=False):
        # The previous profile's arrays are gone once the next result is made.
        for refs in watched:
            assert all(ref() is None for ref in refs)
        watched.append(_watch(r))
        del r
    assert len(watched) == 4 and not checked       # the checked list was consumed


def test_the_command_frees_each_profile_after_its_rows_and_figures(capsys, tmp_path,
                                                                    monkeypatch):
    series = _profiles(tmp_path / "series", 3, points=400)
    real = scattering.analyse_stream
    alive = []

    def watching(*args, **kwargs):
        watched = []
        for r in real(*args, **kwargs):
            gc.collect()      # matplotlib's figures hold cycles; their arrays must go too
            alive.append(sum(ref() is not None for refs in watched for ref in refs))
            watched.append(_watch(r))
            yield r
            del r

    monkeypatch.setattr(scattering, "analyse_stream", watching)
    code, _, err = run(capsys, series, "--lattice", "tetragonal", "--out", tmp_path / "r",
                       "--json")
    assert code == 0, err
    assert alive == [0, 0, 0]
    assert (tmp_path / "r" / "p_2_profile.png").is_file()


def test_reading_a_peak_list_costs_about_its_size(tmp_path):
    # 40 samples x 250 peaks: 10,000 rows, ~0.3 MB. Reading it as lists of Python strings
    # peaked at 23 times the file's size; packed arrays keep it under 10 (measured 3.0).
    path = tmp_path / "big.csv"
    rng = np.random.default_rng(0)
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["sample", "q", "q_err", "unit"])
        for k in range(40):
            for q in np.sort(rng.uniform(0.1, 3.0, 250)):
                w.writerow([f"s{k}", f"{q:.7f}", "0.002", "nm^-1"])
    size = path.stat().st_size
    tracemalloc.start()
    try:
        peak_lists = read_peak_list(path)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert len(peak_lists) == 40 and all(len(p.q) == 250 for p in peak_lists)
    assert peak < 10 * size, (peak, size)


def test_a_bad_profile_late_in_the_series_writes_nothing(capsys, tmp_path):
    series = _profiles(tmp_path / "series", 2, points=100)
    (series / "p_9.dat").write_text("# q_nm^-1 I sigma\n0.5 1 0.1\n")
    code, out, err = run(capsys, series, "--json", "--out", tmp_path / "r")
    assert code == 2 and "p_9.dat" in err and out == ""
    assert not (tmp_path / "r").exists()
