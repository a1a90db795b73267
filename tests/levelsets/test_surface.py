"""Level surfaces in one cell: mesh, area, σ, volume fractions, Euler characteristic, sides.

References: closed forms for planes, cylinders and spheres (area, volume, χ, side
dimensions); exact symmetry for φ = ½; the Euler characteristic by two independent routes
(the welded mesh, 2 χ of each side's cubical complex); the surface area by the coarea formula
(∫ δ(f) |∇f| dV on a fine grid), independent of marching cubes.
"""

import numpy as np
import pytest

from phasefit.levelsets import (
    analyse_surface,
    cosine_basis,
    cubical_euler,
    FourierSeries,
    get_group,
    periodic_mesh,
    sample_cell,
    side_components,
    three_term_series,
)


def _nearest_axis_distance(r, lattice):
    """Distance from r to the nearest vertical lattice line (periodic in x, y)."""
    frac = np.moveaxis(r @ np.linalg.inv(lattice), -1, 0)
    best = np.full(r.shape[:-1], np.inf)
    for i in (-1, 0, 1):
        for j in (-1, 0, 1):
            f = frac.copy()
            f[0] = f[0] - np.rint(f[0]) + i
            f[1] = f[1] - np.rint(f[1]) + j
            p = np.moveaxis(f, 0, -1) @ lattice
            best = np.minimum(best, np.hypot(p[..., 0], p[..., 1]))
    return best


def _nearest_point_distance(r, lattice):
    """Distance from r to the nearest lattice point (rounding, then the 27 neighbours: a
    60-degree cell's rounding alone can miss the nearest point)."""
    frac = r @ np.linalg.inv(lattice)
    frac = frac - np.rint(frac)
    best = np.full(r.shape[:-1], np.inf)
    for shift in np.ndindex(3, 3, 3):
        p = (frac + np.array(shift) - 1) @ lattice
        best = np.minimum(best, np.linalg.norm(p, axis=-1))
    return best


def test_planes_exact():
    # cos λZ = 0: two planes Z = c/4, 3c/4 per cell; flat, so marching cubes is exact.
    c = 0.8
    t2 = next(t for t in cosine_basis("p4mmm", c, n_terms=3) if np.allclose(t.k[:, :2], 0))
    s = FourierSeries("p4mmm", c, [t2], [1.0])
    r = analyse_surface(s, s.lattice(), spacing=0.05)
    assert r.area == pytest.approx(2.0, rel=1e-12)
    assert r.sigma == pytest.approx(2.0 / c ** (2 / 3), rel=1e-12)
    assert r.phi_plus == pytest.approx(0.5, abs=1e-9)
    assert (r.chi_mesh, r.chi_plus, r.chi_minus) == (0, 0, 0)
    assert (r.plus_dim, r.minus_dim) == (2, 2)
    assert (r.plus_components, r.minus_components) == (1, 1)   # one slab each per cell


@pytest.mark.parametrize("group", ["p4mmm", "p6mmm"])
def test_cylinder(group):
    # f = R − ρ: a tube of radius R about the lattice's vertical axes; plus side inside.
    R, c = 0.3, 0.7
    lat = get_group(group).lattice(c)
    r = analyse_surface(lambda p: R - _nearest_axis_distance(p, lat), lat, spacing=0.02)
    volume = abs(np.linalg.det(lat))
    # Marching cubes on a convex curved surface underestimates the area by O(h²): 1 %.
    assert r.area == pytest.approx(2 * np.pi * R * c, rel=0.01)
    assert r.area < 2 * np.pi * R * c
    # φ from the smoothed step, extrapolated in its width: measured error < 1e-5 here.
    assert r.phi_plus == pytest.approx(np.pi * R ** 2 * c / volume, rel=1e-4)
    assert (r.chi_mesh, r.chi_plus, r.chi_minus) == (0, 0, 0)
    assert (r.plus_dim, r.minus_dim) == (1, 3)


def test_sphere():
    R = 0.3
    lat = get_group("p6mmm").lattice(0.9)
    r = analyse_surface(lambda p: R - _nearest_point_distance(p, lat), lat, spacing=0.02)
    assert r.area == pytest.approx(4 * np.pi * R ** 2, rel=0.01)
    assert r.phi_plus == pytest.approx(4 / 3 * np.pi * R ** 3 / abs(np.linalg.det(lat)), rel=1e-3)
    assert (r.chi_mesh, r.chi_plus, r.chi_minus) == (2, 2, 2)
    assert (r.plus_dim, r.minus_dim, r.plus_components) == (0, 3, 1)


def test_two_spheres_per_hexagonal_cell():
    # Type G2 of figure 8: the minus side is two pockets (the two 3-fold points) per cell.
    s = three_term_series("p6mmm", 1.0, -2.3, 0.8)
    r = analyse_surface(s, s.lattice(), spacing=0.03)
    assert (r.minus_components, r.minus_dim, r.plus_dim) == (2, 0, 3)
    assert r.chi_mesh == 4


def test_phi_half_by_symmetry_p4mmm():
    # (X, Y, Z) -> (X + ½, Y + ½, Z + c/2) maps t1 -> −t1 and t2 -> −t2, so the surface at
    # (α, −β) is that at (α, β) with the sides swapped; the even grid maps onto itself.
    for alpha, beta in [(1.0, 0.0), (0.6, 0.35), (2.5, -0.8)]:
        a = analyse_surface(three_term_series("p4mmm", alpha, beta, 0.7),
                            get_group("p4mmm").lattice(0.7), shape=(30, 30, 22))
        b = analyse_surface(three_term_series("p4mmm", alpha, -beta, 0.7),
                            get_group("p4mmm").lattice(0.7), shape=(30, 30, 22))
        assert a.phi_plus == pytest.approx(b.phi_minus, abs=1e-9)   # the 1e-9 nudge
        # on-level samples are nudged by 1e-9 of the range to one side: vertices move ~1e-9 h
        assert a.area == pytest.approx(b.area, rel=1e-7)
        if beta == 0.0:
            assert a.phi_plus == pytest.approx(0.5, abs=1e-9)


def test_schwarz_p_nodal_genus_3():
    # cos X + cos Y + cos Z = 0 (P4/mmm with c = a, α = 1, β = 0): genus 3 per cubic cell.
    s = three_term_series("p4mmm", 1.0, 0.0, 1.0)
    r = analyse_surface(s, s.lattice(), spacing=0.03)
    assert (r.chi_mesh, r.chi_plus, r.chi_minus) == (-4, -4, -4)
    assert (r.plus_dim, r.minus_dim) == (3, 3)


def _coarea_area(series, n=120):
    """A = ∫ δ(f) |∇f| dV (coarea formula) on an n³ grid, independent of the mesh.

    A Gaussian δ of width ε smooths the level: A(ε) = A + k ε² + O(ε⁴), so two widths
    (resolved by the grid: ε/|∇f| spans at least ~1.5 grid steps) are Richardson-extrapolated.
    """
    lat = series.lattice()
    axes = [(np.arange(n) + 0.5) / n] * 3
    frac = np.stack(np.meshgrid(*axes, indexing="ij"), -1)
    f, g, _ = series.derivatives(frac @ lat)
    gn = np.linalg.norm(g, axis=-1)
    est = []
    for rel in (0.02, 0.01):
        eps = rel * np.median(gn)
        delta = np.exp(-0.5 * (f / eps) ** 2) / (np.sqrt(2 * np.pi) * eps)
        est.append(float(np.mean(delta * gn) * abs(np.linalg.det(lat))))
    return (4 * est[1] - est[0]) / 3


@pytest.mark.parametrize("group, alpha, beta", [("p6mmm", 1.5, 0.3), ("p4mmm", 0.7, 0.2)])
def test_area_against_coarea_formula(group, alpha, beta):
    s = three_term_series(group, alpha, beta, 0.8)
    mesh_area = analyse_surface(s, s.lattice(), spacing=0.015).area
    # The mesh's O(h²) error at h = 0.015 a was measured at <= 0.07 % (it falls 4x per halving
    # of h: benchmarks/levelsets.py); the extrapolated coarea value agrees with the h -> 0
    # mesh limit to ~3e-4. Tolerance 2e-3: a few times both.
    assert mesh_area == pytest.approx(_coarea_area(s), rel=2e-3)


def test_cubical_euler_simple_sets():
    m = np.zeros((6, 6, 6), bool)
    assert cubical_euler(m) == 0
    m[2, 2, 2] = True
    assert cubical_euler(m) == 1                      # a point
    m[1:4, 1:4, 1:4] = True
    assert cubical_euler(m) == 1                      # a ball
    m[2, 2, 2] = False
    assert cubical_euler(m) == 2                      # a shell (a cavity) — χ(S²) = 2
    full = np.ones((5, 5, 5), bool)
    assert cubical_euler(full) == 0                   # the 3-torus
    ring = np.zeros((6, 6, 6), bool)
    ring[1:4, 1:4, 2] = True
    ring[2, 2, 2] = False
    assert cubical_euler(ring) == 0                   # a closed loop


def test_side_components_dimensions():
    n = 10
    slab = np.zeros((n, n, n), bool)
    slab[:, :, 3:5] = True
    tube = np.zeros((n, n, n), bool)
    tube[4:6, 4:6, :] = True
    blob = np.zeros((n, n, n), bool)
    blob[0:2, 0:2, 0:2] = True        # touches the faces: a pocket split by the cell boundary
    blob[-1, 0:2, 0:2] = True
    assert [c.dimension for c in side_components(slab)] == [2]
    assert [c.dimension for c in side_components(tube)] == [1]
    assert [(c.dimension, c.size) for c in side_components(blob)] == [(0, 12)]
    assert [c.dimension for c in side_components(np.ones((n, n, n), bool))] == [3]
    diagonal = np.zeros((n, n, n), bool)               # a tube that winds diagonally
    for i in range(n):
        diagonal[i, i, :2] = True
        diagonal[i, (i + 1) % n, :2] = True
    assert [c.dimension for c in side_components(diagonal)] == [1]


def test_mesh_orientation_points_into_plus_side():
    s = three_term_series("p6mmm", 1.5, 0.3, 0.8)
    m = periodic_mesh(sample_cell(s, s.lattice(), spacing=0.03))
    p = m.unwrapped
    n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    _, g, _ = s.derivatives(p.mean(axis=1))
    assert np.mean(np.sum(n * g, axis=1) > 0) > 0.99


def test_no_surface():
    s = three_term_series("p6mmm", 1.0, 5.0, 0.8)     # t1 + t2 <= 4 < 5: all minus
    r = analyse_surface(s, s.lattice(), spacing=0.05)
    assert not r.exists and r.area == 0.0 and r.plus_dim is None and r.minus_dim == 3
