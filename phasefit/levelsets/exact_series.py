"""Fourier level functions of the exact S'-S'' and H'-T surfaces and their accuracy (§3).

The exact member is sampled by its basic-piece mesh (:func:`phasefit.mesh.piece_mesh`, the
Weierstrass parametrization of §2): triangle centroids x_i with unit normals n_i pointing into
the second-listed labyrinth, and areas w_i. A level function with the space group's symmetry,
f = a0 + Σ_{j<N} a_j t_j (the first N terms of :func:`.fourier.cosine_basis` by |k|), is fitted
by linear least squares to

    f(x_i + δ n_i) = δ  for δ in :data:`BAND`   and   ∇f(x_i) · n_i = 1   (area-weighted),

so that f vanishes on the surface and grows into the second labyrinth (its plus side) like
the signed distance in a band about the surface; with a lighter weight (:data:`VOLUME_WEIGHT`)
f is also fitted to the signed distance at a 14³ grid filling the cell, which keeps the
level set free of spurious sheets far from the surface (without it, 12-48 term fits of S'-S''
and H'-T grew extra components). The symmetric basis makes one piece enough: the fit then
holds on every image of the piece. The approximation error is the distance of the exact
surface points from the level set f = 0 (each point projected by Newton steps along ∇f), in
units of a.

Coordinates: the level function's origin is the lattice point Q of the family's prism
(:mod:`phasefit.families`), so exact points are moved by −Q.
"""

from dataclasses import dataclass

import numpy as np

from ..errors import PhasefitError
from ..families import get_family
from ..mesh import piece_mesh
from .fourier import FourierSeries, cosine_basis

#: Offsets along the normal (units of a) at which f is fitted to the signed distance.
BAND = (-0.06, -0.03, 0.0, 0.03, 0.06)
#: Weight of the volume samples relative to the surface samples.
VOLUME_WEIGHT = 0.1

__all__ = ["BAND", "ExactSamples", "exact_samples", "fit_level_function", "distance_to_level",
           "SeriesError", "series_errors", "plot_series_errors"]


@dataclass(frozen=True)
class ExactSamples:
    """Points of an exact member with normals, in level-function coordinates (units of a).

    Attributes
    ----------
    family : str
        ``"ss"`` or ``"ht"``.
    omega0, c_over_a : float
        The member.
    points, normals : (M, 3) ndarray
        Triangle centroids of the piece mesh and unit normals (into the second labyrinth).
    weights : (M,) ndarray
        Triangle areas, units of a².
    vertices : (V, 3) ndarray
        The mesh vertices (exact surface points), for the error.
    """

    family: str
    omega0: float
    c_over_a: float
    points: np.ndarray
    normals: np.ndarray
    weights: np.ndarray
    vertices: np.ndarray


def _group_of(fam):
    return "p4mmm" if fam.n == 4 else "p6mmm"


def exact_samples(family, omega0, edge_length=0.01):
    """Sample the exact member's basic piece (see the module docstring)."""
    fam = get_family(family)
    mesh = piece_mesh(fam, omega0, edge_length)
    q = np.array([-0.5, 0.5, 0.0]) if fam.n == 4 else np.array([0.0, 0.5, 0.0])
    v = mesh.vertices / mesh.a - q
    p = v[mesh.faces]
    cross = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    area = 0.5 * np.linalg.norm(cross, axis=1)
    return ExactSamples(fam.key, float(omega0), float(mesh.c / mesh.a), p.mean(axis=1),
                        cross / (2 * area[:, None]), area, v)


def _volume_targets(samples, n=14):
    """Grid points of the primitive cell and their signed distance to the exact surface
    (nearest centroid among all symmetry and lattice images of the piece; sign from its
    normal: positive in the second labyrinth)."""
    from scipy.spatial import cKDTree

    from .fourier import get_group, lattice_images, point_group

    fam = get_family(samples.family)
    g = get_group(_group_of(fam))
    lat = g.lattice(samples.c_over_a)
    ops = point_group(g)
    pts = np.concatenate([samples.points @ m.T for m in ops])
    nrm = np.concatenate([samples.normals @ m.T for m in ops])
    pts = lattice_images(pts, lat)
    nrm = np.tile(nrm, (27, 1))
    axes = [(np.arange(n) + 0.5) / n] * 3
    y = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3) @ lat
    d, i = cKDTree(pts).query(y)
    return y, np.sign(np.sum((y - pts[i]) * nrm[i], axis=1)) * d


def fit_level_function(samples, n_terms):
    """Least-squares level function with ``n_terms`` cosine terms plus a constant.

    Returns
    -------
    FourierSeries
        Plus side = second-listed labyrinth; ∇f ≈ the unit normal on the surface.
    """
    fam = get_family(samples.family)
    if n_terms < 1:
        raise PhasefitError("need at least one Fourier term")
    if n_terms + 1 > len(samples.points) // 4:
        raise PhasefitError(f"{n_terms} terms need a finer piece mesh (a smaller edge length)")
    terms = cosine_basis(_group_of(fam), samples.c_over_a, n_terms=n_terms)
    x, n, w = samples.points, samples.normals, np.sqrt(samples.weights)
    rows, rhs = [], []
    # f = signed distance on the surface and in a band about it (offsets along the normal
    # well inside the labyrinths' radius): without the band a long series may vanish again
    # away from the surface (spurious sheets).
    for delta in BAND:
        y = x + delta * n
        rows.append(np.column_stack([np.ones(len(y))] + [t(y) for t in terms]) * w[:, None])
        rhs.append(delta * w)
    # ∇t·n for each term at the surface: −Σ_k sin(k·x) (k·n)
    slope = np.column_stack([np.zeros(len(x))] + [
        -(np.sin(x @ t.k.T) * (n @ t.k.T)).sum(axis=1) for t in terms])
    # ...and the signed distance at points filling the cell, so that f keeps its sign inside
    # each labyrinth (total weight VOLUME_WEIGHT times the surface's: enough to keep the
    # topology exact, small enough not to pull the surface towards the distance's kinks).
    y, dist = _volume_targets(samples)
    wv = np.full(len(y), np.sqrt(VOLUME_WEIGHT * samples.weights.sum() / len(y)))
    rows.append(np.column_stack([np.ones(len(y))] + [t(y) for t in terms]) * wv[:, None])
    rhs.append(dist * wv)
    a = np.vstack(rows + [slope * w[:, None]])
    b = np.concatenate(rhs + [w])
    coef, *_ = np.linalg.lstsq(a, b, rcond=None)
    return FourierSeries(_group_of(fam), samples.c_over_a, terms, coef[1:], coef[0])


def distance_to_level(series, points, steps=40, max_step=0.02):
    """Distance of each point from the level set f = 0, units of a.

    Newton projection along ∇f with steps capped at ``max_step`` (so a point far from the
    level walks towards it instead of jumping); the distance is that to the point reached.
    A point that has not reached f = 0 (|f|/|∇f| > 1e-9 a) after ``steps`` is reported as inf.
    """
    x = np.array(points, float)
    for _ in range(steps):
        f, g, _ = series.derivatives(x)
        step = (f / np.maximum(np.sum(g * g, axis=1), 1e-300))[:, None] * g
        length = np.linalg.norm(step, axis=1, keepdims=True)
        x = x - step * np.minimum(1.0, max_step / np.maximum(length, 1e-300))
    f, g, _ = series.derivatives(x)
    d = np.linalg.norm(x - points, axis=1)
    return np.where(np.abs(f) / np.linalg.norm(g, axis=1) > 1e-9, np.inf, d)


@dataclass(frozen=True)
class SeriesError:
    """Approximation error of an N-term level function of an exact member.

    Attributes
    ----------
    n_terms : int
        Cosine terms (the constant not counted).
    k_max : float
        |k| of the last term, units of 1/a.
    max_distance, rms_distance : float
        Largest and area-weighted RMS distance of the exact surface points (mesh vertices,
        centroids) from f = 0, units of a.
    """

    n_terms: int
    k_max: float
    max_distance: float
    rms_distance: float


def series_errors(family, omega0, terms=(2, 4, 8, 12, 16, 24, 32), edge_length=0.01):
    """The error table of :func:`fit_level_function` as the number of terms grows."""
    s = exact_samples(family, omega0, edge_length)
    rows = []
    for n in terms:
        f = fit_level_function(s, n)
        dv = distance_to_level(f, s.vertices)
        dc = distance_to_level(f, s.points)
        rows.append(SeriesError(n, f.terms[-1].norm, float(max(dv.max(), dc.max())),
                                float(np.sqrt(np.average(dc ** 2, weights=s.weights)))))
    return rows


def plot_series_errors(rows, title="", fig=None):
    """Log plot of the largest and RMS distance against the number of terms."""
    import matplotlib.pyplot as plt

    if fig is None:
        fig = plt.figure(figsize=(5.6, 4.2))
    fig.set_layout_engine("constrained")         # the y label inside the saved figure
    ax = fig.add_subplot(111)
    n = [r.n_terms for r in rows]
    ax.semilogy(n, [r.max_distance for r in rows], "o-", label="largest distance")
    ax.semilogy(n, [r.rms_distance for r in rows], "s--", label="RMS distance")
    ax.set_xlabel("number of Fourier terms N")
    ax.set_ylabel("distance of exact points from f = 0 (units of a)")
    ax.set_title(title)
    ax.legend()
    return fig
