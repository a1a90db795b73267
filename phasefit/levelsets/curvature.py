"""Mean curvature of a level surface f = 0 (paper eqs. 3.4-3.5) and its distribution.

Sign convention
---------------
``mean_curvature`` returns H = G / (2 |∇f|³) with G of eq. 3.5, i.e. H = ½ ∇·(∇f/|∇f|):
H > 0 where the surface is curved around the minus side {f < 0} (its mean-curvature vector
points into the minus side); for f = |r|² − R² it is +1/R, for a cylinder f = x² + y² − R²
+1/(2R), for a plane 0. With the second-listed labyrinth (S'' / T) on the plus side (as in
:mod:`.topology`), the labyrinth convention — H·a > 0 when the mean-curvature vector points into
the second-listed labyrinth — is the negative of this H (:func:`to_labyrinth_convention`).

The discrete check
------------------
:func:`cotangent_mean_curvature` estimates H at the vertices of a periodic mesh from the
cotangent Laplacian of the vertex positions (Δx = −2 H n, Meyer et al. 2003), with the
vertex normal n pointing into the plus side, independent of f's derivatives.
"""

import numpy as np

__all__ = ["mean_curvature", "numerator_g", "to_labyrinth_convention",
           "cotangent_mean_curvature", "vertex_normals", "patch_average", "CurvatureDistribution",
           "curvature_distribution"]


def numerator_g(grad, hess):
    """G of eq. 3.5 from the gradient (..., 3) and Hessian (..., 3, 3), written out as printed."""
    fx, fy, fz = np.moveaxis(grad, -1, 0)
    fxx, fyy, fzz = hess[..., 0, 0], hess[..., 1, 1], hess[..., 2, 2]
    fxy, fxz, fyz = hess[..., 0, 1], hess[..., 0, 2], hess[..., 1, 2]
    return ((fy ** 2 + fz ** 2) * fxx - fx * (fy * fxy + fz * fxz)
            + (fz ** 2 + fx ** 2) * fyy - fy * (fx * fxy + fz * fyz)
            + (fx ** 2 + fy ** 2) * fzz - fz * (fx * fxz + fy * fyz))


def mean_curvature(derivatives, points):
    """H of the level surface through ``points`` (eq. 3.4: 2H = G / |∇f|³), units of 1/a.

    Parameters
    ----------
    derivatives : callable or object with ``.derivatives``
        Returns (f, grad, hess) at points (..., 3) — e.g. a FourierSeries.
    points : (..., 3) array_like
        Points (units of a); H is that of the level set of f through each point.
    """
    d = getattr(derivatives, "derivatives", derivatives)
    _, grad, hess = d(np.asarray(points, float))
    return numerator_g(grad, hess) / (2.0 * np.linalg.norm(grad, axis=-1) ** 3)


def to_labyrinth_convention(h):
    """H in the labyrinth convention (positive towards the second-listed labyrinth = plus side)."""
    return -np.asarray(h)


def vertex_normals(mesh):
    """Area-weighted unit vertex normals of a LevelMesh (pointing into the plus side)."""
    p = mesh.unwrapped
    cross = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    n = np.zeros_like(mesh.vertices)
    for k in range(3):
        np.add.at(n, mesh.faces[:, k], cross)
    return n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)


def cotangent_mean_curvature(mesh):
    """Discrete H at each vertex of a periodic LevelMesh, from the cotangent Laplacian.

    Uses each triangle's unwrapped corners, so edges across the cell faces are right. The
    vertex area is one third of the adjacent triangles' areas (barycentric).

    Returns
    -------
    h : (V,) ndarray
        H at the vertices, units of 1/a, in the convention of :func:`mean_curvature`.
    area : (V,) ndarray
        The vertex areas (for area-weighted statistics), units of a².
    """
    p = mesh.unwrapped                                     # (F, 3, 3)
    f = mesh.faces
    lap = np.zeros_like(mesh.vertices)
    area = np.zeros(len(mesh.vertices))
    tri_area = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
    for k in range(3):
        i, j, m = k, (k + 1) % 3, (k + 2) % 3
        u, v = p[:, j] - p[:, i], p[:, m] - p[:, i]
        # cot of the angle at corner i weights the opposite edge (j, m)
        cot = np.sum(u * v, axis=1) / np.maximum(np.linalg.norm(np.cross(u, v), axis=1), 1e-300)
        edge = p[:, m] - p[:, j]
        np.add.at(lap, f[:, j], 0.5 * cot[:, None] * edge)
        np.add.at(lap, f[:, m], -0.5 * cot[:, None] * edge)
        np.add.at(area, f[:, k], tri_area / 3.0)
    lap /= np.maximum(area, 1e-300)[:, None]
    h = -0.5 * np.sum(lap * vertex_normals(mesh), axis=1)
    return h, area


class CurvatureDistribution:
    """Area-weighted distribution of H over a meshed level surface (H at triangle centroids).

    Attributes
    ----------
    h : (F,) ndarray
        H of the level set through each triangle's centroid, eq. 3.4, units of 1/a.
    weight : (F,) ndarray
        Triangle areas, units of a².
    """

    def __init__(self, h, weight):
        self.h = np.asarray(h, float)
        self.weight = np.asarray(weight, float)

    @property
    def mean(self):
        """Area-weighted mean H, units of 1/a."""
        return float(np.average(self.h, weights=self.weight))

    @property
    def std(self):
        """Area-weighted standard deviation of H, units of 1/a."""
        return float(np.sqrt(np.average((self.h - self.mean) ** 2, weights=self.weight)))

    @property
    def spread(self):
        """std / |mean| (the CMC criterion; inf when the mean vanishes)."""
        return self.std / abs(self.mean) if self.mean != 0 else np.inf

    def histogram(self, bins=40):
        """(counts as area fractions, bin edges in 1/a)."""
        counts, edges = np.histogram(self.h, bins=bins, weights=self.weight)
        return counts / self.weight.sum(), edges


def curvature_distribution(series, mesh):
    """H over the surface of ``mesh`` (a LevelMesh of ``series``), area-weighted."""
    p = mesh.unwrapped
    area = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
    return CurvatureDistribution(mean_curvature(series, p.mean(axis=1)), area)


def patch_average(mesh, values, weights, centres, radius):
    """Weighted averages of vertex ``values`` over balls of ``radius`` around ``centres``.

    Distances are taken to the nearest periodic image (27 neighbouring cells), so a ball
    crossing the cell's faces is complete. The cotangent estimate converges only in such
    averages, not vertex by vertex, on marching-cubes meshes (irregular triangles).

    Parameters
    ----------
    mesh : LevelMesh
    values : (V,) or list of (V,) arrays
    weights : (V,) array (e.g. vertex areas)
    centres : (C, 3) array, units of a
    radius : float, units of a

    Returns
    -------
    (C,) or (len(values), C) ndarray
    """
    lat = mesh.lattice
    inv = np.linalg.inv(lat)
    vals = np.atleast_2d(np.asarray(values, float))
    out = np.empty((len(vals), len(centres)))
    for c_i, c in enumerate(np.asarray(centres, float)):
        frac = (mesh.vertices - c) @ inv
        frac -= np.rint(frac)
        dist = np.full(len(frac), np.inf)
        for shift in np.ndindex(3, 3, 3):
            dist = np.minimum(dist, np.linalg.norm((frac + np.array(shift) - 1) @ lat, axis=1))
        w = weights * (dist < radius)
        out[:, c_i] = vals @ w / w.sum()
    return out[0] if np.ndim(values) == 1 else out
