"""Two coexisting phases: merged synthetic peak lists of two known cells, and single lattices.

References: each mixture is made from two known cells with ``synthetic_peaks`` (their first
lines, positions with Gaussian noise of the stated error), merged, and peaks closer than
0.01 1/nm merged into one (a measurement does not resolve them: about 3 effective errors at
q = 1.5 1/nm); the reference is the two cells. Tolerance: each length within 3.5 reported
standard errors (a 3.5-sigma miss has probability < 0.1 % per length, as in
``test_indexing.py``). The single-lattice lists are those of ``test_indexing.py`` (its CELLS
table), where the reference is "one phase": no pair may be decided, and the verdict must stay
what the single-lattice ranking says.
"""

import csv
import json

import numpy as np
import pytest

from phasefit.cli.main import main
from phasefit.scattering import (
    DECISION_DELTA,
    Result,
    Task,
    get_lattice,
    index_peaks,
    sample_record,
    summary_text,
    synthetic_peaks,
)
from phasefit.scattering.coexistence import pair_prior, pair_score

from .test_indexing import CELLS, Q_ERR

#: Peaks closer than this (1/nm) are merged into one.
RESOLUTION = 0.01


def merged(specs, seed):
    """Peaks of several known cells in one ascending list, close peaks merged (1/nm)."""
    rng = np.random.default_rng(seed)
    q = np.sort(np.concatenate([
        synthetic_peaks(get_lattice(name), lengths, n, Q_ERR, rng,
                        min_separation=RESOLUTION)[0]
        for name, lengths, n in specs]))
    q = q[np.concatenate([[True], np.diff(q) > RESOLUTION])]
    return q, np.full(len(q), Q_ERR)


def assert_pair(res, specs):
    """The decided pair is the two lattices of ``specs`` with their cells within 3.5 errors."""
    pair = res.coexisting
    assert res.decided and pair is not None, res.verdict
    assert pair is res.pairs[0]
    truth = {name: np.array(lengths) for name, lengths, _ in specs}
    assert set(pair.lattices) == set(truth), res.verdict
    for sol in pair.solutions:
        err = np.sqrt(np.diag(sol.cov))
        assert np.all(np.abs(sol.lengths - truth[sol.lattice.name]) < 3.5 * err), \
            (sol.lattice.name, sol.lengths, err)
        assert sol.indexed.sum() >= sol.lattice.n_params
    # each peak is of one phase at most, and the assignment says which
    a, b = (s.indexed for s in pair.solutions)
    assert not np.any(a & b)
    np.testing.assert_array_equal(pair.assignment, np.where(a, 0, np.where(b, 1, -1)))
    assert res.best.score - pair.score >= DECISION_DELTA
    assert "coexisting" in res.verdict and "Δscore" in res.verdict


BONNET = [("cubic-Ia3d", (15.0,), 8), ("cubic-Pn3m", (15.0 / 1.576,), 7)]


@pytest.mark.parametrize("seed", [0, 1])
def test_bonnet_pair_ia3d_pn3m(seed):
    """Ia3d (a = 15 nm) with Pn3m at the Bonnet ratio: no single lattice holds both."""
    q, e = merged(BONNET, seed)
    res = index_peaks(q, e, coexistence=True)
    assert_pair(res, BONNET)
    ia3d, pn3m = res.coexisting.solutions          # in the order of the candidates
    assert (ia3d.lattice.name, pn3m.lattice.name) == ("cubic-Ia3d", "cubic-Pn3m")
    # ratio a_Ia3d / a_Pn3m against 1.576, error from the two lengths' errors
    ratio_err = res.coexisting.ratio * np.hypot(ia3d.a_err / ia3d.a, pn3m.a_err / pn3m.a)
    assert abs(res.coexisting.ratio - 1.576) < 3.5 * ratio_err
    assert "ratio 1.57" in res.verdict


def test_cubic_with_lamellar():
    """Pn3m (a = 9 nm, 8 lines) with a swollen lamellar phase (d = 7 nm, 4 orders)."""
    specs = [("cubic-Pn3m", (9.0,), 8), ("lamellar", (7.0,), 4)]
    for seed in (0, 3):
        assert_pair(index_peaks(*merged(specs, seed), coexistence=True), specs)


def test_hex2d_with_lamellar():
    """hex2d (a = 6 nm, 6 lines) with lamellar (d = 4.3 nm, 4 orders). P6/mmm with c = d
    also indexes every peak, but predicts mixed (h k l) lines that are not seen."""
    specs = [("hex2d", (6.0,), 6), ("lamellar", (4.3,), 4)]
    for seed in (0, 1):
        assert_pair(index_peaks(*merged(specs, seed), coexistence=True), specs)


@pytest.mark.parametrize("name", sorted(CELLS))
def test_single_lattice_is_not_coexisting(name):
    """One phase with a missing line and one unrelated peak, or two unrelated peaks: no pair
    is decided, and the verdict is the single-lattice one (a second phase must not win by
    taking over part of the first phase's lines or the stray peaks)."""
    lat = get_lattice(name)
    for seed, kw in ((1, {"missing": 1, "spurious": 1}), (4, {"spurious": 2})):
        q, e, _, _ = synthetic_peaks(lat, CELLS[name], 10, Q_ERR, np.random.default_rng(seed),
                                     min_separation=0.01, **kw)
        single = index_peaks(q, e)
        res = index_peaks(q, e, coexistence=True)
        assert res.coexisting is None, res.verdict
        assert (res.decided, res.verdict) == (single.decided, single.verdict)
        assert res.best.lattice.name == name
        if res.pairs:
            assert res.pairs[0].score > res.best.score - DECISION_DELTA


def test_one_phase_reduces_to_the_single_score():
    """pair_score of one phase is the single-lattice score (module docstring of indexing):
    the same closed-form terms, so agreement to rounding."""
    q, e, _, _ = synthetic_peaks(get_lattice("tetragonal"), CELLS["tetragonal"], 10, Q_ERR,
                                 np.random.default_rng(2), missing=1, spurious=1,
                                 min_separation=0.01)
    res = index_peaks(q, e)
    width = res.q[-1] + 3 * res.q_err[-1]          # index_peaks' default q range
    for sol in res.solutions[:4]:
        score, m2ll = pair_score([sol], res.q, res.q_err, width)
        assert score == pytest.approx(sol.score, abs=1e-9)
        assert m2ll == pytest.approx(sol.m2ll, abs=1e-9)


def test_prior_cost():
    """2 ln((K - 1) / 2): even odds on one phase against two, spread over the pairs."""
    assert pair_prior(12) == pytest.approx(2 * np.log(5.5), abs=1e-12)
    assert pair_prior(3) == 0.0 and pair_prior(2) == 0.0


def test_off_by_default_and_in_the_record():
    """index_peaks searches no pairs unless asked; the JSON record carries the pair under
    "coexisting" beside the existing keys, and the summary has one line for it."""
    q, e = merged(BONNET, 0)
    plain = index_peaks(q, e)
    assert plain.pairs == [] and plain.coexisting is None
    rec = sample_record(Result(Task("GD", q, e), plain))
    assert rec["coexisting"] is None
    assert "coexisting" not in summary_text(Result(Task("GD", q, e), plain))

    res = index_peaks(q, e, sample="GD", coexistence=True)
    rec = json.loads(json.dumps(sample_record(Result(Task("GD", q, e), res))))
    assert {"sample", "decided", "verdict", "competitors", "score_no_lattice",
            "solutions"} <= set(rec)
    assert all(s["lattice"] == sol.lattice.name for s, sol in zip(rec["solutions"],
                                                                   res.solutions))
    c = rec["coexisting"]
    assert c["decided"] and c["lattices"] == ["cubic-Ia3d", "cubic-Pn3m"]
    assert [cell["lattice"] for cell in c["cells"]] == c["lattices"]
    assert c["delta_score_to_single"] == pytest.approx(res.best.score - res.coexisting.score)
    assert c["delta_score_to_single"] >= DECISION_DELTA
    assert len(c["assignment"]) == len(q)
    text = summary_text(Result(Task("GD", q, e), res))
    assert sum("coexisting (decided)" in line for line in text.splitlines()) == 1


def test_cli_flag(capsys, tmp_path):
    """``phasefit index --coexistence --json`` reports the pair; without the flag it is null."""
    q, e = merged(BONNET, 1)
    path = tmp_path / "peaks.csv"
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["sample", "q", "q_err", "unit"])
        w.writerows(["GD", f"{qi:.7f}", f"{ei:.7f}", "nm^-1"] for qi, ei in zip(q, e))
    assert main(["index", str(path), "--json", "--coexistence"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["coexistence"] is True
    assert out["samples"][0]["coexisting"]["decided"]
    assert main(["index", str(path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["coexistence"] is False and out["samples"][0]["coexisting"] is None
