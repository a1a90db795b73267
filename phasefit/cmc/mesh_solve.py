"""One exact-mesh CMC companion at a given H·a or φ, Richardson-extrapolated.

:func:`discrete_cmc` marches from the discrete minimal surface to the target along the branch
(:mod:`.mesh_newton`), solves there, and with ``refine`` solves again on the mesh of twice the
edge length: the h² extrapolation of the two gives φ, σ (or H·a) and its estimated error.
The single solves never rebase: each is a critical point of one discrete problem per mesh.

Validation
----------
``tests/cmc/test_mesh_solver.py``: a sphere (known answer H = +1/R, the sign convention),
exact derivatives against finite differences, the H = 0 limit (the exact member, O(h²)),
ΔA = ∫ λ dV_T along a branch through a fold, the cotangent-Laplacian H of a solved mesh, and
the folds of both branches. ``benchmarks/cmc_reference.py``: the folds of the fixed-c/a
branches (H'-T at c/a = 0.80: φ maximum at H·a = −0.0609, H·a >= −0.1506, φ minimum at
+0.353; S'-S'' at c/a = 0.70: φ minimum at +0.1065, H·a >= −0.446; h² extrapolation from
h = 0.01, 0.005 a), and the reference points of :mod:`.mesh_reference`.
"""

from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import PhasefitError
from .mesh_newton import arclength_weights, branch_start, march, newton
from .mesh_problem import PieceProblem, curvature_spread

__all__ = ["DiscreteCMC", "discrete_cmc", "COMPANION_EDGE_LENGTH"]

#: Edge length (units of a) of the finer mesh for one companion as ``phasefit cmc`` solves it;
#: the coarser one is twice it. Measured against the refined reference
#: (tests/data/cmc_reference.csv, H·a = −0.1, +0.1, +0.2 on both families, python
#: benchmarks/cmc_mesh.py): the extrapolated φ within 2.2e-5 and σ within 2e-6 relative
#: (0.01 a: φ within 6e-5), in 4-15 s of CPU.
COMPANION_EDGE_LENGTH = 0.007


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
        (dimensionless; see ``MeshProblem.residual``).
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


#: How the two targets are named in messages.
_NAMES = {"h": "H·a", "phi": "phi"}


def _solve_target(prob, kind, target, step=0.01, max_step=0.02, min_step=1e-4):
    """The companion on ``prob``'s mesh with H·a (``kind="h"``) or φ (``"phi"``) = target,
    reached by continuation from the minimal surface; returns (u, λ, V_T, iterations, res)."""
    w = arclength_weights(prob)
    nv = prob.nv
    y, tau, it, res = branch_start(prob, w)
    comp = nv if kind == "h" else nv + 1
    value = (lambda y: y[nv] / 2.0) if kind == "h" else (lambda y: prob.phi(y[:nv]))
    if abs(value(y) - target) < 1e-15:
        return y[:nv], y[nv], y[nv + 1], it, res
    direction = 1 if np.sign(tau[comp]) == np.sign(target - value(y)) else -1
    previous, t_prev = y, direction * tau
    gen = march(prob, y, tau, w, 0.0, direction, step, max_step, min_step, np.inf, 10000)
    while True:
        try:
            y, tau, _, _, rebased = next(gen)
        except StopIteration as stop:
            raise PhasefitError(f"no exact-mesh CMC companion of {prob.family} omega0 = "
                                f"{prob.omega0:g} with {_NAMES[kind]} = {target:g} (mesh edge "
                                f"{prob.edge_length:g} a) on this side of the branch: "
                                f"continuation ended ({stop.value})") from None
        if rebased:
            previous, t_prev = y, tau
            continue
        if np.sign(value(y) - target) != np.sign(value(previous) - target):
            break
        if np.sign(tau[comp]) != np.sign(t_prev[comp]):
            raise PhasefitError(f"no exact-mesh CMC companion of {prob.family} omega0 = "
                                f"{prob.omega0:g} with {_NAMES[kind]} = {target:g} on the "
                                f"minimal member's branch: {_NAMES[kind]} turns back at "
                                f"{value(y):.6g} (a fold; mesh edge {prob.edge_length:g} a); "
                                f"beyond it see phasefit cmc --scan")
        previous, t_prev = y, tau
    f = (target - value(previous)) / (value(y) - value(previous))
    guess = previous + f * (y - previous)
    if kind == "h":
        return newton(prob, guess[:nv], 2.0 * target, guess[nv + 1], "h")
    v_target = prob.volume0 + (target - prob.member.phi) * prob.prism_volume
    return newton(prob, guess[:nv], guess[nv], v_target, "volume")


def discrete_cmc(family, omega0, h_times_a=None, volume_fraction=None, edge_length=0.02,
                 refine=True, progress=None):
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
    progress : callable, optional
        Called with no argument after each mesh's solve.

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
    if h_times_a is not None and volume_fraction is not None:
        raise PhasefitError("give h_times_a or volume_fraction, not both")
    kind, target = ("h", float(h_times_a)) if h_times_a is not None else ("phi", volume_fraction)
    results = []
    for h in ((edge_length, 2.0 * edge_length) if refine else (edge_length,)):
        prob = PieceProblem(family, omega0, h)
        if target is None:
            target = prob.member.phi
        u, lam, vt, it, res = _solve_target(prob, kind, float(target))
        results.append((prob, u, lam, it, res))
        if progress is not None:
            progress()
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
                       curvature_spread=curvature_spread(prob, u))
