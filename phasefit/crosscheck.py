"""Independent second routes for the hard quantities (validation, not used by the tables).

* :func:`area_piece_2d` - the piece's area by the 2-D integral of eq. 2.9,
  ``S_p = 3 ∫_0^{π/n} dθ ∫_0^1 dr r (1 + r²)² (|s₊|² + |s₋|²)``, with the three roots from
  Cardano's formula (not the trigonometric form used everywhere else) and the sum over the
  three sheets, so it shares neither the root formula nor the sheet choice with
  :mod:`phasefit.geometry`.

The integrand has a 1/|ω − ω0| singularity at ω0 on the edge θ = 0 (two sheets meet there)
and, for n = 4, |ω|^(−4/3) at the origin. Both are integrable; a tensor product of
Gauss-Legendre panels graded geometrically toward them (ratio 0.15) converges exponentially
in the number of grading levels (the hp-quadrature argument); with the defaults (24 levels,
20 nodes per panel) it agrees with the boundary formula to ~1e-15.
"""

import numpy as np

from .families import get_family
from .geometry import cell_lengths, check_omega0
from .quadrature import gauss_legendre
from .weierstrass import gamma

__all__ = ["sum_abs_R_squared_cardano", "area_piece_2d"]


def sum_abs_R_squared_cardano(omega, n, omega0):
    """``Σ_m |R_m(ω)|²`` over the three roots of eq. 2.4, by Cardano's formula.

    For the depressed cubic ``R³ + pR + q = 0`` the roots are ``u e^{2πim/3} + v e^{−2πim/3}``
    with ``u³ = −q/2 ± √(q²/4 + p³/27)`` and ``uv = −p/3``, so the sum is ``3(|u|² + |v|²)``.
    The sign is chosen for the larger |u³| (no cancellation); P is used in factored form.
    """
    omega = np.asarray(omega, dtype=complex)
    on = omega ** n
    P = (on - omega0 ** n) * (on - omega0 ** (-n))
    alpha = omega ** (6 - n) * P
    p = 3.0 * np.cbrt(gamma(n, omega0)) * omega ** 2 / alpha
    q = 2.0 / alpha
    root = np.sqrt(q * q / 4.0 + p ** 3 / 27.0)
    u3 = np.where(np.abs(-q / 2 + root) >= np.abs(-q / 2 - root), -q / 2 + root, -q / 2 - root)
    u = u3 ** (1.0 / 3.0)
    v = -p / (3.0 * u)
    return 3.0 * (np.abs(u) ** 2 + np.abs(v) ** 2)


def _graded_toward(a, b, point, levels, ratio=0.15):
    """Break points of [a, b] graded geometrically toward ``point`` (one of a, b or inside)."""
    breaks = {a, b}
    for end in (a, b):
        span = abs(end - point)
        if span == 0.0:
            continue
        sign = np.sign(end - point)
        for k in range(1, levels + 1):
            breaks.add(point + sign * span * ratio ** k)
    breaks.add(point)
    return np.array(sorted(breaks))


def _panel_nodes(breaks, order):
    x, w, _ = gauss_legendre(order)
    a, b = breaks[:-1, None], breaks[1:, None]
    return (a + (b - a) * 0.5 * (x + 1.0)).ravel(), (0.5 * (b - a) * w).ravel()


def area_piece_2d(family, omega0, levels=24, order=20):
    """Area S_p of the basic piece (a = 1) by the 2-D integral of eq. 2.9.

    Parameters
    ----------
    family : str or Family
        Family name.
    omega0 : float
        Family parameter.
    levels : int
        Geometric grading levels toward each singular point.
    order : int
        Gauss-Legendre nodes per panel and direction.

    Returns
    -------
    float
        ``S_p / a²``, comparable with ``compute_member(...).area_piece``.
    """
    fam = get_family(family)
    n = fam.n
    omega0 = check_omega0(fam, omega0)
    r_breaks = np.union1d(_graded_toward(0.0, omega0, omega0, levels),
                          _graded_toward(omega0, 1.0, omega0, levels))
    if n == 4:
        r_breaks = np.union1d(r_breaks, _graded_toward(0.0, omega0, 0.0, levels))
    th_breaks = _graded_toward(0.0, np.pi / n, 0.0, levels)
    r, wr = _panel_nodes(r_breaks, order)
    th, wt = _panel_nodes(th_breaks, order)
    omega = r[:, None] * np.exp(1j * th[None, :])
    integrand = (r * (1.0 + r * r) ** 2)[:, None] * sum_abs_R_squared_cardano(omega, n, omega0)
    area = wr @ integrand @ wt
    a, _ = cell_lengths(fam, omega0)
    return float(area / a ** 2)
