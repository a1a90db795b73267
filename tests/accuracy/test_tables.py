"""The shipped tables: provenance, splines at and between the nodes, range errors."""

import numpy as np
import pytest

from phasefit import OutOfRangeError, QUANTITIES, compute_member, get_family, load_table
from phasefit.minimal.tables import INTERPOLATION_TARGET, build_table, read_table, write_table


@pytest.mark.parametrize("family", ["ss", "ht"])
def test_provenance_and_range(family):
    t = load_table(family)
    p = t.provenance
    fam = get_family(family)
    for key in ("grid", "method", "quadrature_order", "max_relative_error_estimate",
                "phasefit_version", "created"):
        assert key in p
    assert p["max_relative_error_estimate"] < 1e-12
    assert (t.omega0[0], t.omega0[-1]) == (fam.omega0_min, fam.omega0_max)
    assert len(t.omega0) >= 400


@pytest.mark.parametrize("family", ["ss", "ht"])
def test_table_rows_are_exact_members(family):
    # Regression against the exact computation: a stale table (e.g. after a change to the
    # geometry) fails here. Tolerance: the table's own quadrature error (~1e-13).
    t = load_table(family)
    for i in (0, 137, 300, 451, len(t.omega0) - 1):
        m = compute_member(family, t.omega0[i])
        for name in QUANTITIES:
            assert abs(t.columns[name][i] / getattr(m, name) - 1) < 1e-12, (name, i)


@pytest.mark.parametrize("family", ["ss", "ht"])
def test_spline_between_nodes_meets_target(family):
    # Midpoints (in logit ω0) of every 7th interval inside [0.01, 0.99], against the exact
    # computation. Target 1e-8 (docs/surfaces.md); measured ~2e-13.
    t = load_table(family)
    u = np.log(t.omega0 / (1 - t.omega0))
    mid = 1 / (1 + np.exp(-0.5 * (u[1:] + u[:-1])))
    mid = mid[(mid >= 0.01) & (mid <= 0.99)][::7]
    for name in QUANTITIES:
        exact = np.array([getattr(compute_member(family, w), name) for w in mid])
        err = np.max(np.abs(t.spline(name)(mid) / exact - 1))
        assert err < INTERPOLATION_TARGET, name


def test_spline_derivative_matches_exact_slope():
    # dφ/dω0 from the spline against a central difference of the exact φ (step 1e-4,
    # truncation ~1e-8 relative).
    t = load_table("ss")
    w, h = 0.6, 1e-4
    fd = (compute_member("ss", w + h).phi - compute_member("ss", w - h).phi) / (2 * h)
    assert abs(t.spline("phi")(w, derivative=1) / fd - 1) < 1e-7


@pytest.mark.parametrize("bad", [0.0, 5e-5, 0.99995, 1.0, np.nan])
def test_no_extrapolation(bad):
    with pytest.raises(OutOfRangeError, match="outside the ss table range"):
        load_table("ss").spline("sigma")(np.array([0.5, bad]))


def test_write_read_round_trip(tmp_path):
    t = build_table("ht", nodes=12, omega0_range=(0.2, 0.8))
    write_table(t, tmp_path / "ht.csv")
    back = read_table(tmp_path / "ht.csv")
    assert back.provenance == t.provenance
    for name in ("omega0",) + QUANTITIES:
        np.testing.assert_array_equal(back.columns[name], t.columns[name])


@pytest.mark.parametrize("family", ["ss", "ht"])
def test_columns_spline_equals_the_column_splines(family):
    # The sampler's vector-valued spline is the same interpolation as the per-column splines
    # (same nodes and knots): equal to rounding (1e-13 relative), NaN outside the range, where
    # the column splines raise.
    table = load_table(family)
    both = table.columns_spline("c_over_a", "phi")
    w = np.concatenate([np.random.default_rng(3).uniform(1e-4, 0.9999, 2000), [1e-4, 0.9999]])
    ratio, phi = both(w)
    assert ratio == pytest.approx(table.spline("c_over_a")(w), rel=1e-13)
    assert phi == pytest.approx(table.spline("phi")(w), rel=1e-13)
    assert both(0.5).shape == (2,)
    assert np.isnan(both(np.array([5e-5, 1.0, np.nan]))).all()
