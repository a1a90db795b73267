"""The surface quadrature (phasefit.levelsets) and the Fourier level-set CMC solver (phasefit.cmc).

The slow accuracy figures (24-48 terms, whole branches, the independent minimiser) are in
benchmarks/cmc.py; these tests use few terms and closed forms.
"""

import numpy as np
import pytest

from phasefit.cmc import (BranchPoint, CMCState, curvature_jacobian, identity_errors, solve_cmc,
                          starting_series)
from phasefit.levelsets import (FourierSeries, closest_points, cosine_basis, mean_curvature,
                                surface_quadrature, symmetric_grid, topology_label)

from . import reference_rows

SS_OMEGA0 = 0.771393713348      # S'-S'' right branch at c/a = 0.70, as in the reference CSV


@pytest.fixture(scope="module")
def ss_series_36():
    """The 36-term Fourier level function of the S'-S'' member (3-4 s to fit)."""
    return starting_series("ss", SS_OMEGA0, 36)


def _planes(beta, c_over_a=0.8):
    """f = cos(2π Z / c) − β: two planes per cell at Z = ±c arccos(β)/(2π)."""
    t2 = next(t for t in cosine_basis("p6mmm", c_over_a, n_terms=4)
              if np.allclose(t.k[:, :2], 0))
    return FourierSeries("p6mmm", c_over_a, [t2], [1.0], -beta)


@pytest.mark.parametrize("beta", [0.3, -0.55])
def test_quadrature_planes_closed_form(beta):
    # Closed form: area 2 × base area (√3/2 a²), φ_plus = arccos(β)/π. The quadrature is
    # exact for planes (J = 1) up to the grid's sampling of the narrowest Gaussian (width
    # 1.4 spacings: error ~ exp(−(1.4π)²) ≈ 3e-9), hence 1e-8.
    s = _planes(beta)
    q = surface_quadrature(s)
    assert q.area == pytest.approx(np.sqrt(3.0), rel=1e-8)
    assert q.phi_plus == pytest.approx(np.arccos(beta) / np.pi, abs=1e-8)
    # χ comes from a difference of two Gaussian sums divided by π Δε² ≈ 6e-4 a², so the
    # 3e-9 sampling error above becomes ~1e-5 here
    assert q.chi_estimate == pytest.approx(0.0, abs=1e-4)
    assert np.allclose(s(q.points), 0.0, atol=1e-12)


def test_symmetric_grid_counts_every_point_once():
    for group in ("p6mmm", "p4mmm"):
        g = symmetric_grid(group, 0.8, 0.05)
        assert g.counts.sum() == np.prod(g.shape)
        # the point group has 24 resp. 16 operations: no orbit is larger
        assert g.counts.max() == (24 if group == "p6mmm" else 16)


def test_closest_points_are_nearest_on_a_plane():
    # For planes the nearest point is the foot of the perpendicular: d = Z − Z_plane.
    s = _planes(0.0)                      # planes at Z = ±c/4
    x = np.array([[0.1, 0.2, 0.25], [0.3, -0.1, 0.12], [0.0, 0.0, -0.3]])   # in the tube
    y, d, ok, _ = closest_points(s, x)
    assert ok.all()
    plane = np.where(x[:, 2] > 0, 0.2, -0.2)
    assert np.allclose(y[:, 2], plane, atol=1e-12) and np.allclose(y[:, :2], x[:, :2])
    # plus side is cos(λZ) > 0, i.e. |Z| < c/4: the signed distance is plane distance inward
    assert np.allclose(np.abs(d), np.abs(x[:, 2] - plane), atol=1e-12)
    assert np.all(np.sign(d) == np.sign(s(x)))


def test_jacobian_matches_finite_differences():
    # Independent route: change one coefficient by 1e-6, move each point along the old
    # normal onto the new surface, and difference H there (error ~1e-6 relative).
    ser = starting_series("ht", 0.5, n_terms=6, edge_length=0.03)
    q = surface_quadrature(ser, width=0.03)
    y = q.points[::97]
    h, dh, speed = curvature_jacobian(ser, y)
    _, g, _ = ser.derivatives(y)
    n = g / np.linalg.norm(g, axis=1, keepdims=True)
    for j in (0, 1, 4):
        e = 1e-6
        coef = np.concatenate([[ser.constant], ser.coefficients])
        coef[j] += e
        s2 = FourierSeries(ser.group, ser.c_over_a, ser.terms, coef[1:], coef[0])
        t = np.zeros(len(y))
        for _ in range(20):
            f2, g2, _ = s2.derivatives(y + t[:, None] * n)
            t -= f2 / np.sum(g2 * n, axis=1)
        fd = (mean_curvature(s2, y + t[:, None] * n) - h) / e
        assert np.max(np.abs(fd - dh[:, j])) <= 1e-4 * np.max(np.abs(dh[:, j]))
        assert np.max(np.abs(t / e - speed[:, j])) <= 1e-4 * np.max(np.abs(speed[:, j]))


def test_minimal_member_from_twelve_terms():
    # Reference: the exact member's φ and σ (boundary integrals, phasefit.compute_member). The
    # target is 1e-3 at H = 0; twelve terms already give far better (measured 3e-6, 5e-8).
    import phasefit

    ser = starting_series("ht", 0.526452772191, n_terms=12, edge_length=0.02)
    st = solve_cmc(ser, h_times_a=0.0)
    exact = phasefit.compute_member("ht", 0.526452772191)
    assert st.solver_converged
    assert abs(st.phi - exact.phi) < 1e-4
    assert abs(st.sigma - exact.sigma) < 1e-4 * exact.sigma
    # H0 is prescribed, the mean is not constrained: it lies within the spread of H
    assert abs(st.h_times_a) < st.h_std_times_a


def test_companion_agrees_with_the_independent_reference():
    # Reference: tests/data/cmc_reference.csv, the discrete area minimisation at fixed volume
    # on refined exact meshes (phasefit.cmc, the exact-mesh solver; its own error ~1e-6 here).
    # Tolerances: the accuracy target, 5e-4 in φ and 2e-4 relative in σ; twelve terms are enough at
    # H·a = −0.04 (measured 2e-6 and 5e-9, though the spread is 11 %: not converged by the
    # 1 % bound, and reported so). The sign of H is tested with it: φ rises here.
    ref = next(r for r in reference_rows("ht") if float(r["h_times_a"]) == -0.04)
    ser = starting_series("ht", float(ref["omega0"]), n_terms=12, edge_length=0.02)
    st = solve_cmc(ser, h_times_a=-0.04)
    assert st.solver_converged
    assert abs(st.phi - float(ref["phi"])) < 5e-4
    assert abs(st.sigma / float(ref["sigma"]) - 1) < 2e-4
    assert abs(st.h_times_a + 0.04) < st.h_std_times_a
    assert st.h_spread > 0.01 and not st.converged


def test_follow_arc_lands_on_the_independent_branch():
    # One pseudo-arclength step from two fixed-H companions (H·a = +0.10, +0.12; 12 terms)
    # must land on the branch of tests/data/cmc_reference.csv (the discrete minimiser; φ and σ
    # interpolated at the step's H by the cubic through the neighbouring reference points,
    # error ~1e-7), to the accuracy target, 5e-4 in φ and 2e-4 relative in σ, ds = 0.2 further on
    # (the first step is no longer than the two points' spacing, 0.21 here). Measured at
    # H·a = 0.138: 2.8e-5 and 2.7e-6 relative; twelve terms leave a spread of 4.5 %.
    from phasefit.cmc import S_H, S_PHI, follow_arc

    rows = [r for r in reference_rows("ht") if float(r["h_times_a"]) >= 0.0]
    ser = starting_series("ht", 0.526452772191, n_terms=12, edge_length=0.02)
    prev = solve_cmc(ser, h_times_a=0.10)
    last = solve_cmc(prev.series, h_times_a=0.12)
    (point,) = follow_arc(prev, last, -1.0, 1.0, steps=1, ds=0.2)
    new = point.state
    # the arclength condition: the step's projection on the secant prev → last is ds
    secant = np.array([(last.phi - prev.phi) / S_PHI, (last.h_times_a - prev.h_times_a) / S_H])
    moved = np.array([(new.phi - last.phi) / S_PHI, (new.h_times_a - last.h_times_a) / S_H])
    assert moved @ secant / np.linalg.norm(secant) == pytest.approx(0.2, abs=1e-3)
    assert point.label == "B" and new.h_times_a > 0.12
    h = np.array([float(r["h_times_a"]) for r in rows])
    near = np.argsort(np.abs(h - new.h_times_a))[:4]
    for key, tol in (("phi", 5e-4), ("sigma", 2e-4 * new.sigma)):
        ref = np.polyval(np.polyfit(h[near], [float(rows[i][key]) for i in near], 3),
                         new.h_times_a)
        assert abs(getattr(new, key) - ref) < tol


def test_step_control_shortens_steps_through_a_bend():
    from phasefit.cmc.fourier_branch import TURN, next_step

    straight = np.array([1.0, 0.0])
    # a straight stretch lengthens the step by 1.5, never beyond ds
    assert next_step(0.2, straight, straight, ds=0.5) == pytest.approx(0.3)
    assert next_step(0.4, straight, 2.0 * straight, ds=0.5) == pytest.approx(0.5)
    # a secant that turned by 2 TURN halves it; a reversal (a cusp) stops at ds/4
    bent = np.array([np.cos(2 * TURN), np.sin(2 * TURN)])
    assert next_step(0.4, straight, bent, ds=0.5) == pytest.approx(0.2)
    assert next_step(0.5, straight, -straight, ds=0.5) == pytest.approx(0.125)


def test_identity_check_on_a_sphere_like_branch():
    # identity_errors on synthetic points obeying A(V) = 3 V^(2/3)·(4π/3)^(1/3) exactly
    # (spheres): dA/dV = 2/R = 2H, so the check must report ~0 (O(Δs⁴) quadrature).
    series = _planes(0.0)
    pts = []
    vol = abs(np.linalg.det(series.lattice()))
    for i, r in enumerate(np.linspace(0.2, 0.3, 7)):
        v = 4.0 / 3.0 * np.pi * r ** 3
        st = CMCState(series, 1.0 / r, 0.0, 0.0, v / vol, 0.0, 4 * np.pi * r * r, True, 1, 0.0)
        pts.append(BranchPoint(st, 2, "G", 0, 3, arclength=float(i)))
    errors = [e for _, e in identity_errors(pts)]
    assert len(errors) == 6 and max(errors) < 1e-4
    # ...and a wrong sign of H is caught
    for p in pts:
        p.state.h_times_a *= -1
    assert min(e for _, e in identity_errors(pts)) > 1.0


def test_topology_labels():
    assert topology_label("p6mmm", -6, 3, 3) == "B"
    assert topology_label("p6mmm", -4, 2, 3) == "M1"
    assert topology_label("p4mmm", -6, 3, 3) == "B"
    assert topology_label("p6mmm", 7, 3, 3) == "other"


@pytest.mark.parametrize("argv, message", [
    (["cmc", "ht", "--omega0", "0.5"], "give --h-times-a H"),
    (["cmc", "ht", "--omega0", "0.5", "--h-times-a", "0.1", "--scan", "-0.1", "0.1"],
     "give --h-times-a H"),
    (["cmc", "ht", "--omega0", "1.5", "--h-times-a", "0.1"], "must lie in (0, 1)"),
    (["cmc", "ht", "--omega0", "0.5", "--h-times-a", "0.1", "--terms", "500"], "at most 120"),
])
def test_cmc_cli_rejects_bad_requests_with_one_line(argv, message, capsys):
    from phasefit.cli.main import main

    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_cmc_cli_will_not_overwrite(tmp_path, capsys):
    from phasefit.cli.main import main

    # A folder with something in it is refused before any work (an empty one is used, as
    # assess does: there is nothing in it to overwrite).
    out = tmp_path / "done"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    assert main(["cmc", "ht", "--omega0", "0.5", "--h-times-a", "0.1", "--out", str(out)]) == 2
    assert "already exists" in capsys.readouterr().err
    assert [f.name for f in out.iterdir()] == ["notes.txt"]


def test_stretching_the_cell_keeps_the_function_of_fractional_coordinates():
    # The c/a-free path changes c/a at fixed coefficients: the level function must then be the
    # same function of the fractional coordinates (Miller indices kept), so φ is unchanged
    # (closed-form reason: a uniform stretch of Z maps the cell onto the cell).
    from phasefit.cmc import with_coefficients

    ser = starting_series("ht", 0.5, n_terms=6, edge_length=0.03)
    vec = np.concatenate([[ser.constant], ser.coefficients])
    other = with_coefficients(ser, vec, 0.9)
    frac = np.random.default_rng(1).random((50, 3))
    assert np.allclose(ser(frac @ ser.lattice()), other(frac @ other.lattice()), atol=1e-12)
    assert surface_quadrature(other).phi_plus == pytest.approx(
        surface_quadrature(ser).phi_plus, abs=1e-8)


def test_branch_folds_on_a_synthetic_loop():
    # A circle in (φ, H a) traversed by arclength: φ = φ0 + 0.01 sin s, H a = 0.2 (1 − cos s)
    # − 0.1: φ has its maximum at s = π/2 (H a = 0.1), H a its maximum at s = π (φ = φ0).
    # The parabola through three points about each turn locates it to O(Δs³).
    from phasefit.cmc import branch_folds

    series = _planes(0.0)
    pts = []
    for s in np.linspace(0.3, 4.0, 25):
        st = CMCState(series, 0.2 * (1 - np.cos(s)) - 0.1, 0.0, 0.0, 0.5 + 0.01 * np.sin(s),
                      0.0, 1.0, True, 1, 0.0)
        pts.append(BranchPoint(st, -6, "B", 3, 3, arclength=float(s)))
    folds = {(f.quantity, f.kind): f for f in branch_folds(pts)}
    assert set(folds) == {("phi", "maximum"), ("h_times_a", "maximum")}
    assert folds["phi", "maximum"].h_times_a == pytest.approx(0.1, abs=2e-3)
    assert folds["phi", "maximum"].phi == pytest.approx(0.51, abs=1e-5)
    assert folds["h_times_a", "maximum"].h_times_a == pytest.approx(0.3, abs=1e-4)
    assert folds["h_times_a", "maximum"].phi == pytest.approx(0.5, abs=2e-4)


def test_cmc_cli_rejects_a_silly_step(capsys):
    from phasefit.cli.main import main

    assert main(["cmc", "ht", "--omega0", "0.5", "--scan", "-0.1", "0.1", "--ds", "0"]) == 2
    assert "--ds must lie in" in capsys.readouterr().err


def _near_pinch_series():
    """The 12-term B companion of tests/data/ht_b_near_pinch_12.csv (see its header)."""
    from pathlib import Path

    path = Path(__file__).parents[1] / "data" / "ht_b_near_pinch_12.csv"
    header = {}
    rows = []
    for line in path.read_text().splitlines():
        if line.startswith("# c_over_a") or line.startswith("# h_times_a"):
            key, value = line[2:].split("=")
            header[key.strip()] = float(value.split()[0])
        elif line and not line.startswith(("#", "h,")):
            rows.append(line.split(","))
    terms = {t.hkl: t for t in cosine_basis("p6mmm", header["c_over_a"], n_terms=12)}
    hkl = [tuple(int(v) for v in r[:3]) for r in rows]
    coef = [float(r[4]) for r in rows]
    series = FourierSeries("p6mmm", header["c_over_a"], [terms[k] for k in hkl[1:]], coef[1:],
                           coef[0])
    return series, header["h_times_a"]


def test_follow_arc_crosses_the_pinch_onto_the_triangular_mesh():
    # From two B companions whose tube on the 6-fold axis narrows below NECK_LIMIT, the arc
    # must cross the pinch (cross_neck) and go on along the triangular mesh M1: χ = −4, T a
    # layer, H' a labyrinth (the voxel/mesh classification, independent of the solver), T's
    # tube cut, the spread within the 1 % bound, back down in H·a (the way B came up), and
    # along the M1 segment the exact identity dA/dV_T = 2H to the target 1 % (measured
    # ≤ 7e-4; cubic interpolation along the arc, which passes M1's φ maximum near
    # H·a = 0.91).
    from phasefit.cmc import NECK_LIMIT, follow_arc, narrowest_neck, neck_at

    series, h = _near_pinch_series()
    last = solve_cmc(series, h_times_a=h)
    prev = solve_cmc(last.series, h_times_a=h - 0.05)
    neck = narrowest_neck(last.series)
    assert neck.site == "6h" and neck.side == "plus" and neck.width < NECK_LIMIT
    assert neck_at(prev.series, "6h").width > neck.width
    points = follow_arc(prev, last, 0.0, 3.0, steps=4, ds=1.0)
    assert [p.segment for p in points] == [1, 1, 1, 1]
    assert points[0].state.h_times_a == pytest.approx(h, abs=1e-3)
    for p in points:
        assert (p.chi_per_cell, p.side_plus_dim, p.side_minus_dim, p.label) == (-4, 2, 3, "M1")
        assert p.state.converged and p.state.h_spread < 0.01
        assert neck_at(p.state.series, "6h").value < 0          # T's tube is cut
    hs = [p.state.h_times_a for p in points]
    assert hs == sorted(hs, reverse=True) and hs[-1] < h - 0.05
    errors = identity_errors(points)
    assert len(errors) == 3 and max(e for _, e in errors) < 1e-2


def test_identity_check_leaves_out_the_step_across_a_pinch():
    # Two synthetic segments with A = 2 H V + A_k exactly (H constant on each): within a
    # segment the check reports ~0; the jump of A between them is not a step of either branch
    # and must not be checked (it would be an error of order 1).
    series = _planes(0.0)
    pts = []
    for segment, (h, offset) in enumerate([(0.9, 0.0), (0.8, 0.3)]):
        for i in range(4):
            v = 0.1 + 0.01 * i + 0.1 * segment
            st = CMCState(series, h, 0.0, 0.0, v / abs(np.linalg.det(series.lattice())), 0.0,
                          2 * h * v + offset, True, 1, 0.0)
            pts.append(BranchPoint(st, -6, "B", 3, 3, arclength=float(len(pts)),
                                   segment=segment))
    errors = [e for _, e in identity_errors(pts)]
    assert len(errors) == 6 and max(errors) < 1e-9
    joined = [BranchPoint(p.state, -6, "B", 3, 3, p.arclength) for p in pts]
    assert max(e for _, e in identity_errors(joined)) > 0.5


@pytest.mark.parametrize("argv, message", [
    (["cmc", "ht", "--omega0", "0.3", "--scan", "0", "1", "--label", "M1"],
     "--label goes with --h-times-a"),
    (["cmc", "ht", "--omega0", "0.3", "--h-times-a", "0.9", "--label", "M9"],
     "unknown --label 'M9'"),
])
def test_cmc_cli_rejects_a_bad_label(argv, message, capsys):
    from phasefit.cli.main import main

    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_interior_floor_lies_deep_inside_and_leaves_the_fit_alone(ss_series_36):
    # The floor's points must be at least FLOOR_DISTANCE from the surface. interior_floor
    # measures that from the quadrature's nodes; the check here measures it from the exact
    # surface instead (the piece mesh's vertices under the point group and lattice shifts).
    # Tolerance 0.015 a: the nodes lie 0.01 a apart (the nearest one may be up to 0.007 a
    # further than the surface), and the 36-term fit is up to 7.9e-3 a from the exact surface
    # (measured; least distance found 0.053 a). The fit keeps s·f ≥ 0.71 d g (measured), far
    # above the floor's 0.1 d g, so a good level function is left as it is.
    from scipy.spatial import cKDTree

    from phasefit.levelsets import exact_samples, lattice_images, point_group
    from phasefit.cmc.fourier_problem import FLOOR_DISTANCE, interior_floor
    from phasefit.levelsets import fitting_quadrature

    ser = ss_series_36
    frac, sign, tau = interior_floor(ser, fitting_quadrature(ser))
    x = frac @ ser.lattice()
    exact = exact_samples("ss", SS_OMEGA0).vertices
    images = np.concatenate([exact @ m.T for m in point_group(ser.group)])
    tree = cKDTree(lattice_images(images, ser.lattice()))
    assert tree.query(x)[0].min() > FLOOR_DISTANCE - 0.015
    assert np.all(sign * ser(x) >= tau) and np.all(tau > 0)
    # the 4-fold axis site in the mirror plane Z = 0 lies in S'' (the plus side), 0.117 a deep
    site = np.all(np.isclose(frac % 1.0, [0.5, 0.5, 0.0]), axis=1)
    assert site.sum() == 1 and sign[site] == 1.0


@pytest.mark.slow        # ~80-130 s: run with -m slow; benchmarks/cmc.py --compare covers the range
def test_ss_companion_from_36_terms_agrees_with_the_independent_reference(ss_series_36):
    # Reference: tests/data/cmc_reference.csv, the discrete area minimisation at fixed volume
    # (its own error here 6e-6 in φ, 9e-7 in σ). Tolerances: the accuracy target, 5e-4 in φ and 2e-4
    # relative in σ (measured 1.3e-6 and 3e-8). H·a = +0.10 is next to this branch's φ minimum
    # (+0.106), 1.8e-3 below the minimal member's φ, so a solver that stayed at H = 0 fails.
    # 36 terms meet the 1 % spread bound here (measured 0.57 %; 24 terms leave std(H)·a 4.2e-3
    # at H = 0 already, 4 % of this H). The solver's interior floor must hold at the result
    # (one-sided rows: a wall, not a bias).
    from phasefit.cmc.fourier_problem import interior_floor
    from phasefit.levelsets import fitting_quadrature
    from phasefit.minimal import compute_member

    ref = next(r for r in reference_rows("ss") if float(r["h_times_a"]) == 0.10)
    assert float(ref["omega0"]) == SS_OMEGA0
    ser = ss_series_36
    st = solve_cmc(ser, h_times_a=0.10)
    assert st.converged and st.h_spread < 0.01
    assert abs(st.phi - float(ref["phi"])) < 5e-4
    assert abs(st.sigma / float(ref["sigma"]) - 1) < 2e-4
    assert st.phi < compute_member("ss", SS_OMEGA0).phi - 1e-3
    frac, sign, tau = interior_floor(ser, fitting_quadrature(ser))
    assert np.all(sign * st.series(frac @ st.series.lattice()) >= 0.99 * tau)


def test_separable_jacobian_matches_the_waves():
    # Independent route: the wave-by-wave Jacobian (fourier_problem._wave_curvature_jacobian,
    # each wave's own derivatives summed into terms), itself checked against finite
    # differences above. The same sums regrouped: rounding only, hence 1e-11 of each column
    # block's scale (entries up to ~1e3 from the third derivatives).
    from phasefit.cmc.fourier_problem import _wave_curvature_jacobian

    ser = starting_series("ht", 0.5, n_terms=12, edge_length=0.03)
    q = surface_quadrature(ser, width=0.03)
    y = q.points[::7]
    assert len(y) > 1024                                # more than one block
    for fast, slow in zip(curvature_jacobian(ser, y), _wave_curvature_jacobian(ser, y)):
        assert np.max(np.abs(fast - slow)) <= 1e-11 * np.max(np.abs(slow))


def test_a_solve_is_bit_identical_under_other_thread_settings_and_a_slow_clock(monkeypatch):
    # The same solve twice: once plainly, once with BLAS asked for two threads around it and
    # every clock of the time module running 1000 s per call. Nothing may change in the last
    # bit: the solver counts iterations, never seconds, and runs BLAS on one thread (with two,
    # long sums change in their last digits, measured on the 24-term H'-T quadrature, and
    # the step acceptances can follow). A solve this small may not show the difference
    # itself, so the thread count seen inside the solve is checked too.
    import time

    import phasefit.cmc.fourier_solve as fs
    from threadpoolctl import threadpool_info, threadpool_limits

    seen = []
    measure = fs.measure_surface

    def counting(*args, **kwargs):
        seen.extend(lib["num_threads"] for lib in threadpool_info() if lib["user_api"] == "blas")
        return measure(*args, **kwargs)

    monkeypatch.setattr(fs, "measure_surface", counting)
    ser = starting_series("ht", 0.5, n_terms=6, edge_length=0.03)
    opts = dict(h_times_a=-0.04, width=0.03, solve_width=0.03, max_iterations=3)
    plain = solve_cmc(ser, **opts)
    ticks = iter(range(0, 10 ** 9, 1000))
    for name in ("time", "monotonic", "perf_counter", "process_time"):
        monkeypatch.setattr(time, name, lambda: float(next(ticks)))
    with threadpool_limits(limits=2, user_api="blas"):
        other = solve_cmc(ser, **opts)
    assert seen and set(seen) == {1}
    assert plain.iterations == other.iterations
    assert np.array_equal(plain.series.coefficients, other.series.coefficients)
    assert plain.series.constant == other.series.constant
    for key in ("h_times_a", "h_std_times_a", "phi", "sigma", "area", "quadrature_check"):
        assert getattr(plain, key) == getattr(other, key), key


def test_solve_refuses_a_start_thinner_than_its_width_floor():
    # The near-pinch B companion with f at the neck's site lowered to 3 % of its value: the
    # tube on the 6-fold axis is then 0.013 a thick (quadratic estimate), so no quadrature of
    # width >= 0.0141 a fits it (its tube is 6 widths). With min_width the solve must raise
    # at once instead of narrowing the grid further (what ARC_MIN_WIDTH does for arcs).
    from phasefit.cmc import narrowest_neck
    from phasefit.errors import PhasefitError

    series, h = _near_pinch_series()
    neck = narrowest_neck(series)
    thin = FourierSeries(series.group, series.c_over_a, series.terms, series.coefficients,
                         series.constant - 0.97 * neck.value)
    assert narrowest_neck(thin).width < 6 * 0.0141
    with pytest.raises(PhasefitError, match="too thin for the quadrature"):
        solve_cmc(thin, h_times_a=h, min_width=0.0141)


def test_an_arc_whose_steps_never_converge_ends_after_a_few_tries(monkeypatch):
    # Every arclength solve fails (as for a hopeless start): follow_arc must try each step
    # length twice (predictor, then from the last point), halve it down to ds/8 and stop,
    # saying why; every try with the width floor. The one-line message names what to change.
    import phasefit.cmc.fourier_branch as fb
    from phasefit.cmc import ARC_MIN_WIDTH, END_NO_CONVERGENCE, no_convergence_message
    from phasefit.errors import PhasefitError

    calls = []

    def failing(start, **kwargs):
        calls.append(kwargs)
        raise PhasefitError("did not fit")

    monkeypatch.setattr(fb, "solve_cmc", failing)
    series = _planes(0.0)
    prev = CMCState(series, 0.10, 0.0, 0.0, 0.50, 1.0, 1.0, True, 3, 0.0)
    last = CMCState(series, 0.15, 0.0, 0.0, 0.51, 1.0, 1.0, True, 3, 0.0)
    arc = fb.follow_arc(prev, last, -1.0, 1.0, steps=5, ds=0.5, neck_limit=None)
    assert list(arc) == [] and arc.ends == {1.0: END_NO_CONVERGENCE}
    # first step: the two points' spacing in the scaled plane (|(0.01/0.01, 0.05/0.1)| = 1.1)
    # capped at ds = 0.5; then 0.25, 0.125 and 0.0625 = ds/8; 0.03125 < ds/8 ends it
    assert len(calls) == 8
    assert all(c["min_width"] == ARC_MIN_WIDTH for c in calls)
    arc.append(BranchPoint(last, -6, "B", 3, 3, arclength=1.0))
    message = no_convergence_message(arc, 0.5, 24)
    assert "\n" not in message
    assert message.startswith("the arc did not converge within steps down to ds/8 = 0.0625")
    assert "H·a = +0.1500" in message and "try a smaller --ds" in message


def test_the_refusal_names_the_outermost_point_of_the_direction_that_failed():
    # An arc along both directions (arclength signed by direction) whose negative side ended
    # without converging: the message must name that side's outermost point, not the other's.
    from phasefit.cmc import END_NO_CONVERGENCE, Arc, no_convergence_message

    series = _planes(0.0)
    points = [BranchPoint(CMCState(series, h, 0.0, 0.0, 0.5, 1.0, 1.0, True, 3, 0.0), -6, "B",
                          3, 3, arclength=s) for h, s in ((-0.3, -2.0), (-0.1, -1.0),
                                                          (0.0, 0.0), (0.2, 1.5))]
    arc = Arc(points, {-1.0: END_NO_CONVERGENCE, 1.0: "range"})
    assert "beyond H·a = -0.3000" in no_convergence_message(arc, 1.0, 36)
    assert "(e.g. 0.25), more --terms (now 36)" in no_convergence_message(arc, 1.0, 36)


def test_cmc_cli_says_in_one_line_that_the_arc_did_not_converge(monkeypatch, capsys):
    # The command's side of the refusal: an arc that ended without converging short of the
    # wanted H·a (here given, instead of solved: the branch is replaced) ends the command
    # with one line naming what to change, exit status 2.
    import phasefit.cmc as cmc
    from phasefit.cli.main import main

    series = _planes(0.0)
    points = cmc.Arc([BranchPoint(CMCState(series, h, 0.0, 0.0, 0.5, 1.0, 1.0, True, 3, 0.0),
                                  -6, "B", 3, 3, arclength=s) for h, s in ((0.0, 0.0),
                                                                           (0.02, 0.2))],
                     {1.0: cmc.END_NO_CONVERGENCE})
    monkeypatch.setattr(cmc, "starting_series", lambda *args, **kwargs: series)
    monkeypatch.setattr(cmc, "cmc_branch", lambda *args, **kwargs: points)
    assert main(["cmc", "ht", "--omega0", "0.5", "--h-times-a", "0.3", "--solver",
                 "fourier", "--json"]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "Traceback" not in err
    assert "did not converge within" in err and "beyond H·a = +0.0200" in err
    assert "try a smaller --ds (e.g. 0.125)" in err
