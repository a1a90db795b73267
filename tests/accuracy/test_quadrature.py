"""Convergence of the boundary quadrature and agreement with independent routes."""

import numpy as np
import pytest

from phasefit import QUANTITIES, compute_member
from phasefit.minimal.crosscheck import area_piece_2d, phi_2d, v1_eq_2_13
from phasefit.minimal.geometry import MemberBoundary

from ..reference_mpmath import reference_member


def _values(family, omega0, order):
    m = compute_member(family, omega0, order=order)
    return np.array([getattr(m, k) for k in QUANTITIES])


@pytest.mark.parametrize("family", ["ss", "ht"])
@pytest.mark.parametrize("omega0", [1e-4, 0.05, 0.5, 0.95, 0.9999])
def test_order_doubling_converges(family, omega0):
    # The error against an order-40 run falls as the order rises, reaching the 1e-10 target
    # by order 12 and rounding level (< 1e-13) at the default order 20.
    ref = _values(family, omega0, 40)
    errors = [np.max(np.abs(_values(family, omega0, q) / ref - 1)) for q in (4, 8, 12, 20)]
    # Strictly decreasing while above the rounding level (1e-13).
    for lower, higher in zip(errors, errors[1:]):
        assert higher < lower or lower < 1e-13
    assert errors[0] > 1e-13              # order 4 is visibly unconverged: the study means something
    assert errors[2] < 1e-10
    assert errors[3] < 1e-13


# One middle and one end point by default (one per family); the other two with -m slow.
@pytest.mark.parametrize("n, family, omega0", [
    (4, "ss", 0.5), (6, "ht", 0.9999),
    pytest.param(6, "ht", 0.3, marks=pytest.mark.slow),
    pytest.param(4, "ss", 1e-4, marks=pytest.mark.slow)])
def test_against_40_digit_mpmath(n, family, omega0):
    # tests/reference_mpmath.py: mpmath tanh-sinh quadrature at 40 digits, no shared code.
    # Measured agreement: ~1e-15 in the middle, ~3e-12 at the ends of the accurate range
    # (there the reference itself is limited by its break points). The target is 1e-10.
    ref = reference_member(n, omega0, dps=40)
    m = compute_member(family, omega0)
    for name, value in ref.items():
        assert abs(getattr(m, name) / value - 1) < 1e-10, name


@pytest.mark.parametrize("family", ["ss", "ht"])
@pytest.mark.parametrize("omega0", [0.01, 0.2, 0.5, 0.8, 0.99])
def test_boundary_area_equals_2d_area_of_eq_2_9(family, omega0):
    # Area by the boundary formula (docs/DESIGN.md §6.3) against the 2-D integral of eq. 2.9 with
    # Cardano roots summed over the three sheets (phasefit.minimal.crosscheck). Measured agreement
    # ~1e-15; 1e-11 allows for the 2-D rule's graded corner cells.
    assert abs(area_piece_2d(family, omega0) / compute_member(family, omega0).area_piece - 1) < 1e-11


@pytest.mark.parametrize("family, n", [("ss", 4), ("ht", 6)])
@pytest.mark.parametrize("omega0", [0.01, 0.3, 0.6, 0.95])
def test_top_face_area_equals_the_paper_eq_2_13(family, n, omega0):
    # V1/(c/2) two ways: the boundary route's polygon-and-curve area of the top face against
    # the paper's closed double integral over f(θ) (eqs. 2.13-2.14, as read in docs/DESIGN.md §5).
    # Measured agreement ~1e-15; tolerance 1e-12.
    assert abs(v1_eq_2_13(family, omega0) / MemberBoundary(n, omega0, 20).top_area() - 1) < 1e-12


@pytest.mark.parametrize("family", ["ss", "ht"])
@pytest.mark.parametrize("omega0", [0.01, 0.2, 0.5, 0.8, 0.99])
def test_phi_equals_the_2d_volume_route(family, omega0):
    # φ from V1 (eq. 2.13) + V2 as the 2-D integral of eq. 2.15 with z integrated along rays
    # (phasefit.minimal.crosscheck.phi_2d), against the boundary route. Measured ~1e-13 (3.5e-12 at
    # ω0 = 0.01, the 2-D rule's graded corner cells); tolerance 1e-10, the accuracy target.
    assert abs(phi_2d(family, omega0) / compute_member(family, omega0).phi - 1) < 1e-10
