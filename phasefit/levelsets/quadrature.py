"""Area, volume and surface integrals of a level surface f = 0 to ~1e-9, on a periodic grid.

Why not the marching-cubes mesh: its area is only O(h²) accurate (~1e-3 at usable grids),
too coarse to check dA/dV = 2H or a σ to 2e-4. Instead every integral is a smooth periodic
integral over the cell, which the trapezoidal rule on a uniform grid computes spectrally:

* d(x) is the signed distance from x to the surface (closest point y(x), positive on the plus
  side {f > 0}), found by Newton's method on the Lagrange conditions of the nearest point;
* within the tube around the surface the volume element is dV = J(y, d) dA(y) dd, with the
  Steiner factor J = 1 + 2 H d + K d² (H = ½ ∇·(∇f/|∇f|) and K the mean and Gaussian
  curvature at y), exactly — so with a normalised Gaussian δ_ε of width ε,

      ∫_S g dA = ∫_cell g(y(x)) δ_ε(d(x)) / J(y(x), d(x)) dV        (exact for any ε),

  as long as the tube of radius ~6ε does not reach the surface's focal points (its reach);
* the volume of the plus side uses a smoothed step Θ_ε(d) = ½ (1 + erf(d/ε)); since the
  tube's cross-section area is exactly quadratic in d, the smoothing bias is exactly
  proportional to ε², and two widths ε and ε/√2 remove it (Richardson, exact).

Three widths (ε, ε 2^-1/4, ε/√2) give the area three times and φ by two Richardson pairs;
the differences measure what is left (reach, grid) and are reported. The Gaussian sums
without the Steiner factor carry (ε²/2) ∫ K dA = π χ ε², a Gauss-Bonnet check of χ. The grid
is reduced by the point group: one representative per orbit of grid points, with its orbit
size as weight (the grid i/n is mapped onto itself by every operation), so the work is ~1/24
(P6/mmm) or ~1/16 (P4/mmm) of the cell's.

Lengths in units of a.
"""

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..errors import PhasefitError
from .fourier import get_group, point_group

__all__ = ["SymmetricGrid", "symmetric_grid", "closest_points", "SurfaceQuadrature",
           "surface_quadrature", "fitting_quadrature", "DEFAULT_WIDTH", "MIN_WIDTH"]

#: Default smoothing width ε (units of a).
DEFAULT_WIDTH = 0.02
#: The narrowest width :func:`fitting_quadrature` tries (grid spacing 0.0025 a).
MIN_WIDTH = 0.005
#: Grid spacing as a fraction of ε (the narrowest width used is ε/√2 = 1.4 spacings).
SPACING = 0.5
#: Points with |d| > TUBE·ε carry Gaussian weights below e^-36 and are left out.
TUBE = 6.0


@dataclass(frozen=True)
class SymmetricGrid:
    """The cell's grid points (i/n0, j/n1, k/n2), one per orbit of the point group.

    Attributes
    ----------
    lattice : (3, 3) ndarray
        Lattice translations (rows), units of a.
    shape : tuple of int
        Grid shape (n0, n1, n2), n0 = n1.
    points : (R, 3) ndarray
        Cartesian positions of the orbit representatives, units of a.
    counts : (R,) ndarray
        Orbit sizes (sum = n0 n1 n2).
    """

    lattice: np.ndarray
    shape: tuple
    points: np.ndarray
    counts: np.ndarray

    def stretched(self, c_over_a):
        """The same grid (same orbits) in the cell of another c/a: Z scaled, X and Y kept."""
        lat = self.lattice.copy()
        scale = c_over_a / lat[2, 2]
        lat[2, 2] = c_over_a
        return SymmetricGrid(lat, self.shape, self.points * np.array([1.0, 1.0, scale]),
                             self.counts)

    @property
    def cell_volume(self):
        """Primitive-cell volume, units of a³."""
        return float(abs(np.linalg.det(self.lattice)))

    @property
    def point_volume(self):
        """Volume per grid point, units of a³."""
        return self.cell_volume / float(np.prod(self.shape))


def symmetric_grid(group, c_over_a, spacing):
    """The symmetry-reduced grid of one primitive cell with about ``spacing`` between points.

    Parameters
    ----------
    group : str or SpaceGroup
    c_over_a : float
    spacing : float
        Grid spacing, units of a.
    """
    g = get_group(group)
    lat = g.lattice(c_over_a)
    n_plane = int(np.ceil(1.0 / spacing))
    shape = (n_plane, n_plane, int(np.ceil(c_over_a / spacing)))
    if np.prod(shape, dtype=float) > 64e6:
        raise PhasefitError(f"grid {shape} is too large; use a wider smoothing")
    frac, counts = _orbits(g.key, shape)
    return SymmetricGrid(lat, shape, frac @ lat, counts)


@lru_cache(maxsize=16)
def _orbits(key, shape):
    """Orbit representatives (fractional coordinates) and orbit sizes of the grid ``shape``.

    They depend on the group and the grid's shape only, not on c/a (the operations are the
    same integer matrices on the lattice for every c/a): a branch of solves at one c/a
    builds them once instead of once per solve (0.8 s each on a fine grid).
    """
    g = get_group(key)
    lat = g.lattice(1.0)
    n = np.array(shape)
    idx = np.stack(np.meshgrid(*[np.arange(k) for k in shape], indexing="ij"), -1).reshape(-1, 3)
    orbit_key = np.full(len(idx), np.iinfo(np.int64).max)
    inv = np.linalg.inv(lat)
    for r in point_group(g):
        m = lat @ r.T @ inv                      # fractional coordinates: u' = u m
        mi = np.rint(m).astype(np.int64)
        if not np.allclose(m, mi, atol=1e-9):
            raise RuntimeError("point-group operation is not integral on the lattice")
        image = (idx @ (mi * n[None, :] // n[:, None])) % n      # n0 = n1 where mi mixes them
        orbit_key = np.minimum(orbit_key, np.ravel_multi_index(image.T, shape))
    reps, counts = np.unique(orbit_key, return_counts=True)
    frac = np.stack(np.unravel_index(reps, shape), -1) / n
    counts = counts.astype(float)
    frac.setflags(write=False)           # shared by every grid of this shape
    counts.setflags(write=False)
    return frac, counts


#: Bound on the Newton error constant κ of :func:`closest_points` (units of 1/a): the surfaces
#: here have a reach of at least 6 ε ≥ 0.03 a, so principal curvatures below 35/a. Measured
#: against iterating on to a step below 1e-12 a (24-term H'-T members at ω0 0.526 and 0.3,
#: the 36-term S'-S'' member; cold and warm starts): the nearest points moved by at most
#: 1.3e-12 a along the surface, the distances d by 1.4e-16 a.
NEWTON_CURVATURE = 100.0


def closest_points(series, x, iterations=12, tol=1e-12, start=None):
    """Closest points y on f = 0 and signed distances d (plus side positive), for points x.

    Newton's method on the Lagrange conditions of min |y − x|² subject to f(y) = 0,
    y − x + λ ∇f(y) = 0 and f(y) = 0 (quadratic convergence), started from two projections
    along ∇f (or from ``start`` = (y, λ) of a nearby surface: the previous Gauss-Newton
    iterate); converged when the error the last step leaves is below ``tol`` (units of a).

    Newton's error after a step of length L is about κ L² (κ of the order of the surface's
    curvature); a point is taken as converged once L² · :data:`NEWTON_CURVATURE` < ``tol``
    (L < 1e-7 a for the default ``tol``), one iteration before its step itself would fall
    below ``tol`` (a quarter of the evaluations with a warm start). The final projection
    along ∇f then puts y on f = 0 to second order.

    Returns
    -------
    y : (M, 3) ndarray
    d : (M,) ndarray
    converged : (M,) bool ndarray
    lam : (M,) ndarray
        The Lagrange multipliers (for a warm start).
    """
    x = np.asarray(x, float)
    if start is not None:
        y, lam = start[0].copy(), start[1].copy()
    else:
        y = x.copy()
        for _ in range(2):
            f, g = series.value_gradient(y)
            y = y - (f / np.sum(g * g, axis=1))[:, None] * g
        f, g = series.value_gradient(y)
        lam = np.sum((x - y) * g, axis=1) / np.sum(g * g, axis=1)
    done = np.zeros(len(x), bool)
    active = np.arange(len(x))
    eye = np.eye(3)
    for _ in range(iterations):
        f, g, hess = series.derivatives(y[active])
        m = np.zeros((len(active), 4, 4))
        m[:, :3, :3] = eye + lam[active, None, None] * hess
        m[:, :3, 3] = g
        m[:, 3, :3] = g
        rhs = np.concatenate([-(y[active] - x[active] + lam[active, None] * g), -f[:, None]], 1)
        step = np.linalg.solve(m, rhs[..., None])[..., 0]
        # a step longer than a tenth of a would leave the point's own sheet: cap it
        length = np.linalg.norm(step[:, :3], axis=1)
        scale = np.minimum(1.0, 0.1 / np.maximum(length, 1e-300))
        y[active] += step[:, :3] * scale[:, None]
        lam[active] += step[:, 3] * scale
        small = length * length * NEWTON_CURVATURE < tol
        done[active[small]] = True
        active = active[~small]
        if not len(active):
            break
    f, g = series.value_gradient(y)
    y = y - (f / np.sum(g * g, axis=1))[:, None] * g
    n = g / np.linalg.norm(g, axis=1, keepdims=True)
    return y, np.sum((x - y) * n, axis=1), done, lam


@dataclass(frozen=True)
class SurfaceQuadrature:
    """A quadrature rule on the surface f = 0 in one primitive cell, with the cell's measures.

    Attributes
    ----------
    points : (M, 3) ndarray
        Nodes on the surface, units of a.
    weights : (M,) ndarray
        Area weights, units of a² (their sum is the area per cell).
    area : float
        Surface area per primitive cell, units of a².
    phi_plus : float
        Volume fraction of the plus side {f > 0}.
    area_check : float
        |area at width ε − area at width ε/√2| / area: what the two widths leave (~1e-8
        when the tube is inside the reach; larger near a topological transition).
    phi_check : float
        |φ from the widths (ε, ε/√2) − φ from (ε 2^-1/4, ε/√2)|: the same for the volume.
    chi_estimate : float
        χ of the surface per cell from the smoothing bias without the Steiner factor
        (∫ K dA = 2πχ; an integer to ~1e-6 when resolved): a check of the quadrature.
    width : float
        ε, units of a.
    """

    points: np.ndarray
    weights: np.ndarray
    area: float
    phi_plus: float
    area_check: float
    phi_check: float
    chi_estimate: float
    width: float
    band: tuple = None

    def mean(self, values):
        """Area-weighted mean of ``values`` at the nodes."""
        return float(np.dot(self.weights, values) / self.area)


def _curvatures(series, y):
    """H = ½ ∇·n and K (Gaussian) of the level set through ``y``, and |∇f|."""
    from .curvature import numerator_g

    _, g, hess = series.derivatives(y)
    gn = np.linalg.norm(g, axis=1)
    h = numerator_g(g, hess) / (2.0 * gn ** 3)
    adj = np.empty_like(hess)             # adjugate (cofactor transpose) of the Hessian
    for i in range(3):
        for j in range(3):
            r = [k for k in range(3) if k != j]
            c = [k for k in range(3) if k != i]
            adj[:, i, j] = (-1) ** (i + j) * (hess[:, r[0], c[0]] * hess[:, r[1], c[1]]
                                              - hess[:, r[0], c[1]] * hess[:, r[1], c[0]])
    k = np.einsum("ni,nij,nj->n", g, adj, g) / gn ** 4
    return h, k


def surface_quadrature(series, grid=None, width=DEFAULT_WIDTH, previous=None, strict=True):
    """Surface quadrature, area and plus-side volume fraction of the level set of ``series``.

    Parameters
    ----------
    series : FourierSeries
    grid : SymmetricGrid, optional
        Built from ``width`` (spacing :data:`SPACING` ε) when not given.
    width : float
        Smoothing width ε, units of a.
    previous : SurfaceQuadrature, optional
        The quadrature of a nearby surface on the same grid: its nearest points start the
        Newton iterations (several times faster).
    strict : bool
        Raise when a nearest point that carries weight has not converged; otherwise leave
        such nodes out (for the solver's working quadrature, where weights only weight).

    Returns
    -------
    SurfaceQuadrature
    """
    from scipy.special import erf

    if grid is None:
        grid = symmetric_grid(series.group, series.c_over_a, SPACING * width)
    x = grid.points
    f, g = series.value_gradient(x)
    rough = f / np.maximum(np.linalg.norm(g, axis=1), 1e-300)
    band = np.abs(rough) < 1.5 * TUBE * width
    if not band.any():
        raise PhasefitError("the level function has no zero in the cell (no surface)")
    index = np.nonzero(band)[0]
    start = None
    if previous is not None and previous.band is not None:
        old_index, old_y, old_lam = previous.band
        pos = np.searchsorted(old_index, index)
        pos = np.minimum(pos, len(old_index) - 1)
        hit = old_index[pos] == index
        f_b, g_b = f[band], g[band]
        y0 = x[band] - (f_b / np.sum(g_b * g_b, axis=1))[:, None] * g_b
        lam0 = np.sum((x[band] - y0) * g_b, axis=1) / np.sum(g_b * g_b, axis=1)
        y0[hit], lam0[hit] = old_y[pos[hit]], old_lam[pos[hit]]
        start = (y0, lam0)
    y, d, ok, lam = closest_points(series, x[band], start=start)
    # Far from the surface Newton may settle on a stationary point that is not the nearest;
    # the side is never in doubt there (the sign of f), and no weight depends on d.
    # A point whose iteration has not settled is far from the surface (near it Newton
    # converges quadratically), so it is treated as far when f/|∇f| says so too.
    far = (np.abs(d) >= TUBE * width) | (~ok & (np.abs(rough[band]) >= 3.0 * width))
    ok = ok | far
    if strict and np.any(np.sign(d[~far]) != np.sign(f[band][~far])):
        raise PhasefitError("closest points on the wrong side of the surface (the tube of "
                            f"width {TUBE * width:g} a crosses the surface's medial axis)")
    d = np.where(far, np.sign(f[band]) * np.maximum(np.abs(d), TUBE * width), d)
    # (non-strict) a point near the surface whose nearest point failed, or landed on the
    # wrong side, keeps f/|∇f| as its distance: its step Θ stays on the right side
    bad = ~far & (~ok | (np.sign(d) != np.sign(f[band])))
    d = np.where(bad, rough[band], d)
    ok = ok & ~bad
    counts = grid.counts[band]
    dv = grid.point_volume
    h, k = _curvatures(series, y)
    widths = (width, width * 2.0 ** -0.25, width / np.sqrt(2.0))
    areas, volumes, raw = [], [], []
    for eps in widths:
        gauss = np.exp(-(d / eps) ** 2) / (np.sqrt(np.pi) * eps)
        jac = 1.0 + 2.0 * h * d + k * d * d
        areas.append(dv * np.sum(counts * gauss / jac))
        raw.append(dv * np.sum(counts * gauss))
        volumes.append(dv * (np.sum(counts * 0.5 * (1.0 + erf(d / eps)))
                             + np.sum(grid.counts[~band] * (rough[~band] > 0))))
    eps = width
    weights = dv * counts * np.exp(-(d / eps) ** 2) / (np.sqrt(np.pi) * eps) \
        / (1.0 + 2.0 * h * d + k * d * d)
    keep = weights > 1e-14 * weights.max()
    if not ok[keep & (np.abs(d) < 4 * eps)].all():
        if strict:
            raise PhasefitError("closest points did not converge near the surface")
        keep &= ok
    area = areas[2]
    # Σ δ_ε(d) dV = A + (ε²/2) ∫K dA; ∫K dA = 2πχ (Gauss-Bonnet, per cell).
    chi = (raw[0] - raw[2]) / (np.pi * (widths[0] ** 2 - widths[2] ** 2))
    phi = (2.0 * volumes[2] - volumes[0]) / grid.cell_volume
    # the same extrapolation from the two narrower widths (ε² ratio 1/√2)
    r = 2.0 ** -0.5
    phi_fine = (volumes[2] - r * volumes[1]) / (1.0 - r) / grid.cell_volume
    return SurfaceQuadrature(points=y[keep], weights=weights[keep], area=float(area),
                             phi_plus=float(phi), area_check=float(abs(areas[0] - areas[2]) / area),
                             phi_check=float(abs(phi - phi_fine)),
                             chi_estimate=float(chi), width=float(width),
                             band=(index, y, lam))


def fitting_quadrature(series, width=DEFAULT_WIDTH, min_width=MIN_WIDTH):
    """:func:`surface_quadrature` at the widest width ≤ ``width`` (steps of √2) whose tube
    fits inside the surface's reach (thin necks and struts need narrower tubes).

    Parameters
    ----------
    series : FourierSeries
    width : float
        The widest width tried, units of a.
    min_width : float
        The narrowest width tried (at least :data:`MIN_WIDTH`), units of a: each √2 step
        doubles the nodes' density per unit area of the surface (the grid gets finer with it),
        so a caller that would rather give up than wait can stop earlier.

    Raises
    ------
    PhasefitError
        When even ``min_width`` does not fit (a surface at or near a topological transition).
    """
    min_width = max(float(min_width), MIN_WIDTH)
    while True:
        try:
            return surface_quadrature(series, width=width)
        except PhasefitError as err:
            # the tolerance lets 0.02 a reach 0.005 a: four √2 steps land 1 ulp below it
            if width / np.sqrt(2.0) < min_width * (1.0 - 1e-9):
                raise PhasefitError(
                    "the surface has a neck or a wall too thin for the quadrature (reach below "
                    f"{TUBE * width:g} a): it is at or close to a topological transition, or "
                    "the series has too few terms for it") from err
            width /= np.sqrt(2.0)
