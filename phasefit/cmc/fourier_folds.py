"""What a followed branch of Fourier companions shows: its folds, pinches and dA/dV_T = 2H.

The points are :class:`.fourier_branch.BranchPoint` in arclength order; a step across a pinch
starts a new ``segment`` (a jump between two branches), so each segment is read on its own.
"""

from dataclasses import dataclass

import numpy as np

__all__ = ["Fold", "crossings", "branch_folds", "identity_errors"]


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
