"""Newton and pseudo-arclength steps for the exact-mesh CMC problem.

The KKT equations ∇A − λ∇V_T = 0, V_T = V_target of :mod:`.mesh_problem` are solved by Newton
with the exact Jacobian (a sparse direct solve of the bordered system) to machine-level
residuals (:func:`newton`): at fixed volume, at fixed λ = 2H, or with a pseudo-arclength
condition. :func:`march` continues a solution along its branch in (φ, H·a, u) (φ scaled by
:data:`PHI_SCALE`, u by :data:`U_SCALE`), so folds in H (H extremum, regular in V) and folds in
V (φ extremum, regular in H) are passed alike; where the mesh distorts it rebases the problem
and goes on.
"""

import numpy as np

from .mesh_problem import cross

__all__ = ["PHI_SCALE", "U_SCALE", "NoConvergence", "newton", "tangent", "arclength_weights",
           "minimal_solution", "branch_start", "march"]

#: Scale of φ against H·a in the continuation's arclength ds² = (dφ/PHI_SCALE)² + d(H·a)²:
#: along the branches φ changes some 50 times less than H·a.
PHI_SCALE = 0.02

#: Scale of the mean square displacement (units of a) in the same arclength.
U_SCALE = 0.05

MAX_NEWTON = 25


class NoConvergence(Exception):
    pass


def _bordered(K, cols, rows, corner):
    """The sparse matrix [[K, cols], [rows, corner]] (cols: (N, k), rows: (k, N))."""
    from scipy import sparse

    return sparse.bmat([[K, sparse.csr_matrix(cols)],
                        [sparse.csr_matrix(rows), sparse.csr_matrix(corner)]], format="csc")


def newton(prob, u, lam, vt, mode, arc=None):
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
    for it in range(1, MAX_NEWTON + 1):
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
            raise NoConvergence("singular Jacobian")
        u += step
        lam += dlam
        vt += dvt
        size = np.max(np.abs(step))
        # Quadratic convergence ends at rounding: a step below 1e-13 a, or one that no longer
        # shrinks (rounding noise of the sparse solve, well below 1e-9 a).
        if size < 1e-13 or (size < 1e-9 and size > 0.3 * previous):
            return u, lam, vt, it, prob.residual(u, lam)
        previous = size
    raise NoConvergence(f"Newton did not converge in {MAX_NEWTON} iterations")


def tangent(prob, u, lam, previous, w):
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


def arclength_weights(prob):
    """Diagonal arclength metric on y = (u, λ, V):
    ds² = (dH·a)² + (dφ/PHI_SCALE)² + <du²>/U_SCALE², H·a = λ a/2 (a = 1), <du²> the
    area-weighted mean square displacement. The u term keeps the metric definite where the
    branch turns in both φ and H at once."""
    x = prob.x0[prob.faces]
    tri = 0.5 * np.linalg.norm(cross(x[:, 1] - x[:, 0], x[:, 2] - x[:, 0]), axis=1)
    vertex_area = np.bincount(prob.faces.ravel(), np.repeat(tri / 3.0, 3), prob.nv)
    return np.concatenate([vertex_area / (vertex_area.sum() * U_SCALE ** 2),
                           [0.25, 1.0 / (prob.prism_volume * PHI_SCALE) ** 2]])


def minimal_solution(prob):
    """The discrete minimal surface at V_T of the exact mesh (λ = O(h²), φ exact)."""
    return newton(prob, np.zeros(prob.nv), 0.0, prob.volume0, "volume")


def branch_start(prob, w):
    """Where every branch of ``prob`` starts: the discrete minimal surface and its tangent.

    Returns (y0, τ0, iterations, residual): y0 = (u, λ, V_T) of :func:`minimal_solution`, τ0
    the unit tangent (metric ``w``) oriented so that V_T grows.
    """
    u, lam, vt, it, res = minimal_solution(prob)
    towards_volume = np.zeros(prob.nv + 2)
    towards_volume[prob.nv + 1] = 1.0
    return (np.concatenate([u, [lam, vt]]), tangent(prob, u, lam, towards_volume, w), it, res)


def march(prob, y, tau, w, s, direction, step, max_step, min_step, h_limit, max_points,
           s_limit=np.inf, rebase=False):
    """Pseudo-arclength continuation from y = (u, λ, V) along ``direction``·τ.

    Yields (y, τ, s, residual, rebased) after each accepted step; stops at |H·a| > h_limit,
    at |s| >= s_limit, after ``max_points`` steps, or when the step falls below ``min_step``.
    The generator's return value is the reason. With ``rebase``, when the mesh has distorted
    (:meth:`.mesh_problem.PieceProblem.distorted`) the problem is rebased in place and the state
    re-solved on the hyperplane through it normal to the tangent: that state is yielded with
    ``rebased = True`` (same s; earlier u vectors are then in the old base and must not be
    mixed with later ones).
    """
    nv = prob.nv
    tau = direction * tau
    ds = step
    for _ in range(max_points):
        while True:
            pred = y + ds * tau
            try:
                u, lam, vt, it, res = newton(prob, pred[:nv], pred[nv], pred[nv + 1], "arc",
                                              (y, tau, w, ds))
                if prob.flipped(u):
                    raise NoConvergence("a triangle turned over")
                break
            except NoConvergence as exc:
                ds *= 0.5
                if ds < min_step:
                    return f"step below {min_step:g} at H·a = {y[nv] / 2:.4f} ({exc})"
        y_new = np.concatenate([u, [lam, vt]])
        tau = tangent(prob, u, lam, tau, w)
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
                u, lam, vt, _, res = newton(prob, np.zeros(nv), lam, vt, "arc",
                                             (y_base, tau, w, 0.0))
            except NoConvergence as exc:
                return f"rebasing failed at H·a = {lam / 2:.4f} ({exc})"
            tau = tangent(prob, u, lam, tau, w)
            y = np.concatenate([u, [lam, vt]])
            yield y, tau, s, res, True
        if abs(lam / 2) > h_limit:
            return f"|H·a| > {h_limit:g}"
        if abs(s) >= s_limit:
            return f"|s| >= {s_limit:g}"
        if it <= 4:
            ds = min(max_step, 1.3 * ds)
    return f"{max_points} steps"
