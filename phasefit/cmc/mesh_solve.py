"""Independent CMC reference: discrete area minimisation at fixed volume on the exact mesh.

Definition
----------
The constant-mean-curvature (CMC) companions of a member of S'-S'' (P4/mmm) or H'-T (P6/mmm)
at the same cell (fixed a and c, so fixed c/a) are the critical points of the area A at fixed
volume V_T of the second-listed labyrinth (S'' resp. T). With the Lagrange multiplier λ of
∇A = λ ∇V_T, the mean curvature is H = λ/2 (dA/dV_T = 2H). Sign convention (issue #12):
H·a > 0 when the mean-curvature vector points into the second-listed labyrinth, i.e. the
surface bulges around it like a bubble around its content (a sphere of radius R around T has
H = +1/R).

Method
------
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
gradients and Hessians are exact and sparse (assembled per triangle with scipy.sparse). The
KKT equations ∇A − λ∇V_T = 0, V_T = V_target are solved by Newton with the exact Jacobian
(a sparse direct solve of the bordered system) to machine-level residuals.

Continuation along a branch at fixed c/a uses pseudo-arclength in (φ, H·a, u) (with φ
scaled by :data:`PHI_SCALE`, u by :data:`U_SCALE`), so folds in H (H extremum, regular in V)
and folds in V (φ extremum, regular in H) are passed alike; both kinds of extremum are located
to 1e-8 in arclength by a secant search on the tangent's component. Far from the minimal
surface the normal lines of the exact mesh converge (within its focal distance, ~0.08 a near
B of S'-S'') and triangles collapse although the surface stays smooth; there the branch
redistributes the mesh tangentially and continues on new normal lines (a *rebase*, recorded
with the jump of H·a it causes, a measure of the discretisation error at that point). The
single solves and the reference points at |H·a| <= 0.2 never rebase: they are the critical
points of one discrete problem per mesh.

Accuracy by differences: φ = φ_exact + (V_T(u) − V_T(0))/V_prism and
σ = σ_exact · A(u)/A(0), with φ_exact, σ_exact of the exact member
(:func:`phasefit.minimal.compute_member`), so that the mesh's own O(h²) error in φ and σ
cancels and only the O(h²) error of the *change* remains; Richardson extrapolation in h²
from two meshes (edge lengths h and 2h) estimates and removes it.

Validation
----------
``tests/cmc/test_mesh_solver.py``: a sphere (known answer H = +1/R, the sign convention),
exact derivatives against finite differences, the H = 0 limit (the exact member, O(h²)),
ΔA = ∫ λ dV_T along a branch through a fold, the cotangent-Laplacian H of a solved mesh, and
the folds of both branches. ``benchmarks/cmc_reference.py``: the folds of issue #12 item 7
reproduced (H'-T at c/a = 0.80: φ maximum at H·a = −0.0609, H·a >= −0.1506, φ minimum at
+0.353; S'-S'' at c/a = 0.70: φ minimum at +0.1065, H·a >= −0.446; h² extrapolation from
h = 0.01, 0.005 a), and reference points at |H·a| <= 0.2 with estimated errors <= 1.9e-5 in
φ and <= 1.6e-6 relative in σ (``tests/data/cmc_reference.csv``).
"""

from dataclasses import dataclass, field, replace

import numpy as np

from ..mesh import piece_mesh
from ..minimal import compute_member

__all__ = ["DiscreteCMC", "DiscreteBranchPoint", "BranchExtremum", "DiscreteBranch", "ReferencePoint",
           "discrete_cmc", "discrete_branch", "reference_points", "PHI_SCALE", "U_SCALE"]

#: Scale of φ against H·a in the continuation's arclength ds² = (dφ/PHI_SCALE)² + d(H·a)²:
#: along the branches φ changes some 50 times less than H·a.
PHI_SCALE = 0.02
#: Scale of the mean square displacement (units of a) in the same arclength.
U_SCALE = 0.05
#: Tolerance (units of a) for a boundary vertex to count as lying on a mirror plane; the
#: exact mesh puts them there to ~1e-15.
_PLANE_TOL = 1e-9
_MAX_NEWTON = 25
#: In :func:`discrete_branch`, a triangle shrunk below this fraction of its base area
#: triggers a rebase with tangential redistribution (:meth:`_PieceProblem.rebase`).
_REBASE_RATIO = 0.5


# -- the discrete problem ---------------------------------------------------------------------
def _cross(a, b):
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
    c = _cross(X[:, 1] - X[:, 0], X[:, 2] - X[:, 0])
    ca = np.stack([_cross(D[:, a], X[:, (a + 1) % 3] - X[:, (a + 2) % 3]) for a in range(3)],
                  axis=1)                                              # (F, a, xyz)
    cab = np.zeros(ca.shape[:2] + (3, 3))                              # (F, a, b, xyz)
    for a in range(3):
        b = (a + 1) % 3
        cab[:, a, b] = cab[:, b, a] = _cross(D[:, a], D[:, b])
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


class _Problem:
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
        return 0.5 * float(np.linalg.norm(_cross(x[:, 1] - x[:, 0], x[:, 2] - x[:, 0]),
                                          axis=1).sum())

    def volume(self, u):
        x = self.positions(u)[self.faces]
        c = _cross(x[:, 1] - x[:, 0], x[:, 2] - x[:, 0])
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
        c = _cross(x[:, 1] - x[:, 0], x[:, 2] - x[:, 0])
        c0 = _cross(x0[:, 1] - x0[:, 0], x0[:, 2] - x0[:, 0])
        return bool(np.any(np.einsum("ij,ij->i", c, c0) <= 0))


def _vertex_normals(x, faces):
    c = _cross(x[faces[:, 1]] - x[faces[:, 0]], x[faces[:, 2]] - x[faces[:, 0]])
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
            raise RuntimeError(f"boundary vertex {i} lies on {len(p)} mirror planes")
        d[i] = v / np.linalg.norm(v)
    return d


class _PieceProblem(_Problem):
    """The basic piece of one member, its mirrors and its exact φ, σ."""

    def __init__(self, family, omega0, edge_length):
        from ..families import get_family
        from ..minimal import ARCS

        from ..errors import PhasefitError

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
        d = _directions(_vertex_normals(mesh.vertices, mesh.faces), planes, boundary, on)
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
            raise RuntimeError("the DE arc of the piece mesh is not on the top mirror")
        self.prism_volume = mesh.a ** 2 * mesh.c / (16.0 if fam.n == 4 else 16.0 * np.sqrt(3.0))
        super().__init__(mesh.vertices, mesh.faces, d, top=top, q=q, z_top=mesh.c / 2)

    def distorted(self, u):
        """Whether some triangle has shrunk below :data:`_REBASE_RATIO` of its area on the
        base: the displacement lines of neighbouring vertices converge there (within the
        focal distance of the base, ~0.08 a near B of S'-S''), while the surface itself stays
        smooth."""
        x, x0 = self.positions(u)[self.faces], self.x0[self.faces]
        ratio = (np.linalg.norm(_cross(x[:, 1] - x[:, 0], x[:, 2] - x[:, 0]), axis=1)
                 / np.linalg.norm(_cross(x0[:, 1] - x0[:, 0], x0[:, 2] - x0[:, 0]), axis=1))
        return bool(ratio.min() < _REBASE_RATIO)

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
        ratio = (np.linalg.norm(_cross(X[:, 1] - X[:, 0], X[:, 2] - X[:, 0]), axis=1)
                 / np.linalg.norm(_cross(X0[:, 1] - X0[:, 0], X0[:, 2] - X0[:, 0]), axis=1))
        region = np.zeros(self.nv, bool)
        region[self.faces[ratio < 2 * _REBASE_RATIO].ravel()] = True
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
            n = _vertex_normals(x, self.faces)
            n = _directions(n, planes, boundary, on)
            t = (self._adjacency @ x) / deg[:, None] - x
            t -= np.einsum("ij,ij->i", t, n)[:, None] * n
            t -= np.einsum("ij,ij->i", t, plane_normal)[:, None] * plane_normal
            t[corner | ~region] = 0.0
            x += 0.5 * t
        d = _directions(_vertex_normals(x, self.faces), planes, boundary, on)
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


# -- Newton -----------------------------------------------------------------------------------
class _NoConvergence(Exception):
    pass


def _bordered(K, cols, rows, corner):
    """The sparse matrix [[K, cols], [rows, corner]] (cols: (N, k), rows: (k, N))."""
    from scipy import sparse

    return sparse.bmat([[K, sparse.csr_matrix(cols)],
                        [sparse.csr_matrix(rows), sparse.csr_matrix(corner)]], format="csc")


def _newton(prob, u, lam, vt, mode, arc=None):
    """Solve the KKT equations from (u, λ, V_target).

    ``mode``: ``"volume"`` (V_T = vt fixed), ``"h"`` (λ fixed; no volume equation) or
    ``"arc"`` (vt free, with the pseudo-arclength equation ``arc = (y0, tangent, w, ds)``).
    Returns (u, λ, vt, iterations, relative residual). Converged when the Newton step is
    below 1e-13 a (rounding level for positions of order a), or below 1e-9 a and no longer
    shrinking (the rounding noise of the sparse solve).
    """
    from scipy.sparse.linalg import spsolve

    u = u.copy()
    nv = prob.nv
    previous = np.inf
    for it in range(1, _MAX_NEWTON + 1):
        A, V, ga, gv, ha, hv = prob.derivatives(u)
        r = ga - lam * gv
        K = ha - lam * hv
        if mode == "h":
            du = spsolve(K.tocsc(), -r)
            step, dlam, dvt = du, 0.0, 0.0
        elif mode == "volume":
            J = _bordered(K, -gv[:, None], gv[None, :], [[0.0]])
            sol = spsolve(J, -np.append(r, V - vt))
            step, dlam, dvt = sol[:nv], sol[nv], 0.0
        else:
            y0, tau, w, ds = arc
            cols = np.zeros((nv, 2))
            cols[:, 0] = -gv
            rows = np.zeros((2, nv))
            wt = w * tau
            rows[0], rows[1] = gv, wt[:nv]
            corner = [[0.0, -1.0], [wt[nv], wt[nv + 1]]]
            g_arc = wt @ (np.concatenate([u, [lam, vt]]) - y0) - ds
            sol = spsolve(_bordered(K, cols, rows, corner), -np.concatenate([r, [V - vt, g_arc]]))
            step, dlam, dvt = sol[:nv], sol[nv], sol[nv + 1]
        if not np.all(np.isfinite(step)):
            raise _NoConvergence("singular Jacobian")
        u += step
        lam += dlam
        vt += dvt
        size = np.max(np.abs(step))
        # Quadratic convergence ends at rounding: a step below 1e-13 a, or one that no longer
        # shrinks (rounding noise of the sparse solve, well below 1e-9 a).
        if size < 1e-13 or (size < 1e-9 and size > 0.3 * previous):
            return u, lam, vt, it, prob.residual(u, lam)
        previous = size
    raise _NoConvergence(f"Newton did not converge in {_MAX_NEWTON} iterations")


def _tangent(prob, u, lam, previous, w):
    """Unit tangent (du, dλ, dV) of the branch at a solution, oriented along ``previous``."""
    from scipy.sparse.linalg import spsolve

    nv = prob.nv
    _, _, _, gv, ha, hv = prob.derivatives(u)
    cols = np.zeros((nv, 2))
    cols[:, 0] = -gv
    rows = np.zeros((2, nv))
    wt = w * previous
    rows[0], rows[1] = gv, wt[:nv]
    corner = [[0.0, -1.0], [wt[nv], wt[nv + 1]]]
    t = spsolve(_bordered(ha - lam * hv, cols, rows, corner), np.append(np.zeros(nv + 1), 1.0))
    return t / np.sqrt(w @ (t * t))


# -- results ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class DiscreteCMC:
    """One discrete CMC companion of a member (fixed cell, so fixed c/a).

    Attributes
    ----------
    family : str
        ``"ss"`` or ``"ht"``.
    omega0 : float
        Parameter of the minimal member whose cell (c/a) is kept.
    c_over_a : float
        c/a of the cell.
    edge_length : float
        Target edge length of the (finer) piece mesh, units of a.
    h_times_a : float
        Mean curvature times a (dimensionless), H = λ/2 with ∇A = λ∇V_T; > 0 when the
        mean-curvature vector points into the second-listed labyrinth.
    phi : float
        Volume fraction of the second-listed labyrinth (dimensionless), by differences.
    sigma : float
        σ = S/V^(2/3) of the unit cell (dimensionless), by differences.
    phi_extrapolated, sigma_extrapolated, h_extrapolated : float
        Richardson extrapolation in h² from the meshes at ``edge_length`` and twice it (the
        quantity the solve did not fix), or the values themselves when ``refine=False``.
    phi_error, sigma_error, h_error : float
        Estimated discretisation error of ``phi``, ``sigma``, ``h_times_a`` at
        ``edge_length``: |x(h) − x(2h)|/3 (NaN without ``refine``; 0 for the fixed one).
    phi_mesh, sigma_mesh : float
        The mesh's own φ and σ (no differences), for the refinement check.
    residual : float
        max|∇A − λ∇V_T| at the solution relative to the per-triangle terms that cancel in it
        (dimensionless; see ``_Problem.residual``).
    iterations : int
        Newton iterations of the last solve.
    mesh : SurfaceMesh
        The solved piece (vertices in units of a).
    curvature_spread : tuple of float
        5th, 50th and 95th percentiles of H·a at the interior vertices from the cotangent
        Laplacian of the solved mesh (independent of λ; equal to ``h_times_a`` up to the
        discretisation).
    """

    family: str
    omega0: float
    c_over_a: float
    edge_length: float
    h_times_a: float
    phi: float
    sigma: float
    phi_extrapolated: float
    sigma_extrapolated: float
    h_extrapolated: float
    phi_error: float
    sigma_error: float
    h_error: float
    phi_mesh: float
    sigma_mesh: float
    residual: float
    iterations: int
    mesh: object = field(repr=False)
    curvature_spread: tuple = ()


@dataclass(frozen=True)
class DiscreteBranchPoint:
    """One step of a branch.

    Attributes
    ----------
    s : float
        Arclength (dimensionless, signed: s > 0 on the side where V_T first grows).
    h_times_a, phi, sigma : float
        As in :class:`DiscreteCMC` (φ and σ by differences).
    area, volume : float
        The mesh's own piece area A (a²) and second-labyrinth volume V_T in the prism (a³),
        for checking dA/dV_T = 2H exactly.
    residual : float
        Relative KKT residual (dimensionless).
    base : int
        How many rebases (tangential redistributions) preceded this point on its side of the
        branch; ``area`` and ``volume`` of points with different ``base`` belong to different
        discrete problems.
    """

    s: float
    h_times_a: float
    phi: float
    sigma: float
    area: float
    volume: float
    residual: float
    base: int = 0


@dataclass(frozen=True)
class BranchExtremum:
    """An extremum along a branch.

    Attributes
    ----------
    kind : str
        ``"phi_max"``, ``"phi_min"`` (a fold in the volume), ``"h_max"`` or ``"h_min"``
        (a fold in H).
    s, h_times_a, phi, sigma : float
        Where it lies (dimensionless), located to 1e-8 in arclength.
    """

    kind: str
    s: float
    h_times_a: float
    phi: float
    sigma: float


@dataclass(frozen=True)
class DiscreteBranch:
    """A branch of discrete CMC companions at fixed c/a, from one end to the other.

    Attributes
    ----------
    family, omega0, c_over_a, edge_length
        As in :class:`DiscreteCMC`.
    points : tuple of DiscreteBranchPoint
        Ordered by arclength s; s = 0 is the discrete minimal surface (V_T of the exact mesh).
    extrema : tuple of BranchExtremum
        The extrema of φ and of H·a found along the branch, ordered by s.
    end_reasons : dict
        Why the branch stopped on each side (keys ``"negative"``, ``"positive"`` of s).
    rebases : tuple of (float, float, float)
        (s, H·a, jump of H·a) at each rebase with tangential redistribution (``rebase=True``):
        the jump is the change of the discrete solution when the mesh is redistributed, an
        estimate of the discretisation error there.
    """

    family: str
    omega0: float
    c_over_a: float
    edge_length: float
    points: tuple
    extrema: tuple
    end_reasons: dict
    rebases: tuple = ()

    @property
    def h_times_a(self):
        """H·a per step, (P,) ndarray."""
        return np.array([p.h_times_a for p in self.points])

    @property
    def phi(self):
        """φ per step, (P,) ndarray."""
        return np.array([p.phi for p in self.points])

    @property
    def sigma(self):
        """σ per step, (P,) ndarray."""
        return np.array([p.sigma for p in self.points])

    @property
    def s(self):
        """Arclength per step, (P,) ndarray."""
        return np.array([p.s for p in self.points])

    def identity_errors(self, points=None):
        """dA/dV_T = 2H as ΔA = ∫ λ dV_T over each pair of equal steps (same base mesh).

        V_T(s) and λ(s) = 2H(s) are interpolated by the quadratics through the three points
        and ∫ λ V_T' ds is taken by 3-point Gauss (error O(Δs⁴)), so the check holds through
        the folds in V, where a secant ΔA/ΔV_T is ill-conditioned.

        Returns
        -------
        list of float
            |ΔA − ∫ λ dV_T| / ∫ |λ V_T'| ds per pair.
        """
        pts = self.points if points is None else points
        xg, wg = np.polynomial.legendre.leggauss(3)
        rel = []
        for p0, p1, p2 in zip(pts[:-2], pts[1:-1], pts[2:]):
            s3 = np.array([p0.s, p1.s, p2.s])
            if p0.base != p2.base or abs((s3[2] - s3[1]) - (s3[1] - s3[0])) > 1e-9:
                continue
            cv = np.polyfit(s3, [p0.volume, p1.volume, p2.volume], 2)
            cl = np.polyfit(s3, [2 * p0.h_times_a, 2 * p1.h_times_a, 2 * p2.h_times_a], 2)
            sg = 0.5 * (s3[0] + s3[2]) + 0.5 * (s3[2] - s3[0]) * xg
            integrand = np.polyval(cl, sg) * np.polyval(np.polyder(cv), sg)
            half = 0.5 * (s3[2] - s3[0])
            rel.append(abs(p2.area - p0.area - half * wg @ integrand)
                       / (half * wg @ np.abs(integrand)))
        return rel


# -- the discrete problem for one member ------------------------------------------------------
def _problem(family, omega0, edge_length):
    return _PieceProblem(family, omega0, edge_length)


def _weights(prob):
    """Diagonal arclength metric on y = (u, λ, V):
    ds² = (dH·a)² + (dφ/PHI_SCALE)² + <du²>/U_SCALE², H·a = λ a/2 (a = 1), <du²> the
    area-weighted mean square displacement. The u term keeps the metric definite where the
    branch turns in both φ and H at once."""
    x = prob.x0[prob.faces]
    tri = 0.5 * np.linalg.norm(_cross(x[:, 1] - x[:, 0], x[:, 2] - x[:, 0]), axis=1)
    vertex_area = np.bincount(prob.faces.ravel(), np.repeat(tri / 3.0, 3), prob.nv)
    return np.concatenate([vertex_area / (vertex_area.sum() * U_SCALE ** 2),
                           [0.25, 1.0 / (prob.prism_volume * PHI_SCALE) ** 2]])


def _state(prob, u, lam, vt, s, res):
    return DiscreteBranchPoint(s=float(s), h_times_a=float(lam / 2.0), phi=float(prob.phi(u)),
                       sigma=float(prob.sigma(u)), area=prob.area(u), volume=prob.volume(u),
                       residual=float(res), base=getattr(prob, "rebases", 0))


def _minimal(prob):
    """The discrete minimal surface at V_T of the exact mesh (λ = O(h²), φ exact)."""
    return _newton(prob, np.zeros(prob.nv), 0.0, prob.volume0, "volume")


def _march(prob, y, tau, w, s, direction, step, max_step, min_step, h_limit, max_points,
           s_limit=np.inf, rebase=False):
    """Pseudo-arclength continuation from y = (u, λ, V) along ``direction``·τ.

    Yields (y, τ, s, residual, rebased) after each accepted step; stops at |H·a| > h_limit,
    at |s| >= s_limit, after ``max_points`` steps, or when the step falls below ``min_step``.
    The generator's return value is the reason. With ``rebase``, when the mesh has
    distorted
    (:meth:`_PieceProblem.distorted`) the problem is rebased in place and the state re-solved
    on the hyperplane through it normal to the tangent: that state is yielded with ``rebased = True`` (same s; earlier u
    vectors are then in the old base and must not be mixed with later ones).
    """
    nv = prob.nv
    tau = direction * tau
    ds = step
    for _ in range(max_points):
        while True:
            pred = y + ds * tau
            try:
                u, lam, vt, it, res = _newton(prob, pred[:nv], pred[nv], pred[nv + 1], "arc",
                                              (y, tau, w, ds))
                if prob.flipped(u):
                    raise _NoConvergence("a triangle turned over")
                break
            except _NoConvergence as exc:
                ds *= 0.5
                if ds < min_step:
                    return f"step below {min_step:g} at H·a = {y[nv] / 2:.4f} ({exc})"
        y_new = np.concatenate([u, [lam, vt]])
        tau = _tangent(prob, u, lam, tau, w)
        s += direction * ds
        y = y_new
        yield y, tau, s, res, False
        if rebase and prob.distorted(u):
            factor = prob.rebase(u)
            # Re-solve on the hyperplane through the old point normal to the (mapped) tangent:
            # regular at folds in V and in H alike.
            tau = np.concatenate([tau[:nv] * factor, tau[nv:]])
            y_base = np.concatenate([np.zeros(nv), [lam, vt]])
            try:
                u, lam, vt, _, res = _newton(prob, np.zeros(nv), lam, vt, "arc",
                                             (y_base, tau, w, 0.0))
            except _NoConvergence as exc:
                return f"rebasing failed at H·a = {lam / 2:.4f} ({exc})"
            tau = _tangent(prob, u, lam, tau, w)
            y = np.concatenate([u, [lam, vt]])
            yield y, tau, s, res, True
        if abs(lam / 2) > h_limit:
            return f"|H·a| > {h_limit:g}"
        if abs(s) >= s_limit:
            return f"|s| >= {s_limit:g}"
        if it <= 4:
            ds = min(max_step, 1.3 * ds)
    return f"{max_points} steps"


def _locate(prob, y, tau, w, ds_hi, component):
    """Arclength offset (from y along τ) where the tangent's ``component`` (nv: λ, nv+1: V)
    vanishes, by a safeguarded secant search; returns (offset, u, λ, V)."""
    nv = prob.nv

    def solve(ds):
        pred = y + ds * tau
        u, lam, vt, _, _ = _newton(prob, pred[:nv], pred[nv], pred[nv + 1], "arc",
                                   (y, tau, w, ds))
        return _tangent(prob, u, lam, tau, w)[component], u, lam, vt

    lo, hi = 0.0, ds_hi
    f_lo = tau[component]
    f_hi, *sol = solve(hi)
    for _ in range(60):
        mid = hi - f_hi * (hi - lo) / (f_hi - f_lo)
        if not lo + 0.05 * (hi - lo) < mid < hi - 0.05 * (hi - lo):
            mid = 0.5 * (lo + hi)
        f_mid, *sol = solve(mid)
        if np.sign(f_mid) == np.sign(f_lo):
            lo, f_lo = mid, f_mid
        else:
            hi, f_hi = mid, f_mid
        if hi - lo < 1e-8 or f_mid == 0:
            break
    return mid, sol


# -- public API -------------------------------------------------------------------------------
def discrete_branch(family, omega0, edge_length=0.02, h_limit=0.5, s_limit=1.5, step=0.01,
                    max_step=0.02, min_step=1e-4, max_points=400, rebase=True,
                    sides=("positive", "negative"), progress=False):
    """Branch of discrete CMC companions at the fixed cell of one member, both directions.

    Parameters
    ----------
    family : str
        ``"ss"`` or ``"ht"``.
    omega0 : float
        The minimal member (H = 0) the branch starts from; its a and c are kept.
    edge_length : float
        Target edge length of the piece mesh, units of a.
    h_limit : float
        Stop a direction when |H·a| exceeds this.
    s_limit : float
        Stop a direction when the arclength |s| reaches this.
    step, max_step, min_step : float
        First, largest and smallest arclength step, in ds² = (dH·a)² + (dφ/PHI_SCALE)².
    max_points : int
        Most steps per direction.
    rebase : bool
        Where triangles have shrunk to half their area (the displacement lines of the exact
        mesh converge), redistribute the mesh tangentially and continue on new normal lines
        (:meth:`_PieceProblem.rebase`); each rebase and the jump of H·a it causes are
        recorded. Without it the branch is the critical set of one discrete problem and ends
        where the triangles collapse (S'-S'' at c/a = 0.70: H·a ≈ −0.33).
    sides : tuple of str
        Which sides to follow: ``"positive"`` (s > 0, V_T first growing) and/or
        ``"negative"``.
    progress : bool
        Show a tqdm bar per direction.

    Returns
    -------
    DiscreteBranch
        Steps ordered by arclength, the extrema of φ and H·a, and why each side ended.

    Notes
    -----
    The side s > 0 is the one where V_T first grows. A fold in V (φ extremum) or in H is
    passed by the pseudo-arclength continuation and located by :func:`_locate`. The branch
    also stops when a triangle would turn over (the normal-line parametrisation breaks
    down) or Newton fails at ``min_step``: ``end_reasons`` says which.
    """
    prob = _problem(family, omega0, edge_length)
    w = _weights(prob)
    nv = prob.nv
    u, lam, vt, _, res = _minimal(prob)
    y0 = np.concatenate([u, [lam, vt]])
    start = np.zeros(nv + 2)
    start[nv + 1] = 1.0
    tau0 = _tangent(prob, u, lam, start, w)
    points = [_state(prob, u, lam, vt, 0.0, res)]
    extrema, reasons, jumps = [], {}, []
    unknown = set(sides) - {"positive", "negative"}
    if unknown or not sides:
        from ..errors import PhasefitError
        raise PhasefitError(f"sides must be 'positive' and/or 'negative', got {sides!r}")
    for direction, side in ((1, "positive"), (-1, "negative")):
        if side not in sides:
            continue
        prob.reset()
        y_prev, t_prev, s_prev = y0, direction * tau0, 0.0
        gen = _march(prob, y0, tau0, w, 0.0, direction, step, max_step, min_step, h_limit,
                     max_points, s_limit, rebase=rebase)
        bar = None
        if progress:
            from tqdm import tqdm
            bar = tqdm(desc=f"{prob.family} branch, s {'>' if direction > 0 else '<'} 0",
                       unit="step")
        while True:
            try:
                y, tau, s, res, rebased = next(gen)
            except StopIteration as stop:
                reasons[side] = stop.value
                break
            if rebased:                     # the same step, re-solved on the new base
                jumps.append((s, points[-1].h_times_a, y[nv] / 2.0 - points[-1].h_times_a))
                points[-1] = _state(prob, y[:nv], y[nv], y[nv + 1], s, res)
                y_prev, t_prev, s_prev = y, tau, s
                continue
            points.append(_state(prob, y[:nv], y[nv], y[nv + 1], s, res))
            for comp, names in ((nv + 1, ("phi_max", "phi_min")), (nv, ("h_max", "h_min"))):
                if np.sign(tau[comp]) != np.sign(t_prev[comp]):
                    off, (u_e, lam_e, vt_e) = _locate(prob, y_prev, t_prev, w, abs(s - s_prev),
                                                      comp)
                    kind = names[0] if t_prev[comp] > 0 else names[1]
                    e = _state(prob, u_e, lam_e, vt_e, s_prev + direction * off, 0.0)
                    extrema.append(BranchExtremum(kind, e.s, e.h_times_a, e.phi, e.sigma))
            y_prev, t_prev, s_prev = y, tau, s
            if bar is not None:
                bar.update()
        if bar is not None:
            bar.close()
    points.sort(key=lambda p: p.s)
    extrema.sort(key=lambda e: e.s)
    return DiscreteBranch(family=prob.family, omega0=prob.omega0,
                          c_over_a=prob.member.c_over_a, edge_length=prob.edge_length,
                          points=tuple(points), extrema=tuple(extrema), end_reasons=reasons,
                          rebases=tuple(jumps))


def _curvature_spread(prob, u):
    """Percentiles (5, 50, 95) of H·a at the interior vertices from the cotangent Laplacian.

    ∂A/∂x_i = ½ Σ_f (x_{i+1} − x_{i+2}) × n_f (= −A_i Δx_i, the cotangent formula), and
    H_i = −(∂A/∂x_i · n_i)/(2 A_i) with the barycentric vertex area A_i and the area-weighted
    normal n_i (into the second labyrinth): a sphere of radius R around its content gives
    +1/R. Uses only the solved positions, not λ.
    """
    x = prob.positions(u)
    X = x[prob.faces]
    c = _cross(X[:, 1] - X[:, 0], X[:, 2] - X[:, 0])
    norm = np.linalg.norm(c, axis=1)
    n = c / norm[:, None]
    grad = np.zeros_like(x)
    for a in range(3):
        np.add.at(grad, prob.faces[:, a], 0.5 * _cross(X[:, (a + 1) % 3] - X[:, (a + 2) % 3], n))
    area = np.bincount(prob.faces.ravel(), np.repeat(norm / 6.0, 3), prob.nv)
    h = -np.einsum("ij,ij->i", grad, _vertex_normals(x, prob.faces)) / (2.0 * area)
    return tuple(float(v) for v in np.percentile(h[prob.interior], [5, 50, 95]))


def _solve_target(prob, kind, target, step=0.01, max_step=0.02, min_step=1e-4):
    """The companion on ``prob``'s mesh with H·a (``kind="h"``) or φ (``"phi"``) = target,
    reached by continuation from the minimal surface; returns (u, λ, V_T, iterations, res)."""
    from ..errors import PhasefitError

    w = _weights(prob)
    nv = prob.nv
    u, lam, vt, it, res = _minimal(prob)
    comp = nv if kind == "h" else nv + 1
    value = (lambda y: y[nv] / 2.0) if kind == "h" else (lambda y: prob.phi(y[:nv]))
    y = np.concatenate([u, [lam, vt]])
    if abs(value(y) - target) < 1e-15:
        return u, lam, vt, it, res
    start = np.zeros(nv + 2)
    start[nv + 1] = 1.0
    tau = _tangent(prob, u, lam, start, w)
    direction = 1 if np.sign(tau[comp]) == np.sign(target - value(y)) else -1
    previous, t_prev = y, direction * tau
    gen = _march(prob, y, tau, w, 0.0, direction, step, max_step, min_step, np.inf, 10000)
    while True:
        try:
            y, tau, _, _, rebased = next(gen)
        except StopIteration as stop:
            raise PhasefitError(f"no discrete CMC companion of {prob.family} omega0 = "
                                f"{prob.omega0:g} with {kind} = {target:g} on this side of the "
                                f"branch: continuation ended ({stop.value})") from None
        if rebased:
            previous, t_prev = y, tau
            continue
        if np.sign(value(y) - target) != np.sign(value(previous) - target):
            break
        if np.sign(tau[comp]) != np.sign(t_prev[comp]):
            raise PhasefitError(f"no discrete CMC companion of {prob.family} omega0 = "
                                f"{prob.omega0:g} with {kind} = {target:g} before the fold of "
                                f"{kind} at {value(y):.6g}")
        previous, t_prev = y, tau
    f = (target - value(previous)) / (value(y) - value(previous))
    guess = previous + f * (y - previous)
    if kind == "h":
        return _newton(prob, guess[:nv], 2.0 * target, guess[nv + 1], "h")
    v_target = prob.volume0 + (target - prob.member.phi) * prob.prism_volume
    return _newton(prob, guess[:nv], guess[nv], v_target, "volume")


def discrete_cmc(family, omega0, h_times_a=None, volume_fraction=None, edge_length=0.02,
                 refine=True):
    """The discrete CMC companion of a member at its own cell (fixed c/a).

    Parameters
    ----------
    family : str
        ``"ss"`` or ``"ht"``.
    omega0 : float
        The minimal member whose cell lengths a, c are kept.
    h_times_a : float, optional
        Mean curvature times a (dimensionless; > 0 towards the second labyrinth).
    volume_fraction : float, optional
        φ of the second-listed labyrinth. Give at most one of the two; with neither, the
        discrete minimal surface at φ of the exact member (H·a = O(h²)).
    edge_length : float
        Target edge length of the piece mesh, units of a.
    refine : bool
        Also solve on a mesh of twice the edge length and report the Richardson estimates
        (``*_error``, ``*_extrapolated``).

    Returns
    -------
    DiscreteCMC

    Raises
    ------
    PhasefitError
        If both targets are given, if ``edge_length`` (with ``refine`` also twice it) is
        outside [0.002, 0.25] a, or if the branch from the minimal member has a fold of the
        target quantity (or ends) before reaching it.

    Notes
    -----
    The companion is reached by continuation from the minimal member (H = 0), so it is the one
    on the branch through that member, before any fold of the target quantity.
    """
    from ..errors import PhasefitError

    if h_times_a is not None and volume_fraction is not None:
        raise PhasefitError("give h_times_a or volume_fraction, not both")
    kind, target = ("h", float(h_times_a)) if h_times_a is not None else ("phi", volume_fraction)
    results = []
    for h in ((edge_length, 2.0 * edge_length) if refine else (edge_length,)):
        prob = _problem(family, omega0, h)
        if target is None:
            target = prob.member.phi
        u, lam, vt, it, res = _solve_target(prob, kind, float(target))
        results.append((prob, u, lam, it, res))
    prob, u, lam, it, res = results[0]
    fine = np.array([lam / 2.0, prob.phi(u), prob.sigma(u)])
    if refine:
        p2, u2, lam2, _, _ = results[1]
        coarse = np.array([lam2 / 2.0, p2.phi(u2), p2.sigma(u2)])
        error = np.abs(fine - coarse) / 3.0
        extrapolated = fine + (fine - coarse) / 3.0
    else:
        error, extrapolated = np.full(3, np.nan), fine
    phi_mesh, sigma_mesh = prob.raw(u)
    solved = replace(prob.mesh, vertices=prob.positions(u))
    return DiscreteCMC(family=prob.family, omega0=prob.omega0, c_over_a=prob.member.c_over_a,
                       edge_length=prob.edge_length, h_times_a=float(fine[0]),
                       phi=float(fine[1]), sigma=float(fine[2]),
                       h_extrapolated=float(extrapolated[0]),
                       phi_extrapolated=float(extrapolated[1]),
                       sigma_extrapolated=float(extrapolated[2]), h_error=float(error[0]),
                       phi_error=float(error[1]), sigma_error=float(error[2]),
                       phi_mesh=float(phi_mesh), sigma_mesh=float(sigma_mesh),
                       residual=float(res), iterations=int(it), mesh=solved,
                       curvature_spread=_curvature_spread(prob, u))


def _fixed_h_sweep(prob, h_values, step=0.01, max_step=0.04, min_step=1e-4):
    """φ, σ (by differences) at each H·a of ``h_values`` on ``prob``'s mesh, on the branch
    through the minimal member before the first fold in H on each side (NaN beyond it).
    The continuation only supplies starting guesses (hence the long steps); each value is a
    Newton solve at its fixed H."""
    w = _weights(prob)
    nv = prob.nv
    u, lam, vt, _, _ = _minimal(prob)
    y0 = np.concatenate([u, [lam, vt]])
    start = np.zeros(nv + 2)
    start[nv + 1] = 1.0
    tau0 = _tangent(prob, u, lam, start, w)
    h_values = np.asarray(h_values, float)
    out = np.full((len(h_values), 2), np.nan)
    for direction in (1, -1):
        prob.reset()
        previous, t_prev = y0, direction * tau0
        for y, tau, _, _, rebased in _march(prob, y0, tau0, w, 0.0, direction, step, max_step,
                                            min_step, np.abs(h_values).max() + 0.01, 10000):
            if not rebased and np.sign(tau[nv]) != np.sign(t_prev[nv]):
                break                                        # the fold in H: stop before it
            h0, h1 = previous[nv] / 2.0, y[nv] / 2.0
            for k, target in enumerate(h_values):
                if rebased or not np.isnan(out[k, 0]) or (h0 - target) * (h1 - target) > 0:
                    continue
                f = (target - h0) / (h1 - h0) if h1 != h0 else 0.0
                guess = previous + f * (y - previous)
                uu = _newton(prob, guess[:nv], 2.0 * target, guess[nv + 1], "h")[0]
                out[k] = prob.phi(uu), prob.sigma(uu)
            previous, t_prev = y, tau
    return out


@dataclass(frozen=True)
class ReferencePoint:
    """A CMC companion at one H·a from several meshes, Richardson-extrapolated.

    Attributes
    ----------
    family, omega0, c_over_a
        As in :class:`DiscreteCMC`.
    h_times_a : float
        The imposed H·a (dimensionless).
    phi, sigma : float
        Extrapolated φ and σ (dimensionless): the two finest meshes, error ∝ h².
    phi_error, sigma_error : float
        Estimated error of ``phi``, ``sigma``: the larger of the change of the extrapolation
        between the coarser and the finer pair of meshes and of the finest mesh's distance to
        it (with two meshes only the latter).
    edge_lengths : tuple of float
        Target edge lengths of the meshes, units of a, coarse to fine.
    phi_by_mesh, sigma_by_mesh : tuple of float
        φ and σ on each mesh (by differences).
    """

    family: str
    omega0: float
    c_over_a: float
    h_times_a: float
    phi: float
    sigma: float
    phi_error: float
    sigma_error: float
    edge_lengths: tuple
    phi_by_mesh: tuple
    sigma_by_mesh: tuple


def reference_points(family, omega0, h_values, edge_lengths=(0.02, 0.01, 0.005),
                     progress=False):
    """Reference φ, σ of the CMC companions at given H·a, refined and extrapolated.

    Parameters
    ----------
    family : str
        ``"ss"`` or ``"ht"``.
    omega0 : float
        The minimal member; its cell (c/a) is kept.
    h_values : sequence of float
        H·a values (dimensionless). Values beyond the first fold in H on their side have no
        companion on this branch and are left out of the result.
    edge_lengths : sequence of float
        At least two target edge lengths (units of a), coarse to fine, each half the previous
        one for the h² extrapolation to be exact in form.
    progress : bool
        Show a tqdm bar over the meshes.

    Returns
    -------
    tuple of ReferencePoint
    """
    from ..errors import PhasefitError

    edge_lengths = tuple(float(h) for h in edge_lengths)
    if len(edge_lengths) < 2 or any(b >= a for a, b in zip(edge_lengths, edge_lengths[1:])):
        raise PhasefitError(f"reference_points needs at least two edge lengths, coarse to "
                            f"fine, got {edge_lengths!r}")
    meshes = edge_lengths
    if progress:
        from tqdm import tqdm
        meshes = tqdm(edge_lengths, desc=f"{family} meshes", unit="mesh")
    values, prob = [], None
    for h in meshes:
        prob = _problem(family, omega0, h)
        values.append(_fixed_h_sweep(prob, h_values))
    values = np.array(values)                                  # (meshes, points, 2)
    ratio = [(edge_lengths[i] / edge_lengths[i + 1]) ** 2 for i in range(len(edge_lengths) - 1)]
    rich = [values[i + 1] + (values[i + 1] - values[i]) / (ratio[i] - 1)
            for i in range(len(ratio))]
    best = rich[-1]
    error = np.abs(values[-1] - best)
    if len(rich) > 1:
        error = np.maximum(error, np.abs(rich[-1] - rich[-2]))
    points = []
    for k, hval in enumerate(h_values):
        if np.isnan(values[:, k, 0]).any():
            continue
        points.append(ReferencePoint(
            family=prob.family, omega0=prob.omega0, c_over_a=prob.member.c_over_a,
            h_times_a=float(hval), phi=float(best[k, 0]), sigma=float(best[k, 1]),
            phi_error=float(error[k, 0]), sigma_error=float(error[k, 1]),
            edge_lengths=edge_lengths, phi_by_mesh=tuple(float(v) for v in values[:, k, 0]),
            sigma_by_mesh=tuple(float(v) for v in values[:, k, 1])))
    return tuple(points)
