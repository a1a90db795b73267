"""Symmetry-adapted cosine bases: invariance under every group operation, eq. 3.3, ordering.

References: the invariance is checked against the point group generated independently of
the stars (each operation applied to random points, not to k); eq. 3.3 is the paper's formula
written out by hand here; the star sizes are the orders of the orbits of 6/mmm and 4/mmm on
the reciprocal lattice (International Tables multiplicities divided by 2 for ±k).
"""

import numpy as np
import pytest

from phasefit.errors import PhasefitError
from phasefit.levelsets import cosine_basis, get_group, point_group, three_term_series

RNG = np.random.default_rng(12)


@pytest.mark.parametrize("group, order", [("p6mmm", 24), ("p4mmm", 16)])
def test_point_group_closure_and_orthogonality(group, order):
    ops = point_group(group)
    assert len(ops) == order
    for m in ops:
        assert np.allclose(m @ m.T, np.eye(3), atol=1e-14)
    # every operation maps the lattice onto itself (integer matrix in the lattice basis)
    lat = get_group(group).lattice(0.83)
    for m in ops:
        integer = np.linalg.solve(lat.T, m @ lat.T)
        assert np.allclose(integer, np.rint(integer), atol=1e-12)


@pytest.mark.parametrize("group", ["p6mmm", "p4mmm"])
@pytest.mark.parametrize("c_over_a", [0.55, 0.8, 1.7])
def test_every_term_invariant_under_every_operation(group, c_over_a):
    terms = cosine_basis(group, c_over_a, n_terms=30)
    ops = point_group(group)
    lat = get_group(group).lattice(c_over_a)
    r = RNG.uniform(-1, 1, size=(40, 3))
    shifts = RNG.integers(-3, 4, size=(40, 3)) @ lat
    for t in terms:
        v = t(r)
        assert np.std(v) > 1e-3                  # not a constant: a test that can fail
        for m in ops:
            np.testing.assert_allclose(t(r @ m.T), v, atol=1e-11)
        np.testing.assert_allclose(t(r + shifts), v, atol=1e-10)


def test_a_non_invariant_function_is_caught():
    # Half a star (one cosine of t1) is not invariant: the same check must fail for it.
    t1 = cosine_basis("p6mmm", 0.8, n_terms=1)[0]
    r = RNG.uniform(-1, 1, size=(20, 3))
    ops = point_group("p6mmm")
    half = lambda p: np.cos(p @ t1.k[0])   # noqa: E731
    assert max(np.abs(half(r @ m.T) - half(r)).max() for m in ops) > 0.1


def test_eq_3_3_p6mmm():
    s = three_term_series("p6mmm", alpha=0.7, beta=-0.2, c_over_a=0.8)
    X, Y, Z = RNG.uniform(-2, 2, size=(3, 50))
    mu, lam = 4 * np.pi / np.sqrt(3), 2 * np.pi / 0.8
    ref = (np.cos(mu * X) + np.cos(mu * (X / 2 + np.sqrt(3) * Y / 2))
           + np.cos(mu * (X / 2 - np.sqrt(3) * Y / 2)) + 0.7 * np.cos(lam * Z) + 0.2)
    np.testing.assert_allclose(s(np.stack([X, Y, Z], -1)), ref, atol=1e-12)


def test_eq_3_3_p4mmm():
    s = three_term_series("p4mmm", alpha=1.3, beta=0.4, c_over_a=0.7)
    X, Y, Z = RNG.uniform(-2, 2, size=(3, 50))
    ref = np.cos(2 * np.pi * X) + np.cos(2 * np.pi * Y) + 1.3 * np.cos(2 * np.pi * Z / 0.7) - 0.4
    np.testing.assert_allclose(s(np.stack([X, Y, Z], -1)), ref, atol=1e-12)


@pytest.mark.parametrize("group", ["p6mmm", "p4mmm"])
def test_ordering_and_star_sizes(group):
    terms = cosine_basis(group, 0.8, kmax=25.0)
    norms = [t.norm for t in terms]
    assert norms == sorted(norms)
    # every reciprocal vector with |k| <= kmax appears in exactly one star (±k once)
    b = get_group(group).reciprocal(0.8)
    rng = np.arange(-8, 9)
    hkl = np.stack(np.meshgrid(rng, rng, rng, indexing="ij"), -1).reshape(-1, 3)
    k = hkl @ b
    inside = (np.linalg.norm(k, axis=1) <= 25.0) & np.any(hkl != 0, axis=1)
    assert sum(len(t.k) for t in terms) * 2 == inside.sum()
    allowed = {1, 3, 6, 12} if group == "p6mmm" else {1, 2, 4, 8}
    assert {len(t.k) for t in terms} <= allowed


def test_c_over_a_changes_the_order():
    # cos λZ comes before t1 when c is long (λ < μ), after it when c is short.
    assert np.allclose(cosine_basis("p4mmm", 1.5, n_terms=1)[0].k[:, :2], 0)
    assert not np.allclose(cosine_basis("p4mmm", 0.7, n_terms=1)[0].k[:, :2], 0)


def test_derivatives_match_finite_differences():
    s = three_term_series("p6mmm", 0.6, 0.3, 0.9)
    r = RNG.uniform(0, 1, size=(5, 3))
    f, g, h = s.derivatives(r)
    e = 1e-6
    for i in range(3):
        d = np.zeros(3)
        d[i] = e
        fp, gp, _ = s.derivatives(r + d)
        fm, gm, _ = s.derivatives(r - d)
        np.testing.assert_allclose((fp - fm) / (2 * e), g[:, i], rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose((gp - gm) / (2 * e), h[:, :, i], rtol=1e-6, atol=1e-5)


@pytest.mark.parametrize("name", ["p6mmm", "P6/mmm", "191", " P4/MMM ", "p4mmm", "123"])
def test_group_spellings(name):
    assert get_group(name).key in ("p6mmm", "p4mmm")


def test_bad_group_and_c_over_a():
    with pytest.raises(PhasefitError, match="unknown space group"):
        get_group("Im-3m")
    with pytest.raises(PhasefitError, match="c/a"):
        cosine_basis("p4mmm", -1.0, n_terms=3)


@pytest.mark.parametrize("group, c_over_a, n_terms", [("p6mmm", 0.8, 24), ("p6mmm", 1.7, 40),
                                                      ("p4mmm", 0.7, 36), ("p4mmm", 1.3, 20)])
def test_separable_evaluation_matches_the_waves(group, c_over_a, n_terms):
    # Independent route: Σ cos(k·r) wave by wave (FourierSeries._wave_derivatives). The
    # products of one-dimensional cosines regroup the same sum, so they agree to rounding:
    # ~1e-15 relative per wave (the angle-addition tables add ~1 ulp per multiple), times the
    # ~150 waves and |k|² ≤ 1e3 of the Hessian, hence 1e-12 of each quantity's scale.
    from phasefit.levelsets import FourierSeries

    terms = cosine_basis(group, c_over_a, n_terms=n_terms)
    s = FourierSeries(group, c_over_a, terms, RNG.normal(size=len(terms)), 0.3)
    assert s.separable
    r = RNG.uniform(-1.5, 1.5, size=(2500, 3))            # more than one evaluation block
    for fast, slow in zip(s.derivatives(r), s._wave_derivatives(r)):
        assert np.max(np.abs(fast - slow)) <= 1e-12 * np.max(np.abs(slow))
    f, g = s.value_gradient(r)
    f_ref, g_ref, _ = s._wave_derivatives(r)
    assert np.max(np.abs(f - f_ref)) <= 1e-12 * np.max(np.abs(f_ref))
    assert np.max(np.abs(g - g_ref)) <= 1e-12 * np.max(np.abs(g_ref))
    # shapes as for the wave route: one point, and a batch of (..., 3)
    assert s.derivatives(r[0])[2].shape == (3, 3)
    assert s.value_gradient(r[:6].reshape(2, 3, 3))[1].shape == (2, 3, 3)


def test_terms_without_mirror_closure_are_evaluated_wave_by_wave():
    # A lone wave (1, 2, 3) is not closed under x -> −x: no factorisation, and the series
    # must still be exact (reference: cos(k·r) written out).
    from phasefit.levelsets import FourierSeries, Term

    k = np.array([[1.0, 2.0, 3.0]])
    s = FourierSeries("p4mmm", 1.0, [Term((1, 2, 3), k, float(np.linalg.norm(k)))], [2.0], 0.5)
    assert not s.separable
    r = RNG.uniform(-1, 1, size=(7, 3))
    f, g, h = s.derivatives(r)
    phase = r @ k[0]
    np.testing.assert_allclose(f, 0.5 + 2.0 * np.cos(phase), rtol=1e-14)
    np.testing.assert_allclose(g, -2.0 * np.sin(phase)[:, None] * k, rtol=1e-13)
    np.testing.assert_allclose(h, -2.0 * np.cos(phase)[:, None, None] * np.outer(k[0], k[0]),
                               rtol=1e-13)
