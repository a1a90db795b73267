"""Constant-mean-curvature companions of the exact surfaces, as Fourier level surfaces (§3).

The model
---------
A level function f = a0 + Σ_j a_j t_j (the first N terms of :func:`phasefit.levelsets.cosine_basis`,
at the member's fixed c/a) starts from the Fourier series of the exact minimal surface
(:func:`phasefit.levelsets.fit_level_function`, plus side = the second-listed labyrinth). A companion
with mean curvature H0 minimises

    E(a, H0) = ∫_S (H − H0)² dA

over the coefficients (Gauss-Newton with Levenberg damping; the surface integral by the
spectrally accurate quadrature of :mod:`phasefit.levelsets.quadrature`). The Jacobian is analytic: for a change
δa_j the surface point y moves along the normal by −t_j(y)/|∇f| and H changes there by
∂H/∂a_j + (n·∇H)(−t_j/|∇f|), with the third derivatives of f in ∇H. The gauge (f → λ f
leaves the surface unchanged) is fixed by holding the largest coefficient.

A truncated series cannot have exactly constant H; the area-weighted spread std(H)/|mean H|
says how close it is, and a solution above :data:`SPREAD_BOUND` is reported as not converged.

Interior floor
--------------
E only sees f near its zero set. With many terms nothing in it keeps f from sinking to zero
deep inside a labyrinth, where a spurious pocket would then appear. One-sided rows hold
s·f(x) ≥ τ at grid points well inside each side (:func:`interior_floor`, τ a tenth of what
a linear f would have there); they are zero at any solution that keeps them.

Continuation
------------
At fixed c/a the branch folds close to H = 0 (φ has an extremum, then H does), so it is
followed by pseudo-arclength in (φ, H a) together: each step adds the condition
t_φ (φ − φ_p)/S_φ + t_H (H a − H_p a)/S_H = Δs along the secant (t_φ, t_H) of the last two
points, with H0 free.

Across a pinch
--------------
Where a neck of the surface at a symmetry point narrows below :data:`NECK_LIMIT`, the arc
is taken across the pinch (:func:`cross_neck`): the neck is cut (:func:`.necks.open_neck`),
the problem solved again at the same H, and the arc goes on along the branch of the new
topology, which meets the old one at the pinched surface. So the genus-4 branch of H'-T
reaches the triangular mesh M1 (:func:`companion`).

Sign convention
---------------
Internally H is that of :mod:`phasefit.levelsets.curvature` (½ ∇·(∇f/|∇f|), positive when curved around the
minus side); results are in the issue's convention (H·a > 0 when the mean-curvature vector
points into the second-listed labyrinth S'' / T, the plus side): h_times_a = −H a. Then
dA/dV_T = 2H exactly for a CMC surface, with V_T the second labyrinth's volume.

Lengths in units of a.
"""

from dataclasses import dataclass, field

import numpy as np

from ..errors import PhasefitError
from ..families import get_family
from ..levelsets import (DEFAULT_WIDTH, SPACING, FourierSeries, Term, fitting_quadrature,
                         lattice_images, mean_curvature, surface_quadrature, symmetric_grid)
from .necks import narrowest_neck, neck_at, open_neck

__all__ = ["SPREAD_BOUND", "S_PHI", "S_C", "S_H", "NECK_LIMIT", "PATH_TERMS", "DEFAULT_TERMS",
           "CMCState", "BranchPoint", "Fold", "curvature_jacobian", "solve_cmc", "cross_neck",
           "cmc_branch", "follow_arc", "companion", "crossings", "branch_folds", "identity_errors",
           "classify_state", "interior_floor", "starting_series", "with_coefficients"]

#: Largest accepted std(H)/|mean H| over the surface.
SPREAD_BOUND = 0.01
#: Quadrature width during the Gauss-Newton iterations. A wider (cheaper) one was tried: its
#: φ is off by up to 3e-5 at a few grid points, too much for the arclength condition.
SOLVE_WIDTH = DEFAULT_WIDTH
#: Scales of the arclength in (φ, H a) resp. (c/a, H a): a step of length 1 moves φ by S_PHI,
#: c/a by S_C or H a by S_H.
S_PHI, S_C, S_H = 0.01, 0.05, 0.1
#: A branch is taken across a pinch (:func:`cross_neck`) once its narrowest neck is thinner
#: than this (units of a): closer to the pinch the quadrature needs ever narrower widths
#: (its tube, 6 widths, must fit inside the neck), so each step costs more.
NECK_LIMIT = 0.08
#: Width of the gap that :func:`cross_neck` opens (units of a).
NECK_GAP = 0.1
#: Gauss-Newton iterations allowed for one arclength step. Converged steps take 3-9; a step
#: that wanders off is stopped earlier still (see ``_wandered``), and a shorter one is cheaper.
ARC_ITERATIONS = 15
#: Fourier terms by default, as the 1 % spread bound needs them near H = 0 (measured at H = 0
#: on the right branches: std(H)·a 8e-5 for H'-T with 24 terms; S'-S'' 4.2e-3 with 24,
#: 3e-4 with 36, so that |H a| ≥ 0.04 meets the bound).
DEFAULT_TERMS = {"ht": 24, "ss": 36}
#: The interior floor (:func:`interior_floor`): grid spacing and least distance from the
#: surface (units of a), τ / (d g), and the weight of a shortfall in the solver's merit
#: (units 1/f²; a shortfall of 1e-3 then costs 1e-2, far above E at any usable solution, so
#: the floor acts as a wall).
FLOOR_SPACING, FLOOR_DISTANCE, FLOOR_FRACTION, FLOOR_WEIGHT = 0.05, 0.06, 0.1, 1e4


def starting_series(family, omega0, n_terms=None, edge_length=0.01):
    """The N-term Fourier level function of the exact member (plus side = second labyrinth).

    ``n_terms`` defaults to :data:`DEFAULT_TERMS` of the family.
    """
    from ..levelsets import exact_samples, fit_level_function

    if n_terms is None:
        n_terms = DEFAULT_TERMS[get_family(family).key]
    return fit_level_function(exact_samples(family, omega0, edge_length), n_terms)


def _wave_to_term(series):
    """(waves × terms) 0/1 matrix: which term each wave vector belongs to."""
    sizes = [len(t.k) for t in series.terms]
    m = np.zeros((sum(sizes), len(sizes)))
    m[np.arange(sum(sizes)), np.repeat(np.arange(len(sizes)), sizes)] = 1.0
    return m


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
    k, amp = series._k, series._amp
    phase = y @ k.T
    c, s = np.cos(phase), np.sin(phase)
    g = -(s * amp) @ k
    kk = (k[:, :, None] * k[:, None, :]).reshape(len(k), 9)
    hess = -((c * amp) @ kk).reshape(-1, 3, 3)
    gn = np.linalg.norm(g, axis=1)
    n = g / gn[:, None]
    tr = np.trace(hess, axis1=1, axis2=2)
    hg = np.einsum("nij,nj->ni", hess, g)
    big_g = gn ** 2 * tr - np.sum(g * hg, axis=1)
    h = big_g / (2.0 * gn ** 3)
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
        Area-weighted mean H times a, the issue's sign convention.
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
        The larger of the quadrature's own area and φ checks (see :mod:`phasefit.levelsets.quadrature`).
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


def _measure(series, grid, width, previous=None):
    q = surface_quadrature(series, grid, width, previous, strict=False)
    h, dh, speed = curvature_jacobian(series, q.points)
    return q, h, dh, speed


def _state(series, q, h, converged, iterations, minimal=False):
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


def solve_cmc(series, h_times_a=None, arclength=None, cell="fixed", phi=None,
              width=DEFAULT_WIDTH, max_iterations=30, tol=1e-2, solve_width=SOLVE_WIDTH,
              floor=True):
    """Coefficients whose zero set has (as nearly as N terms allow) constant H.

    Parameters
    ----------
    series : FourierSeries
        Starting level function (plus side = second-listed labyrinth); its terms are kept.
    h_times_a : float, optional
        Prescribed mean curvature H·a (issue's convention). Without it H is free and
        ``arclength`` must be given.
    arclength : tuple, optional
        (x_p, h_p, t_x, t_h, s_x, s_h, ds): the pseudo-arclength condition
        t_x (x − x_p)/s_x + t_H (H a − h_p)/s_H = ds, where x is φ for ``cell="fixed"`` and
        c/a for ``cell="constant_phi"``.
    cell : {"fixed", "constant_phi"}
    stop_at_h_fold : bool
        End a direction where H a turns back (for a search of one H a beyond the fold).
        Hold c/a (the series' own), or let c/a vary and hold φ at ``phi`` instead.
    phi : float, optional
        The volume fraction held with ``cell="constant_phi"``.
    width : float
        Smoothing width of the quadrature that measures the result, units of a.
    solve_width : float
        The quadrature's width during the iterations, units of a.
    max_iterations : int
    tol : float
        Stop when an iteration lowers E by less than the fraction ``tol`` or moves φ, H a,
        c/a and the area by less than 1e-8 (after the third), and the constraints hold to 1e-4
        (φ to 1e-6; the quadrature's φ is smooth only to ~1e-7 under tiny changes).
    floor : bool
        Keep the sign of f well inside both sides (:func:`interior_floor`). Off only for a
        start whose interior is known to be wrong: a cut neck (:func:`cross_neck`).

    Returns
    -------
    CMCState
    """
    if (h_times_a is None) == (arclength is None):
        raise ValueError("give exactly one of h_times_a and arclength")
    if cell not in ("fixed", "constant_phi"):
        raise ValueError(f"cell must be 'fixed' or 'constant_phi', not {cell!r}")
    free_cell = cell == "constant_phi"
    if free_cell and phi is None:
        raise ValueError("cell='constant_phi' needs phi")
    # the tube must fit inside the surface's reach: narrower for thin struts and necks
    first = fitting_quadrature(series, width=solve_width)
    solve_width = first.width
    base_grid = symmetric_grid(series.group, series.c_over_a, SPACING * solve_width)
    coef = np.concatenate([[series.constant], series.coefficients])
    gauge = 1 + int(np.argmax(np.abs(series.coefficients)))
    free = np.array([j for j in range(len(coef)) if j != gauge])
    free_h = arclength is not None
    c_over_a = series.c_over_a
    current = series
    floor_frac, floor_sign, floor_min = (interior_floor(series, first) if floor else
                                         (np.zeros((0, 3)), np.zeros(0), np.zeros(0)))
    floor_root = np.sqrt(FLOOR_WEIGHT)

    def measure(cand, previous=None):
        grid = base_grid.stretched(cand.c_over_a)
        q, h, dh, speed = _measure(cand, grid, solve_width, previous)
        return q, h, dh, speed, grid.cell_volume

    def pieces(cand, m, h0):
        q, h, dh, speed, volume = m
        sw = np.sqrt(q.weights)
        # the interior floor's rows, only where it is short: zero columns for H0 and c/a
        # (stretching at fixed coefficients keeps f at fractional coordinates)
        x = floor_frac @ cand.lattice()
        short = floor_min - floor_sign * cand(x)
        on = short > 0
        t = np.column_stack([np.ones(int(on.sum()))] + [term(x[on]) for term in cand.terms])
        r = np.concatenate([sw * (h - h0), floor_root * short[on]])
        cols = [np.vstack([sw[:, None] * dh[:, free],
                           -floor_root * floor_sign[on, None] * t[:, free]])]
        extra = np.zeros((int(on.sum()), 1))
        if free_h:
            cols.append(np.vstack([-sw[:, None], extra]))
        if free_cell:
            # Stretching Z at fixed coefficients keeps the surface (in fractional
            # coordinates) and φ; only the metric, hence H, changes.
            dc = 1e-6
            y = q.points * np.array([1.0, 1.0, (cand.c_over_a + dc) / cand.c_over_a])
            stretched = with_coefficients(cand, np.concatenate([[cand.constant],
                                                                 cand.coefficients]),
                                           cand.c_over_a + dc)
            cols.append(np.vstack([(sw * (mean_curvature(stretched, y) - h) / dc)[:, None],
                                   extra]))
        jac = np.hstack(cols)
        n = jac.shape[1]
        dphi = np.zeros(n)
        dphi[:len(free)] = -(q.weights @ speed[:, free]) / volume
        values, grads = [], []
        if free_cell:
            values.append((q.phi_plus - phi) / S_PHI)
            grads.append(dphi / S_PHI)
        if arclength is not None:
            x_p, h_p, t_x, t_h, s_x, s_h, ds = arclength
            g = np.zeros(n)
            g[len(free)] = -t_h / s_h                       # d(H a)/dh0 = −1
            if free_cell:
                x = cand.c_over_a
                g[-1] = t_x / s_x
            else:
                x = q.phi_plus
                g += t_x * dphi / s_x
            values.append(t_x * (x - x_p) / s_x + t_h * (-h0 - h_p) / s_h - ds)
            grads.append(g)
        return r, jac, np.array(values), np.array(grads).reshape(len(values), n)

    def merit(r, cons):
        return float(r @ r) + float(cons @ cons)

    # the fitted quadrature is the first measurement (same grid, same width)
    m = (first, *curvature_jacobian(series, first.points), base_grid.cell_volume)
    h0 = -float(h_times_a) if h_times_a is not None else m[0].mean(m[1])
    r, jac, cv, cg = pieces(current, m, h0)
    lam, converged, it = 1e-3, False, 0
    for it in range(1, max_iterations + 1):
        jtj = jac.T @ jac
        diag = np.diag(jtj) + 1e-12 * np.max(np.diag(jtj))
        grad = jac.T @ r
        accepted, predicted = False, None
        for _ in range(6):                  # damping ×10 per rejected step, at most 6 times
            a = jtj + lam * np.diag(diag)
            k = len(cv)
            if k:
                kkt = np.block([[a, cg.T], [cg, np.zeros((k, k))]])
                step = np.linalg.solve(kkt, np.concatenate([-grad, -cv]))[:-k]
            else:
                step = np.linalg.solve(a, -grad)
            if predicted is None:           # the Gauss-Newton model's gain, least damping
                predicted = -float(2.0 * grad @ step + step @ jtj @ step)
            trial = coef.copy()
            trial[free] += step[:len(free)]
            trial_h0 = h0 + (step[len(free)] if free_h else 0.0)
            trial_c = c_over_a + (step[-1] if free_cell else 0.0)
            try:
                if not trial_c > 0.05:
                    raise PhasefitError("c/a left the range")
                cand = with_coefficients(series, trial, trial_c)
                m2 = measure(cand, m[0])
                r2, jac2, cv2, cg2 = pieces(cand, m2, trial_h0)
            except PhasefitError:
                lam *= 10.0
                continue
            if merit(r2, cv2) <= merit(r, cv):
                accepted = True
                break
            lam *= 10.0
        if not accepted:
            # No step lowers the merit: at the quadrature's noise floor that is convergence,
            # if the constraints hold and the model promised less than 10 % of E anyway (std(H)
            # within 5 % of its least value).
            converged = bool(np.all(np.abs(cv) < 1e-4)) and predicted < 0.1 * float(r @ r)
            break
        old = merit(r, cv)
        moved = max(abs(m2[0].phi_plus - m[0].phi_plus), abs(trial_h0 - h0),
                    abs(m2[0].area - m[0].area), abs(trial_c - c_over_a))
        coef, h0, c_over_a, current = trial, trial_h0, trial_c, cand
        m, r, jac, cv, cg = m2, r2, jac2, cv2, cg2
        lam = max(lam / 10.0, 1e-9)
        settled = (old - merit(r, cv)) <= tol * old or moved < 1e-8
        if it >= 3 and settled and np.all(np.abs(cv) < 1e-4):
            converged = True
            break
        if arclength is not None and _wandered(arclength, m[0].phi_plus, c_over_a, -h0,
                                               free_cell):
            break
    # The result is measured afresh: the iterations' quadratures start each nearest point from
    # the last one, and Newton can then settle on a point that is near but not the nearest
    # (measured: area off by 3.6e-5 relative on one branch step, the two widths' check at
    # 7e-6 instead of ~1e-8). Not for a solve that did not converge: it is no result, and an
    # iterate that wandered off may need the narrowest width (minutes at 24 terms).
    if converged:
        final = fitting_quadrature(current, width=min(width, solve_width))
        h_final = mean_curvature(current, final.points)
    else:
        final, h_final = m[0], m[1]
    return _state(current, final, h_final, converged, it,
                  minimal=h_times_a is not None and float(h_times_a) == 0.0)


def cross_neck(state, towards, gap=NECK_GAP, first_step=0.02, width=DEFAULT_WIDTH,
               cell="fixed", phi=None):
    """Step across the pinch of the narrowest neck onto the branch of the other topology.

    A branch that runs into a pinch ends there for the solver (the quadrature's tube no longer
    fits the neck). The branch of the other topology meets it at the pinched surface. Where
    both approach the pinch from the same side in H a, as H'-T's B and M1 do (measured: both
    from below), both exist at an H a short of the pinch. So the neck is cut
    (:func:`.necks.open_neck`) and the problem solved again at the same H a (and the same
    c/a, resp. φ): the result is the companion across the transition. Its neighbour at
    H a + ``towards`` · ``first_step`` gives the secant for :func:`follow_arc`, which steps
    back the way the first branch came in H a, away from the pinch.

    Parameters
    ----------
    state : CMCState
        A companion with a narrow neck at a symmetry point (:func:`.necks.narrowest_neck`).
    towards : {1.0, -1.0}
        Direction in H a of the neighbour.
    gap : float
        Width of the cut (units of a) in the starting guess; if that fails, twice as wide.
    first_step : float
        |Δ(H a)| of the neighbour.
    width, cell, phi
        As in :func:`solve_cmc`.

    Returns
    -------
    across, beyond : CMCState
        The companion across the pinch at the same H a, and its neighbour.

    Raises
    ------
    PhasefitError
        If the surface has no neck, or a solve does not converge or closes the neck again.
    """
    neck = narrowest_neck(state.series)
    if neck is None:
        raise PhasefitError("the surface has no neck at a symmetry point to cross")
    opts = dict(width=width, cell=cell, phi=phi)

    def cut(new):
        # converged, and the neck's site still on the other side
        return (new.solver_converged
                and np.sign(neck_at(new.series, neck.site).value) != np.sign(neck.value))

    for wider in (1.0, 2.0):                # a wider cut if the first one closes or fails
        try:
            # no interior floor: beyond the cut the old channel retracts, and f changes sign
            # there (measured: on H'-T's 6-fold axis next to the cut, from +0.04 to −0.07)
            across = solve_cmc(open_neck(state.series, neck, wider * gap),
                               h_times_a=state.h_times_a, floor=False, **opts)
            if cut(across):
                beyond = solve_cmc(across.series,
                                   h_times_a=across.h_times_a + towards * first_step, **opts)
                if cut(beyond):
                    return across, beyond
        except PhasefitError:
            continue
    raise PhasefitError(f"no companion found across the neck at {neck.site} "
                        f"(H·a = {state.h_times_a:+.4f})")


def _wandered(arclength, phi, c_over_a, h_times_a, free_cell):
    """Whether an arclength iterate has left the step's neighbourhood (4 steps away).

    :func:`follow_arc` refuses a result more than two steps from where it started; an
    iterate that far off has found another part of the branch, or none (measured at 24
    terms: steps of 0.25 that ran to H a = −1.1 for all their iterations).
    """
    x_p, h_p, _, _, s_x, s_h, ds = arclength
    x = c_over_a if free_cell else phi
    return float(np.hypot((x - x_p) / s_x, (h_times_a - h_p) / s_h)) > 4.0 * abs(ds)


@dataclass
class BranchPoint:
    """One continuation step: the solved companion and its topology.

    Attributes
    ----------
    state : CMCState
    chi_per_cell : int or None
        Euler characteristic of the surface per primitive cell (marching-cubes mesh).
    label : str
        Topology type (:func:`phasefit.levelsets.topology_label`).
    side_plus_dim, side_minus_dim : int or None
        Connectivity dimensions of the second (plus) and first (minus) labyrinth.
    arclength : float
        Arclength from the minimal member in the scaled (φ/S_PHI, H a/S_H) plane, signed
        (a step across a pinch counts with its length in that plane).
    segment : int
        How many pinches the branch has crossed before this point (:func:`cross_neck`); the
        points of one segment lie on one smooth branch.
    """

    state: CMCState
    chi_per_cell: object
    label: str
    side_plus_dim: object
    side_minus_dim: object
    arclength: float
    segment: int = 0


def classify_state(state, spacing=0.025):
    """χ per cell, side dimensions and label of a solved companion (voxels and mesh)."""
    from ..levelsets import analyse_surface, topology_label

    s = analyse_surface(state.series, state.series.lattice(), spacing=spacing)
    chi = s.chi_mesh if s.consistent else None
    return chi, s.plus_dim, s.minus_dim, topology_label(state.series.group, chi, s.plus_dim,
                                                        s.minus_dim)


def _point(state, arclength, segment=0):
    chi, plus, minus, label = classify_state(state)
    return BranchPoint(state, chi, label, plus, minus, arclength, segment)


def _coefficients(state):
    return np.concatenate([[state.series.constant], state.series.coefficients])


def cmc_branch(series, h_min, h_max, steps=40, ds=0.5, first_step=0.02, progress=None,
               width=DEFAULT_WIDTH, cell="fixed", stop_at_h_fold=False, neck_limit=NECK_LIMIT,
               until=None):
    """The companions from the minimal member in both directions of the arc.

    At fixed c/a (``cell="fixed"``, the arclength in (φ, H a)), or at the minimal member's
    φ with c/a free (``cell="constant_phi"``, the arclength in (c/a, H a)). Pinches are
    crossed onto the branch of the next topology (``neck_limit``, :func:`follow_arc`).

    Parameters
    ----------
    series : FourierSeries
        Level function of the minimal member (e.g. :func:`starting_series`).
    h_min, h_max : float
        Stop a direction when H a leaves [h_min, h_max] (h_min <= 0 <= h_max).
    steps : int
        At most this many steps in each direction.
    ds : float
        Largest arclength step in the scaled (φ/S_PHI, H a/S_H) plane (see
        :func:`follow_arc`).
    first_step : float
        |H a| of the first, fixed-H step that gives the secant.
    progress : callable, optional
        Called with each new BranchPoint.
    cell : {"fixed", "constant_phi"}
    neck_limit : float or None
        Cross a pinch where a neck gets thinner than this (see :func:`follow_arc`).
    until : callable, optional
        Called with a direction's points so far, from the minimal member outwards (the
        member included); that direction ends when it returns True.

    Returns
    -------
    list of BranchPoint
        Ordered along the arc (from the h_min end to the h_max end), the minimal member
        included. A direction ends early when a step fails to converge even at ds/8.
    """
    if not h_min <= 0.0 <= h_max:
        raise PhasefitError("the scan range must contain H = 0 (the minimal member)")
    zero = solve_cmc(series, h_times_a=0.0, width=width)
    free_cell = cell == "constant_phi"
    opts = dict(width=width, cell=cell, phi=zero.phi if free_cell else None)
    scale = S_C if free_cell else S_PHI

    def x(state):
        return state.c_over_a if free_cell else state.phi

    start = _point(zero, 0.0)
    if progress:
        progress(start)
    sides = []
    for sign in (-1.0, 1.0):
        limit = h_min if sign < 0 else h_max
        side = []
        if limit == 0.0:
            sides.append(side)
            continue
        try:
            first = solve_cmc(zero.series, h_times_a=sign * min(first_step, abs(limit)), **opts)
        except PhasefitError:               # it ran into a singular (pinched) surface
            first = None
        if first is None or not first.solver_converged:
            sides.append(side)
            continue
        length = sign * np.hypot((x(first) - x(zero)) / scale, first.h_times_a / S_H)
        side.append(_point(first, length))
        if progress:
            progress(side[-1])
        if until is None or not until([start] + side):
            side += follow_arc(
                zero, first, h_min, h_max, steps=steps - 1, ds=ds, progress=progress,
                width=width, cell=cell, phi=opts["phi"], stop_at_h_fold=stop_at_h_fold,
                arclength=length, direction=sign, neck_limit=neck_limit,
                until=None if until is None else (lambda new: until([start] + side + new)))
        sides.append(side)
    return sides[0][::-1] + [start] + sides[1]


def follow_arc(prev, last, h_min, h_max, steps=40, ds=0.5, progress=None, width=DEFAULT_WIDTH,
               cell="fixed", phi=None, stop_at_h_fold=False, arclength=0.0, direction=1.0,
               neck_limit=NECK_LIMIT, segment=0, until=None):
    """Continue a branch by pseudo-arclength beyond ``last``, away from ``prev``.

    The two solved companions give the first secant, so a branch can be followed from any
    pair of neighbouring solutions (e.g. a mesh branch that does not contain a minimal member).
    Where a neck at a symmetry point narrows below ``neck_limit``, the arc is taken across the
    pinch (:func:`cross_neck`) and goes on along the branch of the new topology, away from
    the pinch; the points after it carry the next ``segment`` number.

    Parameters
    ----------
    prev, last : CMCState
        Neighbouring companions on one branch (same terms; at one c/a for ``cell="fixed"``,
        at one φ for ``cell="constant_phi"``).
    h_min, h_max : float
        Stop when H a leaves [h_min, h_max].
    steps : int
        At most this many new points.
    ds : float
        Largest arclength step in the scaled (φ/S_PHI resp. c/a/S_C, H a/S_H) plane; steps
        are shortened where the arc bends (:func:`next_step`).
    progress : callable, optional
        Called with each new BranchPoint.
    cell : {"fixed", "constant_phi"}
    phi : float, optional
        The volume fraction held with ``cell="constant_phi"``.
    stop_at_h_fold : bool
        End where H a turns back.
    arclength : float
        Signed arclength of ``last``, carried on in the new points.
    direction : {1.0, -1.0}
        Sign of the arclength's increments.
    neck_limit : float or None
        Width (units of a) of a narrowing neck below which the arc crosses its pinch; None
        never crosses.
    segment : int
        Segment number of ``last``.
    until : callable, optional
        Called with the list of new points after each one; the arc ends when it returns True.

    Returns
    -------
    list of BranchPoint
        The new points in order; fewer than ``steps`` when H a left the range, a step failed
        to converge even at ds/8, or a pinch could not be crossed.
    """
    free_cell = cell == "constant_phi"
    opts = dict(width=width, cell=cell, phi=phi)
    scale = S_C if free_cell else S_PHI

    def x(state):
        return state.c_over_a if free_cell else state.phi

    def secant(a, b):
        # from a to b in the scaled plane of the arclength
        return np.array([(x(b) - x(a)) / scale, (b.h_times_a - a.h_times_a) / S_H])

    def add(state):
        points.append(_point(state, length, segment))
        if progress:
            progress(points[-1])

    def first_step(a, b):
        # no longer than the given points' spacing at first: a fold may lie just beyond them
        return min(ds, max(ds / 4.0, float(np.linalg.norm(secant(a, b)))))

    def narrowing(a, b):
        neck = narrowest_neck(b.series)
        return (neck is not None and neck.width < neck_limit
                and neck_at(a.series, neck.site).width > neck.width)

    def arc_solve(start, condition):
        try:
            return solve_cmc(start, arclength=condition, max_iterations=ARC_ITERATIONS, **opts)
        except PhasefitError:
            return None

    def far(last, new, step):
        # a step must land near the predicted point: a solve far off the arc (another
        # branch, or garbage past a topological transition) is refused
        return new is None or np.linalg.norm(secant(last, new)) > 2 * step

    points, length = [], arclength
    step = first_step(prev, last)
    while len(points) < steps and h_min <= last.h_times_a <= h_max and last.solver_converged:
        if neck_limit is not None and narrowing(prev, last):
            try:
                back = -np.sign(last.h_times_a - prev.h_times_a)
                across, beyond = cross_neck(last, back, width=width, cell=cell, phi=phi)
            except PhasefitError:
                break
            segment += 1
            for a, b in ((last, across), (across, beyond)):
                length += direction * float(np.linalg.norm(secant(a, b)))
                add(b)
            prev, last = across, beyond
            step = first_step(prev, last)
            if until is not None and until(points):
                break
            continue
        t = secant(prev, last)
        gap = np.linalg.norm(t)
        t /= gap
        guess = _coefficients(last) + (_coefficients(last) - _coefficients(prev)) * step / gap
        c_guess = last.c_over_a + (last.c_over_a - prev.c_over_a) * step / gap
        condition = (x(last), last.h_times_a, t[0], t[1], scale, S_H, step)
        new = arc_solve(with_coefficients(last.series, guess, c_guess if free_cell else None),
                        condition)
        if far(last, new, step):
            # The secant extrapolates the coefficients' drift along directions that barely
            # move the surface (measured, 36-term S'-S'': f at the site (½, ½, 0) 0.011 →
            # 0.026 in the guess, and the solve ran off to H a = −1.2), so the step is taken
            # once more from ``last`` itself before it is shortened.
            new = arc_solve(last.series, condition)
        if far(last, new, step) or not new.solver_converged:
            step /= 2.0
            if step < ds / 8.0:
                break
            continue
        moved = secant(last, new)
        if _turn(t, moved) > 2.0 * TURN and step > ds / 4.0 * (1.0 + 1e-9):
            step = next_step(step, t, moved, ds)    # a fold inside the step: take it shorter
            continue
        length += direction * step
        turned = (new.h_times_a - last.h_times_a) * (last.h_times_a - prev.h_times_a) < 0
        step = next_step(step, t, moved, ds)
        prev, last = last, new
        add(new)
        if (stop_at_h_fold and turned) or (until is not None and until(points)):
            break
    return points


#: Terms of the level function along the path of :func:`companion` (the result gets all).
PATH_TERMS = 16


def companion(series, h_times_a, label, steps=60, ds=0.5, h_span=2.0, progress=None,
              width=DEFAULT_WIDTH, neck_limit=NECK_LIMIT, path_terms=PATH_TERMS):
    """The companion of a given topology at H a on the branch of a minimal member.

    The arc at fixed c/a is followed from the minimal member towards the sign of
    ``h_times_a`` (:func:`follow_arc`, across pinches) until two neighbouring points of type
    ``label`` bracket ``h_times_a``, or the arc on that type moves away from it (a pinch
    crossed short of ``h_times_a``): :func:`cmc_branch` in one direction. The companion is
    then solved at ``h_times_a`` from the nearest point of that type. This is how the meshes
    are reached: e.g. for H'-T at ω0 = 0.3 the genus-4 branch runs up in H a until T's tube
    on the 6-fold axis pinches, and the triangular mesh M1 runs back down from there.

    The path is followed with the first ``path_terms`` terms only, and the companion found
    there is extended by zeros and solved again with all of them. The path only has to
    reach the right branch, and with fewer terms its steps are cheaper and fail less: with
    24 terms, arclength steps near H·a = 0.13 on the ω0 = 0.3 branch kept failing and being
    retaken shorter, at minutes each; with 16 the whole path takes about 100 s.

    Parameters
    ----------
    series : FourierSeries
        Level function of the minimal member.
    h_times_a : float
        The wanted H·a (issue's convention).
    label : str
        The wanted topology type (:func:`phasefit.levelsets.topology_label`), e.g. ``"M1"``.
    steps : int
        At most this many arclength steps.
    ds : float
        Largest arclength step (:func:`follow_arc`).
    h_span : float
        The arc may run this far beyond 0 and ``h_times_a`` in H a.
    progress : callable, optional
        Called with each BranchPoint of the path.
    width, neck_limit
        As in :func:`follow_arc`.
    path_terms : int or None
        Terms along the path (None: all).

    Returns
    -------
    state : CMCState
        The companion, with all the terms of ``series``.
    path : list of BranchPoint
        The points followed, from the minimal member outwards (with ``path_terms`` terms).

    Raises
    ------
    PhasefitError
        If no point of that type reaches ``h_times_a`` within ``steps``.
    """
    h = float(h_times_a)
    n = len(series.terms) if path_terms is None else min(path_terms, len(series.terms))
    # the basis is ordered by |k|, so the first n terms are the n-term basis
    walk = FourierSeries(series.group, series.c_over_a, series.terms[:n],
                         series.coefficients[:n], series.constant)

    def bracket(run):
        # run: the points from the minimal member outwards
        for a, b in zip(run[:-1], run[1:]):
            if (a.label == b.label == label and a.segment == b.segment
                    and (a.state.h_times_a - h) * (b.state.h_times_a - h) <= 0):
                return a, b
        # on the wanted type but moving away from h (a pinch crossed short of it): the
        # companion lies back towards the pinch, close to the nearest point
        if len(run) >= 2 and run[-2].label == run[-1].label == label and \
                run[-2].segment == run[-1].segment and \
                abs(run[-1].state.h_times_a - h) > abs(run[-2].state.h_times_a - h):
            return (run[-2],)
        return None

    # one direction only: towards h (the positive one for h = 0)
    limits = (0.0, h + h_span) if h >= 0 else (h - h_span, 0.0)
    path = cmc_branch(walk, *limits, steps=steps, ds=ds, progress=progress, width=width,
                      neck_limit=neck_limit, until=lambda run: bracket(run) is not None)
    if h < 0:
        path = path[::-1]
    found = bracket(path)
    if found is None:
        seen = ", ".join(sorted({p.label for p in path}))
        raise PhasefitError(f"no companion of type {label} reaches H·a = {h:+g} on this "
                            f"member's branch within {steps} steps (types met: {seen}; "
                            f"H·a {min(p.state.h_times_a for p in path):+.3f} to "
                            f"{max(p.state.h_times_a for p in path):+.3f})")
    near = min(found, key=lambda p: abs(p.state.h_times_a - h)).state.series
    start = FourierSeries(series.group, series.c_over_a, series.terms,
                          np.concatenate([near.coefficients,
                                          np.zeros(len(series.terms) - n)]), near.constant)
    state = solve_cmc(start, h_times_a=h, width=width)
    if classify_state(state)[3] != label:
        raise PhasefitError(f"the solve at H·a = {h:+g} left the {label} branch")
    return state, path


#: Turn of the arc's secant per step (radians) that the step control aims at.
TURN = np.radians(10.0)


def next_step(step, before, after, ds):
    """The arclength step after one that turned the secant from ``before`` to ``after``.

    Scaled so that the next step turns by about :data:`TURN`: short steps through a fold,
    where the branch bends sharply (and the dA/dV check needs its points), at most 1.5×
    longer on straight stretches; never above ``ds`` nor below ds/4. (:func:`follow_arc`
    also takes a step again, shorter, when it turned by more than 2·TURN.)
    """
    angle = _turn(before, after)
    factor = 1.5 if angle < TURN / 1.5 else TURN / angle
    return float(np.clip(step * factor, ds / 4.0, ds))


def _turn(before, after):
    cos = float(before @ after) / (np.linalg.norm(before) * np.linalg.norm(after))
    return float(np.arccos(np.clip(cos, -1.0, 1.0)))


@dataclass(frozen=True)
class Fold:
    """A turning point of the branch: φ or H a at an extremum along the arc.

    Attributes
    ----------
    quantity : str
        ``"phi"`` or ``"h_times_a"``: which one has the extremum.
    kind : str
        ``"maximum"`` or ``"minimum"``.
    h_times_a, phi : float
        Where (parabola through the three points about the extremum).
    """

    quantity: str
    kind: str
    h_times_a: float
    phi: float


def crossings(points):
    """The pinches crossed along a branch: (last point before, first point after) pairs."""
    return [(a, b) for a, b in zip(points[:-1], points[1:]) if a.segment != b.segment]


def _segments(points):
    """The runs of consecutive points on one smooth branch (same segment number)."""
    runs = []
    for p in points:
        if runs and runs[-1][-1].segment == p.segment:
            runs[-1].append(p)
        else:
            runs.append([p])
    return runs


def branch_folds(points):
    """The folds of a branch (from the sign changes of Δφ and Δ(H a) along the arc).

    Each segment between crossed pinches is searched on its own.
    """
    return [f for run in _segments(points) for f in _segment_folds(run)]


def _segment_folds(points):
    s = np.array([p.arclength for p in points])
    values = {"phi": np.array([p.state.phi for p in points]),
              "h_times_a": np.array([p.state.h_times_a for p in points])}
    folds = []
    for name, v in values.items():
        dv = np.diff(v)
        for i in range(1, len(dv)):
            if dv[i - 1] * dv[i] < 0:
                # vertex of the parabola through (s, v) at i-1, i, i+1, and the other
                # quantity there
                c = np.polyfit(s[i - 1:i + 2], v[i - 1:i + 2], 2)
                at = -c[1] / (2 * c[0])
                other = "h_times_a" if name == "phi" else "phi"
                o = np.polyval(np.polyfit(s[i - 1:i + 2], values[other][i - 1:i + 2], 2), at)
                peak = np.polyval(c, at)
                folds.append(Fold(name, "maximum" if dv[i - 1] > 0 else "minimum",
                                  float(o if name == "phi" else peak),
                                  float(peak if name == "phi" else o)))
    return folds


def identity_errors(points, h_floor=0.02):
    """The identity dA/dV_T = 2H along a branch, step by step.

    Between neighbouring points the area difference ΔA is compared with ∫ 2H dV_T along
    the arc: H(s) and V_T(s) interpolated by the cubic through four neighbouring points,
    the product integrated by four-point Gauss (error O(Δs⁴)); the relative error is
    |ΔA − ∫ 2H dV| / |∫ 2H dV|. Folds need no special care: s, not V, is the variable.
    Steps with |H a| < ``h_floor`` at their middle are left out (there ΔA and the integral
    both vanish and the ratio says nothing). With coarse steps the error is the
    interpolation's; it falls as the steps are refined. A step across a pinch (to the next
    segment) is a jump between two branches and is left out.

    Returns
    -------
    list of (h_times_a at the step's midpoint, relative error)
    """
    return [e for run in _segments(points) if len(run) > 1
            for e in _segment_identity(run, h_floor)]


def _segment_identity(points, h_floor):
    s = np.array([p.arclength for p in points])
    h = np.array([p.state.h_times_a for p in points])
    vol = np.array([abs(np.linalg.det(p.state.series.lattice())) for p in points])
    v = np.array([p.state.phi for p in points]) * vol
    area = np.array([p.state.area for p in points])
    x, w = np.polynomial.legendre.leggauss(4)
    out = []
    deg = min(3, len(points) - 1)
    for i in range(len(points) - 1):
        j = min(max(i - 1, 0), len(points) - deg - 1)
        sl = slice(j, j + deg + 1)
        ch = np.polyfit(s[sl], h[sl], deg)
        cv = np.polyder(np.polyfit(s[sl], v[sl], deg))
        mid, half = (s[i] + s[i + 1]) / 2, (s[i + 1] - s[i]) / 2
        nodes = mid + half * x
        work = half * np.sum(w * 2 * np.polyval(ch, nodes) * np.polyval(cv, nodes))
        h_mid = float(np.polyval(ch, mid))
        if abs(h_mid) >= h_floor and work != 0:
            out.append((h_mid, float(abs(area[i + 1] - area[i] - work) / abs(work))))
    return out
