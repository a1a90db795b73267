"""Exact geometry of one member of the S'-S'' or H'-T family, from boundary integrals.

Definition
----------
The basic piece is the image of the Gauss-map region (docs/DESIGN.md §3)
``S = {|ω| < 1, 0 < arg ω < 3π/n}`` minus the slit ``{t e^(2πi/n): ω0 <= t <= 1}``, whose
boundary, counter-clockwise, is A→B (ω = t), B→C (unit circle), C→F→D (both sides of the
slit, F the tip), D→E (unit circle), E→A (ray at 3π/n). Every arc lies in a mirror plane of the
prism, so all reported quantities are boundary integrals:

* vertices A..E by integrating ``Φ dω`` along the arcs (A at height z_A on the axis, B at z = 0);
  the cell lengths follow from C and D: ``a = −2 C_x`` (n = 4), ``a = 2 (C_y − √3 C_x)`` (n = 6),
  ``c = 2 D_z``;
* the piece's area from ``2S = ∮ X·ν ds`` (docs/DESIGN.md §6.3): only the CD and DE mirrors lie off
  the origin, so ``S_p = ½ (d_CD L_CD + (c/2) L_DE)``;
* the volume of the second-listed labyrinth in the prism as ``V_p = V1 + V2`` (eq. 2.12):
  ``V1 = (c/2) A_top`` (top-face area on the Q side of DE) and
  ``V2 = ∫∫_S (1 − |ω|⁴) |R|² z du dv`` (eq. 2.15). V2 is turned into a boundary integral by
  Green's theorem in the ω plane: with ``φ_j`` the components of Φ and ``G_j = ∫_A φ_j dω``,
  ``∫∫ h φ_k conj(φ_l) du dv = −(i/2) ∮ h φ_k conj(G_l) dω`` for holomorphic h.

The same identity gives an independent volume (the divergence theorem with the field X/3 over
the labyrinth's part of the prism, docs/DESIGN.md §6.5), returned as ``phi_divergence``.

Quadrature: composite Gauss-Legendre on panels graded geometrically toward the points where
the integrand or its nearest complex singularity sits (the origin for n = 4, the slit tip,
and the ends C, D of the unit-circle arcs as ω0 → 1). The integrable singularities are removed
analytically: ``t = t1 v³`` on the first and last radial panels (R ~ ω^(−2/3) at A for n = 4)
and ``t = ω0 + s²`` along the slit (R ~ (ω − ω_F)^(−1/2)).

Validation
----------
Converges to ~1e-14 relative with the default order (see ``benchmarks/geometry.py`` and
``tests/accuracy``): order doubling, closure of the boundary loop, the exact relations
Z_A = 1/3 and X_B = Y_C + Y_D (n = 4) or 2 (Y_C + Y_D) − 1 (n = 6), V1 + V2 against the
divergence-theorem volume, and the boundary area against the 2-D integral of eq. 2.9
(:mod:`phasefit.minimal.crosscheck`). The paper's printed values (c/a maxima, σ extrema, φ = 1/2
crossings) are reproduced to their printed precision.

References
----------
A. Fogden, Phil. Trans. R. Soc. Lond. A 354 (1996) 2159-2172.
"""

from dataclasses import asdict, dataclass

import numpy as np

from ..errors import OutOfRangeError
from ..families import get_family
from .gauss_rules import gauss_legendre
from .weierstrass import sheet_R, weierstrass_vector

__all__ = ["MemberGeometry", "compute_member", "cell_lengths", "surface_points",
           "boundary_nodes", "check_omega0", "piece_sheet", "DEFAULT_ORDER", "QUANTITIES"]

#: Gauss-Legendre nodes per panel. 20 reaches ~1e-14 over the accurate range; order
#: doubling (the convergence study) shows no change above the rounding level.
DEFAULT_ORDER = 20

#: The per-member quantities, in the order of the CLI contract and the tables.
QUANTITIES = ("c_over_a", "z_a", "x_b", "y_c", "y_d", "y_e", "area_piece", "sigma", "phi")

ARCS = ("AB", "BC", "CD", "DE", "EA")


@dataclass(frozen=True)
class MemberGeometry:
    """Exact geometry of one family member (all dimensionless).

    Attributes
    ----------
    family : str
        ``"ss"`` or ``"ht"``.
    omega0 : float
        Family parameter.
    c_over_a : float
        Cell ratio c/a.
    z_a, x_b, y_c, y_d, y_e : float
        Vertex ordinates Z_A, X_B, Y_C, Y_D, Y_E as defined in Fogden (1996) §2.
    area_piece : float
        Area S_p of the basic piece for a = 1.
    sigma : float
        σ = S / V^(2/3) of the genus-4 translational unit cell.
    phi : float
        Volume fraction of the second-listed labyrinth (S'' resp. T).
    phi_divergence : float
        The same volume fraction by the divergence theorem with X/3 (independent check).
    """

    family: str
    omega0: float
    c_over_a: float
    z_a: float
    x_b: float
    y_c: float
    y_d: float
    y_e: float
    area_piece: float
    sigma: float
    phi: float
    phi_divergence: float

    def as_dict(self):
        """The contract fields (``family``, ``omega0`` and :data:`QUANTITIES`) as a dict."""
        d = asdict(self)
        return {k: d[k] for k in ("family", "omega0") + QUANTITIES}


def check_omega0(family, omega0):
    """Validate ``omega0`` for ``family`` and return it as a float.

    Raises
    ------
    OutOfRangeError
        If ``omega0`` is not a finite number inside the family's accurate range.
    """
    fam = get_family(family)
    try:
        value = float(omega0)
    except (TypeError, ValueError):
        raise OutOfRangeError(f"omega0 must be a number, got {omega0!r}") from None
    if not np.isfinite(value) or not 0.0 < value < 1.0:
        raise OutOfRangeError(f"omega0 must lie in (0, 1), got {omega0!r}")
    if not fam.omega0_min <= value <= fam.omega0_max:
        raise OutOfRangeError(
            f"omega0 = {value:g} is outside [{fam.omega0_min}, {fam.omega0_max}], the range where "
            f"the {fam.name} computation meets its accuracy target (relative error <= 1e-10)")
    return value


def _graded(length, scale):
    """Break points on [0, length]: 0, scale, 2 scale, 4 scale, ... (dropping slivers)."""
    breaks = [0.0]
    d = scale
    while d < length:
        breaks.append(d)
        d *= 2.0
    if len(breaks) > 1 and length - breaks[-1] < 0.25 * (breaks[-1] - breaks[-2]):
        breaks.pop()
    breaks.append(length)
    return np.array(breaks)


@dataclass(frozen=True)
class BoundaryNodes:
    """Quadrature nodes along the boundary of the Gauss-map region, in path order.

    Arrays have shape ``(P, q)``: P panels of q nodes each.

    Attributes
    ----------
    omega : complex ndarray
        Nodes in the ω plane.
    domega : complex ndarray
        ``dω/dx`` at the nodes (x the panel's Gauss variable), orientation included.
    R : complex ndarray
        R on the piece's sheet at the nodes.
    weights, cumulative : ndarray
        Gauss weights ``(q,)`` and cumulative matrix ``(q, q)``.
    arc : int ndarray
        ``(P,)`` index into :data:`ARCS` of each panel.
    """

    omega: np.ndarray
    domega: np.ndarray
    R: np.ndarray
    weights: np.ndarray
    cumulative: np.ndarray
    arc: np.ndarray


def boundary_nodes(n, omega0, order=DEFAULT_ORDER):
    """Build the graded boundary quadrature for the family with integer ``n`` at ``omega0``.

    Parameters
    ----------
    n : int
        4 or 6.
    omega0 : float
        Family parameter in (0, 1).
    order : int
        Gauss-Legendre nodes per panel.

    Returns
    -------
    BoundaryNodes
    """
    x, wts, cum = gauss_legendre(order)
    h = 0.5 * (x + 1.0)                     # nodes mapped to [0, 1]
    m = n // 2
    w0 = omega0 ** m
    theta_c, theta_e = 2.0 * np.pi / n, 3.0 * np.pi / n
    e_slit, e_ea = np.exp(1j * theta_c), np.exp(1j * theta_e)

    panels_by_arc = {i: [] for i in range(len(ARCS))}

    def add(arc, sheet, omega, domega, minus=None, plus=None):
        panels_by_arc[arc].append(
            (omega, domega, sheet, arc, w0 - omega ** m if minus is None else minus,
             w0 + omega ** m if plus is None else plus))

    # A -> B and E -> A: radial, graded from the origin with scale omega0 (the nearest branch
    # points sit at |omega| = omega0); t = t1 v^3 on the first panel removes omega^(-2/3).
    radial = _graded(1.0, 0.5 * omega0)
    for direction, arc, sheet, reverse in ((1.0 + 0j, 0, 1, False), (e_ea, 4, 0, True)):
        panels = list(zip(radial[:-1], radial[1:]))
        if reverse:
            panels = [(b, a) for a, b in reversed(panels)]
        for a, b in panels:
            if min(a, b) == 0.0:
                t1 = max(a, b)
                v = h if b > a else 1.0 - h      # v runs in the path's direction
                t = t1 * v ** 3
                dt = 3.0 * t1 * v ** 2 * (0.5 if b > a else -0.5)
            else:
                t = a + (b - a) * h
                dt = np.full_like(h, 0.5 * (b - a))
            add(arc, sheet, direction * t, direction * dt)

    # B -> C and D -> E: unit circle, graded toward C resp. D (scale 1 - omega0, the distance
    # to the slit tip).
    for arc, sheet, start, end in ((1, 1, 0.0, theta_c), (3, 0, theta_c, theta_e)):
        length = abs(end - start)
        br = _graded(length, 1.0 - omega0)
        toward_slit = end - np.sign(end - start) * br[::-1] if arc == 1 else start + br
        for a, b in zip(toward_slit[:-1], toward_slit[1:]):
            th = a + (b - a) * h
            om = np.exp(1j * th)
            add(arc, sheet, om, 1j * om * 0.5 * (b - a))

    # C -> F -> D: the slit, t = omega0 + s^2, graded from the tip with scale sqrt(omega0)/2.
    # On the slit w = omega^(n/2) = -t^(n/2) exactly, so w0 + w = -(t^m - omega0^m) is
    # evaluated as -s^2 * sum_j t^j omega0^(m-1-j), free of cancellation next to the tip.
    s_breaks = _graded(np.sqrt(1.0 - omega0), 0.5 * np.sqrt(omega0))
    s_panels = list(zip(s_breaks[:-1], s_breaks[1:]))
    for sheet, panels in ((1, [(b, a) for a, b in reversed(s_panels)]), (0, s_panels)):
        for a, b in panels:
            s = a + (b - a) * h
            t = omega0 + s * s
            tm = t ** m
            geometric = sum(t ** j * omega0 ** (m - 1 - j) for j in range(m))
            add(2, sheet, e_slit * t, e_slit * 2.0 * s * 0.5 * (b - a),
                minus=(w0 + tm) + 0j, plus=(-(s * s) * geometric) + 0j)

    # Path order A -> B -> C -> D -> E -> A.
    panels = [p for i in range(len(ARCS)) for p in panels_by_arc[i]]
    omega, domega, sheet, arc, minus, plus = (np.array(col) for col in zip(*panels))
    R = sheet_R(omega, n, omega0, sheet[:, None], minus, plus)
    return BoundaryNodes(omega=omega, domega=domega, R=R, weights=wts, cumulative=cum, arc=arc)


def _prism(n, a):
    """Base-triangle corners P and Q (x, y) and distance of the CD mirror from the axis."""
    if n == 4:
        return np.array([-a / 2, 0.0]), np.array([-a / 2, a / 2]), a / 2
    return np.array([-a / (2 * np.sqrt(3.0)), 0.0]), np.array([0.0, a / 2]), a / 4


def _area_2d(p, dp, closing):
    """Signed area ½∮(x dy − y dx) of a curve (nodes ``p``, tangents ``dp``, both (2, N) with
    quadrature weights folded into ``dp``) closed by the straight polyline ``closing``."""
    curve = 0.5 * np.sum(p[0] * dp[1] - p[1] * dp[0])
    lines = 0.5 * np.sum(closing[:-1, 0] * closing[1:, 1] - closing[1:, 0] * closing[:-1, 1])
    return curve + lines


class MemberBoundary:
    """Running integrals along the boundary; the pieces every quantity is assembled from."""

    def __init__(self, n, omega0, order):
        self.n = n
        nodes = boundary_nodes(n, omega0, order)
        self.nodes = nodes
        self.Phi = weierstrass_vector(nodes.omega) * nodes.R          # (3, P, q)
        integrand = self.Phi * nodes.domega                           # d G / dx
        panel_totals = integrand @ nodes.weights                      # (3, P)
        starts = np.concatenate([np.zeros((3, 1)), np.cumsum(panel_totals, axis=1)], axis=1)
        self.G = starts[:, :-1, None] + integrand @ nodes.cumulative.T  # (3, P, q)
        self.loop_total = starts[:, -1]
        self.vertex_G = {}
        for i, name in enumerate(ARCS):
            self.vertex_G[name[0]] = starts[:, np.argmax(nodes.arc == i)]
        self.wdomega = nodes.domega * nodes.weights                   # dω at the nodes
        # Surface coordinates: A on the axis, B at z = 0.
        self.origin = np.array([0.0, 0.0, -self.vertex_G["B"][2].real])
        self.X = self.origin[:, None, None] + self.G.real
        self.dX = (integrand * nodes.weights).real                    # dX at the nodes
        self.vertex = {k: self.origin + g.real for k, g in self.vertex_G.items()}
        C, D = self.vertex["C"], self.vertex["D"]
        self.a = -2.0 * C[0] if n == 4 else 2.0 * (C[1] - np.sqrt(3.0) * C[0])
        self.c = 2.0 * D[2]

    def green(self, h, k, l):
        """``∫∫_S h φ_k conj(φ_l) du dv`` for h holomorphic (values at the nodes, or 1)."""
        return -0.5j * np.sum(h * self.Phi[k] * np.conj(self.G[l]) * self.wdomega)

    def re_g_times_jacobian(self, j, k, l):
        """``∫∫_S Re(G_j) Im(φ_k conj(φ_l)) du dv``."""
        return (self.green(self.G[j], k, l) + np.conj(self.green(self.G[j], l, k))).imag / 2.0

    def arc_mask(self, name):
        return self.nodes.arc == ARCS.index(name)

    def arc_length(self, name):
        sel = self.arc_mask(name)
        om, R = self.nodes.omega[sel], self.nodes.R[sel]
        return np.sum((1.0 + np.abs(om) ** 2) * np.abs(R) * np.abs(self.wdomega[sel]))

    def top_area(self):
        """Area of the top face (z = c/2) on the Q side of the curve DE."""
        sel = self.arc_mask("DE")
        _, Q, _ = _prism(self.n, self.a)
        D, E = self.vertex["D"][:2], self.vertex["E"][:2]
        area = _area_2d(self.X[:2, sel].reshape(2, -1), self.dX[:2, sel].reshape(2, -1),
                        np.array([E, Q, D]))
        return abs(area)

    def cd_face_area(self):
        """Area of the CD mirror face on the Q side of the curve CD (in-plane coordinates)."""
        sel = self.arc_mask("CD")
        P, Q, _ = _prism(self.n, self.a)
        e = (Q - P) / np.linalg.norm(Q - P)
        # In-plane coordinates (distance from P along PQ, z) of the curve and its tangents.
        s = (self.X[0, sel] - P[0]) * e[0] + (self.X[1, sel] - P[1]) * e[1]
        ds = self.dX[0, sel] * e[0] + self.dX[1, sel] * e[1]
        C, D = ([(v[:2] - P) @ e, v[2]] for v in (self.vertex["C"], self.vertex["D"]))
        sq = np.linalg.norm(Q - P)
        closing = np.array([D, [sq, self.c / 2], [sq, 0.0], C])
        area = _area_2d(np.array([s.ravel(), self.X[2, sel].ravel()]),
                        np.array([ds.ravel(), self.dX[2, sel].ravel()]), closing)
        return abs(area)


def _member_from_boundary(b, family, omega0):
    n, a, c = b.n, b.a, b.c
    P, Q, d_cd = _prism(n, a)
    A, B, C, D, E = (b.vertex[k] for k in "ABCDE")
    if n == 4:
        x_b, y_c, y_d, y_e = -2 * B[0] / a, 2 * C[1] / a, 2 * D[1] / a, -2 * E[0] / a
        v_prism = a * a * c / 16.0
    else:
        x_b, y_c, y_d, y_e = -2 * np.sqrt(3.0) * B[0] / a, 2 * C[1] / a, 2 * D[1] / a, 2 * E[1] / a
        v_prism = a * a * c / (16.0 * np.sqrt(3.0))
    area = 0.5 * (d_cd * b.arc_length("CD") + 0.5 * c * b.arc_length("DE"))
    pieces = 4 * n
    sigma = pieces * area / (pieces * v_prism) ** (2.0 / 3.0)

    # Volume of the second-listed labyrinth in the prism: V1 + V2 (eq. 2.12).
    a_top = b.top_area()
    z_axis = b.origin[2]
    projected = -b.green(1.0, 0, 1).imag                    # ∫∫ (1 − |ω|⁴)|R|² du dv
    v2 = z_axis * projected - b.re_g_times_jacobian(2, 0, 1)
    v_p = 0.5 * c * a_top + v2

    # Independent: divergence theorem with X/3; only the CD and top faces lie off the origin.
    flux = 0.0                                              # ∫ X·N dA over the piece
    for j in range(3):
        k, l = (j + 1) % 3, (j + 2) % 3
        flux += b.origin[j] * b.green(1.0, k, l).imag + b.re_g_times_jacobian(j, k, l)
    v_div = (d_cd * b.cd_face_area() + 0.5 * c * a_top - flux) / 3.0

    values = dict(c_over_a=c / a, z_a=2 * A[2] / c, x_b=x_b, y_c=y_c, y_d=y_d, y_e=y_e,
                  area_piece=area / a ** 2, sigma=sigma, phi=v_p / v_prism,
                  phi_divergence=v_div / v_prism)
    return MemberGeometry(family=family, omega0=omega0,
                          **{k: float(v) for k, v in values.items()})


def compute_member(family, omega0, order=DEFAULT_ORDER):
    """Compute the exact geometry of one family member.

    Parameters
    ----------
    family : str or Family
        Any accepted family name (``"ss"``, ``"S'-S''"``, ``"tetragonal"``, ``"123"``, ...).
    omega0 : float
        Family parameter; must lie in the family's accurate range
        (``get_family(family).omega0_min`` .. ``omega0_max``).
    order : int, optional
        Gauss-Legendre nodes per panel (default :data:`DEFAULT_ORDER`).

    Returns
    -------
    MemberGeometry

    Raises
    ------
    OutOfRangeError
        If ``omega0`` is not finite or lies outside the accurate range.

    Examples
    --------
    >>> m = compute_member("ss", 0.517)
    >>> round(m.c_over_a, 3), round(m.z_a, 12)
    (0.783, 0.333333333333)
    """
    fam = get_family(family)
    omega0 = check_omega0(fam, omega0)
    return _member_from_boundary(MemberBoundary(fam.n, omega0, order), fam.key, omega0)


def cell_lengths(family, omega0, order=DEFAULT_ORDER):
    """Cell lengths a and c in the scale fixed by eq. 2.4 (R normalised by its cubic).

    The surface is defined up to dilation; quantities that are computed in this natural scale
    (such as the 2-D integrals of :mod:`phasefit.minimal.crosscheck`) divide by these to become
    dimensionless.

    Returns
    -------
    a, c : float
    """
    fam = get_family(family)
    b = MemberBoundary(fam.n, check_omega0(fam, omega0), order)
    return float(b.a), float(b.c)


def piece_sheet(omega, n):
    """Sheet index (1 or 0) of the basic piece at points of the Gauss-map region."""
    return np.where(np.angle(omega) < 2.0 * np.pi / n, 1, 0)


def surface_points(family, omega0, omega, order=DEFAULT_ORDER):
    """Surface points of the basic piece for Gauss-map parameters inside the region S.

    Each point is reached along the ray from ω = 0 (the vertex A), which stays inside S, with
    the same graded rule as the boundary arc AB. Points within ~1e-3 of the slit tip are less
    accurate (the ray passes close to the branch point). Points on the ray arg ω = 2π/n
    below the tip (where both sheets agree but the closed form has its cut) are evaluated a
    relative 1e-12 off the ray.

    Parameters
    ----------
    family : str or Family
        Family name.
    omega0 : float
        Family parameter.
    omega : complex array_like
        Points with ``0 < |ω| <= 1``, ``0 <= arg ω <= 3π/n`` (not on the slit).

    Returns
    -------
    (3,) + omega.shape ndarray
        Coordinates (x, y, z) in units of the cell length a, with the paper's origin (O at the
        foot of the axis through A).

    Raises
    ------
    OutOfRangeError
        For points outside S or on the slit itself (ambiguous: it has two sides).
    """
    fam = get_family(family)
    omega0 = check_omega0(fam, omega0)
    b = MemberBoundary(fam.n, omega0, order)
    omega = np.asarray(omega, dtype=complex)
    ray = 2.0 * np.pi / fam.n
    arg = np.angle(omega)
    on_ray = np.abs(arg - ray) < 1e-12
    if np.any(~((np.abs(omega) > 0) & (np.abs(omega) <= 1) & (arg >= 0) & (arg <= 3 * np.pi / fam.n))):
        raise OutOfRangeError("surface_points needs 0 < |omega| <= 1 and 0 <= arg omega <= 3 pi/n")
    if np.any(on_ray & (np.abs(omega) >= omega0)):
        raise OutOfRangeError("points on the slit (arg omega = 2 pi/n, |omega| >= omega0) are "
                              "ambiguous: the slit has two sides; step off it")
    omega = np.where(on_ray, omega * np.exp(-1e-12j), omega)
    x, wts, _ = gauss_legendre(order)
    h = 0.5 * (x + 1.0)
    out = np.empty((3,) + omega.shape)
    for idx, om in np.ndenumerate(omega):
        r = abs(om)
        direction = om / r
        breaks = _graded(r, min(0.5 * omega0, 0.5 * r))
        total = np.zeros(3, dtype=complex)
        for a, c in zip(breaks[:-1], breaks[1:]):
            if a == 0.0:
                t, dt = c * h ** 3, 3.0 * c * h ** 2 * 0.5
            else:
                t, dt = a + (c - a) * h, np.full_like(h, 0.5 * (c - a))
            nodes = direction * t
            R = sheet_R(nodes, fam.n, omega0, piece_sheet(om, fam.n))
            total += (weierstrass_vector(nodes) * R * direction * dt) @ wts
        out[(slice(None),) + idx] = (b.origin + total.real) / b.a
    return out
