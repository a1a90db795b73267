"""The closed-form roots of eq. 2.4 and the piece's sheet (docs/DESIGN.md §3-§4)."""

import numpy as np
import pytest

from phasefit.minimal.geometry import boundary_nodes
from phasefit.minimal.weierstrass import all_sheets_R, gamma, sheet_R

RNG = np.random.default_rng(1234)


def _cubic_residual(R, omega, n, omega0):
    P = (omega ** n + 1) ** 2 - gamma(n, omega0) * omega ** n
    terms = [omega ** (6 - n) * P * R ** 3, 3 * np.cbrt(gamma(n, omega0)) * omega ** 2 * R, 2.0]
    scale = sum(np.abs(t) for t in terms)
    return np.abs(sum(terms)) / scale


@pytest.mark.parametrize("n", [4, 6])
@pytest.mark.parametrize("omega0", [0.01, 0.3, 0.7, 0.99])
def test_three_distinct_roots_solve_the_cubic(n, omega0):
    # Random points of the unit disc; the residual, relative to the size of the terms, is
    # at rounding level (tolerance 1e-12 allows for the cancellation of the sum).
    omega = np.sqrt(RNG.uniform(0, 1, 200)) * np.exp(2j * np.pi * RNG.uniform(0, 1, 200))
    R = all_sheets_R(omega, n, omega0)
    for k in range(3):
        assert np.max(_cubic_residual(R[:, k], omega, n, omega0)) < 1e-12
    # Distinct (away from the branch points): the three formulas give three different roots.
    gaps = np.abs(R[:, [0, 1, 2]] - R[:, [1, 2, 0]])
    assert np.min(gaps) > 0


@pytest.mark.parametrize("n", [4, 6])
@pytest.mark.parametrize("omega0", [0.05, 0.5, 0.95])
def test_piece_sheet_is_continuous_across_the_ray_below_the_tip(n, omega0):
    # docs/DESIGN.md §4: sheets 1 (below the ray arg = 2π/n) and 0 (above) join analytically for
    # |ω| < ω0 and differ across the slit (|ω| > ω0). Points 1e-9 either side of the ray.
    ray = 2 * np.pi / n
    t = np.linspace(0.05, 0.95, 19)
    eps = 1e-9
    below = sheet_R(omega0 * t * np.exp(1j * (ray - eps)), n, omega0, 1)
    above = sheet_R(omega0 * t * np.exp(1j * (ray + eps)), n, omega0, 0)
    np.testing.assert_allclose(below, above, rtol=1e-6)
    t_slit = omega0 + (1 - omega0) * np.linspace(0.1, 0.9, 9)
    below = sheet_R(t_slit * np.exp(1j * (ray - eps)), n, omega0, 1)
    above = sheet_R(t_slit * np.exp(1j * (ray + eps)), n, omega0, 0)
    assert np.min(np.abs(below - above) / np.abs(below)) > 1e-3


@pytest.mark.parametrize("n", [4, 6])
@pytest.mark.parametrize("omega0", [0.02, 0.5, 0.98])
def test_reality_conditions_on_the_mirror_arcs(n, omega0):
    # docs/DESIGN.md §3, "R on it": R real on AB, ω²R real on BC and DE, e^{4πi/n}R real on CD,
    # e^{6πi/n}R real on EA. These are the conditions for each arc to lie in a mirror plane.
    nodes = boundary_nodes(n, omega0)
    factors = {0: lambda w: 1.0, 1: lambda w: w * w, 2: lambda w: np.exp(4j * np.pi / n),
               3: lambda w: w * w, 4: lambda w: np.exp(6j * np.pi / n)}
    for arc, factor in factors.items():
        sel = nodes.arc == arc
        value = factor(nodes.omega[sel]) * nodes.R[sel]
        assert np.max(np.abs(value.imag) / np.abs(value)) < 1e-12, f"arc {arc}"
