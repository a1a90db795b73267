"""Family landmarks and the inverse map c/a -> ω0, from the exact computation.

Every landmark is located by root finding on the exact quantities of
:func:`phasefit.minimal.geometry.compute_member` (never read off a table): extrema as roots of a
fourth-order central difference of the exact function (step 1e-3, truncation ~1e-13,
rounding ~1e-12), bracketed by a scan of 121 exact members. Known exact relation used as a
test (docs/DESIGN.md §6.4): σ is stationary exactly where c/a is, so the σ minimum sits at the c/a
maximum.
"""

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..errors import OutOfRangeError
from ..families import get_family
from .geometry import compute_member

__all__ = ["Extremum", "Landmarks", "landmarks", "omega0_for_c_over_a"]


def _brentq(*args, **kwargs):
    # scipy.optimize is imported on first use: it was most of `phasefit family`'s start-up.
    from scipy.optimize import brentq

    return brentq(*args, **kwargs)


_FD_STEP = 1e-3
_SCAN = 121
_XTOL = 1e-13


@dataclass(frozen=True)
class Extremum:
    """A stationary point of a family quantity: its ω0 and the value there."""

    omega0: float
    value: float

    def as_dict(self):
        return {"omega0": self.omega0, "value": self.value}


@dataclass(frozen=True)
class Landmarks:
    """The landmarks of one family (all dimensionless).

    Attributes
    ----------
    family : str
        ``"ss"`` or ``"ht"``.
    c_over_a_max : Extremum
        The maximum of c/a; no member of the family has a larger cell ratio.
    sigma_min, sigma_max : Extremum
        The local minimum and maximum of σ = S/V^(2/3) in the middle of the range.
    phi_half_omega0 : float
        The ω0 where the two labyrinths have equal volume (φ = 1/2).
    """

    family: str
    c_over_a_max: Extremum
    sigma_min: Extremum
    sigma_max: Extremum
    phi_half_omega0: float

    def as_dict(self):
        """The CLI/JSON contract: ``c_over_a_max``, ``sigma_min``, ``sigma_max`` as
        ``{"omega0", "value"}`` objects and ``phi_half_omega0``."""
        return {"c_over_a_max": self.c_over_a_max.as_dict(),
                "sigma_min": self.sigma_min.as_dict(), "sigma_max": self.sigma_max.as_dict(),
                "phi_half_omega0": self.phi_half_omega0}


def _exact(fam, name):
    return lambda w: float(getattr(compute_member(fam, w), name))


def _derivative(f, w, h=_FD_STEP):
    return (-f(w + 2 * h) + 8 * f(w + h) - 8 * f(w - h) + f(w - 2 * h)) / (12 * h)


def _stationary(f, lo, hi):
    w = _brentq(lambda x: _derivative(f, x), lo, hi, xtol=_XTOL)
    return Extremum(omega0=float(w), value=f(w))


def _scan_grid():
    # Uniform in logit over [0.02, 0.98]: all landmarks lie well inside.
    u = np.linspace(np.log(0.02 / 0.98), np.log(0.98 / 0.02), _SCAN)
    return 1.0 / (1.0 + np.exp(-u))


def landmarks(family) -> Landmarks:
    """Compute the landmarks of a family.

    Parameters
    ----------
    family : str or Family
        Any accepted family name.

    Returns
    -------
    Landmarks

    Examples
    --------
    >>> lm = landmarks("ss")
    >>> round(lm.c_over_a_max.value, 3), round(lm.c_over_a_max.omega0, 3)
    (0.783, 0.517)
    """
    return _landmarks(get_family(family).key)


@lru_cache(maxsize=None)
def _landmarks(key):
    fam = get_family(key)
    grid = _scan_grid()
    members = [compute_member(fam, w) for w in grid]
    ca = np.array([m.c_over_a for m in members])
    sigma = np.array([m.sigma for m in members])
    phi = np.array([m.phi for m in members])

    i = int(np.argmax(ca))
    ca_max = _stationary(_exact(fam, "c_over_a"), grid[i - 1], grid[i + 1])

    # σ decreases from +inf, has one local minimum then one local maximum, then decreases.
    dsig = np.diff(sigma)
    turns = np.nonzero(np.sign(dsig[1:]) != np.sign(dsig[:-1]))[0] + 1
    if len(turns) != 2 or not dsig[turns[0] - 1] < 0 < dsig[turns[0]]:
        raise RuntimeError(f"expected one local minimum then one maximum of sigma for "
                           f"{fam.name}, found turning points at {grid[turns]}")
    f_sigma = _exact(fam, "sigma")
    s_min = _stationary(f_sigma, grid[turns[0] - 1], grid[turns[0] + 1])
    s_max = _stationary(f_sigma, grid[turns[1] - 1], grid[turns[1] + 1])

    j = int(np.nonzero(np.diff(np.sign(phi - 0.5)))[0][0])
    f_phi = _exact(fam, "phi")
    phi_half = _brentq(lambda w: f_phi(w) - 0.5, grid[j], grid[j + 1], xtol=_XTOL)
    return Landmarks(family=fam.key, c_over_a_max=ca_max, sigma_min=s_min, sigma_max=s_max,
                     phi_half_omega0=float(phi_half))


def omega0_for_c_over_a(family, c_over_a):
    """The two family members with a given cell ratio.

    Parameters
    ----------
    family : str or Family
        Any accepted family name.
    c_over_a : float
        Cell ratio c/a (> 0, at most the family maximum).

    Returns
    -------
    dict
        ``{"left": ω0 or None, "right": ω0 or None}``: the solutions below and above the
        ω0 of the c/a maximum. A branch whose solution lies outside the accurate ω0 range is
        ``None``.

    Raises
    ------
    OutOfRangeError
        If ``c_over_a`` is not a positive number, exceeds the family maximum, or has no
        solution inside the accurate range on either branch.

    Examples
    --------
    >>> sol = omega0_for_c_over_a("ss", 0.64)
    >>> sol["left"] < 0.517 < sol["right"]
    True
    """
    fam = get_family(family)
    try:
        r = float(c_over_a)
    except (TypeError, ValueError):
        raise OutOfRangeError(f"c/a must be a number, got {c_over_a!r}") from None
    if not np.isfinite(r) or r <= 0:
        raise OutOfRangeError(f"c/a must be a positive number, got {c_over_a!r}")
    peak = landmarks(fam).c_over_a_max
    if r > peak.value:
        # Enough digits that the two numbers visibly differ (0.7826345 vs 0.7826338, not
        # "0.782634 exceeds the maximum 0.782634").
        digits = next((d for d in range(6, 18) if f"{r:.{d}g}" != f"{peak.value:.{d}g}"), 17)
        raise OutOfRangeError(
            f"c/a = {r:.{digits}g} exceeds the {fam.name} maximum {peak.value:.{digits}g} "
            f"(at omega0 = "
            f"{peak.omega0:.6f}): no {fam.name} minimal surface has this cell ratio")
    f = _exact(fam, "c_over_a")
    out = {}
    for side, lo, hi in (("left", fam.omega0_min, peak.omega0), ("right", peak.omega0, fam.omega0_max)):
        f_lo, f_hi = f(lo) - r, f(hi) - r
        if r == peak.value:
            out[side] = peak.omega0
        elif f_lo * f_hi > 0:
            out[side] = None
        else:
            out[side] = float(_brentq(lambda w: f(w) - r, lo, hi, xtol=_XTOL))
    if out["left"] is None and out["right"] is None:
        raise OutOfRangeError(
            f"c/a = {r:g} is below the {fam.name} range covered accurately "
            f"(omega0 in [{fam.omega0_min}, {fam.omega0_max}])")
    return out
