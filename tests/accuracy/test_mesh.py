"""Meshes of the exact surfaces: independent checks of area, volume and topology.

References: σ and φ from phasefit.compute_member (boundary quadrature, ~1e-14); the mesh is
built from the exact parametrization, so its errors are the O(h²) errors of flat triangles,
which must fall as the resolution rises.
"""

import numpy as np
import pytest

from phasefit import compute_member
from phasefit.mesh.meshing import (DEFAULT_EDGE_LENGTH, cell_mesh, euler_characteristic, piece_mesh,
                           piece_phi, piece_sigma)

MEMBERS = [("ss", 0.01), ("ss", 0.5), ("ss", 0.99), ("ht", 0.01), ("ht", 0.5), ("ht", 0.99)]


@pytest.mark.parametrize("family, omega0", MEMBERS)
def test_mesh_area_and_volume_at_default_resolution(family, omega0):
    # Target: σ (from the mesh area) and φ (from the mesh-enclosed volume) within 1e-4.
    m = compute_member(family, omega0)
    mesh = piece_mesh(family, omega0)
    assert abs(piece_sigma(mesh) / m.sigma - 1) < 1e-4
    assert abs(piece_phi(mesh) / m.phi - 1) < 1e-4


@pytest.mark.parametrize("family, omega0", [("ss", 0.5), ("ht", 0.9)])
def test_mesh_errors_shrink_with_resolution(family, omega0):
    # Halving the edge length cuts the area error by about 4 (second order); required: by 2.
    m = compute_member(family, omega0)
    err = [abs(piece_sigma(piece_mesh(family, omega0, h)) / m.sigma - 1) for h in (0.04, 0.02, 0.01)]
    assert err[0] > 2 * err[1] > 4 * err[2]


@pytest.mark.parametrize("family", ["ss", "ht"])
@pytest.mark.parametrize("omega0", [1e-4, 0.3, 0.9999])
def test_unit_cell_is_a_closed_genus_4_surface(family, omega0):
    # χ = 2 − 2g = −6 for the periodic translational unit cell; every edge of the periodic
    # surface is shared by exactly two triangles. Topology does not depend on resolution,
    # so a coarse mesh is used.
    cell = cell_mesh(piece_mesh(family, omega0, 0.05))
    assert euler_characteristic(cell) == -6
    assert euler_characteristic(cell_mesh(piece_mesh(family, omega0, 0.05), (2, 1, 1))) == -12


@pytest.mark.parametrize("family, n", [("ss", 4), ("ht", 6)])
@pytest.mark.parametrize("omega0", [0.01, 0.5, 0.99])
def test_piece_boundary_vertices_lie_on_their_mirrors(family, n, omega0):
    # Positions are integrated, not projected: the distance from the mirror measures the
    # quadrature error (measured ~1e-14 a). Tolerance 1e-12 a.
    mesh = piece_mesh(family, omega0, 0.02)
    v, arc, c = mesh.vertices, mesh.boundary_arc, mesh.c
    x, y, z = v.T
    planes = [y, z, x + 0.5 if n == 4 else y - np.sqrt(3) * x - 0.5, z - c / 2,
              x + y if n == 4 else x]
    for i, distance in enumerate(planes):
        assert np.max(np.abs(distance[arc == i])) < 1e-12, i
    assert abs(c / compute_member(family, omega0).c_over_a - 1) < 1e-13


@pytest.mark.parametrize("family", ["ss", "ht"])
def test_face_normals_point_into_the_second_labyrinth(family):
    # At A the unit normal is −e_z (docs/DESIGN.md §1): the faces around A must face down.
    mesh = piece_mesh(family, 0.5, 0.02)
    at_a = np.any(mesh.faces == 0, axis=1)
    assert np.all(mesh.face_normals[at_a][:, 2] < -0.9)
    # The cell keeps a consistent orientation: no edge is traversed twice in one direction.
    cell = cell_mesh(mesh)
    f = cell.faces
    directed = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    assert len(np.unique(directed, axis=0)) == len(directed)


def test_default_resolution_is_documented_value():
    assert DEFAULT_EDGE_LENGTH == 0.004
