"""The Fourier level-set CMC problem: the level function, its curvature and its state.

The model
---------
A level function f = a0 + Σ_j a_j t_j (the first N terms of
:func:`phasefit.levelsets.cosine_basis`, at the member's fixed c/a) starts from the Fourier
series of the exact minimal surface (:func:`phasefit.levelsets.fit_level_function`, plus side
= the second-listed labyrinth). A companion with mean curvature H0 minimises

    E(a, H0) = ∫_S (H − H0)² dA

over the coefficients (:func:`.fourier_solve.solve_cmc`; the surface integral by the spectrally
accurate quadrature of :mod:`phasefit.levelsets.quadrature`). The Jacobian is analytic
(:func:`curvature_jacobian`): for a change δa_j the surface point y moves along the normal by
−t_j(y)/|∇f| and H changes there by ∂H/∂a_j + (n·∇H)(−t_j/|∇f|), with the third derivatives of
f in ∇H.

A truncated series cannot have exactly constant H; the area-weighted spread std(H)/|mean H|
says how close it is, and a solution above :data:`SPREAD_BOUND` is reported as not converged.

Interior floor
--------------
E only sees f near its zero set. With many terms nothing in it keeps f from sinking to zero
deep inside a labyrinth, where a spurious pocket would then appear. One-sided rows hold
s·f(x) ≥ τ at grid points well inside each side (:func:`interior_floor`, τ a tenth of what
a linear f would have there); they are zero at any solution that keeps them.

Sign convention
---------------
Internally H is that of :mod:`phasefit.levelsets.curvature` (½ ∇·(∇f/|∇f|), positive when
curved around the minus side); results are in the labyrinth convention (H·a > 0 when the
mean-curvature vector points into the second-listed labyrinth S'' / T, the plus side):
h_times_a = −H a. Then dA/dV_T = 2H exactly for a CMC surface, with V_T the second
labyrinth's volume.

Lengths in units of a.
"""

import functools
from dataclasses import dataclass, field

import numpy as np

from ..families import get_family
from ..levelsets import (FourierSeries, Term, exact_samples, fit_level_function, lattice_images,
                         surface_quadrature, symmetric_grid)

__all__ = ["single_blas_thread", "SPREAD_BOUND", "DEFAULT_TERMS", "CMCState", "curvature_jacobian",
           "starting_series",
           "with_coefficients", "measure_surface", "cmc_state", "interior_floor"]

#: Largest accepted std(H)/|mean H| over the surface.
SPREAD_BOUND = 0.01

#: Fourier terms by default, as the 1 % spread bound needs them near H = 0 (measured at H = 0
#: on the right branches: std(H)·a 8e-5 for H'-T with 24 terms; S'-S'' 4.2e-3 with 24,
#: 3e-4 with 36, so that |H a| ≥ 0.04 meets the bound).
DEFAULT_TERMS = {"ht": 24, "ss": 36}

#: The interior floor (:func:`interior_floor`): grid spacing and least distance from the
#: surface (units of a), τ / (d g), and the weight of a shortfall in the solver's merit
#: (units 1/f²; a shortfall of 1e-3 then costs 1e-2, far above E at any usable solution, so
#: the floor acts as a wall).
FLOOR_SPACING, FLOOR_DISTANCE, FLOOR_FRACTION, FLOOR_WEIGHT = 0.05, 0.06, 0.1, 1e4


def single_blas_thread(func):
    """Run ``func`` with the BLAS library on one thread: its numbers then do not depend on
    the machine's thread count or settings, and it runs faster.

    A multithreaded BLAS splits long sums across threads, so the last digits of a dot product
    change with the thread count (measured: the curvature Jacobian's largest entry moved in
    the 15th digit between 1 and 2 OpenBLAS threads). The Gauss-Newton step's acceptance and
    the arclength step's halving are decisions on such numbers, so a whole branch could take
    another path. The solver's matrices are too small to gain from threads anyway (measured
    on 2 shared cores: the Jacobian of 21 503 nodes took 1.2 s of CPU with 2 threads,
    0.15 s with 1). Nested calls are free.
    """
    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        from threadpoolctl import threadpool_limits

        with threadpool_limits(limits=1, user_api="blas"):
            return func(*args, **kwargs)
    return wrapper


@single_blas_thread
def starting_series(family, omega0, n_terms=None, edge_length=0.01):
    """The N-term Fourier level function of the exact member (plus side = second labyrinth).

    ``n_terms`` defaults to :data:`DEFAULT_TERMS` of the family.
    """
    if n_terms is None:
        n_terms = DEFAULT_TERMS[get_family(family).key]
    return fit_level_function(exact_samples(family, omega0, edge_length), n_terms)


def _wave_to_term(series):
    """(waves × terms) 0/1 matrix: which term each wave vector belongs to."""
    sizes = [len(t.k) for t in series.terms]
    m = np.zeros((sum(sizes), len(sizes)))
    m[np.arange(sum(sizes)), np.repeat(np.arange(len(sizes)), sizes)] = 1.0
    return m


#: Points per block in :func:`curvature_jacobian` (its temporaries are (points × terms) arrays).
JACOBIAN_BLOCK = 1024


def curvature_jacobian(series, y):
    """H at surface points ``y`` and its derivatives with respect to the coefficients.

    Parameters
    ----------
    series : FourierSeries
    y : (M, 3) ndarray
        Points on f = 0, units of a.

    Returns
    -------
    h : (M,) ndarray
        H (convention of :mod:`phasefit.levelsets.curvature`), units of 1/a.
    dh : (M, N + 1) ndarray
        dH/da at the moving surface point; column 0 is the constant a0.
    normal_speed : (M, N + 1) ndarray
        The surface's displacement along ∇f/|∇f| per unit change of each coefficient
        (−t_j/|∇f|), units of a.
    """
    y = np.asarray(y, float)
    if not series.separable:
        return _wave_curvature_jacobian(series, y)
    h = np.empty(len(y))
    dh = np.empty((len(y), len(series.terms) + 1))
    speed = np.empty_like(dh)
    for lo in range(0, len(y), JACOBIAN_BLOCK):     # pointwise: blocks bound the temporaries
        part = slice(lo, lo + JACOBIAN_BLOCK)
        h[part], dh[part], speed[part] = _jacobian_block(series, y[part])
    return h, dh, speed


def _mean_curvature(g, hess):
    """|∇f|, the unit normal, tr Hess, Hess·∇f, G = |∇f|² tr Hess − ∇f·Hess·∇f and the mean
    curvature H = G / (2|∇f|³) of the level surface, from ∇f (N, 3) and Hess f (N, 3, 3)."""
    gn = np.linalg.norm(g, axis=1)
    tr = np.trace(hess, axis1=1, axis2=2)
    hg = np.einsum("nij,nj->ni", hess, g)
    big_g = gn ** 2 * tr - np.sum(g * hg, axis=1)
    return gn, g / gn[:, None], tr, hg, big_g, big_g / (2.0 * gn ** 3)


def _multi_index(*axes):
    m = [0, 0, 0]
    for a in axes:
        m[a] += 1
    return tuple(m)


def _jacobian_block(series, y):
    """:func:`curvature_jacobian` at a block of points, from one :class:`Jet` of them."""
    jet = series.jet(y)

    def f_d(*axes):
        return jet.function(_multi_index(*axes))

    def t_d(*axes):
        return jet.terms(_multi_index(*axes))

    g = np.stack([f_d(a) for a in range(3)], axis=1)
    hess = np.empty((len(y), 3, 3))
    for a in range(3):
        for b in range(a, 3):
            hess[:, a, b] = hess[:, b, a] = f_d(a, b)
    third = np.empty((len(y), 3, 3, 3))                 # symmetric: 10 distinct components
    for a in range(3):
        for b in range(a, 3):
            for c in range(b, 3):
                value = f_d(a, b, c)
                for i, j, m in {(a, b, c), (a, c, b), (b, a, c), (b, c, a), (c, a, b),
                                (c, b, a)}:
                    third[:, i, j, m] = value
    gn, n, tr, hg, big_g, h = _mean_curvature(g, hess)
    # each term t_j's value, gradient and Hessian (unit coefficient), (N, T) each
    t0 = t_d()
    t1 = [t_d(a) for a in range(3)]
    t2 = {(a, b): t_d(a, b) for a in range(3) for b in range(a, 3)}
    g_t = sum(g[:, a, None] * t1[a] for a in range(3))             # g·∇t_j
    hg_t = sum(hg[:, a, None] * t1[a] for a in range(3))           # (H g)·∇t_j
    lap_t = t2[(0, 0)] + t2[(1, 1)] + t2[(2, 2)]
    g_hess_t_g = sum((1.0 if a == b else 2.0) * (g[:, a] * g[:, b])[:, None] * t2[(a, b)]
                     for (a, b) in t2)                              # gᵀ (∇∇t_j) g
    # change of G = |g|² tr H − gᵀ H g and of |g|²/2 at a fixed point, per unit a_j
    d_big_g = 2.0 * tr[:, None] * g_t + (gn ** 2)[:, None] * lap_t - 2.0 * hg_t - g_hess_t_g
    dh_fixed = d_big_g / (2.0 * gn ** 3)[:, None] - 3.0 * (h / gn ** 2)[:, None] * g_t
    # n·∇H from the third derivatives of f
    n_grad_lap = np.einsum("na,nabb->n", n, third)
    n_t_gg = np.einsum("nabc,na,nb,nc->n", third, n, g, g)
    hhg = np.einsum("nij,nj->ni", hess, hg)
    n_grad_g = (2.0 * np.sum(hg * n, axis=1) * tr + gn ** 2 * n_grad_lap
                - 2.0 * np.sum(hhg * n, axis=1) - n_t_gg)
    n_grad_h = n_grad_g / (2.0 * gn ** 3) - 3.0 * h * np.sum(hg * n, axis=1) / gn ** 2
    speed_terms = -t0 / gn[:, None]
    dh = np.column_stack([-n_grad_h / gn, dh_fixed + n_grad_h[:, None] * speed_terms])
    speed = np.column_stack([-1.0 / gn, speed_terms])
    return h, dh, speed


def _wave_curvature_jacobian(series, y):
    """:func:`curvature_jacobian` wave by wave (any terms; the reference the tests compare
    the separable route with)."""
    k, amp = series._k, series._amp
    phase = y @ k.T
    c, s = np.cos(phase), np.sin(phase)
    g = -(s * amp) @ k
    kk = (k[:, :, None] * k[:, None, :]).reshape(len(k), 9)
    hess = -((c * amp) @ kk).reshape(-1, 3, 3)
    gn, n, tr, hg, big_g, h = _mean_curvature(g, hess)
    kg, khg, kn = g @ k.T, hg @ k.T, n @ k.T
    k2 = np.sum(k * k, axis=1)
    # change of G and |g| at a fixed point, per unit amplitude of each wave cos(k·y)
    d_big_g = (-2.0 * s * kg * tr[:, None] - c * k2 * (gn ** 2)[:, None] + 2.0 * s * khg
               + c * kg ** 2)
    d_gg = -s * kg
    dh_fixed = d_big_g / (2.0 * gn ** 3)[:, None] - 3.0 * (h / gn ** 2)[:, None] * d_gg
    # n·∇H from the third derivatives ∂abc f = Σ amp sin(k·y) k_a k_b k_c
    n_grad_lap = np.sum(s * amp * k2 * kn, axis=1)
    n_t_gg = np.sum(s * amp * kg ** 2 * kn, axis=1)
    hhg = np.einsum("nij,nj->ni", hess, hg)
    n_grad_g = (2.0 * np.sum(hg * n, axis=1) * tr + gn ** 2 * n_grad_lap
                - 2.0 * np.sum(hhg * n, axis=1) - n_t_gg)
    n_grad_h = n_grad_g / (2.0 * gn ** 3) - 3.0 * h * np.sum(hg * n, axis=1) / gn ** 2
    speed_waves = -c / gn[:, None]
    to_terms = _wave_to_term(series)
    dh_waves = dh_fixed + n_grad_h[:, None] * speed_waves
    dh = np.column_stack([-n_grad_h / gn, dh_waves @ to_terms])
    speed = np.column_stack([-1.0 / gn, speed_waves @ to_terms])
    return h, dh, speed


@dataclass
class CMCState:
    """One solved (or attempted) companion.

    Attributes
    ----------
    series : FourierSeries
        The level function (plus side = second-listed labyrinth).
    h_times_a : float
        Area-weighted mean H times a, the labyrinth sign convention.
    h_std_times_a : float
        Area-weighted standard deviation of H, times a.
    h_spread : float
        std(H)/|mean H| (inf at H = 0).
    phi : float
        Volume fraction of the second-listed labyrinth (unit cell).
    sigma : float
        S/V^(2/3) of the unit cell.
    area : float
        Surface area per primitive cell, units of a².
    solver_converged : bool
        Whether the Gauss-Newton iteration converged.
    iterations : int
    quadrature_check : float
        The larger of the quadrature's own area and φ checks (see
        :mod:`phasefit.levelsets.quadrature`).
    chi_estimate : float
        χ per cell from the quadrature's Gauss-Bonnet check (an integer when resolved).
    minimal : bool
        Whether H = 0 was prescribed (the minimal member; see :attr:`converged`).
    """

    series: FourierSeries
    h_times_a: float
    h_std_times_a: float
    h_spread: float
    phi: float
    sigma: float
    area: float
    solver_converged: bool
    iterations: int
    quadrature_check: float
    chi_estimate: float = field(default=float("nan"))
    minimal: bool = False

    @property
    def converged(self):
        """Solver converged and H spread within :data:`SPREAD_BOUND`.

        For the minimal member (prescribed H = 0) std/|mean| is undefined; there the bound
        applies to std(H)·a instead.
        """
        spread = self.h_std_times_a if self.minimal else self.h_spread
        return bool(self.solver_converged and spread <= SPREAD_BOUND)

    @property
    def c_over_a(self):
        return self.series.c_over_a


def with_coefficients(series, vector, c_over_a=None):
    """The series with coefficients ``vector`` (constant first), at another c/a if given
    (same Miller indices, so the same function of the fractional coordinates)."""
    if c_over_a is None or c_over_a == series.c_over_a:
        return FourierSeries(series.group, series.c_over_a, series.terms, vector[1:], vector[0])
    old_lattice = series.lattice()
    new_b = series.group.reciprocal(c_over_a)
    terms = []
    for t in series.terms:
        k = np.rint(t.k @ old_lattice.T / (2.0 * np.pi)) @ new_b
        terms.append(Term(t.hkl, k, float(np.linalg.norm(k[0]))))
    return FourierSeries(series.group, c_over_a, terms, vector[1:], vector[0])


def measure_surface(series, grid, width, previous=None):
    q = surface_quadrature(series, grid, width, previous, strict=False)
    h, dh, speed = curvature_jacobian(series, q.points)
    return q, h, dh, speed


def cmc_state(series, q, h, converged, iterations, minimal=False):
    mean = q.mean(h)
    std = float(np.sqrt(q.mean((h - mean) ** 2)))
    volume = abs(np.linalg.det(series.lattice()))
    return CMCState(series=series, h_times_a=-mean, h_std_times_a=std,
                    h_spread=std / abs(mean) if mean != 0 else float("inf"),
                    phi=q.phi_plus, sigma=q.area / volume ** (2.0 / 3.0), area=q.area,
                    solver_converged=converged, iterations=iterations,
                    quadrature_check=max(q.area_check, q.phi_check), chi_estimate=q.chi_estimate,
                    minimal=minimal)


def interior_floor(series, quadrature, spacing=FLOOR_SPACING, distance=FLOOR_DISTANCE,
                   fraction=FLOOR_FRACTION):
    """Points well inside the two sides, and the least |f| each must keep.

    The curvature residual only sees f near its zero set, so nothing in it holds f up deep
    inside a labyrinth. With many terms Gauss-Newton lets f there sink towards zero while E
    still falls (measured, 36-term S'-S'': f at the 4-fold axis site (½, ½, 0), 0.117 a from
    the surface, fell from 0.08 to 3e-4 in eight iterations, the surface unchanged), and a
    spurious pocket is about to form. The floor asks s·f(x) ≥ τ = ``fraction`` · d(x) · g,
    with d the distance from the surface and g the rms |∇f| on it: a tenth of what a
    linear f would have there. The 36-term fits of the exact surfaces keep 0.71 of it at
    least. τ is set by the geometry, not by the start's f, so solves chained along a branch
    cannot wear it down. The floor is one-sided: a solution that keeps it is not changed.

    Parameters
    ----------
    series : FourierSeries
        The solve's start.
    quadrature : SurfaceQuadrature
        Its quadrature: the nodes give d (to within their spacing, ~0.01 a), the weights g.
    spacing : float
        Grid spacing (a symmetric grid: every symmetry point of the cell is on it), units of a.
    distance : float
        Least d of a point, units of a.
    fraction : float
        τ / (d g).

    Returns
    -------
    fractional : (P, 3) ndarray
        The points in fractional coordinates (the same points for any c/a).
    sign : (P,) ndarray
        The side of each point (sign of f).
    floor : (P,) ndarray
        τ, the least value of sign · f at each point.
    """
    from scipy.spatial import cKDTree

    grid = symmetric_grid(series.group, series.c_over_a, spacing)
    d = cKDTree(lattice_images(quadrature.points, grid.lattice)).query(grid.points)[0]
    slope = np.linalg.norm(series.derivatives(quadrature.points)[1], axis=1)
    g = np.sqrt(quadrature.mean(slope ** 2))
    inside = d >= distance
    fractional = grid.points[inside] @ np.linalg.inv(grid.lattice)
    return (fractional, np.sign(series(grid.points[inside])),
            fraction * d[inside] * g)
