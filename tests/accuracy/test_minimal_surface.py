"""The parametrized surface is minimal: mean curvature from finite differences of positions.

Interior points are computed by integrating Φ along rays from A (phasefit.minimal.geometry.surface_points);
the fundamental forms are then estimated by central differences (step 1e-3 in ω) of those
positions, independently of the Weierstrass formulas for the normal and the metric.

Any holomorphic R gives a minimal surface, so this does not test R itself: it tests that the
numerical integration produces a smooth conformal minimal surface with the stated Gauss map
(the normal is the inverse stereographic image of ω, N(0) = −e_z), i.e. the sheet choice and
the quadrature in the interior.
"""

import numpy as np
import pytest

from phasefit.minimal.geometry import surface_points


@pytest.mark.parametrize("family, n", [("ss", 4), ("ht", 6)])
@pytest.mark.parametrize("omega0", [0.3, 0.7])
def test_zero_mean_curvature_and_gauss_map(family, n, omega0):
    rng = np.random.default_rng(7)
    r = rng.uniform(0.2, 0.9, 8)
    th = rng.uniform(0.1, 3 * np.pi / n - 0.1, 8)
    centre = r * np.exp(1j * th)
    tip = omega0 * np.exp(2j * np.pi / n)
    centre = centre[np.abs(centre - tip) > 0.15]
    h = 1e-3
    offsets = {"0": 0, "u+": h, "u-": -h, "v+": 1j * h, "v-": -1j * h,
               "uv++": h + 1j * h, "uv+-": h - 1j * h, "uv-+": -h + 1j * h, "uv--": -h - 1j * h,
               "u++": 2 * h, "u--": -2 * h, "v++": 2j * h, "v--": -2j * h}
    X = {k: surface_points(family, omega0, centre + d) for k, d in offsets.items()}
    # First derivatives to fourth order (error ~h⁴), second derivatives to second order.
    Xu = (-X["u++"] + 8 * X["u+"] - 8 * X["u-"] + X["u--"]) / (12 * h)
    Xv = (-X["v++"] + 8 * X["v+"] - 8 * X["v-"] + X["v--"]) / (12 * h)
    Xuu = (X["u+"] - 2 * X["0"] + X["u-"]) / h ** 2
    Xvv = (X["v+"] - 2 * X["0"] + X["v-"]) / h ** 2
    Xuv = (X["uv++"] - X["uv+-"] - X["uv-+"] + X["uv--"]) / (4 * h ** 2)
    N = np.cross(Xu, Xv, axis=0)
    N /= np.linalg.norm(N, axis=0)
    E, F, G = (Xu * Xu).sum(0), (Xu * Xv).sum(0), (Xv * Xv).sum(0)
    e, f, g = (Xuu * N).sum(0), (Xuv * N).sum(0), (Xvv * N).sum(0)
    H = (e * G - 2 * f * F + g * E) / (2 * (E * G - F ** 2))
    K = (e * g - f ** 2) / (E * G - F ** 2)
    # Lengths are in units of a, so H is H·a. The difference error is O(h²) relative to the
    # principal curvatures (|K|^(1/2) ~ 1-10): require |H| < 1e-4 |K|^(1/2), with K clearly
    # non-zero so that the test is not satisfied by a flat piece.
    assert np.all(np.abs(K) > 1e-2)
    assert np.all(np.abs(H) < 1e-4 * np.sqrt(np.abs(K)))
    # Conformal: E = G, F = 0 to the accuracy of the fourth-order differences (~1e-10).
    np.testing.assert_allclose(E, G, rtol=1e-8)
    assert np.all(np.abs(F) < 1e-8 * E)
    # The normal is the inverse stereographic image of ω (docs/DESIGN.md §1), N(0) = −e_z.
    u, v = centre.real, centre.imag
    N_formula = np.array([2 * u, 2 * v, u * u + v * v - 1]) / (1 + u * u + v * v)
    np.testing.assert_allclose(N, N_formula, atol=1e-8)


@pytest.mark.parametrize("family, n", [("ss", 4), ("ht", 6)])
def test_points_on_the_ray_below_the_tip_and_the_slit(family, n):
    # On arg ω = 2π/n below the tip both sheets agree, but the closed form has its cut there:
    # the value must equal the limits from either side (a limit that is easy to get wrong).
    from phasefit import OutOfRangeError

    omega0, ray = 0.5, 2 * np.pi / n
    on = surface_points(family, omega0, np.array([0.15 * np.exp(1j * ray)]))
    below = surface_points(family, omega0, np.array([0.15 * np.exp(1j * (ray - 1e-9))]))
    above = surface_points(family, omega0, np.array([0.15 * np.exp(1j * (ray + 1e-9))]))
    np.testing.assert_allclose(on, below, atol=1e-8)
    np.testing.assert_allclose(on, above, atol=1e-8)
    with pytest.raises(OutOfRangeError, match="slit"):
        surface_points(family, omega0, np.array([0.7 * np.exp(1j * ray)]))
