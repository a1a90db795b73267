"""Necks and walls of a level surface at the cell's symmetry points, and how to open one.

A topological transition of a level surface f = 0 happens where a critical point of f crosses
the zero level: a tube of one side pinches off there (a neck), or a wall between two parts
of one side breaks through. In a symmetric series the likely places are the symmetry points
of the cell (the sites of :func:`phasefit.levelsets.critical_points` at Z = 0 and Z = c/2), where
∇f = 0 for every series of the group. Near such a point p

    f(p + x) ≈ f(p) + ½ Σ_i λ_i x_i²        (λ_i the eigenvalues of the Hessian),

so the surface crosses the eigen-direction i at |x_i| = (2 |f(p)| / |λ_i|)^½ when λ_i has
the sign opposite to f(p): that is the neck's radius (f(p) > 0: a tube of the plus side
through p, narrowed in those directions) or the wall's half-thickness (f(p) < 0).

:func:`open_neck` subtracts a multiple of a kernel peaked at p so that f(p) changes sign: the
tube is cut (and the other side joins up through the gap), with a gap of a chosen width along
the direction in which the tube ran. A constant-mean-curvature solve from there
(:func:`cross_neck`) lands on the branch of the other topology, which meets the first one at
the pinched surface.

Lengths in units of a.
"""

from dataclasses import dataclass

import numpy as np

from ..errors import PhasefitError
from ..levelsets import DEFAULT_WIDTH, FourierSeries, critical_points
from .fourier_problem import single_blas_thread
from .fourier_solve import solve_cmc

__all__ = ["Neck", "necks", "narrowest_neck", "neck_at", "open_neck", "cross_neck"]


@dataclass(frozen=True)
class Neck:
    """A narrowing of one side of the surface at a symmetry point.

    Attributes
    ----------
    site : str
        Name of the symmetry point, as in :func:`phasefit.levelsets.critical_points` (e.g. ``"6h"``:
        the 6-fold axis at Z = c/2).
    point : (3,) ndarray
        Its Cartesian position, units of a.
    value : float
        f at the point: positive when the plus side (second-listed labyrinth) runs through
        it, negative for the minus side.
    curvatures : (3,) ndarray
        Eigenvalues of the Hessian of f there, units of 1/a².
    width : float
        Distance from the point to the surface across the narrowing (the radius of a tube,
        the half-thickness of a wall), quadratic estimate, units of a.
    """

    site: str
    point: np.ndarray
    value: float
    curvatures: np.ndarray
    width: float

    @property
    def side(self):
        """``"plus"`` or ``"minus"``: which side runs through the point."""
        return "plus" if self.value > 0 else "minus"


def _neck(series, name, point):
    f, _, hess = series.derivatives(point)
    lam = np.linalg.eigvalsh(hess)
    across = lam[np.sign(lam) == -np.sign(f)]
    # a narrowing is a saddle of f: the side runs on along some directions and is bounded
    # across the others; at an extremum the point is the middle of a pocket or of a side's
    # bulk instead
    saddle = 0 < len(across) < 3
    width = float(np.sqrt(2.0 * abs(f) / np.max(np.abs(across)))) if saddle else np.inf
    return Neck(name, point, float(f), lam, width)


def _points(series):
    half = np.array([0.0, 0.0, series.c_over_a / 2.0])
    return [(p.name, np.array([*p.site, 0.0]) + p.height * half)
            for p in critical_points(series.group.key)]


def necks(series):
    """The narrowings at the cell's symmetry points, narrowest first.

    Parameters
    ----------
    series : FourierSeries

    Returns
    -------
    list of Neck
        The saddle points of f (finite width).
    """
    found = [_neck(series, name, p) for name, p in _points(series)]
    return sorted((n for n in found if np.isfinite(n.width)), key=lambda n: n.width)


def narrowest_neck(series):
    """The narrowest :class:`Neck` of the surface, or None if there is none."""
    found = necks(series)
    return found[0] if found else None


def neck_at(series, site):
    """The :class:`Neck` at the named symmetry point (its width may be inf)."""
    for name, p in _points(series):
        if name == site:
            return _neck(series, name, p)
    raise ValueError(f"no symmetry point {site!r} in {series.group.key}")


def open_neck(series, neck, gap, blur=0.08):
    """The series with the neck cut by a gap: a change concentrated about the neck's point.

    The change is a multiple of the kernel K(r) = Σ_j t_j(p) t_j(r) e^(−(|k_j| b)²/2) / m_j
    (m_j the number of waves of term j): the projection on the series' terms of a Gaussian
    bump of width b at p, the same for any number of terms. Shifting the constant instead
    would move the whole surface and thin every other strut with it (measured on a 12-term
    H'-T companion: the quadrature then needs half the width and 4× the nodes, and the
    solve from it takes over 10× longer).

    Parameters
    ----------
    series : FourierSeries
    neck : Neck
        The narrowing to cut (of this series, finite width).
    gap : float
        Width of the new gap along the direction in which the tube (or wall) ran, units of a;
        in the quadratic estimate the new surface crosses that direction at ±gap/2.
    blur : float
        Width b of the bump, units of a.

    Returns
    -------
    FourierSeries
        Same terms and constant; f at the point changes sign.
    """
    if not np.isfinite(neck.width):
        raise ValueError(f"f has an extremum at {neck.site}, not a neck")
    p = neck.point
    kernel = np.array([np.cos(t.k @ p).sum() / len(t.k) * np.exp(-0.5 * (t.norm * blur) ** 2)
                       for t in series.terms])
    k_value, _, k_hess = FourierSeries(series.group, series.c_over_a, series.terms,
                                       kernel).derivatives(p)
    # the steepest of the directions along which the tube ran (curvature of f's sign there)
    lam, vectors = np.linalg.eigh(series.derivatives(p)[2])
    along = np.flatnonzero(np.sign(lam) == np.sign(neck.value))
    j = along[np.argmax(np.abs(lam[along]))]
    u = vectors[:, j]
    # f − s K: at p the value f(p) − s K(p) = −sign·δ, along u the curvature λ − s u·K''u;
    # the crossing at ±gap/2 asks sign·δ = q (λ − s u·K''u), q = ½ (gap/2)²: linear in s
    q = 0.5 * (gap / 2.0) ** 2
    s = (neck.value + q * lam[j]) / (k_value + q * float(u @ k_hess @ u))
    return FourierSeries(series.group, series.c_over_a, series.terms,
                         series.coefficients - s * kernel, series.constant)


#: Width of the gap that :func:`cross_neck` opens (units of a).
NECK_GAP = 0.1


@single_blas_thread
def cross_neck(state, towards, gap=NECK_GAP, first_step=0.02, width=DEFAULT_WIDTH,
               cell="fixed", phi=None):
    """Step across the pinch of the narrowest neck onto the branch of the other topology.

    A branch that runs into a pinch ends there for the solver (the quadrature's tube no longer
    fits the neck). The branch of the other topology meets it at the pinched surface. Where
    both approach the pinch from the same side in H a, as H'-T's B and M1 do (measured: both
    from below), both exist at an H a short of the pinch. So the neck is cut
    (:func:`open_neck`) and the problem solved again at the same H a (and the same
    c/a, resp. φ): the result is the companion across the transition. Its neighbour at
    H a + ``towards`` · ``first_step`` gives the secant for :func:`.fourier_branch.follow_arc`,
    which steps back the way the first branch came in H a, away from the pinch.

    Parameters
    ----------
    state : CMCState
        A companion with a narrow neck at a symmetry point (:func:`narrowest_neck`).
    towards : {1.0, -1.0}
        Direction in H a of the neighbour.
    gap : float
        Width of the cut (units of a) in the starting guess; if that fails, twice as wide.
    first_step : float
        |Δ(H a)| of the neighbour.
    width, cell, phi
        As in :func:`.fourier_solve.solve_cmc`.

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
