"""Independent routes for the cubic surfaces' geometry (validation, not used by the results).

* :func:`sheet_area_2d` - S₁ = ∫∫ (1 + |ω|²)² |R|² du dv by a 2-D tensor Gauss-Legendre rule
  over 1/16 of the ω plane, instead of the mirror-arc boundary formula of
  :mod:`phasefit.minimal.cubic`.
* :func:`period_lattice` - the labyrinth-preserving translations from the Weierstrass
  integrals from ω = 0 to all eight branch points (the half-periods): it shows that the
  lattice parameters and θ_G of :mod:`phasefit.minimal.cubic` make the periods a simple cubic
  (P), face-centred (D) or body-centred (G) lattice and gives the primitive-cell volume, hence χ.
* :func:`gauss_bonnet_euler_characteristic` - χ = (1/2π) ∫ K dA per conventional cell, with
  K and dA evaluated from R on the 2-D rule and the number of sheets per cell from the period
  lattice.
* :func:`patch_mesh` - a triangulated Weierstrass patch: the surface points of 1/16 of a
  Gauss-map sheet on a grid, joined into triangles; its area converges as h² to S₁/16, and
  :func:`parallel_volume` gives the volume of the film of half-thickness ℓ over it (the
  offset patches X ± ℓN joined into prisms), for a check of Steiner's formula.

The 1/16 of the plane is the sector W = {|ω| ≤ 1, 0 ≤ arg ω ≤ π/4} (|p| with
p = ω⁸ − 14ω⁴ + 1 is invariant under ω → iω, ω → ω̄ and ω → 1/ω̄, and so is the area density).
W has the flat point r₁ = √(2 − √3) on its edge, where |R|² ~ 1/|ω − r₁|. Both the 2-D rule and
the mesh use coordinates centred there, ω = r₁ + s² e^{iα} (0 ≤ α ≤ π), in which the density and
the map s -> X are smooth; the range of s at each α ends on the unit circle (α < α_c) or on the
diagonal ray (α > α_c), α_c = arg(e^{iπ/4} − r₁).
"""

import math
from itertools import combinations

import numpy as np

from .cubic import FLAT_POINT_RADIUS, _cubic, cubic_lattice_parameters
from .gauss_rules import gauss_legendre

__all__ = ["sheet_area_2d", "half_periods", "period_lattice", "gauss_bonnet_euler_characteristic",
           "patch_mesh", "mesh_area", "parallel_volume", "bonnet_angle_rad", "CUBE_FRAME"]

#: Rows: the cube axes (e_x + e_y)/√2, (e_x − e_y)/√2, e_z in the Weierstrass frame.
CUBE_FRAME = np.array([[1.0, 1.0, 0.0], [1.0, -1.0, 0.0],
                       [0.0, 0.0, math.sqrt(2.0)]]) / math.sqrt(2.0)

_R1 = FLAT_POINT_RADIUS
_ALPHA_CORNER = float(np.angle(np.exp(0.25j * np.pi) - _R1))


def bonnet_angle_rad(name):
    """Association angle θ of P, D or G in radians (θ_G from the lattice parameters)."""
    key = _cubic(name).key
    return {"p": 0.5 * math.pi, "d": 0.0, "g": cubic_lattice_parameters()["theta_g"]}[key]


def _rho_max(alpha):
    """Distance from r₁ to the edge of W along the direction α."""
    alpha = np.asarray(alpha, dtype=float)
    c, s = np.cos(alpha), np.sin(alpha)
    to_circle = -_R1 * c + np.sqrt(_R1 ** 2 * c ** 2 + 1.0 - _R1 ** 2)
    with np.errstate(divide="ignore"):
        to_diagonal = _R1 / (s - c)
    return np.where(alpha <= _ALPHA_CORNER, to_circle, to_diagonal)


def _minus_q(omega):
    """−p(ω)/(ω − r₁), factored (no cancellation near r₁); on W its argument stays in
    [0°, 105°], so its principal square root is continuous there."""
    r2_4 = 1.0 / _R1 ** 4
    return -(omega + _R1) * (omega * omega + _R1 ** 2) * (omega ** 4 - r2_4)


def _unit_panels(order, panels):
    """Composite Gauss-Legendre nodes and weights on [0, 1] (``panels`` equal panels)."""
    x, w, _ = gauss_legendre(order)
    edges = np.linspace(0.0, 1.0, panels + 1)
    lo, hi = edges[:-1, None], edges[1:, None]
    return (0.5 * (lo + hi) + 0.5 * (hi - lo) * x).ravel(), (0.5 * (hi - lo) * w).ravel()


def _alpha_panels(order, panels_per_side):
    """Gauss-Legendre nodes and weights in α over [0, α_c] and [α_c, π]."""
    x, w, _ = gauss_legendre(order)
    nodes, weights = [], []
    for lo, hi in ((0.0, _ALPHA_CORNER), (_ALPHA_CORNER, math.pi)):
        edges = np.linspace(lo, hi, panels_per_side + 1)
        for a, b in zip(edges[:-1], edges[1:]):
            nodes.append(0.5 * (a + b) + 0.5 * (b - a) * x)
            weights.append(0.5 * (b - a) * w)
    return np.concatenate(nodes), np.concatenate(weights)


def sheet_area_2d(order=24, panels=4):
    """S₁ by a 2-D Gauss-Legendre rule over W, times 16.

    In ω = r₁ + ρ e^{iα} the density is ρ (1 + |ω|²)² / |p| = (1 + |ω|²)² / |q(ω)|, smooth.

    Parameters
    ----------
    order : int
        Nodes per panel in each direction.
    panels : int
        Panels per α-interval and in ρ.

    Returns
    -------
    float
        S₁ in Weierstrass units squared.
    """
    alpha, w_alpha = _alpha_panels(order, panels)
    frac, w_frac = _unit_panels(order, panels)
    rho_max = _rho_max(alpha)
    rho = frac[None, :] * rho_max[:, None]
    omega = _R1 + rho * np.exp(1j * alpha)[:, None]
    density = (1.0 + np.abs(omega) ** 2) ** 2 / np.abs(_minus_q(omega))
    return 16.0 * float(np.sum(w_alpha[:, None] * rho_max[:, None] * w_frac[None, :] * density))


def gauss_bonnet_euler_characteristic(name, order=24, panels=4):
    """χ per conventional cell from Gauss-Bonnet, (1/2π) ∫ K dA.

    K = −4 / ((1 + |ω|²)⁴ |R|²) and dA = (1 + |ω|²)² |R|² du dv are evaluated separately from
    R on the rule of :func:`sheet_area_2d` (one sheet, times 16); a conventional cell holds
    2 a³/V_prim sheets (V_prim from :func:`period_lattice`; two sheets per genus-3 cell).

    Returns
    -------
    float
        χ (close to an integer; not rounded).
    """
    alpha, w_alpha = _alpha_panels(order, panels)
    frac, w_frac = _unit_panels(order, panels)
    rho_max = _rho_max(alpha)
    rho = frac[None, :] * rho_max[:, None]
    omega = _R1 + rho * np.exp(1j * alpha)[:, None]
    abs_p = rho * np.abs(_minus_q(omega))
    abs_r2 = 1.0 / abs_p
    one_plus = 1.0 + np.abs(omega) ** 2
    curvature = -4.0 / (one_plus ** 4 * abs_r2)
    area_density = one_plus ** 2 * abs_r2 * rho          # polar Jacobian ρ
    sheet_curvature = 16.0 * float(np.sum(w_alpha[:, None] * rho_max[:, None] * w_frac[None, :]
                                          * curvature * area_density))
    sheets = 2.0 / period_lattice(name)["primitive_volume_over_a3"]
    return sheets * sheet_curvature / (2.0 * math.pi)


def _phi_vector(omega):
    return np.stack([1.0 - omega ** 2, 1j * (1.0 + omega ** 2), 2.0 * omega], axis=-1)


def _signed_sqrt_along(values):
    """Principal square roots of ``values`` (sampled in order along a path) with signs
    flipped so that the root is continuous (compared by direction, as it tends to 0 at a
    branch point)."""
    roots = np.sqrt(values.astype(complex))
    previous = roots[0] / abs(roots[0])
    for k in range(len(roots)):
        unit = roots[k] / abs(roots[k]) if roots[k] != 0 else previous
        if abs(unit - previous) > abs(unit + previous):
            roots[k] = -roots[k]
            unit = -unit
        previous = unit
    return roots


def _path_integral(omega_of, domega_of, order, panels):
    tau, w_tau = _unit_panels(order, panels)
    omega = omega_of(tau)
    return omega, w_tau[:, None] * _phi_vector(omega) * domega_of(tau)[:, None]


def half_periods(order=24, panels=64):
    """∫_0^b Φ dω (Φ = (1 − ω², i(1 + ω²), 2ω) R) to each of the eight branch points b.

    Paths from ω = 0 on the sheet R(0) = 1: to r₁ i^k along the axis ray (R real there), with
    t = r₁(1 − (1 − τ)²) so the endpoint's inverse square root becomes smooth; to r₂ i^k = i^k/r₁
    along the diagonal ray at angle (k + ½)π/2 (no branch point on it) out to |ω| = r₂ and then
    along the circle |ω| = r₂ to angle kπ/2, with the square root continued along the path.

    Returns
    -------
    (8, 3) complex ndarray
        Rows for r₁, r₁ i, r₁ i², r₁ i³, r₂, r₂ i, r₂ i², r₂ i³.
    """
    r1, r2 = _R1, 1.0 / _R1
    rows = []
    for k in range(4):
        e = 1j ** k
        omega, terms = _path_integral(lambda t: r1 * e * (1.0 - (1.0 - t) ** 2),
                                      lambda t: r1 * e * 2.0 * (1.0 - t), order, panels)
        rows.append((terms / _signed_sqrt_along(omega ** 8 - 14 * omega ** 4 + 1)[:, None]).sum(0))
    for k in range(4):
        d = np.exp(1j * (k + 0.5) * np.pi / 2)
        start = k * np.pi / 2 + np.pi / 4
        omega1, terms1 = _path_integral(lambda t: r2 * d * t, lambda t: r2 * d + 0 * t,
                                        order, panels)
        omega2, terms2 = _path_integral(
            lambda t: r2 * np.exp(1j * (start - np.pi / 4 * (1 - (1 - t) ** 2))),
            lambda t: r2 * 1j * np.exp(1j * (start - np.pi / 4 * (1 - (1 - t) ** 2)))
            * (-np.pi / 4 * 2 * (1 - t)), order, panels)
        omega = np.concatenate([omega1, omega2])
        terms = np.concatenate([terms1, terms2])
        roots = _signed_sqrt_along(omega ** 8 - 14 * omega ** 4 + 1)
        rows.append((terms / roots[:, None]).sum(0))
    return np.array(rows)


def period_lattice(name, theta=None, order=24, panels=64):
    """The labyrinth-preserving translations of P, D or G from the Weierstrass periods.

    The periods of the hyperelliptic curve are generated by 2(F_i − F_j) for the half-periods
    F (:func:`half_periods`); the translations are their real parts at the angle θ. They are
    expressed in the cube frame in units of a/2 (a from :func:`cubic_lattice_parameters`).

    Parameters
    ----------
    name : str
        ``p``, ``d`` or ``g``.
    theta : float, optional
        Association angle in radians (default: the surface's own).

    Returns
    -------
    dict
        ``vectors`` ((28, 3) ndarray, in units of a/2, cube frame), ``integer_deviation``
        (largest distance of a component from an integer), ``primitive_volume_over_a3``
        (the volume of the lattice they generate, from the gcd of all 3 x 3 minors of the
        rounded vectors, in units of a³).
    """
    key = _cubic(name).key
    theta = bonnet_angle_rad(key) if theta is None else float(theta)
    a = cubic_lattice_parameters()[key]
    F = half_periods(order, panels)
    vectors = np.array([CUBE_FRAME @ np.real(np.exp(1j * theta) * 2.0 * (F[i] - F[j]))
                        for i, j in combinations(range(len(F)), 2)]) / (0.5 * a)
    rounded = np.round(vectors).astype(np.int64)
    index = 0
    for rows in combinations(range(len(rounded)), 3):
        index = math.gcd(index, abs(int(round(np.linalg.det(rounded[list(rows)].astype(float))))))
    return {"vectors": vectors, "integer_deviation": float(np.abs(vectors - rounded).max()),
            "primitive_volume_over_a3": index / 8.0}


def patch_mesh(name, n_radial, n_angular, theta=None):
    """Triangulated Weierstrass patch: the image of W on a grid, as vertices and triangles.

    Vertices at ω = r₁ + s² e^{iα}, s = τ √ρ_max(α), on a uniform grid in τ ∈ [0, 1] and in α
    on each of [0, α_c], [α_c, π]; X(ω) − X(r₁) = Re e^{iθ} ∫_0^s Φ(ω(u)) 2 e^{i(α+π)/2} / √(−q) du
    by a 24-point Gauss-Legendre rule (smooth integrand: rounding-level accurate).

    Parameters
    ----------
    name : str
        ``p``, ``d`` or ``g`` (the shape differs, the area does not).
    n_radial, n_angular : int
        Grid intervals in τ and in each of the two α ranges.
    theta : float, optional
        Association angle in radians (default: the surface's own); the mirror patch W̄ of
        the surface at θ is the image of this patch at −θ under y -> −y.

    Returns
    -------
    vertices : (V, 3) ndarray
        Surface points in Weierstrass units.
    triangles : (T, 3) int ndarray
        Vertex indices, increasing along each row's grid order (consistently oriented).
    normals : (V, 3) ndarray
        Unit normals N = (2u, 2v, |ω|² − 1)/(1 + |ω|²) at the vertices (the Gauss map, the
        same for P, D and G).
    """
    theta = bonnet_angle_rad(name) if theta is None else float(theta)
    tau = np.linspace(0.0, 1.0, n_radial + 1)
    alpha = np.concatenate([np.linspace(0.0, _ALPHA_CORNER, n_angular + 1),
                            np.linspace(_ALPHA_CORNER, math.pi, n_angular + 1)[1:]])
    s_end = tau[None, :] * np.sqrt(_rho_max(alpha))[:, None]          # (n_alpha, n_tau)
    x, w, _ = gauss_legendre(24)
    u = 0.5 * s_end[..., None] * (1.0 + x)                              # (n_alpha, n_tau, 24)
    e = np.exp(1j * alpha)[:, None, None]
    omega = _R1 + u * u * e
    integrand = _phi_vector(omega) * (2.0 * np.exp(0.5j * (alpha + math.pi))[:, None, None]
                                      / np.sqrt(_minus_q(omega)))[..., None]
    X = np.real(np.exp(1j * theta) * np.einsum("abqk,q->abk", integrand, w)
                * (0.5 * s_end)[..., None])
    n_a, n_t = X.shape[:2]
    vertices = X.reshape(-1, 3)
    idx = np.arange(n_a * n_t).reshape(n_a, n_t)
    v00, v01 = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel()
    v10, v11 = idx[1:, :-1].ravel(), idx[1:, 1:].ravel()
    triangles = np.concatenate([np.stack([v00, v10, v11], 1), np.stack([v00, v11, v01], 1)])
    omega_vertices = (_R1 + s_end ** 2 * np.exp(1j * alpha)[:, None]).ravel()
    normals = np.stack([2.0 * omega_vertices.real, 2.0 * omega_vertices.imag,
                        np.abs(omega_vertices) ** 2 - 1.0], axis=1)
    normals /= (1.0 + np.abs(omega_vertices) ** 2)[:, None]
    return vertices, triangles, normals


def mesh_area(vertices, triangles):
    """Sum of the triangle areas of a mesh (units of the vertices, squared)."""
    p0, p1, p2 = (vertices[triangles[:, k]] for k in range(3))
    return 0.5 * float(np.linalg.norm(np.cross(p1 - p0, p2 - p0), axis=1).sum())


def parallel_volume(vertices, triangles, normals, half_thickness, order=8):
    """Volume of the region {X + tN : X on the patch, |t| ≤ ℓ} from the offset meshes.

    The normal lines meet every parallel surface at right angles, so dV = dA_t dt and the
    volume is ∫_{−ℓ}^{ℓ} A(t) dt, with A(t) the area of the mesh X + tN (Gauss-Legendre in t).
    A(t) converges as h², like the mesh area; joining the offsets into prisms instead would
    err by O(h) through the patch's side faces (twisted quadrilaterals cut into triangles).
    Valid while ℓ stays below the focal distance (the offset meshes do not fold).

    Parameters
    ----------
    vertices, normals : (V, 3) ndarray
        Mesh points and unit normals.
    triangles : (T, 3) int ndarray
        Triangles.
    half_thickness : float
        ℓ, in the units of the vertices.
    order : int
        Gauss-Legendre nodes in t (A(t) of one triangle is the square root of a quartic in t).

    Returns
    -------
    float
        The volume (units of the vertices, cubed).
    """
    x, w, _ = gauss_legendre(order)
    return float(sum(wk * half_thickness * mesh_area(vertices + half_thickness * xk * normals,
                                                     triangles) for xk, wk in zip(x, w)))
