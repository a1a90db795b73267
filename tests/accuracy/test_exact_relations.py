"""Exact relations of docs/DESIGN.md §6 and the geometric closure of the boundary.

These are identities of the exact surfaces, so the tolerance is set by the quadrature's
measured accuracy (~1e-14 relative): 1e-12 leaves room for rounding across the range.
"""

import numpy as np
import pytest

from phasefit import compute_member, landmarks
from phasefit.minimal.geometry import MemberBoundary, _prism

OMEGAS = [1e-4, 0.01, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99, 0.9999]


@pytest.mark.parametrize("family", ["ss", "ht"])
@pytest.mark.parametrize("omega0", OMEGAS)
def test_z_a_is_one_third(family, omega0):
    # §6.1: the three sheets sum to zero, so z_B + z_C + z_D = 3 z_A.
    assert abs(compute_member(family, omega0).z_a - 1 / 3) < 1e-12


@pytest.mark.parametrize("omega0", OMEGAS)
def test_vertex_identities(omega0):
    # §6.2: n = 4: X_B = Y_C + Y_D; n = 6: X_B = 2 (Y_C + Y_D) − 1.
    ss, ht = compute_member("ss", omega0), compute_member("ht", omega0)
    assert abs(ss.x_b - (ss.y_c + ss.y_d)) < 1e-12
    assert abs(ht.x_b - (2 * (ht.y_c + ht.y_d) - 1)) < 1e-12


@pytest.mark.parametrize("family", ["ss", "ht"])
def test_sigma_is_stationary_where_c_over_a_is(family):
    # §6.4: the σ minimum coincides with the c/a maximum. Both are located to ~1e-10 by
    # root finding on a 4th-order finite difference of the exact functions.
    lm = landmarks(family)
    assert abs(lm.sigma_min.omega0 - lm.c_over_a_max.omega0) < 1e-8


@pytest.mark.parametrize("family", ["ss", "ht"])
@pytest.mark.parametrize("omega0", OMEGAS)
def test_volume_two_routes(family, omega0):
    # §6.5: V1 + V2 (eq. 2.12) against the divergence theorem with X/3. They share the
    # boundary nodes, the running integrals G and the top-face area (the fully independent
    # route is test_quadrature.py::test_phi_equals_the_2d_volume_route); what differs is the
    # surface integral (z N_z vs X·N) and the CD-face area.
    m = compute_member(family, omega0)
    assert abs(m.phi - m.phi_divergence) < 1e-12


@pytest.mark.parametrize("n", [4, 6])
@pytest.mark.parametrize("omega0", [0.01, 0.5, 0.99])
def test_boundary_closes_and_arcs_lie_in_their_mirrors(n, omega0):
    b = MemberBoundary(n, omega0, 20)
    a, c = b.a, b.c
    # The loop integral of Φ vanishes (Φ is analytic in the region): the surface and its
    # conjugate both close.
    assert np.max(np.abs(b.loop_total)) < 1e-13 * a
    P, Q, _ = _prism(n, a)
    x, y, z = b.X
    tol = 1e-12 * a
    planes = {
        "AB": y,
        "BC": z,
        "CD": x + a / 2 if n == 4 else y - np.sqrt(3) * x - a / 2,
        "DE": z - c / 2,
        "EA": x + y if n == 4 else x,
    }
    for name, distance in planes.items():
        sel = b.arc_mask(name)
        assert np.max(np.abs(distance[sel])) < tol, name
    # Each vertex on its prism edge, inside the edge.
    A, B, C, D, E = (b.vertex[k] for k in "ABCDE")
    assert np.allclose(A[:2], 0, atol=tol) and 0 < A[2] < c / 2
    assert abs(B[1]) < tol and abs(B[2]) < tol and P[0] < B[0] < 0
    for V, height in ((C, 0.0), (D, c / 2)):
        t = np.dot(V[:2] - P, Q - P) / np.dot(Q - P, Q - P)
        assert np.linalg.norm(P + t * (Q - P) - V[:2]) < tol and 0 < t < 1
        assert abs(V[2] - height) < tol
    t = np.dot(E[:2], Q) / np.dot(Q, Q)
    assert np.linalg.norm(t * Q - E[:2]) < tol and 0 < t < 1 and abs(E[2] - c / 2) < tol
