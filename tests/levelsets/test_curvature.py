"""Mean curvature of level surfaces: eqs. 3.4-3.5 against closed forms, against the divergence
form ½ ∇·(∇f/|∇f|) by finite differences, and against the cotangent-Laplacian estimate on
the marching-cubes mesh (an independent, derivative-free route).
"""

import numpy as np
import pytest

from phasefit.levelsets import (
    cotangent_mean_curvature,
    curvature_distribution,
    get_group,
    mean_curvature,
    patch_average,
    periodic_mesh,
    sample_cell,
    three_term_series,
    to_labyrinth_convention,
)

RNG = np.random.default_rng(34)


def _quadric(diag, shift=0.0):
    """f = Σ d_i x_i² − shift with its exact derivatives."""
    d = np.asarray(diag, float)

    def derivatives(r):
        return (r ** 2) @ d - shift, 2 * r * d, np.broadcast_to(2 * np.diag(d), r.shape + (3,))
    return derivatives


def test_sphere_cylinder_plane_closed_forms():
    R = 0.37
    u = RNG.normal(size=(20, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    np.testing.assert_allclose(mean_curvature(_quadric([1, 1, 1], R ** 2), R * u), 1 / R,
                               rtol=1e-12)
    phi = RNG.uniform(0, 2 * np.pi, 20)
    pts = np.stack([R * np.cos(phi), R * np.sin(phi), RNG.uniform(-1, 1, 20)], -1)
    np.testing.assert_allclose(mean_curvature(_quadric([1, 1, 0], R ** 2), pts), 1 / (2 * R),
                               rtol=1e-12)
    n = np.array([0.3, -0.5, 0.8])

    def plane(r):
        return r @ n - 0.1, np.broadcast_to(n, r.shape), np.zeros(r.shape + (3,))
    np.testing.assert_allclose(mean_curvature(plane, RNG.normal(size=(5, 3))), 0.0, atol=1e-15)
    # the sign: the minus side of f = R² − |r|² is outside, so H flips
    np.testing.assert_allclose(mean_curvature(lambda r: tuple(-x for x in _quadric(
        [1, 1, 1], R ** 2)(r)), R * u), -1 / R, rtol=1e-12)
    assert to_labyrinth_convention(1.0) == -1.0


def test_eq_3_5_equals_the_divergence_form():
    # ½ ∇·(∇f/|∇f|) by central differences of the exact gradient, at random points.
    s = three_term_series("p6mmm", 1.2, 0.1, 0.8)
    r = RNG.uniform(0, 1, size=(30, 3))
    e = 1e-5
    div = 0.0
    for i in range(3):
        d = np.zeros(3)
        d[i] = e
        gp, gm = s.derivatives(r + d)[1], s.derivatives(r - d)[1]
        np_, nm = gp / np.linalg.norm(gp, axis=1)[:, None], gm / np.linalg.norm(gm, axis=1)[:, None]
        div = div + (np_[:, i] - nm[:, i]) / (2 * e)
    np.testing.assert_allclose(mean_curvature(s, r), 0.5 * div, rtol=1e-5, atol=1e-6)


def test_cotangent_estimate_on_a_periodic_sphere():
    R = 0.3
    lat = get_group("p4mmm").lattice(1.0)

    def f(p):
        q = p @ np.linalg.inv(lat)
        return R - np.linalg.norm((q - np.rint(q)) @ lat, axis=-1)
    m = periodic_mesh(sample_cell(f, lat, spacing=0.02))
    h, area = cotangent_mean_curvature(m)
    # plus side inside: the surface is curved around the plus side, so H = −1/R here.
    # Area-weighted mean over the whole sphere (a boundary-free integral: converges): 1 %.
    assert np.average(h, weights=area) == pytest.approx(-1 / R, rel=0.01)


def test_cotangent_estimate_converges_to_eq_3_4():
    # Vertex-by-vertex the cotangent estimate on a marching-cubes mesh does not converge
    # (irregular triangles); averages over balls of radius 0.1 a do. Measured RMS difference
    # over 100 balls: 0.094, 0.043, 0.034, 0.020 (1/a) at h = 0.03, 0.02, 0.015, 0.01 a, with
    # the spread of H itself 1.6/a. Bounds: 0.06 at h = 0.015 and a fall by >1.5 from 0.03.
    s = three_term_series("p6mmm", 1.5, 0.3, 0.8)
    rms = []
    for h in (0.03, 0.015):
        m = periodic_mesh(sample_cell(s, s.lattice(), spacing=h))
        hc, area = cotangent_mean_curvature(m)
        ha = mean_curvature(s, m.vertices)
        centres = m.vertices[np.random.default_rng(0).choice(len(m.vertices), 60, replace=False)]
        pc, pa = patch_average(m, [hc, ha], area, centres, 0.1)
        rms.append(np.sqrt(np.mean((pc - pa) ** 2)))
    assert rms[1] < 0.06
    assert rms[0] / rms[1] > 1.5


def test_distribution_of_h():
    s = three_term_series("p6mmm", 1.5, 0.3, 0.8)
    m = periodic_mesh(sample_cell(s, s.lattice(), spacing=0.03))
    d = curvature_distribution(s, m)
    counts, edges = d.histogram(30)
    assert counts.sum() == pytest.approx(1.0)
    assert edges[0] <= d.mean <= edges[-1] and d.std > 0
    # a three-term surface is far from constant H: its spread is of order one
    assert d.spread > 0.5
