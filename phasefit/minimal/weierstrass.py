"""Weierstrass data of the S'-S'' (n = 4) and H'-T (n = 6) minimal surfaces: pure kernels.

Definition
----------
A minimal surface is ``X = Re ∫ Φ(ω) dω`` with ``Φ = (1 − ω², i(1 + ω²), 2ω) R(ω)``
(Fogden 1996, eq. 2.1). For these families R solves the cubic (eq. 2.4)

    ω^(6−n) P R³ + 3 γ^(1/3) ω² R + 2 = 0,   P = (ωⁿ + 1)² − γ ωⁿ,   γ = (ω0ⁿ + 1)²/ω0ⁿ.

With ``w = ω^(n/2)``, ``ξ = (w + 1/w)/√γ`` and ``X = γ^(1/3) ω² R`` it becomes
``(ξ² − 1) X³ + 3X + 2 = 0``, whose roots are (docs/DESIGN.md §4)

    X_k = 2 sin((π + arccos ξ + 2πk)/3) / sin(arccos ξ),   k = 0, 1, 2,

with the principal arccos. The basic piece uses sheet k = 1 for 0 < arg ω < 2π/n and sheet
k = 0 for 2π/n < arg ω < 3π/n. This closed form is used instead of root tracking because
nearest-root tracking jumps sheets at double roots (docs/DESIGN.md §7).

Numerics
--------
``1 ∓ ξ`` vanish at the branch points; they are computed in factored form,
``1 ∓ ξ = (w0 ∓ w)(w w0 ∓ 1) / (w (1 + w0²))`` with ``w0 = ω0^(n/2)``, and callers that know
``w0 ∓ w`` more accurately than by subtraction (near the slit tip) pass it in. ``arccos`` is
then evaluated by Kahan's formula from √(1 − ξ) and √(1 + ξ), so that ``sin(arccos ξ)`` is
their product and keeps full relative accuracy next to ξ = ±1.

References
----------
A. Fogden, Phil. Trans. R. Soc. Lond. A 354 (1996) 2159-2172.
W. Kahan, "Branch cuts for complex elementary functions", in The State of the Art in
Numerical Analysis (1987).
"""

import numpy as np

__all__ = ["gamma", "cubic_roots_X", "sheet_R", "all_sheets_R", "weierstrass_vector"]


def gamma(n, omega0):
    """γ = (ω0ⁿ + 1)² / ω0ⁿ of eq. 2.3 (dimensionless)."""
    w0 = np.asarray(omega0, dtype=float) ** (n // 2)
    return (w0 * w0 + 1.0) ** 2 / (w0 * w0)


def _one_minus_plus_xi(omega, n, omega0, w0_minus_w=None, w0_plus_w=None):
    w = omega ** (n // 2)
    w0 = omega0 ** (n // 2)
    if w0_minus_w is None:
        w0_minus_w = w0 - w
    if w0_plus_w is None:
        w0_plus_w = w0 + w
    denom = w * (1.0 + w0 * w0)
    return w0_minus_w * (w * w0 - 1.0) / denom, w0_plus_w * (w * w0 + 1.0) / denom


def cubic_roots_X(omega, n, omega0, k, w0_minus_w=None, w0_plus_w=None):
    """Root ``X_k`` of ``(ξ² − 1) X³ + 3X + 2 = 0`` at the points ``omega``.

    Parameters
    ----------
    omega : complex ndarray
        Points of the ω plane (not 0).
    n : int
        4 (S'-S'') or 6 (H'-T).
    omega0 : float
        Family parameter in (0, 1).
    k : int or int ndarray
        Root index 0, 1 or 2 (broadcast against ``omega``).
    w0_minus_w, w0_plus_w : complex ndarray, optional
        ``ω0^(n/2) ∓ ω^(n/2)``, when the caller can compute them without cancellation.

    Returns
    -------
    complex ndarray
        ``X_k = γ^(1/3) ω² R_k``.
    """
    one_minus, one_plus = _one_minus_plus_xi(omega, n, omega0, w0_minus_w, w0_plus_w)
    s1 = np.sqrt(one_minus)
    s2 = np.sqrt(one_plus)
    # Kahan's principal arccos; cos(phi) = xi and sin(phi) = s1*s2 hold to full relative accuracy.
    phi = 2.0 * np.arctan2(s1.real, s2.real) + 1j * np.arcsinh((np.conj(s2) * s1).imag)
    return 2.0 * np.sin((np.pi + phi + 2.0 * np.pi * k) / 3.0) / (s1 * s2)


def sheet_R(omega, n, omega0, k, w0_minus_w=None, w0_plus_w=None):
    """R on sheet ``k`` (see :func:`cubic_roots_X`), ``R_k = X_k / (γ^(1/3) ω²)``."""
    X = cubic_roots_X(omega, n, omega0, k, w0_minus_w, w0_plus_w)
    return X / (np.cbrt(gamma(n, omega0)) * omega * omega)


def all_sheets_R(omega, n, omega0):
    """All three roots R_0, R_1, R_2 of eq. 2.4 at ``omega``; shape ``omega.shape + (3,)``."""
    omega = np.asarray(omega, dtype=complex)[..., None]
    return sheet_R(omega, n, omega0, np.arange(3))


def weierstrass_vector(omega):
    """The polynomial part ``(1 − ω², i(1 + ω²), 2ω)`` of Φ; shape ``(3,) + omega.shape``."""
    omega = np.asarray(omega, dtype=complex)
    w2 = omega * omega
    return np.stack([1.0 - w2, 1j * (1.0 + w2), 2.0 * omega])
