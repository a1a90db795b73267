"""Distances inside the labyrinths: two methods, symmetry, the shipped tables."""

import numpy as np
import pytest

from phasefit import compute_member
from phasefit.mesh.distances import (DISTANCE_COLUMNS, SurfaceDistance, labyrinth_distances,
                                load_distance_table)


# Both methods and the shipped table's interpolation, on one fresh computation (between the
# table's nodes) of S'-S'' (the same code serves both families); benchmarks/distances.py sweeps
# both across the range, and the slow test below recomputes H'-T's first row.
@pytest.mark.parametrize("family, omega0", [("ss", 0.8)])
def test_fresh_distances_between_the_nodes(family, omega0):
    r = labyrinth_distances(family, omega0)
    # The voxel maximum sits on a grid of voxel centres and is biased low by up to
    # ~√3/2 voxel plus the half-voxel interface correction: agreement within 1.5 voxels,
    # the voxel value not above the refined nearest-point value by more than half a voxel.
    for name in ("first", "second"):
        exact, voxel = getattr(r, f"max_{name}"), getattr(r, f"max_{name}_voxel")
        assert abs(exact - voxel) < 1.5 * r.voxel, name
        assert voxel < exact + 0.5 * r.voxel
        assert getattr(r, f"median_{name}") < getattr(r, f"q90_{name}") < exact
    # The sides: the grid's share of the second labyrinth against the exact φ. Counting grid
    # points (spacing δ = 0.0125 a) quantises the volume near surfaces parallel to a grid
    # plane by up to half a layer, δ/c here ~2 %; measured 0.005 (ss 0.3), 0.003 (ht 0.6) and
    # 0.0013 (ht 0.15).
    assert abs(r.phi_grid - compute_member(family, omega0).phi) < 0.01
    # Interpolation (PCHIP in logit ω0) against the fresh computation between the nodes.
    # Measured ≤ 2e-4 a over every 5th interval of both tables (provenance: "~3e-4 a");
    # tolerance 1e-3 a leaves room for kinks where the farthest point changes place.
    t = load_distance_table(family)
    for name in ("max_first", "max_second"):
        assert abs(float(t(name, omega0)) - getattr(r, name)) < 1e-3, name


@pytest.mark.parametrize("family", ["ss", "ht"])
def test_signed_distance_has_the_surface_symmetry_and_side(family):
    d = SurfaceDistance(family, 0.5, edge_length=0.03)
    rng = np.random.default_rng(5)
    p = rng.uniform(-0.3, 0.3, (50, 3)) * np.array([1, 1, d.c])
    mirror_z = p * np.array([1, 1, -1])                   # z = 0 is a mirror plane
    mirror_y = p * np.array([1, -1, 1])                   # so is y = 0 (AB's mirror)
    base = d(p)
    # Mesh resolution 0.03 a: the images are meshed by reflection, so they agree to rounding
    # only where the nearest triangle is itself reflected; allow the chord error ~1e-4 a.
    np.testing.assert_allclose(d(mirror_z), base, atol=2e-4)
    np.testing.assert_allclose(d(mirror_y), base, atol=2e-4)
    # Just below A on the axis lies the second labyrinth (the normal at A is −e_z).
    z_a = compute_member(family, 0.5).z_a * d.c / 2
    assert d(np.array([[0, 0, z_a - 0.01]]))[0] > 0 > d(np.array([[0, 0, z_a + 0.01]]))[0]


@pytest.mark.parametrize("family", ["ss", "ht"])
def test_shipped_distance_table(family):
    t = load_distance_table(family)
    for key in ("grid", "method", "units", "accuracy", "phasefit_version", "created"):
        assert key in t.provenance
    assert set(DISTANCE_COLUMNS) <= set(t.columns)
    # The two methods agree along the whole table (within 1.5 voxels of 1/64 a).
    for name in ("first", "second"):
        gap = t.columns[f"max_{name}"] - t.columns[f"max_{name}_voxel"]
        assert np.all(np.abs(gap) < 1.5 / 64 * 1.01)
    from phasefit import OutOfRangeError

    with pytest.raises(OutOfRangeError):
        t("max_first", 0.995)


@pytest.mark.slow          # a regression of the table build (~20 s); the fresh test covers the code
def test_shipped_distance_table_reproduces_its_first_row():
    # Regression against a fresh computation of one row with the table's own method, to
    # rounding (1e-9 a). One family: the method is the same code for both, and
    # benchmarks/distances.py compares both tables with fresh values between the nodes.
    t = load_distance_table("ht")
    r = labyrinth_distances("ht", t.omega0_min)
    for name in ("max_first", "max_second"):
        assert abs(t(name, t.omega0_min) - getattr(r, name)) < 1e-9
