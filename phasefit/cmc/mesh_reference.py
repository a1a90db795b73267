"""Reference points of the CMC companions: fixed-H sweeps on refined meshes, h²-extrapolated.

:func:`reference_points` solves the companions at given H·a on a sequence of meshes and
extrapolates φ and σ in h² from the two finest, with the difference as the error estimate.
These are the independent reference that ``tests/data/cmc_reference.csv`` holds and that
``benchmarks/cmc_reference.py`` writes (estimated errors ≤ 1.9e-5 in φ and ≤ 1.6e-6 relative
in σ at |H·a| ≤ 0.2).
"""

from dataclasses import dataclass

import numpy as np

from ..errors import PhasefitError
from .mesh_newton import arclength_weights, branch_start, march, newton
from .mesh_problem import PieceProblem

__all__ = ["ReferencePoint", "reference_points"]


def _fixed_h_sweep(prob, h_values, step=0.01, max_step=0.04, min_step=1e-4):
    """φ, σ (by differences) at each H·a of ``h_values`` on ``prob``'s mesh, on the branch
    through the minimal member before the first fold in H on each side (NaN beyond it).
    The continuation only supplies starting guesses (hence the long steps); each value is a
    Newton solve at its fixed H."""
    w = arclength_weights(prob)
    nv = prob.nv
    y0, tau0, _, _ = branch_start(prob, w)
    h_values = np.asarray(h_values, float)
    out = np.full((len(h_values), 2), np.nan)
    for direction in (1, -1):
        prob.reset()
        previous, t_prev = y0, direction * tau0
        for y, tau, _, _, rebased in march(prob, y0, tau0, w, 0.0, direction, step, max_step,
                                            min_step, np.abs(h_values).max() + 0.01, 10000):
            if not rebased and np.sign(tau[nv]) != np.sign(t_prev[nv]):
                break                                        # the fold in H: stop before it
            h0, h1 = previous[nv] / 2.0, y[nv] / 2.0
            for k, target in enumerate(h_values):
                if rebased or not np.isnan(out[k, 0]) or (h0 - target) * (h1 - target) > 0:
                    continue
                f = (target - h0) / (h1 - h0) if h1 != h0 else 0.0
                guess = previous + f * (y - previous)
                uu = newton(prob, guess[:nv], 2.0 * target, guess[nv + 1], "h")[0]
                out[k] = prob.phi(uu), prob.sigma(uu)
            previous, t_prev = y, tau
    return out


@dataclass(frozen=True)
class ReferencePoint:
    """A CMC companion at one H·a from several meshes, Richardson-extrapolated.

    Attributes
    ----------
    family, omega0, c_over_a
        As in :class:`.mesh_solve.DiscreteCMC`.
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
        prob = PieceProblem(family, omega0, h)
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
