"""Indexing synthetic peak lists from known cells of every candidate.

The reference is the cell the peaks were made from (``synthetic_peaks``: the cell's first
lines, one dropped, one unrelated peak added, positions with Gaussian noise of the stated
error). Tolerances: lengths within 3.5 reported standard errors (two lengths; a 3.5-sigma
miss has probability < 0.1 % each), covariance against the scatter of 300 draws (the
standard error of a sample standard deviation is 1/sqrt(2 N) = 4 %, of a correlation about
(1 - rho^2)/sqrt(N) < 6 %; bounds at about 3 of those).
"""

import numpy as np
import pytest

from phasefit.errors import PhasefitError
from phasefit.scattering import get_lattice, index_peaks, refine, synthetic_peaks
from phasefit.scattering.lattices import _design

CELLS = {"tetragonal": (10.0, 13.0), "hexagonal": (10.0, 8.0), "lamellar": (5.0,),
         "hex2d": (6.0,), "rect2d": (8.0, 5.0), "cubic-Ia3d": (12.0,), "cubic-Pn3m": (9.0,),
         "cubic-Im3m": (11.0,), "cubic-Pm3n": (10.0,), "cubic-Fd3m": (15.0,),
         "rhombohedral": (9.0, 20.0), "tetragonal-I": (9.0, 12.0)}
Q_ERR = 0.002     # 1/nm


@pytest.mark.parametrize("name", sorted(CELLS))
def test_true_lattice_first_and_within_errors(name):
    """Noise, a missing line and a spurious peak, three draws per lattice."""
    lat, L = get_lattice(name), np.array(CELLS[name])
    for seed in (1, 2, 3):
        q, e, hkl, q_true = synthetic_peaks(lat, L, 10, Q_ERR, np.random.default_rng(seed),
                                            missing=1, spurious=1, min_separation=0.01)
        res = index_peaks(q, e)
        best = res.best
        assert best.lattice.name == name, (seed, res.verdict)
        err = np.sqrt(np.diag(best.cov))
        assert np.all(np.abs(best.lengths - L) < 3.5 * err), (seed, best.lengths, err)
        # Every real peak is indexed by a reflection of its own line (same d).
        real = ~np.isnan(q_true)
        assert best.indexed[real].all()
        np.testing.assert_allclose(_design(lat.metric, best.hkl[real]),
                                   _design(lat.metric, hkl[real]), atol=1e-9)
        assert best.dof == best.indexed.sum() - lat.n_params
        assert best.figure_of_merit > 10          # de Wolff: M20 > 10 marks a sound cell


@pytest.mark.parametrize("name, rel_tol", [("tetragonal", 0.13), ("hexagonal", 0.13)])
def test_covariance_matches_scatter(name, rel_tol):
    lat, L = get_lattice(name), np.array(CELLS[name])
    est, cov = [], []
    for seed in range(300):
        q, e, _, _ = synthetic_peaks(lat, L, 10, Q_ERR, np.random.default_rng(seed),
                                     min_separation=0.01)
        sol = refine(lat, q, e, L)
        est.append(sol.lengths)
        cov.append(sol.cov)
    est, cov = np.array(est), np.mean(cov, axis=0)
    sample = np.cov(est.T)
    np.testing.assert_allclose(np.sqrt(np.diag(sample)), np.sqrt(np.diag(cov)), rtol=rel_tol)
    corr = lambda m: m[0, 1] / np.sqrt(m[0, 0] * m[1, 1])     # noqa: E731
    assert abs(corr(sample) - corr(cov)) < 0.15
    assert np.all(np.abs(est.mean(0) - L) < 4 * np.sqrt(np.diag(cov) / len(est)))   # no bias


def test_few_peaks_are_undecided():
    """Three lines of a tetragonal cell: every two-length cell indexes them; not forced."""
    lat = get_lattice("tetragonal")
    for seed in range(4):
        q, e, _, _ = synthetic_peaks(lat, CELLS["tetragonal"], 3, Q_ERR,
                                     np.random.default_rng(seed))
        res = index_peaks(q, e)
        assert not res.decided
        assert "undecided" in res.verdict
        one_length = [s for s in res.solutions if s.lattice.n_params == 1]
        assert all(s.indexed.sum() < 3 for s in one_length) or res.competitors


def test_undecided_names_the_rivals():
    lat = get_lattice("tetragonal")
    q, e, _, _ = synthetic_peaks(lat, CELLS["tetragonal"], 3, Q_ERR, np.random.default_rng(0))
    res = index_peaks(q, e)
    assert res.competitors
    for name in res.competitors:
        assert name in res.verdict
    assert "Δscore" in res.verdict


def test_two_families_separated():
    """A tetragonal and a hexagonal peak set: each decided for its own lattice."""
    for name in ("tetragonal", "hexagonal"):
        q, e, _, _ = synthetic_peaks(get_lattice(name), CELLS[name], 10, Q_ERR,
                                     np.random.default_rng(7), min_separation=0.01)
        res = index_peaks(q, e)
        assert res.decided and res.best.lattice.name == name


def test_subset_of_candidates():
    q, e, _, _ = synthetic_peaks(get_lattice("cubic-Ia3d"), (12.0,), 8, Q_ERR,
                                 np.random.default_rng(0))
    res = index_peaks(q, e, [get_lattice("tetragonal"), get_lattice("hexagonal")])
    assert {s.lattice.name for s in res.solutions} <= {"tetragonal", "hexagonal"}


def test_bad_peak_lists():
    with pytest.raises(PhasefitError, match="positive"):
        index_peaks([1.0, -0.5], [0.01, 0.01])
    with pytest.raises(PhasefitError, match="matching"):
        index_peaks([1.0, 2.0], [0.01])
    assert not index_peaks([], []).decided


def test_family_cells_for_assess():
    """Both families' own cells with their covariance, the true one best (score 0)."""
    from phasefit.scattering import family_cells

    q, e, _, _ = synthetic_peaks(get_lattice("tetragonal"), CELLS["tetragonal"], 10, Q_ERR,
                                 np.random.default_rng(5), min_separation=0.01)
    cells = family_cells(index_peaks(q, e))
    t = cells["tetragonal"]
    assert t["delta_score"] == 0 and t["decided"]
    assert abs(t["a"] - 10.0) < 3.5 * t["a_err"] and abs(t["c"] - 13.0) < 3.5 * t["c_err"]
    if "hexagonal" in cells:
        assert cells["hexagonal"]["delta_score"] >= 6 and not cells["hexagonal"]["decided"]


def test_log_peak_evidence_against_direct_integration():
    """ln of the integral of L(a, c) over (a, c), by a 2-D grid sum, against the Laplace form.

    L(a, c) is the peak likelihood with the refined assignment held fixed (the unrelated-peak
    and detection terms do not depend on a, c near the optimum). For Gaussian position errors
    and errors small against the cell, L is close to Gaussian in (a, c): agreement to 0.01.
    """
    from phasefit.scattering import family_cells
    from phasefit.scattering.lattices import q_of

    lat = get_lattice("tetragonal")
    q, e, _, _ = synthetic_peaks(lat, CELLS["tetragonal"], 10, Q_ERR,
                                 np.random.default_rng(8), min_separation=0.01)
    ix = index_peaks(q, e)
    sol = ix.best
    cell = family_cells(ix)["tetragonal"]
    X = _design(lat.metric, sol.hkl[sol.indexed])
    # the errors the indexing used: the peaks' own with the systematic term
    qi, si = ix.q[sol.indexed], ix.q_err[sol.indexed]
    sa, sc = sol.a_err, sol.c_err
    A, C = np.meshgrid(np.linspace(sol.a - 8 * sa, sol.a + 8 * sa, 321),
                       np.linspace(sol.c - 8 * sc, sol.c + 8 * sc, 321), indexing="ij")
    P = np.stack([1 / A.ravel() ** 2, 1 / C.ravel() ** 2], axis=1)
    chi2 = (((qi[None, :] - q_of(X, P.T).T) / si) ** 2).sum(1)
    # -2 ln L = chi2 + const, with const = sol.m2ll - sol.chi2 (the a, c independent terms).
    log_l = -0.5 * (chi2 + sol.m2ll - sol.chi2)
    cell_area = (A[1, 0] - A[0, 0]) * (C[0, 1] - C[0, 0])
    log_int = np.log(np.sum(np.exp(log_l - log_l.max())) * cell_area) + log_l.max()
    assert abs(log_int - cell["log_peak_evidence"]) < 0.01
