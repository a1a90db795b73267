"""Branches of exact-mesh CMC companions at fixed c/a, with their extrema.

:func:`discrete_branch` follows the branch through the discrete minimal surface in both
directions of its arclength (:func:`.mesh_newton.march`) and locates the extrema of φ (folds in
the volume) and of H·a (folds in H) to 1e-8 in arclength by a secant search on the tangent's
component. Where the mesh distorts the branch is rebased (tangential redistribution, new
normal lines), recorded with the jump of H·a it causes: a measure of the discretisation error
there.
"""

from dataclasses import dataclass

import numpy as np

from ..errors import PhasefitError
from .mesh_newton import arclength_weights, branch_start, march, newton, tangent
from .mesh_problem import PieceProblem

__all__ = ["DiscreteBranchPoint", "BranchExtremum", "DiscreteBranch", "discrete_branch"]


@dataclass(frozen=True)
class DiscreteBranchPoint:
    """One step of a branch.

    Attributes
    ----------
    s : float
        Arclength (dimensionless, signed: s > 0 on the side where V_T first grows).
    h_times_a, phi, sigma : float
        As in :class:`.mesh_solve.DiscreteCMC` (φ and σ by differences).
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
        As in :class:`.mesh_solve.DiscreteCMC`.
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


def _state(prob, u, lam, vt, s, res):
    return DiscreteBranchPoint(s=float(s), h_times_a=float(lam / 2.0), phi=float(prob.phi(u)),
                       sigma=float(prob.sigma(u)), area=prob.area(u), volume=prob.volume(u),
                       residual=float(res), base=getattr(prob, "rebases", 0))


def _locate(prob, y, tau, w, ds_hi, component):
    """Arclength offset (from y along τ) where the tangent's ``component`` (nv: λ, nv+1: V)
    vanishes, by a safeguarded secant search; returns (offset, u, λ, V)."""
    nv = prob.nv

    def solve(ds):
        pred = y + ds * tau
        u, lam, vt, _, _ = newton(prob, pred[:nv], pred[nv], pred[nv + 1], "arc",
                                   (y, tau, w, ds))
        return tangent(prob, u, lam, tau, w)[component], u, lam, vt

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
        (:meth:`PieceProblem.rebase`); each rebase and the jump of H·a it causes are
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
    prob = PieceProblem(family, omega0, edge_length)
    w = arclength_weights(prob)
    nv = prob.nv
    y0, tau0, _, res = branch_start(prob, w)
    points = [_state(prob, y0[:nv], y0[nv], y0[nv + 1], 0.0, res)]
    extrema, reasons, jumps = [], {}, []
    unknown = set(sides) - {"positive", "negative"}
    if unknown or not sides:
        raise PhasefitError(f"sides must be 'positive' and/or 'negative', got {sides!r}")
    for direction, side in ((1, "positive"), (-1, "negative")):
        if side not in sides:
            continue
        prob.reset()
        y_prev, t_prev, s_prev = y0, direction * tau0, 0.0
        gen = march(prob, y0, tau0, w, 0.0, direction, step, max_step, min_step, h_limit,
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
