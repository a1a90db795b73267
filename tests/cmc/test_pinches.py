"""Necks at the symmetry points and how they are cut (phasefit.cmc.pinches).

Reference values: on the three-term surfaces t1 + α t2 = β the surface's crossing of an axis
through a symmetry point is a root of a cosine sum, found here by root finding (brentq);
the topology after a cut is the Morse classification of the diagram (:func:`classify`).
"""

import numpy as np
import pytest
from scipy.optimize import brentq

from phasefit.cmc import narrowest_neck, neck_at, necks, open_neck
from phasefit.levelsets import classify, three_term_series

C_OVER_A = 0.8


def _root(series, start, direction, reach):
    """Distance from ``start`` along ``direction`` to f = 0 (first sign change within reach)."""
    def f(t):
        return float(series(np.asarray(start) + t * np.asarray(direction)))
    grid = np.linspace(0.0, reach, 400)
    values = [f(t) for t in grid]
    j = next(i for i in range(1, len(grid)) if np.sign(values[i]) != np.sign(values[0]))
    return brentq(f, grid[j - 1], grid[j], xtol=1e-14)


# B (resp. P) just short of its boundary with M1, where the tube of the plus side through the
# lattice point at Z = c/2 pinches: f there is 3 − α − β (resp. 2 − α − β) = 0.01
CASES = [("p6mmm", 2.1, 0.89, "6h"), ("p4mmm", 1.5, 0.49, "4ah")]


@pytest.mark.parametrize("group, alpha, beta, site", CASES)
def test_neck_width_matches_root_finding(group, alpha, beta, site):
    series = three_term_series(group, alpha, beta, C_OVER_A)
    neck = narrowest_neck(series)
    assert neck.site == site and neck.side == "plus"
    assert neck.value == pytest.approx(0.01, abs=1e-12)
    radius = _root(series, neck.point, [1.0, 0.0, 0.0], 0.2)
    # the estimate is the quadratic term of f: relative error O((k r)²) ≈ 1e-4 at r ≈ 0.02 a
    assert neck.width == pytest.approx(radius, rel=2e-3)
    assert [n.width for n in necks(series)] == sorted(n.width for n in necks(series))


@pytest.mark.parametrize("group, alpha, beta, site", CASES)
def test_open_neck_cuts_the_tube_with_the_gap_asked_for(group, alpha, beta, site):
    series = three_term_series(group, alpha, beta, C_OVER_A)
    neck = narrowest_neck(series)
    gap = 0.1
    cut = open_neck(series, neck, gap)
    after = neck_at(cut, neck.site)
    assert after.value < 0 and after.side == "minus"
    half = _root(cut, neck.point, [0.0, 0.0, 1.0], C_OVER_A / 2)
    # along Z f is α(1 − cos λz) about the point: the quartic term makes the crossing
    # (λ z)²/24 ≈ 0.6 % relative farther than the quadratic estimate
    assert half == pytest.approx(gap / 2, rel=1e-2)
    # the cut surface is the diagram's next region: the triangular (square) mesh M1
    alpha_after, beta_after = cut.coefficients[1] / cut.coefficients[0], \
        -cut.constant / cut.coefficients[0]
    assert classify(group, alpha, beta).label in ("B", "P")
    assert classify(group, alpha_after, beta_after).label == "M1"


def test_extrema_are_not_necks():
    # at the lattice point of Z = 0 f = t1 + α t2 − β has its maximum: no narrowing there
    series = three_term_series("p6mmm", 2.1, 0.89, C_OVER_A)
    assert neck_at(series, "60").width == np.inf
    assert "60" not in [n.site for n in necks(series)]
    with pytest.raises(ValueError, match="extremum"):
        open_neck(series, neck_at(series, "60"), 0.1)
