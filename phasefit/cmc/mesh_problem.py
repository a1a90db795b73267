"""The exact-mesh CMC problem: area and labyrinth volume of the piece mesh, exactly differentiated.

Definition
----------
The constant-mean-curvature (CMC) companions of a member of S'-S'' (P4/mmm) or H'-T (P6/mmm)
at the same cell (fixed a and c, so fixed c/a) are the critical points of the area A at fixed
volume V_T of the second-listed labyrinth (S'' resp. T). With the Lagrange multiplier λ of
∇A = λ ∇V_T, the mean curvature is H = λ/2 (dA/dV_T = 2H). Sign convention: H·a > 0 when the
mean-curvature vector points into the second-listed labyrinth, i.e. the surface bulges around
it like a bubble around its content (a sphere of radius R around T has H = +1/R).

The discrete problem
--------------------
By symmetry the companion meets every mirror of the cell orthogonally, so one basic piece —
1/(4n) of the cell, n = 4 resp. 6 — with its boundary vertices kept on their mirror planes
is the whole problem (the welded cell would give the same surface with 4n times the
unknowns). The piece is the exact mesh of :func:`phasefit.mesh.piece_mesh` (vertices exact to
quadrature accuracy). Each vertex moves on a fixed line, x_i = x0_i + u_i d_i: d_i is the
area-weighted vertex normal of the minimal mesh, projected into the vertex's mirror plane
(boundary vertices) or taken along the intersection line of its two mirrors (corners A, B,
C, D, E). The discrete area A(u) (sum of flat triangles) and the volume

    V_T(u) = (c/2) A_top(u) − Σ_faces z̄ (area n_z),

(divergence theorem with the field (0, 0, z); only the top mirror z = c/2 contributes besides
the surface, through the polygon of the DE arc and the prism corner Q — the same formula as
:func:`phasefit.mesh.piece_phi`, exact for the polyhedral piece) are polynomials in u, so their
gradients and Hessians are exact and sparse (assembled per triangle with scipy.sparse).

Far from the minimal surface the normal lines of the exact mesh converge (within its focal
distance, ~0.08 a near B of S'-S'') and triangles collapse although the surface stays smooth;
there :meth:`PieceProblem.rebase` redistributes the mesh tangentially and puts the lines
along the new normals.

Accuracy by differences: φ = φ_exact + (V_T(u) − V_T(0))/V_prism and
σ = σ_exact · A(u)/A(0), with φ_exact, σ_exact of the exact member
(:func:`phasefit.minimal.compute_member`), so that the mesh's own O(h²) error in φ and σ
cancels and only the O(h²) error of the *change* remains.
"""

import numpy as np

from ..errors import PhasefitError
from ..families import get_family
from ..mesh import piece_mesh
from ..minimal import ARCS, compute_member

__all__ = ["MeshProblem", "PieceProblem", "face_derivatives", "vertex_normals",
           "curvature_spread", "cross", "REBASE_RATIO"]

#: Tolerance (units of a) for a boundary vertex to count as lying on a mirror plane; the
#: exact mesh puts them there to ~1e-15.
_PLANE_TOL = 1e-9

#: In :func:`.mesh_branch.discrete_branch`, a triangle shrunk below this fraction of its base area
#: triggers a rebase with tangential redistribution (:meth:`PieceProblem.rebase`).
REBASE_RATIO = 0.5


def cross(a, b):
    return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
                     a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)


def face_derivatives(x, d, faces):
    """Per-triangle area and z-flux with their exact derivatives in the displacements.

    For x_i = x0_i + u_i d_i, triangle (0, 1, 2) has c = (x1 − x0) × (x2 − x0) (twice its
    area times its unit normal), ∂c/∂u_a = d_a × (x_{a+1} − x_{a+2}) and
    ∂²c/∂u_a∂u_{a+1} = d_a × d_{a+1} (indices mod 3; ∂²c/∂u_a² = 0), so

    A = |c|/2,  ∂A/∂u_a = n·c_a/2,
    ∂²A/∂u_a∂u_b = (c_a·c_b + c·c_ab − (n·c_a)(n·c_b)) / (2|c|),

    and the flux S = −z̄ c_z/2 = −(z0 + z1 + z2) c_z/6 is a cubic with the derivatives below.

    Parameters
    ----------
    x, d : (V, 3) ndarray
        Current vertex positions (units of a) and unit displacement directions.
    faces : (F, 3) int ndarray
        Triangles.

    Returns
    -------
    area, flux : (F,) ndarray
        Triangle areas (a²) and −∫ z n_z dA over each triangle (a³).
    g_area, g_flux : (F, 3) ndarray
        Their derivatives in the corner displacements (a, a²).
    h_area, h_flux : (F, 3, 3) ndarray
        Their second derivatives (1, a).
    """
    X, D = x[faces], d[faces]
    c = cross(X[:, 1] - X[:, 0], X[:, 2] - X[:, 0])
    ca = np.stack([cross(D[:, a], X[:, (a + 1) % 3] - X[:, (a + 2) % 3]) for a in range(3)],
                  axis=1)                                              # (F, a, xyz)
    cab = np.zeros(ca.shape[:2] + (3, 3))                              # (F, a, b, xyz)
    for a in range(3):
        b = (a + 1) % 3
        cab[:, a, b] = cab[:, b, a] = cross(D[:, a], D[:, b])
    norm = np.linalg.norm(c, axis=1)
    n = c / norm[:, None]
    nca = np.einsum("fk,fak->fa", n, ca)
    area = 0.5 * norm
    g_area = 0.5 * nca
    h_area = (np.einsum("fak,fbk->fab", ca, ca) + np.einsum("fk,fabk->fab", c, cab)
              - nca[:, :, None] * nca[:, None, :]) / (2.0 * norm)[:, None, None]
    Z = X[:, :, 2].sum(axis=1)
    dz = D[:, :, 2]
    flux = -Z * c[:, 2] / 6.0
    g_flux = -(dz * c[:, 2][:, None] + Z[:, None] * ca[:, :, 2]) / 6.0
    h_flux = -(dz[:, :, None] * ca[:, None, :, 2] + dz[:, None, :] * ca[:, :, None, 2]
               + Z[:, None, None] * cab[..., 2]) / 6.0
    return area, flux, g_area, g_flux, h_area, h_flux


class MeshProblem:
    """Discrete area and volume of a triangulated surface with one unknown per vertex.

    ``top`` (optional) is the ordered polygon of vertex indices on the top mirror z = z_top,
    closed through the fixed point ``q`` (x, y); the volume is then the piece formula of the
    module docstring, else −∫ z n_z dA alone (a closed surface).
    """

    def __init__(self, x0, faces, d, top=None, q=None, z_top=0.0):
        self.x0 = np.asarray(x0, float)
        self.faces = np.asarray(faces)
        self.d = np.asarray(d, float)
        self.nv = len(self.x0)
        self.top = None if top is None else np.asarray(top)
        self.q = None if q is None else np.asarray(q, float)
        self.z_top = z_top
        self.top_sign = 1.0
        if self.top is not None:
            self.top_sign = np.sign(self._top_terms(np.zeros(self.nv))[0]) or 1.0
        self._rows = np.repeat(self.faces[:, :, None], 3, axis=2).ravel()
        self._cols = np.repeat(self.faces[:, None, :], 3, axis=1).ravel()
        self.area0, self.volume0 = self.area(np.zeros(self.nv)), self.volume(np.zeros(self.nv))

    def positions(self, u):
        return self.x0 + u[:, None] * self.d

    def _top_terms(self, u):
        """Signed top-polygon area ½Σ(x_p y_q − x_q y_p), its gradient and Hessian entries."""
        x = self.positions(u)
        idx = np.append(self.top, -1)                                   # -1: the fixed Q
        pts = np.vstack([x[self.top, :2], self.q[None, :]])
        dd = np.vstack([self.d[self.top, :2], np.zeros((1, 2))])
        p, q = np.arange(len(idx)), np.roll(np.arange(len(idx)), -1)
        f = pts[p, 0] * pts[q, 1] - pts[q, 0] * pts[p, 1]
        gp = dd[p, 0] * pts[q, 1] - pts[q, 0] * dd[p, 1]
        gq = pts[p, 0] * dd[q, 1] - dd[q, 0] * pts[p, 1]
        hpq = dd[p, 0] * dd[q, 1] - dd[q, 0] * dd[p, 1]
        return 0.5 * f.sum(), idx[p], idx[q], 0.5 * gp, 0.5 * gq, 0.5 * hpq

    def area(self, u):
        x = self.positions(u)[self.faces]
        return 0.5 * float(np.linalg.norm(cross(x[:, 1] - x[:, 0], x[:, 2] - x[:, 0]),
                                          axis=1).sum())

    def volume(self, u):
        x = self.positions(u)[self.faces]
        c = cross(x[:, 1] - x[:, 0], x[:, 2] - x[:, 0])
        v = -float(np.sum(x[:, :, 2].sum(axis=1) * c[:, 2])) / 6.0
        if self.top is not None:
            v += self.z_top * self.top_sign * self._top_terms(u)[0]
        return v

    def derivatives(self, u):
        """A, V and their exact gradients (arrays) and Hessians (sparse CSR) in u."""
        from scipy import sparse

        area, flux, ga, gf, ha, hf = face_derivatives(self.positions(u), self.d, self.faces)
        nv, fl = self.nv, self.faces.ravel()
        g_a = np.bincount(fl, ga.ravel(), nv)
        g_v = np.bincount(fl, gf.ravel(), nv)
        h_a = sparse.csr_matrix((ha.ravel(), (self._rows, self._cols)), shape=(nv, nv))
        h_v = sparse.csr_matrix((hf.ravel(), (self._rows, self._cols)), shape=(nv, nv))
        v = float(flux.sum())
        if self.top is not None:
            t, ip, iq, gp, gq, hpq = self._top_terms(u)
            s = self.z_top * self.top_sign
            v += s * t
            for i, g in ((ip, gp), (iq, gq)):
                ok = i >= 0
                g_v += s * np.bincount(i[ok], g[ok], nv)
            ok = (ip >= 0) & (iq >= 0)
            h_top = sparse.coo_matrix((s * hpq[ok], (ip[ok], iq[ok])), shape=(nv, nv))
            h_v = h_v + h_top + h_top.T
        return float(area.sum()), v, g_a, g_v, h_a.tocsr(), h_v.tocsr()

    def residual(self, u, lam):
        """max|∇A − λ∇V| relative to the largest sum of per-triangle terms |∂A_f/∂u_i| at a
        vertex (the terms that cancel in ∇A; rounding leaves ~1e-16 of them)."""
        _, _, ga, gv, _, _ = self.derivatives(u)
        _, _, g_face, _, _, _ = face_derivatives(self.positions(u), self.d, self.faces)
        scale = np.bincount(self.faces.ravel(), np.abs(g_face).ravel(), self.nv).max()
        return float(np.max(np.abs(ga - lam * gv)) / scale)

    def flipped(self, u):
        """Whether any triangle has turned over relative to the starting mesh."""
        x, x0 = self.positions(u)[self.faces], self.x0[self.faces]
        c = cross(x[:, 1] - x[:, 0], x[:, 2] - x[:, 0])
        c0 = cross(x0[:, 1] - x0[:, 0], x0[:, 2] - x0[:, 0])
        return bool(np.any(np.einsum("ij,ij->i", c, c0) <= 0))


def vertex_normals(x, faces):
    c = cross(x[faces[:, 1]] - x[faces[:, 0]], x[faces[:, 2]] - x[faces[:, 0]])
    n = np.zeros_like(x)
    for k in range(3):
        np.add.at(n, faces[:, k], c)
    return n / np.linalg.norm(n, axis=1, keepdims=True)


def _prism_planes(n, a, c):
    """Unit normals and offsets (normal·x = offset) of the piece's five mirror planes.

    The prism over the triangle O (0, 0), P, Q (as in :mod:`phasefit.minimal.geometry`):
    S'-S'': P = (−a/2, 0), Q = (−a/2, a/2); H'-T: P = (−a/(2√3), 0), Q = (0, a/2);
    and the mirrors z = 0, z = c/2.
    """
    P = np.array([-a / 2, 0.0]) if n == 4 else np.array([-a / (2 * np.sqrt(3.0)), 0.0])
    Q = np.array([-a / 2, a / 2]) if n == 4 else np.array([0.0, a / 2])
    normals, offsets = [], []
    for p0, p1 in ((np.zeros(2), P), (P, Q), (Q, np.zeros(2))):
        t = p1 - p0
        nrm = np.array([-t[1], t[0], 0.0]) / np.linalg.norm(t)
        normals.append(nrm)
        offsets.append(float(nrm[:2] @ p0))
    normals += [np.array([0.0, 0.0, 1.0])] * 2
    offsets += [0.0, c / 2]
    return np.array(normals), np.array(offsets), Q


def _plane_membership(mesh, planes, offsets):
    """Boundary vertex indices and which of the mirror planes each lies on, (B, 5) bool."""
    boundary = np.nonzero(mesh.boundary_arc >= 0)[0]
    return boundary, np.abs(mesh.vertices[boundary] @ planes.T - offsets) < _PLANE_TOL


def _directions(normals, planes, boundary, on):
    """Displacement lines: the vertex normal, kept inside the vertex's mirror plane(s)."""
    d = normals.copy()
    for row, i in enumerate(boundary):
        p = planes[on[row]]
        if len(p) == 1:
            v = d[i] - (d[i] @ p[0]) * p[0]
        elif len(p) == 2:
            line = np.cross(p[0], p[1])
            v = line * np.sign(line @ d[i])
        else:
            raise PhasefitError(f"the piece mesh is too coarse for the exact-mesh solver: "
                                f"boundary vertex {i} lies on {len(p)} mirror planes (use a "
                                f"smaller edge length)")
        d[i] = v / np.linalg.norm(v)
    return d


class PieceProblem(MeshProblem):
    """The basic piece of one member, its mirrors and its exact φ, σ."""

    def __init__(self, family, omega0, edge_length):
        fam = get_family(family)
        try:
            edge_length = float(edge_length)
        except (TypeError, ValueError):
            raise PhasefitError(f"edge_length must be a number, got {edge_length!r}") from None
        # Below 0.002 a the piece has ~1e5 vertices and a Newton step takes seconds.
        if not 0.002 <= edge_length <= 0.25:
            raise PhasefitError(f"edge_length must lie in [0.002, 0.25] (units of a), got "
                                f"{edge_length!r}")
        mesh = piece_mesh(fam.key, omega0, edge_length)
        self.mesh, self.family, self.n = mesh, fam.key, fam.n
        self.omega0, self.edge_length = float(omega0), float(edge_length)
        self.member = compute_member(fam.key, omega0)
        planes, offsets, q = _prism_planes(fam.n, mesh.a, mesh.c)
        boundary, on = _plane_membership(mesh, planes, offsets)
        self._planes = (planes, boundary, on)
        d = _directions(vertex_normals(mesh.vertices, mesh.faces), planes, boundary, on)
        self.rebases = 0
        self._original = (mesh.vertices, d)
        edges = np.concatenate([mesh.faces[:, [0, 1]], mesh.faces[:, [1, 2]],
                                mesh.faces[:, [2, 0]]])
        from scipy import sparse
        adj = sparse.coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])),
                                shape=(len(d), len(d))).tocsr()
        adj = ((adj + adj.T) > 0).astype(float)
        self._adjacency = adj
        self.interior = np.ones(len(d), bool)
        self.interior[boundary] = False
        # The top polygon: the DE arc (with D) then E, closed through Q (as piece_phi).
        arc = mesh.boundary_arc
        top = np.concatenate([np.nonzero(arc == ARCS.index("DE"))[0],
                              np.nonzero(arc == ARCS.index("EA"))[0][:1]])
        if not np.all(np.abs(mesh.vertices[top, 2] - mesh.c / 2) < _PLANE_TOL):
            raise PhasefitError("the piece mesh is too coarse for the exact-mesh solver: its DE "
                                "arc is not on the top mirror (use a smaller edge length)")
        self.prism_volume = mesh.a ** 2 * mesh.c / (16.0 if fam.n == 4 else 16.0 * np.sqrt(3.0))
        super().__init__(mesh.vertices, mesh.faces, d, top=top, q=q, z_top=mesh.c / 2)

    def distorted(self, u):
        """Whether some triangle has shrunk below :data:`REBASE_RATIO` of its area on the
        base: the displacement lines of neighbouring vertices converge there (within the
        focal distance of the base, ~0.08 a near B of S'-S''), while the surface itself stays
        smooth."""
        x, x0 = self.positions(u)[self.faces], self.x0[self.faces]
        ratio = (np.linalg.norm(cross(x[:, 1] - x[:, 0], x[:, 2] - x[:, 0]), axis=1)
                 / np.linalg.norm(cross(x0[:, 1] - x0[:, 0], x0[:, 2] - x0[:, 0]), axis=1))
        return bool(ratio.min() < REBASE_RATIO)

    def reset(self):
        """Back to the exact mesh as the base."""
        self.x0, self.d = self._original
        self.rebases = 0

    def rebase(self, u, rings=3, sweeps=5):
        """New base at the positions of ``u``, with the distorted region redistributed.

        Vertices within ``rings`` edges of a shrunk triangle are moved *tangentially* (in
        their tangent plane, boundary vertices along their mirror arc, corners not at all)
        toward the mean of their neighbours, ``sweeps`` times by half the distance; then the
        lines are the new vertex normals. The tangential moves leave the surface by
        O(move² × curvature), which the re-solve that follows takes back. The reference
        A(0), V_T(0) of the exact mesh are kept. Returns the factor d_old·d_new per vertex.
        """
        x = self.positions(u).copy()
        X, X0 = x[self.faces], self.x0[self.faces]
        ratio = (np.linalg.norm(cross(X[:, 1] - X[:, 0], X[:, 2] - X[:, 0]), axis=1)
                 / np.linalg.norm(cross(X0[:, 1] - X0[:, 0], X0[:, 2] - X0[:, 0]), axis=1))
        region = np.zeros(self.nv, bool)
        region[self.faces[ratio < 2 * REBASE_RATIO].ravel()] = True
        for _ in range(rings):
            region |= (self._adjacency @ region.astype(float)) > 0
        planes, boundary, on = self._planes
        deg = np.asarray(self._adjacency.sum(axis=1)).ravel()
        corner = np.zeros(self.nv, bool)
        corner[boundary[on.sum(axis=1) >= 2]] = True
        plane_normal = np.zeros((self.nv, 3))
        single = on.sum(axis=1) == 1
        plane_normal[boundary[single]] = planes[np.argmax(on[single], axis=1)]
        for _ in range(sweeps):
            n = vertex_normals(x, self.faces)
            n = _directions(n, planes, boundary, on)
            t = (self._adjacency @ x) / deg[:, None] - x
            t -= np.einsum("ij,ij->i", t, n)[:, None] * n
            t -= np.einsum("ij,ij->i", t, plane_normal)[:, None] * plane_normal
            t[corner | ~region] = 0.0
            x += 0.5 * t
        d = _directions(vertex_normals(x, self.faces), planes, boundary, on)
        factor = np.einsum("ij,ij->i", self.d, d)
        self.x0, self.d = x, d
        self.rebases += 1
        return factor

    def phi(self, u):
        """φ by differences: φ_exact + (V_T(u) − V_T(0))/V_prism."""
        return self.member.phi + (self.volume(u) - self.volume0) / self.prism_volume

    def sigma(self, u):
        """σ by differences: σ_exact · A(u)/A(0)."""
        return self.member.sigma * self.area(u) / self.area0

    def raw(self, u):
        """The mesh's own φ and σ (no differences), as piece_phi / piece_sigma compute them."""
        pieces = 4 * self.n
        sigma = pieces * self.area(u) / (pieces * self.prism_volume) ** (2.0 / 3.0)
        return self.volume(u) / self.prism_volume, sigma


def curvature_spread(prob, u):
    """Percentiles (5, 50, 95) of H·a at the interior vertices from the cotangent Laplacian.

    ∂A/∂x_i = ½ Σ_f (x_{i+1} − x_{i+2}) × n_f (= −A_i Δx_i, the cotangent formula), and
    H_i = −(∂A/∂x_i · n_i)/(2 A_i) with the barycentric vertex area A_i and the area-weighted
    normal n_i (into the second labyrinth): a sphere of radius R around its content gives
    +1/R. Uses only the solved positions, not λ.
    """
    x = prob.positions(u)
    X = x[prob.faces]
    c = cross(X[:, 1] - X[:, 0], X[:, 2] - X[:, 0])
    norm = np.linalg.norm(c, axis=1)
    n = c / norm[:, None]
    grad = np.zeros_like(x)
    for a in range(3):
        np.add.at(grad, prob.faces[:, a], 0.5 * cross(X[:, (a + 1) % 3] - X[:, (a + 2) % 3], n))
    area = np.bincount(prob.faces.ravel(), np.repeat(norm / 6.0, 3), prob.nv)
    h = -np.einsum("ij,ij->i", grad, vertex_normals(x, prob.faces)) / (2.0 * area)
    return tuple(float(v) for v in np.percentile(h[prob.interior], [5, 50, 95]))
