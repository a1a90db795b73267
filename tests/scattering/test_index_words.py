"""What ``phasefit index`` says to a reader: ratio tables, distinguishing lines, verdicts.

The references are closed forms: the ideal ratios are sqrt(N) with N = h^2 + k^2 + l^2
(cubic), h^2 + hk + k^2 (hex2d) or h^2 (lamellar), and exact peak lists are built from them,
so observed ratios must equal q_i / q_1 to rounding (1e-12).
"""

import json
import subprocess
import sys

import numpy as np
import pytest

from phasefit.scattering import get_lattice, index_peaks, synthetic_peaks
from phasefit.scattering.ratios import distinguishing_lines, ratio_table
from phasefit.scattering.results import ratio_lines

#: Exact peak lists from the closed forms q = q_unit sqrt(N): (lattice, N of the peaks, q_unit
#: in 1/nm, the ratio table's ideal text). Lamellar's table has one line more than its four
#: peaks (MIN_RATIO_LINES = 5), beyond the data.
EXACT = [("cubic-Pn3m", [2, 3, 4, 6, 8, 9], 2 * np.pi / 9, ["√2", "√3", "√4", "√6", "√8", "√9"]),
         ("hex2d", [1, 3, 4, 7, 9], 1.2, ["1", "√3", "√4", "√7", "√9"]),
         ("lamellar", [1, 4, 9, 16], 0.9, ["1", "2", "3", "4", "5"])]


def _range(ix):
    """The measured range ``index_peaks`` takes for a plain peak list."""
    return (0.0, float(ix.q[-1] + 3 * ix.q_err[-1]))


def test_peaks_at_exact_line_ratios_raise_no_warning():
    """Peaks at exactly the ratio of two lines: a two-length trial cell whose second 1/c^2
    rounds to 0 gave 1/sqrt(0) (a RuntimeWarning, an error under pytest's filterwarnings)."""
    for q in ([1.0, 1.0], [1.0, 2.0, 2.0], np.sqrt([1, 3, 4, 7, 9]),
              0.8 * np.sqrt([2, 3, 4, 6, 8, 9])):
        res = index_peaks(q, np.full(len(q), 1e-3))
        assert res.solutions


def test_undecided_verdict_in_plain_words():
    """1 : √3 : 2 is hex2d (10, 11, 20), Im3m (110, 211, 220) and Pn3m (110, 211, 220): the
    verdict names the best, the rivals with their Δscore, and what would have decided."""
    res = index_peaks(np.array([1.0, 3 ** 0.5, 2.0]), np.full(3, 0.002))
    assert not res.decided and len(res.competitors) >= 2
    best = res.best.lattice.name
    assert res.verdict.startswith(f"undecided: {best} fits best, but {res.competitors[0]} "
                                  f"(Δscore ")
    assert res.verdict.endswith(" fit nearly as well; a difference of 6 (strong evidence) is "
                                "needed to decide")
    for name in res.competitors:
        assert name in res.verdict
    assert f" and {res.competitors[-1]} (" in res.verdict
    assert "needed;" not in res.verdict and res.verdict.count(";") == 1     # one sentence


def test_undecided_against_unrelated_peaks_in_plain_words():
    """One peak: every lattice indexes it, and none beats taking it as unrelated."""
    res = index_peaks([1.0], [0.01])
    assert not res.decided
    assert "taking the peaks as unrelated fits" in res.verdict
    assert res.verdict.endswith("a difference of 6 (strong evidence) is needed to decide")


@pytest.mark.parametrize("name, n, q_unit, text", EXACT)
def test_ratio_table_of_exact_lists(name, n, q_unit, text):
    q = q_unit * np.sqrt(n)
    ix = index_peaks(q, np.full(len(q), 0.002))
    assert ix.decided and ix.best.lattice.name == name, ix.verdict
    table = ratio_table(ix.best, ix.q, _range(ix))
    assert table["ideal_text"] == text
    # ideal: sqrt(N / N_first) from the lattice's own lines, against the closed form.
    n_all = table["n"]
    assert n_all[:len(n)] == n
    np.testing.assert_allclose(table["ideal"], np.sqrt(np.array(n_all) / n_all[0]), rtol=1e-14)
    # observed: q_i / q_1 (each peak on its own line; the first line is seen), to rounding.
    np.testing.assert_allclose(table["observed"][:len(n)], q / q[0], rtol=1e-12, atol=0)
    assert all(v is None for v in table["observed"][len(n):])
    assert table["in_range"] == [True] * len(n) + [False] * (len(text) - len(n))
    rows = ratio_lines(name, table)
    assert " ".join(rows[0].split()) == f"{name} ideal " + " : ".join(text)
    # The seen row is on the ideal's scale (times √N_first): 1.414 reads against √2.
    seen = [f"{v:.3f}" for v in np.sqrt(n)] + ["·"] * (len(text) - len(n))
    assert " ".join(rows[1].split()) == "seen " + " : ".join(seen)
    assert all(len(r) <= 100 for r in rows)


def test_ratio_table_of_a_two_length_cell():
    """Tetragonal: the ratios of the refined cell's own lines, written as decimals."""
    lat = get_lattice("tetragonal")
    q, e, _, _ = synthetic_peaks(lat, (10.0, 13.0), 8, 0.002, np.random.default_rng(3),
                                 min_separation=0.01)
    ix = index_peaks(q, e)
    sol = ix.best
    assert sol.lattice.name == "tetragonal"
    table = ratio_table(sol, ix.q, _range(ix))
    _, q_line = sol.calculated_lines(table["q"][-1] * (1 + 1e-9))
    np.testing.assert_allclose(table["q"], q_line[:len(table["q"])], rtol=1e-12)
    np.testing.assert_allclose(table["ideal"], np.array(table["q"]) / table["q"][0], rtol=1e-12)
    assert table["n"] is None and table["ideal_text"][0] == "1.000"


def test_distinguishing_lines_of_hex2d_and_im3m():
    """1 : √3 : 2, read as hex2d (10, 11, 20) or Im3m (110, 211, 220), by hand:

    * Im3m (h + k + l even) has lines at √N, N = 2, 4, 6, 8, 10, ...; relative to (110) at
      sqrt(N / 2) = 1, √2, √3, 2, √5, ... Its (200) at √2 q_1 lies inside the data (between
      the peaks at 1 and √3), more than 4 errors from every hex2d line (1, √3, 2, √7, ...):
      the first Im3m line that hex2d does not have.
    * hex2d's lines are sqrt(M), M = h² + hk + k² (1, 3, 4, 7, 9, 12, 13, ...); on the Im3m
      scale they sit at N = 2 M. An N of three squares is excluded only when it is 4^a (8b + 7),
      i.e. 2 M = 4^a (8b + 7) with a >= 1, so M would hold the prime 2 to an odd power; a
      number h² + hk + k² holds 2 (a prime = 2 mod 3) only to an even power. So every hex2d
      line is an Im3m line: none tells hex2d from Im3m, and the search returns no hex2d line.

    Pn3m (110, 211, 220) likewise has its (111) at sqrt(3/2) q_1 that hex2d lacks.
    (The 2D hex2d (21) at √7 coincides with Im3m's (321), N = 14, so it cannot decide.)
    """
    q = np.array([1.0, 3 ** 0.5, 2.0])
    ix = index_peaks(q, np.full(3, 0.002))
    assert ix.best.lattice.name == "hex2d" and "cubic-Im3m" in ix.competitors
    recs = distinguishing_lines(ix, _range(ix))
    assert len(recs) == 2 * len(ix.competitors)
    by = {(tuple(r["lattices"]), r["lattice"]): r for r in recs}
    im3m = by[(("hex2d", "cubic-Im3m"), "cubic-Im3m")]
    assert im3m["hkl"] == [2, 0, 0] and im3m["root"] == "√4" and im3m["in_range"]
    # the refined Im3m cell puts (110) on the first peak, to far below its error (exact list)
    np.testing.assert_allclose(im3m["q"], np.sqrt(2), rtol=1e-6)
    hex2d = by[(("hex2d", "cubic-Im3m"), "hex2d")]
    assert hex2d["q"] is None and hex2d["hkl"] is None
    assert hex2d["searched_to"] > 2 * q[-1]
    if "cubic-Pn3m" in ix.competitors:
        pn3m = by[(("hex2d", "cubic-Pn3m"), "cubic-Pn3m")]
        assert pn3m["hkl"] == [1, 1, 1] and pn3m["root"] == "√3"
        np.testing.assert_allclose(pn3m["q"], np.sqrt(1.5), rtol=1e-6)


def test_distinguishing_lines_empty_when_decided():
    q = 2 * np.pi / 9 * np.sqrt([2, 3, 4, 6, 8, 9])
    ix = index_peaks(q, np.full(len(q), 0.002))
    assert ix.decided and distinguishing_lines(ix, _range(ix)) == []


def test_cli_prints_the_tables(tmp_path):
    """``python -m phasefit index FILE`` as a user runs it: the tables and the advice."""
    path = tmp_path / "peaks.csv"
    rows = ["sample,q,q_err,unit"]
    rows += [f"PN,{v:.7f},0.002,nm^-1" for v in 2 * np.pi / 9 * np.sqrt([2, 3, 4, 6, 8, 9])]
    rows += [f"HX,{v:.7f},0.002,nm^-1" for v in (1.0, 3 ** 0.5, 2.0)]
    path.write_text("\n".join(rows) + "\n", encoding="utf-8")
    env_cmd = [sys.executable, "-m", "phasefit", "index", str(path)]
    out = subprocess.run(env_cmd, capture_output=True, text=True, encoding="utf-8",
                         check=True).stdout
    lines = out.splitlines()
    ideal = [ln for ln in lines if ln.lstrip().startswith("cubic-Pn3m ") and " ideal " in ln]
    assert " ".join(ideal[0].split()) == "cubic-Pn3m ideal √2 : √3 : √4 : √6 : √8 : √9"
    seen = lines[lines.index(ideal[0]) + 1]
    assert " ".join(seen.split()) == "seen 1.414 : 1.732 : 2.000 : 2.449 : 2.828 : 3.000"
    assert "hex2d fits best, but cubic-Im3m (Δscore " in out
    advice = " ".join(" ".join(lines).split())
    assert ("hex2d and cubic-Im3m index these peaks alike; a peak at q = 1.414 (cubic-Im3m "
            "(2 0 0), √4) would tell them apart; every hex2d line up to q = ") in advice
    table_rows = [ln for ln in lines if " ideal " in ln or " seen " in ln or "alike" in ln]
    assert table_rows and all(len(ln) <= 100 for ln in table_rows)
    doc = json.loads(subprocess.run(env_cmd + ["--json"], capture_output=True, text=True,
                                    encoding="utf-8", check=True).stdout)
    by = {s["sample"]: s for s in doc["samples"]}
    assert by["PN"]["distinguishing_lines"] == []
    ratios = by["PN"]["solutions"][0]["ratios"]
    assert ratios["ideal_text"] == ["√2", "√3", "√4", "√6", "√8", "√9"]
    assert set(ratios) == {"hkl", "q", "n", "ideal", "ideal_text", "observed", "in_range"}
    lines_hx = by["HX"]["distinguishing_lines"]
    assert {"lattices", "lattice", "hkl", "q", "root", "in_range", "searched_to"} == set(
        lines_hx[0])
