"""One Fourier level-set CMC companion: Gauss-Newton on ∫ (H − H0)² dA.

:func:`solve_cmc` minimises E of :mod:`.fourier_problem` over the coefficients by Gauss-Newton
with Levenberg damping, the interior floor as one-sided rows and the constraints (a
pseudo-arclength condition, or φ held while c/a varies) by a KKT system. The gauge (f → λ f
leaves the surface unchanged) is fixed by holding the largest coefficient. At H0 prescribed it
gives the companion at that H·a; with the arclength condition H0 is free, and
:mod:`.fourier_branch` follows a branch through its folds with it.

Lengths in units of a; H·a in the labyrinth convention of :mod:`.fourier_problem`.
"""

import numpy as np

from ..errors import PhasefitError
from ..levelsets import (DEFAULT_WIDTH, MIN_WIDTH, SPACING, fitting_quadrature, mean_curvature,
                         symmetric_grid)
from .fourier_problem import (FLOOR_WEIGHT, cmc_state, curvature_jacobian, interior_floor,
                              measure_surface, single_blas_thread, with_coefficients)

__all__ = ["S_PHI", "S_C", "S_H", "solve_cmc"]

#: Quadrature width during the Gauss-Newton iterations. A wider (cheaper) one was tried: its
#: φ is off by up to 3e-5 at a few grid points, too much for the arclength condition.
SOLVE_WIDTH = DEFAULT_WIDTH

#: Scales of the arclength in (φ, H a) resp. (c/a, H a): a step of length 1 moves φ by S_PHI,
#: c/a by S_C or H a by S_H.
S_PHI, S_C, S_H = 0.01, 0.05, 0.1


@single_blas_thread
def solve_cmc(series, h_times_a=None, arclength=None, cell="fixed", phi=None,
              width=DEFAULT_WIDTH, max_iterations=30, tol=1e-2, solve_width=SOLVE_WIDTH,
              floor=True, min_width=MIN_WIDTH):
    """Coefficients whose zero set has (as nearly as N terms allow) constant H.

    Parameters
    ----------
    series : FourierSeries
        Starting level function (plus side = second-listed labyrinth); its terms are kept.
    h_times_a : float, optional
        Prescribed mean curvature H·a (labyrinth convention). Without it H is free and
        ``arclength`` must be given.
    arclength : tuple, optional
        (x_p, h_p, t_x, t_h, s_x, s_h, ds): the pseudo-arclength condition
        t_x (x − x_p)/s_x + t_H (H a − h_p)/s_H = ds, where x is φ for ``cell="fixed"`` and
        c/a for ``cell="constant_phi"``.
    cell : {"fixed", "constant_phi"}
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
        Keep the sign of f well inside both sides (:func:`.fourier_problem.interior_floor`).
        Off only for a start whose interior is known to be wrong: a cut neck
        (:func:`.pinches.cross_neck`).
    min_width : float
        The narrowest quadrature width the start and the result may need, units of a: a
        surface with a thinner neck raises at once instead of being solved on a finer grid
        (:func:`.fourier_branch.follow_arc` refuses its predictor's start so).

    Returns
    -------
    CMCState

    Raises
    ------
    PhasefitError
        When the start or the result needs a quadrature narrower than ``min_width``.
    """
    if (h_times_a is None) == (arclength is None):
        raise ValueError("give exactly one of h_times_a and arclength")
    if cell not in ("fixed", "constant_phi"):
        raise ValueError(f"cell must be 'fixed' or 'constant_phi', not {cell!r}")
    free_cell = cell == "constant_phi"
    if free_cell and phi is None:
        raise ValueError("cell='constant_phi' needs phi")
    # the tube must fit inside the surface's reach: narrower for thin struts and necks
    first = fitting_quadrature(series, width=solve_width, min_width=min_width)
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
        q, h, dh, speed = measure_surface(cand, grid, solve_width, previous)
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
        final = fitting_quadrature(current, width=min(width, solve_width), min_width=min_width)
        h_final = mean_curvature(current, final.points)
    else:
        final, h_final = m[0], m[1]
    return cmc_state(current, final, h_final, converged, it,
                  minimal=h_times_a is not None and float(h_times_a) == 0.0)


def _wandered(arclength, phi, c_over_a, h_times_a, free_cell):
    """Whether an arclength iterate has left the step's neighbourhood (4 steps away).

    :func:`.fourier_branch.follow_arc` refuses a result more than two steps from where it
    started; an iterate that far off has found another part of the branch, or none (measured at 24
    terms: steps of 0.25 that ran to H a = −1.1 for all their iterations).
    """
    x_p, h_p, _, _, s_x, s_h, ds = arclength
    x = c_over_a if free_cell else phi
    return float(np.hypot((x - x_p) / s_x, (h_times_a - h_p) / s_h)) > 4.0 * abs(ds)
