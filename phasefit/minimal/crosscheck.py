"""Independent second routes for the hard quantities (validation, not used by the tables).

* :func:`phi_2d` - the volume fraction φ with both of its parts computed differently from
  :mod:`phasefit.minimal.geometry`: V1 by the paper's closed double integral (eqs. 2.13-2.14, over
  the real function f(θ) along DE) and V2 by the 2-D integral of eq. 2.15 over the Gauss-map
  region, with z at every node integrated along the ray from A. It is *not* fully
  independent: it shares the cell lengths a, c (themselves checked against the mpmath
  reference) and the root of the cubic with its sheet choice (:func:`sheet_R`, the
  trigonometric form) with the boundary route, so an error in ``sheet_R`` would reach both.
  What it checks independently is the integration (2-D quadrature and the closed V1 formula
  instead of Green's theorem on the boundary).
* :func:`area_piece_2d` - the piece's area by the 2-D integral of eq. 2.9,
  ``S_p = 3 ∫_0^{π/n} dθ ∫_0^1 dr r (1 + r²)² (|s₊|² + |s₋|²)``, with the three roots from
  Cardano's formula (not the trigonometric form used everywhere else) and the sum over the
  three sheets, so it shares neither the root formula nor the sheet choice with
  :mod:`phasefit.minimal.geometry`.

The integrand has a 1/|ω − ω0| singularity at ω0 on the edge θ = 0 (two sheets meet there)
and, for n = 4, |ω|^(−4/3) at the origin. Both are integrable; a tensor product of
Gauss-Legendre panels graded geometrically toward them (ratio 0.15) converges exponentially
in the number of grading levels (the hp-quadrature argument); with the defaults (24 levels,
20 nodes per panel) it agrees with the boundary formula to ~1e-15.
"""

import numpy as np

from ..families import get_family
from .geometry import cell_lengths, check_omega0
from .gauss_rules import gauss_legendre
from .weierstrass import gamma, sheet_R

__all__ = ["sum_abs_R_squared_cardano", "area_piece_2d", "v1_eq_2_13", "phi_2d"]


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


def _graded_panels(a, b, point, levels, order):
    """Nodes and weights (flattened) and the (P, q) panel layout of a graded rule on [a, b]."""
    breaks = _graded_toward(a, b, point, levels)
    x, w, C = gauss_legendre(order)
    lo, hi = breaks[:-1, None], breaks[1:, None]
    nodes = lo + (hi - lo) * 0.5 * (x + 1.0)
    return nodes, 0.5 * (hi - lo) * w, 0.5 * (hi - lo), C


def v1_eq_2_13(family, omega0, levels=20, order=20):
    """V1 / (c/2) of eq. 2.13: the area of the top face on the Q side of DE (natural units).

    ``f(θ) = 4γ^(1/6) (γ − 4cos²(nθ/2))^(−1/2) sin((π + arccos(2cos(nθ/2)/√γ))/3)`` with θ
    measured from D along DE (docs/DESIGN.md §5), and the prefactor 2^(−(6−n)/4).
    """
    fam = get_family(family)
    n = fam.n
    omega0 = check_omega0(fam, omega0)
    g = gamma(n, omega0)
    theta, w, half, C = _graded_panels(0.0, np.pi / n, 0.0, levels, order)

    def f(t):
        c2 = np.cos(n * t / 2)
        return (4 * g ** (1 / 6) / np.sqrt(g - 4 * c2 ** 2)
                * np.sin((np.pi + np.arccos(2 * c2 / np.sqrt(g))) / 3))

    ft = f(theta)
    outer = np.sum(w * np.cos(theta - np.pi / n) * ft)
    # ∫_0^θ sin(θ − θ') f(θ') dθ' = sin θ ∫ cos θ' f − cos θ ∫ sin θ' f (running integrals)
    def running(values):
        starts = np.concatenate([[0.0], np.cumsum(np.sum(values * w, axis=1))])[:-1]
        return starts[:, None] + (values @ C.T) * half

    inner = np.sin(theta) * running(np.cos(theta) * ft) - np.cos(theta) * running(np.sin(theta) * ft)
    prefactor = 2.0 ** (-(6 - n) / 4)
    return float(np.sum(w * ft * (prefactor * np.cos(theta) * outer + 0.5 * inner)))


def phi_2d(family, omega0, levels=24, order=16):
    """φ from V1 of eq. 2.13 and V2 of eq. 2.15 as a 2-D integral (see the module notes)."""
    fam = get_family(family)
    n = fam.n
    omega0 = check_omega0(fam, omega0)
    a, c = cell_lengths(fam, omega0)
    ray = 2 * np.pi / n
    r_breaks = np.union1d(_graded_toward(0.0, omega0, omega0, levels),
                          _graded_toward(omega0, 1.0, omega0, levels))
    r_breaks = np.union1d(r_breaks, _graded_toward(0.0, omega0, 0.0, levels))
    x, w, C = gauss_legendre(order)
    lo, hi = r_breaks[:-1, None], r_breaks[1:, None]
    r = lo + (hi - lo) * 0.5 * (x + 1.0)                      # (P, q)
    wr = 0.5 * (hi - lo) * w

    def running_z(direction, R, r_nodes, weights, halfwidth):
        """Re ∫_0^r 2ωR dω along rays (columns), at every radial node."""
        dz = 2.0 * r_nodes[..., None] * direction ** 2 * R
        totals = np.einsum("pj,pjt->pt", weights, dz)
        starts = np.concatenate([np.zeros((1, dz.shape[-1])), np.cumsum(totals, axis=0)])[:-1]
        return (starts[:, None, :] + np.einsum("ij,pjt->pit", C, dz) * halfwidth[..., None]).real, \
            totals.sum(axis=0).real

    # z_A from z_B = 0: along AB the piece's sheet is analytic at ω0, so grade toward 0 only.
    ab = _graded_toward(0.0, 1.0, 0.0, levels)
    lo_ab, hi_ab = ab[:-1, None], ab[1:, None]
    r_ab = lo_ab + (hi_ab - lo_ab) * 0.5 * (x + 1.0)
    R_ab = sheet_R(r_ab[..., None] + 0j, n, omega0, 1)
    _, total_ab = running_z(np.ones(1), R_ab, r_ab, 0.5 * (hi_ab - lo_ab) * w,
                            0.5 * (hi_ab - lo_ab))
    z_a = -total_ab[0]

    v2 = 0.0
    for sheet, (t0, t1) in ((1, (0.0, ray)), (0, (ray, 3 * np.pi / n))):
        th, wt = _panel_nodes(_graded_toward(t0, t1, ray, levels), order)
        direction = np.exp(1j * th)
        omega = r[..., None] * direction                       # (P, q, T)
        R = sheet_R(omega, n, omega0, sheet)
        z_rel, _ = running_z(direction, R, r, wr, 0.5 * (hi - lo))
        integrand = (1 - r[..., None] ** 4) * np.abs(R) ** 2 * (z_a + z_rel) * r[..., None]
        v2 += np.einsum("pj,pjt,t->", wr, integrand, wt)
    v1 = 0.5 * c * v1_eq_2_13(fam, omega0)
    v_prism = a * a * c / 16.0 if n == 4 else a * a * c / (16.0 * np.sqrt(3.0))
    return float((v1 + v2) / v_prism)
