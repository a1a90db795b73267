"""Exact geometry of the cubic bicontinuous minimal surfaces P, D and G.

Definition
----------
P, D and G are the associate (Bonnet) surfaces of one Weierstrass datum,

    X(ω) = Re e^{iθ} ∫_0^ω (1 − ζ², i(1 + ζ²), 2ζ) R(ζ) dζ,   R(ζ) = 1/√(ζ⁸ − 14ζ⁴ + 1),

with R(0) = 1 and the association angle θ = 0 (D), 90° (P) or θ_G (G); the normal and the
metric are those of docs/DESIGN.md §1 (ds = (1 + |ω|²)|R||dω|). The Bonnet transformation is an
isometry, so every surface has the same area element; what differs is the lattice. The flat
points (the zeros of ζ⁸ − 14ζ⁴ + 1, ζ⁴ = (2 ± √3)²) have normals along the cube diagonals
⟨111⟩ when the cube axes are e_z and (e_x ± e_y)/√2; ω = 0 has normal −e_z, a cube axis.

All per-cell quantities refer to the conventional cubic cell of edge ``a`` of the full
symmetry group (labyrinth exchange included): Im-3m (P), Pn-3m (D), Ia-3d (G). The translations
that keep each labyrinth in place form the period lattice of the genus-3 Riemann surface
y² = ζ⁸ − 14ζ⁴ + 1: simple cubic of edge a (P), face-centred of edge 2a (D: a Pn-3m translation
by a exchanges the labyrinths), body-centred of edge a (G). One primitive cell of that lattice
holds a genus-3 surface (χ = −4) whose Gauss map covers the sphere twice, so a conventional cell
holds 1 (P), ½ (D) or 2 (G) such cells: χ = −4, −2, −8, and the area is (−χ/2)·S₁ with
S₁ = ∫∫_C (1 + |ω|²)² |R|² du dv the area of one sheet of the Gauss map.

The lengths come from boundary integrals along straight lines and mirror curves, placed by
symmetry:

* D (θ = 0): the ray ω = t e^{iπ/4}, 0 ≤ t ≤ 1, is a straight line of the surface along a cube
  axis, from the point with normal −e_z to the next point with normal along a cube axis;
  these are a/2 apart, so ``a_D = 2 ∫_0^1 (1 + t²) dt / √(t⁸ + 14t⁴ + 1)``.
* P (θ = 90°): the ray ω = t, 0 ≤ t ≤ r₁ = √(2 − √3), is a straight line along a face
  diagonal, from the point with normal −e_z to the flat point on a 3-fold axis, a distance
  a/(2√2): ``a_P = 2√2 ∫_0^{r₁} (1 + t²) dt / √(t⁸ − 14t⁴ + 1)``.
* G (θ_G): a cycle around the slit [r₁, r₂] has the complex period (0, A, iB) with A = √2 a_D
  and B = a_P (its real part is a D translation, its real part at θ = 90° a P translation);
  at θ it is (0, A cos θ, −B sin θ), a body-centred lattice vector ½a_G(1, −1, ∓1) in the
  cube frame only if tan θ = a_D/a_P, which fixes ``θ_G = arctan(a_D/a_P)`` (≈ 38.0148°) and
  ``a_G = 2 a_P sin θ_G``.
* Area: the P surface's piece in the asymmetric unit 0 ≤ x ≤ y ≤ z ≤ a/2 of Pm-3m is a
  quadrilateral bounded by four mirror arcs, only one of which (in a cube face x = 0) lies off
  the corner (a/2, a/2, a/2); with 2S = ∮ X·ν ds (docs/DESIGN.md §6.3) its area is a·L/4, with
  L the length of that arc, the image of ω = t e^{iπ/4}, 0 ≤ t ≤ tan(π/8). The cell holds 48
  pieces and two sheets: ``S₁ = 6 a_P L``.

Closed forms (each checked against the quadrature to rounding and against 30-digit mpmath in
the tests): a_D = K(1/4), a_P = K(3/4) (K the complete elliptic integral of the first kind,
parameter m = k²), S₁ = (3/2) K(1/4) K(3/4), θ_G = arctan(K(1/4)/K(3/4)), so that
A₀(P) = 3 K(1/4)/K(3/4), A₀(D) = (3/2) K(3/4)/K(1/4) and
A₀(G) = (3/2) (K(1/4)/K(3/4) + K(3/4)/K(1/4)). The identity for S₁ was found numerically
(agreement to 20 digits at 40-digit precision), not proven here.

Quadrature: composite Gauss-Legendre (:func:`phasefit.minimal.gauss_legendre`); the inverse
square root at the flat point r₁ is removed by t = r₁ − u², with the quartic factors of
t⁸ − 14t⁴ + 1 written out so that nothing cancels near r₁.

Validation
----------
Against the closed forms (1e-14), 30-digit mpmath quadrature (1e-13), the printed constants
A₀ = 2.3451, 1.9189, 3.0915 (4 decimals; the gyroid's printed 3.0915 is 5.6e-5 above the exact
3.091444, which rounds to 3.0914; checked within 1e-4), an independent 2-D area integral
and a triangulated Weierstrass patch (:mod:`phasefit.minimal.cubic_checks`), the period
lattice computed from the Weierstrass integrals to every branch point (which gives χ and
confirms θ_G), and Gauss-Bonnet (∫K dA = 2πχ).

References
----------
H. A. Schwarz, Gesammelte Mathematische Abhandlungen (Springer, 1890).
A. H. Schoen, NASA Technical Note D-5541 (1970).
D. M. Anderson, H. T. Davis, J. C. C. Nitsche, L. E. Scriven, Adv. Chem. Phys. 77 (1990) 337.
S. Hyde et al., The Language of Shape (Elsevier, 1997), ch. 1.
P. J. F. Gandy, J. Klinowski, Chem. Phys. Lett. 321 (2000) 363 (gyroid by Weierstrass).
"""

import math
from dataclasses import asdict, dataclass

import numpy as np

from ..families import CUBIC_SURFACES, get_surface
from ..errors import OutOfRangeError, UnknownFamilyError
from .gauss_rules import gauss_legendre

__all__ = ["CubicGeometry", "cubic_geometry", "cubic_lattice_parameters", "sheet_area",
           "film_volume_fraction", "film_thickness_over_a", "film_thickness_limit",
           "FLAT_POINT_RADIUS", "CUBIC_QUANTITIES", "CUBIC_DEFAULT_ORDER"]

#: |ω| of the flat points inside the unit disk, r₁ = √(2 − √3) (ω⁴ = 7 − 4√3).
FLAT_POINT_RADIUS = math.sqrt(2.0 - math.sqrt(3.0))

#: Gauss-Legendre nodes per panel; with the panels below the integrals reach rounding level
#: (order 12 already agrees with 40 to 1e-15; see the tests).
CUBIC_DEFAULT_ORDER = 20

#: Panels per integral: the nearest complex singularity of each integrand is at least ~0.3
#: from its interval (scaled to the panel), so 4 panels converge geometrically and fast.
_PANELS = 4

#: The per-surface quantities, in the order of the CLI contract.
CUBIC_QUANTITIES = ("area_over_a2", "euler_characteristic", "genus", "sigma", "phi")

#: Genus-3 primitive cells (of the labyrinth-preserving lattice) per conventional cell.
_PRIMITIVE_CELLS_PER_CELL = {"p": 1.0, "d": 0.5, "g": 2.0}


@dataclass(frozen=True)
class CubicGeometry:
    """Exact geometry of one cubic surface in its conventional cubic cell.

    Attributes
    ----------
    family : str
        ``"p"``, ``"d"`` or ``"g"``.
    name : str
        ``"P"``, ``"D"`` or ``"G"``.
    space_group : str
        Hermann-Mauguin symbol of the conventional cell's group.
    space_group_number : int
        International Tables number.
    bonnet_angle_deg : float
        Association angle θ, degrees.
    area_over_a2 : float
        A₀ = S/a², surface area per conventional cell in units of a² (dimensionless).
    euler_characteristic : int
        χ of the surface per conventional cell.
    genus : int
        1 − χ/2 per conventional cell (for P and G the genus of the surface modulo the cubic
        lattice of the cell; for D that quotient is non-orientable, see docs/cubic.md).
    sigma : float
        σ = S/V^(2/3) of the conventional cell (V = a³, so σ = A₀).
    phi : float
        Volume fraction of either labyrinth (½: the two are congruent).
    weierstrass_lattice_parameter : float
        a in the units of the Weierstrass data above (R(0) = 1).
    weierstrass_sheet_area : float
        S₁, area of one sheet of the Gauss map in the same units squared (the same for P,
        D, G).
    """

    family: str
    name: str
    space_group: str
    space_group_number: int
    bonnet_angle_deg: float
    area_over_a2: float
    euler_characteristic: int
    genus: int
    sigma: float
    phi: float
    weierstrass_lattice_parameter: float
    weierstrass_sheet_area: float

    def as_dict(self):
        """All fields as a dict (the keys of ``phasefit family p --json``)."""
        return asdict(self)


def _composite(integrand, lo, hi, order, panels=_PANELS):
    """∫_lo^hi integrand(t) dt by ``panels`` equal Gauss-Legendre panels of ``order`` nodes."""
    x, w, _ = gauss_legendre(order)
    edges = np.linspace(lo, hi, panels + 1)
    half = 0.5 * np.diff(edges)
    t = (0.5 * (edges[:-1] + edges[1:]))[:, None] + half[:, None] * x[None, :]
    return float(np.sum(half[:, None] * w[None, :] * integrand(t)))


def _diagonal_ray_length(t_end, order):
    """Arc length of the image of ω = t e^{iπ/4}, 0 ≤ t ≤ t_end (there ζ⁸ − 14ζ⁴ + 1 =
    t⁸ + 14t⁴ + 1 > 0: no branch point on the diagonals)."""
    return _composite(lambda t: (1.0 + t * t) / np.sqrt(t ** 8 + 14.0 * t ** 4 + 1.0),
                      0.0, t_end, order)


def _real_ray_length_to_flat_point(order):
    """Arc length of the image of ω = t, 0 ≤ t ≤ r₁ (the flat point), by t = r₁ − u².

    t⁸ − 14t⁴ + 1 = (r₁ − t) q(t) with q = (t + r₁)(t² + r₁²)(r₂⁴ − t⁴), r₂ = 1/r₁, so the
    integrand (1 + t²)/√(u² q) · 2u du = 2(1 + t²)/√q du is smooth on [0, √r₁].
    """
    r1 = FLAT_POINT_RADIUS
    r2_4 = 1.0 / r1 ** 4

    def integrand(u):
        t = r1 - u * u
        q = (t + r1) * (t * t + r1 * r1) * (r2_4 - t ** 4)
        return 2.0 * (1.0 + t * t) / np.sqrt(q)

    return _composite(integrand, 0.0, math.sqrt(r1), order)


def cubic_lattice_parameters(order=CUBIC_DEFAULT_ORDER):
    """Lattice parameters of P, D, G and the gyroid angle, in the units of the Weierstrass data.

    Parameters
    ----------
    order : int
        Gauss-Legendre nodes per panel.

    Returns
    -------
    dict
        ``{"p": a_P, "d": a_D, "g": a_G, "theta_g": θ_G (radians)}``; a in the units where
        R(0) = 1 (dimensionless; only ratios and A₀ = S/a² are physical).
    """
    a_d = 2.0 * _diagonal_ray_length(1.0, order)
    a_p = 2.0 * math.sqrt(2.0) * _real_ray_length_to_flat_point(order)
    theta_g = math.atan2(a_d, a_p)
    return {"p": a_p, "d": a_d, "g": 2.0 * a_p * math.sin(theta_g), "theta_g": theta_g}


def sheet_area(order=CUBIC_DEFAULT_ORDER):
    """S₁ = ∫∫_C (1 + |ω|²)² |R|² du dv, the area of one sheet of the Gauss map.

    From the P surface's mirror quadrilateral (module docstring): S₁ = 6 a_P L with L the
    length of the mirror arc ω = t e^{iπ/4}, 0 ≤ t ≤ tan(π/8). Units: those of the Weierstrass
    data, squared.
    """
    a_p = cubic_lattice_parameters(order)["p"]
    return 6.0 * a_p * _diagonal_ray_length(math.tan(math.pi / 8.0), order)


def _cubic(name):
    surface = get_surface(name)
    if surface.key not in CUBIC_SURFACES:
        raise UnknownFamilyError(f"{name!r} is an omega0 family, not a cubic surface; "
                                 f"cubic surfaces: p, d, g")
    return surface


def cubic_geometry(name, order=CUBIC_DEFAULT_ORDER) -> CubicGeometry:
    """Exact geometry of the P, D or G surface per conventional cubic cell.

    Parameters
    ----------
    name : str or CubicSurface
        ``p``, ``d``, ``g`` or any accepted alias (``Im3m``, ``Pn3m``, ``Ia3d``, ``gyroid``).
    order : int
        Gauss-Legendre nodes per panel.

    Returns
    -------
    CubicGeometry

    Raises
    ------
    UnknownFamilyError
        For a name that is not a cubic surface.
    """
    surface = _cubic(name)
    lattice = cubic_lattice_parameters(order)
    a = lattice[surface.key]
    cells = _PRIMITIVE_CELLS_PER_CELL[surface.key]
    chi = int(round(-4 * cells))
    s1 = sheet_area(order)
    # The Gauss map of each genus-3 primitive cell covers the sphere twice.
    area_over_a2 = 2.0 * cells * s1 / a ** 2
    angle = {"p": 90.0, "d": 0.0, "g": math.degrees(lattice["theta_g"])}[surface.key]
    return CubicGeometry(
        family=surface.key, name=surface.name, space_group=surface.space_group,
        space_group_number=surface.space_group_number, bonnet_angle_deg=angle,
        area_over_a2=area_over_a2, euler_characteristic=chi, genus=1 - chi // 2,
        sigma=area_over_a2, phi=0.5, weierstrass_lattice_parameter=a,
        weierstrass_sheet_area=s1)


# --- the film model --------------------------------------------------------------------------

def film_thickness_limit(name, order=CUBIC_DEFAULT_ORDER):
    """Largest half-thickness L/a for which the film formula is applied.

    The parallel surfaces at distance ℓ stay regular while ℓ < 1/√|K|_max. With
    K = −4 |ζ⁸ − 14ζ⁴ + 1| / (1 + |ω|²)⁴ (Weierstrass units) the maximum |K| = 4 is reached at
    ω = 0 and at the other points whose normal is a cube axis, so ℓ_max = 1/2 and
    L/a ≤ 1/(2 a_W), a_W the lattice parameter in Weierstrass units. (Whether film faces from opposite sides of a channel meet before that is a
    global question this bound does not decide; for P, D and G the channels are wider.)
    """
    return 0.5 / cubic_lattice_parameters(order)[_cubic(name).key]


def film_volume_fraction(name, thickness_over_a, order=CUBIC_DEFAULT_ORDER):
    """Volume fraction of a film of half-thickness L on both sides of the P, D or G surface.

    φ_film = 2 A₀ (L/a) + (4π/3) χ (L/a)³ (Steiner's formula for the parallel region of a
    minimal surface: ∫_{−L}^{L} (1 + K t²) dt dA, with ∫K dA = 2πχ per cell).

    Parameters
    ----------
    name : str
        ``p``, ``d`` or ``g`` (or an alias).
    thickness_over_a : float or array_like
        L/a, the distance from the surface to each face of the film in units of the lattice
        parameter; 0 ≤ L/a ≤ :func:`film_thickness_limit`.
    order : int
        Gauss-Legendre nodes per panel.

    Returns
    -------
    float or ndarray
        φ_film, dimensionless.

    Raises
    ------
    OutOfRangeError
        For L/a outside [0, the limit].
    """
    geometry = cubic_geometry(name, order)
    x = np.asarray(thickness_over_a, dtype=float)
    limit = film_thickness_limit(name, order)
    if not np.all(np.isfinite(x)) or np.any(x < 0.0) or np.any(x > limit):
        raise OutOfRangeError(f"L/a must lie in [0, {limit:.6f}] for {geometry.name} (beyond, "
                              f"the parallel surfaces are singular), got {thickness_over_a!r}")
    chi = geometry.euler_characteristic
    phi = 2.0 * geometry.area_over_a2 * x + (4.0 * math.pi / 3.0) * chi * x ** 3
    return float(phi) if phi.ndim == 0 else phi


def film_thickness_over_a(name, phi_film, order=CUBIC_DEFAULT_ORDER):
    """Half-thickness L/a of the film that fills the volume fraction ``phi_film``.

    The inverse of :func:`film_volume_fraction`: the root of
    (4π/3) χ x³ + 2 A₀ x − φ = 0 on [0, limit], where φ_film rises monotonically (its
    maximum, at x = √(A₀ / (2π|χ|)), lies beyond the limit for P, D and G).

    Parameters
    ----------
    name : str
        ``p``, ``d`` or ``g``.
    phi_film : float
        Film volume fraction, 0 ≤ φ ≤ φ_film(limit).
    order : int
        Gauss-Legendre nodes per panel.

    Returns
    -------
    float
        L/a.

    Raises
    ------
    OutOfRangeError
        For φ outside the range the film model covers.
    """
    geometry = cubic_geometry(name, order)
    limit = film_thickness_limit(name, order)
    phi_max = film_volume_fraction(name, limit, order)
    phi = float(phi_film)
    if not math.isfinite(phi) or not 0.0 <= phi <= phi_max:
        raise OutOfRangeError(f"phi_film must lie in [0, {phi_max:.6f}] for {geometry.name} "
                              f"(the film half-thickness limit L/a = {limit:.6f}), "
                              f"got {phi_film!r}")
    c3 = (4.0 * math.pi / 3.0) * geometry.euler_characteristic
    c1 = 2.0 * geometry.area_over_a2
    roots = np.roots([c3, 0.0, c1, -phi])
    real = roots[np.abs(roots.imag) <= 1e-12 * max(1.0, np.abs(roots).max())].real
    inside = real[(real >= -1e-14) & (real <= limit * (1.0 + 1e-12))]
    x = float(np.clip(inside.min(), 0.0, limit))
    # One Newton step polishes the companion-matrix root to rounding.
    x -= (c3 * x ** 3 + c1 * x - phi) / (3.0 * c3 * x ** 2 + c1)
    return float(np.clip(x, 0.0, limit))
