"""The independent discrete CMC reference (phasefit.cmc, the exact-mesh solver).

References: a sphere (closed form H = 1/R, the labyrinth sign convention), the exact minimal
member (phasefit.minimal, H = 0), the identity dA/dV_T = 2H (calculus of the constrained
problem), finite differences of the exact derivatives, and mesh refinement (O(h²)).
"""

import numpy as np
import pytest

from phasefit.cmc import discrete_branch, discrete_cmc
from phasefit.cmc.mesh_newton import newton
from phasefit.cmc.mesh_problem import MeshProblem, PieceProblem, curvature_spread, vertex_normals
from phasefit.minimal import compute_member

from . import REFERENCE_CSV, reference_rows

HT = ("ht", 0.526452772191)          # right branch, c/a = 0.80
SS = ("ss", 0.771393713348)          # right branch, c/a = 0.70


def _icosphere(level):
    """Unit icosphere, faces oriented with the right-hand normal pointing inward."""
    t = (1 + 5 ** 0.5) / 2
    v = [[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t], [0, -1, -t],
         [0, 1, -t], [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]]
    f = [[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4],
         [11, 10, 2], [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8],
         [3, 8, 9], [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]]
    v = [np.array(p, float) / np.linalg.norm(p) for p in v]
    for _ in range(level):
        cache, new = {}, []

        def mid(i, j):
            key = (min(i, j), max(i, j))
            if key not in cache:
                p = v[i] + v[j]
                v.append(p / np.linalg.norm(p))
                cache[key] = len(v) - 1
            return cache[key]

        for a, b, c in f:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            new += [[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]
        f = new
    return np.array(v), np.array(f)[:, ::-1]          # reversed: normals point inward


def test_sphere_sign_and_value():
    """A closed sphere with T inside, grown to 1.2 times the volume: the solver returns a
    sphere of radius R = 1.2^(1/3) with H = λ/2 = +1/R (a bubble around its content has
    H > 0). Tolerance 1e-3: the icosphere (level 3, edge ~0.08) is O(h²) ~ 1e-3 off a
    sphere in curvature; the relative spread of the vertex radii measures the same."""
    x0, faces = _icosphere(3)
    n = vertex_normals(x0, faces)
    assert np.all(np.einsum("ij,ij->i", n, x0) < 0)    # normals into T (the inside)
    prob = MeshProblem(x0, faces, n)
    assert prob.volume0 == pytest.approx(4 / 3 * np.pi, rel=0.02)
    target = 1.2 * prob.volume0
    u, lam, vt, _, res = newton(prob, np.zeros(prob.nv), 0.0, target, "volume")
    assert prob.volume(u) == pytest.approx(target, rel=1e-13)
    assert res < 1e-12
    radius = np.linalg.norm(prob.positions(u), axis=1)
    r_eq = (3 * target / (4 * np.pi)) ** (1 / 3)
    assert np.std(radius) / r_eq < 1e-3
    assert lam / 2 == pytest.approx(1 / r_eq, rel=1e-3)
    assert lam > 0                                         # the labyrinth sign convention


def test_exact_derivatives_match_finite_differences():
    """Gradient and Hessian of A and V_T on the H'-T piece against central differences
    (step 1e-6 a: truncation ~1e-12 relative to the O(1) entries, rounding ~1e-10)."""
    prob = PieceProblem(*HT, 0.04)
    rng = np.random.default_rng(7)
    u = 1e-3 * rng.normal(size=prob.nv)
    du = rng.normal(size=prob.nv)
    e = 1e-6
    _, _, ga, gv, ha, hv = prob.derivatives(u)
    assert (prob.area(u + e * du) - prob.area(u - e * du)) / (2 * e) == \
        pytest.approx(ga @ du, rel=1e-7)
    assert (prob.volume(u + e * du) - prob.volume(u - e * du)) / (2 * e) == \
        pytest.approx(gv @ du, rel=1e-7)
    plus, minus = prob.derivatives(u + e * du), prob.derivatives(u - e * du)
    np.testing.assert_allclose((plus[2] - minus[2]) / (2 * e), ha @ du,
                               atol=1e-6 * np.abs(ha @ du).max())
    np.testing.assert_allclose((plus[3] - minus[3]) / (2 * e), hv @ du,
                               atol=1e-6 * np.abs(hv @ du).max())


def test_piece_volume_is_piece_phi():
    """The solver's V_T of the unsolved piece is phasefit.mesh.piece_phi's (same formula,
    written independently with the exact derivatives): agreement to rounding."""
    from phasefit.mesh import piece_phi

    prob = PieceProblem(*SS, 0.04)
    assert prob.raw(np.zeros(prob.nv))[0] == pytest.approx(piece_phi(prob.mesh), abs=1e-14)


def test_minimal_limit_converges_to_the_exact_member():
    """At φ of the exact member the discrete solution is the discrete minimal surface: its
    H·a and the mesh's raw φ, σ tend to 0 and the exact values under refinement (O(h²); at
    h = 0.01 a measured |H·a| = 3e-4 and raw errors 7e-7 (φ), 3e-4 (σ), so the bounds below
    have a factor ~3 of room), and each is smaller on the finer mesh."""
    exact = compute_member(*HT)
    coarse = discrete_cmc(*HT, edge_length=0.02, refine=False)
    fine = discrete_cmc(*HT, edge_length=0.01, refine=False)
    assert fine.phi == pytest.approx(exact.phi, abs=1e-15)     # fixed by construction
    assert abs(fine.h_times_a) < 1e-3
    assert abs(fine.phi_mesh - exact.phi) < 3e-6
    assert abs(fine.sigma_mesh - exact.sigma) / exact.sigma < 3e-4
    assert abs(fine.h_times_a) < abs(coarse.h_times_a)
    assert abs(fine.phi_mesh - exact.phi) < abs(coarse.phi_mesh - exact.phi)
    assert abs(fine.sigma_mesh - exact.sigma) < abs(coarse.sigma_mesh - exact.sigma)
    assert fine.residual < 1e-11


def test_area_derivative_is_twice_h_along_the_branch():
    """dA/dV_T = 2H, i.e. ΔA = ∫ λ dV_T along the branch (an identity of the constrained
    problem, independent of how λ is computed): over each pair of equal steps, V_T(s) and
    λ(s) interpolated by quadratics through the three points and ∫ λ V_T' ds by 3-point
    Gauss, against the change of the mesh area. Through the maximum of φ (a fold in V, where
    the secant ΔA/ΔV_T is ill-conditioned). The quadrature error is O(Δs⁴): measured <= 4e-5
    of ∫|λ V_T'| ds at Δs = 0.02 (median 4e-9), so 2e-4."""
    branch = discrete_branch(*HT, edge_length=0.04, s_limit=0.5)
    pts = [p for p in branch.points if p.s >= 0]
    assert any(e.kind == "phi_max" and e.s < 0.5 for e in branch.extrema)
    errors = branch.identity_errors(pts)
    worst, checked = max(errors), len(errors)
    assert checked >= 15
    assert worst < 2e-4


def test_branch_folds_of_ht_at_c_over_a_080():
    """The H'-T right-branch member at c/a = 0.80: a maximum of φ at H·a < 0 followed by a
    minimum of H·a (−0.061 and −0.151 from an independent minimiser). On
    the coarse mesh (h = 0.04 a) these sit at −0.0715 and −0.1608 (the benchmark's
    refinement moves them to −0.0611 and −0.1508 at h = 0.005 a), so ±0.015 around the
    reference values; the order and kinds of the folds are exact statements."""
    branch = discrete_branch(*HT, edge_length=0.04, s_limit=1.1, sides=("positive",))
    kinds = [e.kind for e in branch.extrema if e.s > 0]
    assert kinds[:2] == ["phi_max", "h_min"]
    phi_max, h_min = [e for e in branch.extrema if e.s > 0][:2]
    assert phi_max.h_times_a == pytest.approx(-0.061, abs=0.015)
    assert h_min.h_times_a == pytest.approx(-0.151, abs=0.015)
    assert h_min.h_times_a == pytest.approx(branch.h_times_a.min(), abs=1e-4)
    assert phi_max.phi == pytest.approx(branch.phi.max(), abs=1e-5)



def test_rebasing_continues_the_ss_branch_to_its_fold_in_h():
    """S'-S'' right branch at c/a = 0.70 (h = 0.04 a): on the fixed normal lines of the exact
    mesh the triangles near B collapse at H·a ≈ −0.345 (the lines converge; the surface's
    Gaussian curvature stays bounded, curvature radius ~0.06 a). With tangential
    redistribution the branch goes on past a maximum of φ to a minimum of H·a — the
    "H·a ends at −0.444" of an independent minimiser. At this coarse mesh the minimum sits at
    −0.474 (−0.465 at 0.02 a, −0.454 at 0.01 a in the benchmark), hence ±0.04; each rebase
    must change H·a by less than 0.02 (measured <= 0.010 at 0.04 a, <= 0.0013 at 0.01 a)."""
    fixed = discrete_branch(*SS, edge_length=0.04, s_limit=2.45, rebase=False,
                            sides=("positive",))
    assert fixed.h_times_a.min() > -0.36
    assert "step below" in fixed.end_reasons["positive"]
    moving = discrete_branch(*SS, edge_length=0.04, s_limit=2.45, sides=("positive",))
    kinds = [e.kind for e in moving.extrema if e.s > 0]
    assert kinds == ["phi_max", "h_min"]
    h_min = [e for e in moving.extrema if e.kind == "h_min"][0]
    assert h_min.h_times_a == pytest.approx(-0.444, abs=0.04)
    assert moving.rebases and max(abs(j) for _, _, j in moving.rebases) < 0.02


def test_curvature_of_the_solved_mesh_is_constant():
    """Independent of λ: the cotangent-Laplacian H at the interior vertices of a solved
    companion (H·a = −0.05, h = 0.02 a) equals the imposed H·a. Median to 2e-4 and the
    5-95 % range within ±3e-3 (the pointwise cotangent estimate has O(h)-irregular-mesh
    noise; measured median error 6e-6, range ±6e-4 at h = 0.01 a)."""
    result = discrete_cmc(*HT, h_times_a=-0.05, edge_length=0.02, refine=False)
    lo, median, hi = result.curvature_spread
    assert median == pytest.approx(-0.05, abs=2e-4)
    assert -0.053 < lo <= median <= hi < -0.047


def test_refinement_estimates_and_differences():
    """At fixed H·a = 0.05 the φ, σ by differences from h = 0.02 and 0.01 a: the reported
    Richardson error is |x(h) − x(2h)|/3, the extrapolation x(h) + (x(h) − x(2h))/3, and
    the finer value lies within 1e-4 (φ) and 1e-5 relative (σ) of the extrapolation by
    reference_points from h = 0.02, 0.01, 0.005 a (0.5238467, 2.5765231; between its
    neighbours at H·a = 0.04, 0.06 from h = 0.01..0.0025 a in tests/data/cmc_reference.csv),
    a bound from the measured O(h²) errors at h = 0.01 a (7e-6 and 4e-7 relative)."""
    r = discrete_cmc(*HT, h_times_a=0.05, edge_length=0.01)
    coarse = discrete_cmc(*HT, h_times_a=0.05, edge_length=0.02, refine=False)
    assert r.phi_error == pytest.approx(abs(r.phi - coarse.phi) / 3, rel=1e-9)
    assert r.phi_extrapolated == pytest.approx(r.phi + (r.phi - coarse.phi) / 3, rel=1e-12)
    assert r.h_error == 0.0 and r.h_extrapolated == 0.05
    assert r.phi == pytest.approx(0.5238467, abs=1e-4)
    assert r.sigma == pytest.approx(2.5765231, rel=1e-5)


def test_both_targets_is_an_error():
    from phasefit.errors import PhasefitError

    with pytest.raises(PhasefitError, match="not both"):
        discrete_cmc(*HT, h_times_a=0.1, volume_fraction=0.5)


def test_bad_edge_lengths_are_errors():
    from phasefit.errors import PhasefitError
    from phasefit.cmc import reference_points

    with pytest.raises(PhasefitError, match="edge_length"):
        discrete_cmc(*HT, edge_length=0.0005)
    with pytest.raises(PhasefitError, match="coarse to fine"):
        reference_points(*HT, [0.0], edge_lengths=(0.01, 0.02))


def test_target_beyond_the_fold_is_an_error():
    """φ above the branch's maximum (φ0 + 0.002 on the coarse mesh) has no companion on
    the branch: a clear error, not a wrong number."""
    from phasefit.errors import PhasefitError

    with pytest.raises(PhasefitError, match="fold"):
        discrete_cmc(*HT, volume_fraction=compute_member(*HT).phi + 0.01, edge_length=0.04,
                     refine=False)


def test_curvature_spread_sign_on_sphere():
    """The cotangent estimate alone, on a unit sphere with normals into T: +1 (closed form)
    within the O(h²) ~ 1e-2 of a level-3 icosphere."""
    x0, faces = _icosphere(3)
    prob = MeshProblem(x0, faces, vertex_normals(x0, faces))
    prob.interior = np.ones(prob.nv, bool)
    lo, median, hi = curvature_spread(prob, np.zeros(prob.nv))
    assert median == pytest.approx(1.0, abs=1e-2)


def test_shipped_reference_points_agree_with_coarse_meshes():
    """tests/data/cmc_reference.csv (benchmarks/cmc_reference.py, meshes h = 0.01, 0.005,
    0.0025 a) against a fresh extrapolation from two coarser, independent meshes (0.02,
    0.01 a) at three of its points. Tolerance 1.5e-4 in φ and 2e-5 relative in σ: the
    coarse pair's own extrapolation error, measured 3e-5..8e-5 (φ) and <= 6e-6 (σ) against
    the finer meshes; the file's stated errors are below 2e-5 and 2e-6 relative."""
    from phasefit.cmc import reference_points

    header = [ln for ln in REFERENCE_CSV.read_text().splitlines() if ln.startswith("#")]
    rows = reference_rows()
    assert any("Units" in line for line in header) and any("phasefit" in line for line in header)
    assert {r["family"] for r in rows} == {"ss", "ht"}
    assert all(abs(float(r["h_times_a"])) <= 0.2 for r in rows)
    assert max(float(r["phi_error"]) for r in rows) < 2e-5
    for family, omega0 in (HT, SS):
        mine = {r["h_times_a"]: r for r in rows if r["family"] == family}
        targets = (-0.1, 0.0, 0.1)
        for p in reference_points(family, omega0, targets, edge_lengths=(0.02, 0.01)):
            ref = mine[f"{p.h_times_a:.2f}"]
            assert p.phi == pytest.approx(float(ref["phi"]), abs=1.5e-4)
            assert p.sigma == pytest.approx(float(ref["sigma"]), rel=2e-5)


def test_a_piece_mesh_too_coarse_for_the_mirrors_is_a_clear_error():
    # At 0.2 a the H'-T piece (c/a 0.80) has a boundary vertex on none of its mirror planes
    # (the mesh's boundary is too coarse for the corners): one PhasefitError, not a traceback.
    from phasefit import PhasefitError

    with pytest.raises(PhasefitError, match="too coarse"):
        PieceProblem(*HT, 0.2)
