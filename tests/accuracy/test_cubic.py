"""The cubic P, D and G surfaces against literature constants, closed forms, mpmath and
independent numerical routes.

Kinds of reference, kept apart:

* literature constants (A₀ printed to 4 decimals; χ per conventional cell): Hyde et al.,
  The Language of Shape (1997), ch. 1; Anderson, Davis, Nitsche & Scriven, Adv. Chem. Phys. 77
  (1990) 337;
* closed forms in complete elliptic integrals (mpmath at 40 digits);
* the same Weierstrass integrals by mpmath's tanh-sinh quadrature at 30 digits (independent
  quadrature and arithmetic, same formulas);
* independent numerical routes (phasefit.minimal.cubic_checks): a 2-D area integral, the
  period lattice, Gauss-Bonnet, a triangulated Weierstrass patch.
"""

import math

import mpmath
import numpy as np
import pytest

from phasefit.minimal import (cubic_geometry, cubic_lattice_parameters, film_thickness_limit,
                              film_thickness_over_a, film_volume_fraction, sheet_area)
from phasefit.minimal import cubic_checks as checks
from phasefit.errors import OutOfRangeError

# Printed A₀ = S/a² and χ per conventional cell (Hyde et al. 1997, Table 1.1; Anderson et al.
# 1990). σ = A₀ for a cubic cell.
PRINTED = {"p": (2.3451, -4), "d": (1.9189, -2), "g": (3.0915, -8)}


@pytest.mark.parametrize("key", "pdg")
def test_printed_constants(key):
    """A₀ to the printed 4 decimals, χ exactly.

    Half a unit of the last digit (5e-5) for P and D. The gyroid's printed 3.0915 is 5.6e-5
    above the exact 3.0914438 (closed form, and 30-digit mpmath below: the exact value rounds
    to 3.0914), so it is checked within one unit of the last digit, 1e-4.
    """
    g = cubic_geometry(key)
    printed_area, printed_chi = PRINTED[key]
    tolerance = 1e-4 if key == "g" else 5e-5
    assert abs(g.area_over_a2 - printed_area) <= tolerance
    assert g.euler_characteristic == printed_chi
    assert g.genus == 1 - printed_chi // 2
    assert g.sigma == g.area_over_a2 and g.phi == 0.5


def test_gyroid_printed_value_is_one_unit_high():
    """The exact gyroid A₀ does not round to the printed 3.0915 (documented discrepancy)."""
    assert round(cubic_geometry("g").area_over_a2, 4) == 3.0914


def _mpmath_reference(dps=30):
    """A₀ of P, D, G and θ_G from the module's Weierstrass integrals, by mpmath tanh-sinh."""
    with mpmath.workdps(dps):
        r1 = mpmath.sqrt(2 - mpmath.sqrt(3))
        diagonal = lambda t: (1 + t * t) / mpmath.sqrt(t ** 8 + 14 * t ** 4 + 1)   # noqa: E731
        # |.|: the polynomial is positive on [0, r1); at r1 itself rounding can make it < 0.
        axis = lambda t: (1 + t * t) / mpmath.sqrt(abs(t ** 8 - 14 * t ** 4 + 1))  # noqa: E731
        a_d = 2 * mpmath.quad(diagonal, [0, 1])
        a_p = 2 * mpmath.sqrt(2) * mpmath.quad(axis, [0, r1])
        s1 = 6 * a_p * mpmath.quad(diagonal, [0, mpmath.tan(mpmath.pi / 8)])
        theta = mpmath.atan(a_d / a_p)
        a_g = 2 * a_p * mpmath.sin(theta)
        return {"p": 2 * s1 / a_p ** 2, "d": s1 / a_d ** 2, "g": 4 * s1 / a_g ** 2,
                "theta_deg": mpmath.degrees(theta), "s1": s1}


def test_against_mpmath_30_digits():
    """Target 1e-10 relative; double-precision Gauss-Legendre reaches rounding (~1e-15), so the
    assertion is at 1e-13."""
    ref = _mpmath_reference()
    for key in "pdg":
        assert cubic_geometry(key).area_over_a2 == pytest.approx(float(ref[key]), rel=1e-13)
    assert cubic_geometry("g").bonnet_angle_deg == pytest.approx(float(ref["theta_deg"]), rel=1e-13)
    assert sheet_area() == pytest.approx(float(ref["s1"]), rel=1e-13)


def test_closed_forms_in_elliptic_integrals():
    """a_D = K(1/4), a_P = K(3/4), S₁ = (3/2) K(1/4) K(3/4), tan θ_G = K(1/4)/K(3/4) (parameter
    m = k²), evaluated by mpmath at 40 digits; the gyroid angle is about 38.0148°.
    Tolerance 1e-14: double rounding of a few dozen terms."""
    with mpmath.workdps(40):
        k1, k3 = mpmath.ellipk(mpmath.mpf(1) / 4), mpmath.ellipk(mpmath.mpf(3) / 4)
        closed = {"p": 3 * k1 / k3, "d": mpmath.mpf(3) / 2 * k3 / k1,
                  "g": mpmath.mpf(3) / 2 * (k1 / k3 + k3 / k1)}
        theta = mpmath.degrees(mpmath.atan(k1 / k3))
    lattice = cubic_lattice_parameters()
    assert lattice["d"] == pytest.approx(float(k1), rel=1e-14)
    assert lattice["p"] == pytest.approx(float(k3), rel=1e-14)
    assert sheet_area() == pytest.approx(float(1.5 * k1 * k3), rel=1e-14)
    for key in "pdg":
        assert cubic_geometry(key).area_over_a2 == pytest.approx(float(closed[key]), rel=1e-14)
    assert cubic_geometry("g").bonnet_angle_deg == pytest.approx(float(theta), rel=1e-14)
    assert abs(float(theta) - 38.0148) < 5e-5


def test_quadrature_order_converged():
    """Order 12 and order 40 agree to rounding: the default order is far from its limit."""
    for key in "pdg":
        assert cubic_geometry(key, order=12).area_over_a2 == pytest.approx(
            cubic_geometry(key, order=40).area_over_a2, rel=1e-14)


def test_sheet_area_by_2d_integral():
    """S₁ from the mirror-arc boundary formula against the 2-D integral of the area density
    (an independent rule over a different domain). Both converge to rounding: 1e-13."""
    assert checks.sheet_area_2d() == pytest.approx(sheet_area(), rel=1e-13)
    # The 2-D rule converges: a coarse rule is measurably worse but already close.
    coarse = checks.sheet_area_2d(order=6, panels=1)
    assert 1e-12 < abs(coarse / sheet_area() - 1) < 1e-3


@pytest.mark.parametrize("key, primitive_volume", [("p", 1.0), ("d", 2.0), ("g", 0.5)])
def test_period_lattice(key, primitive_volume):
    """The Weierstrass periods at the surface's angle are integer vectors in units of a/2 in
    the cube frame (the half-periods reach rounding ~1e-11; tolerance 1e-8), generating a
    simple cubic (P), face-centred of edge 2a (D) or body-centred (G) lattice."""
    lattice = checks.period_lattice(key)
    assert lattice["integer_deviation"] < 1e-8
    assert lattice["primitive_volume_over_a3"] == primitive_volume


def test_slit_cycle_period():
    """The cycle around the slit [r₁, 1/r₁] has the complex period (0, √2 a_D, ∓i a_P), the
    relation behind tan θ_G = a_D/a_P (docs/cubic.md); half-periods to ~1e-12, tolerance 1e-10."""
    half = checks.half_periods()
    period = 2 * (half[0] - half[4])          # rows: r₁ and r₂ = 1/r₁ on the real axis
    lattice = cubic_lattice_parameters()
    assert np.abs(period[0]) < 1e-10
    assert abs(period[1].real) == pytest.approx(math.sqrt(2) * lattice["d"], abs=1e-10)
    assert abs(period[2].imag) == pytest.approx(lattice["p"], abs=1e-10)
    assert abs(period[1].imag) < 1e-10 and abs(period[2].real) < 1e-10


def test_gyroid_angle_is_pinned_by_the_periods():
    """Away from θ_G (by 1e-3 rad) the periods are no longer a lattice of edge a_G."""
    theta = checks.bonnet_angle_rad("g")
    for shift in (-1e-3, 1e-3):
        assert checks.period_lattice("g", theta=theta + shift)["integer_deviation"] > 1e-4


@pytest.mark.parametrize("key", "pdg")
def test_euler_characteristic_by_gauss_bonnet(key):
    """(1/2π) ∫K dA per cell, K and dA from R on a 2-D rule, sheets per cell from the period
    lattice: the integers −4, −2, −8 to 1e-10 (the rule reaches ~1e-14)."""
    chi = checks.gauss_bonnet_euler_characteristic(key)
    assert chi == pytest.approx(PRINTED[key][1], abs=1e-10)
    assert chi == pytest.approx(cubic_geometry(key).euler_characteristic, abs=1e-10)


@pytest.mark.parametrize("key", "pdg")
def test_triangulated_patch_area(key):
    """A₀ from the triangle areas of a triangulated Weierstrass patch (1/16 of a sheet).

    The polyhedral area converges as h² (checked: the error falls by 4 ± 0.2 per halving);
    Richardson extrapolation of the 32 and 64 grids leaves ≤ 1.5e-7 relative (measured:
    1.4e-7 P, 1.0e-7 D, 1.9e-8 G), so the tolerance is 5e-7. The three surfaces have
    different meshes (different shapes) and the same limit (the Bonnet isometry).
    """
    g = cubic_geometry(key)
    sheets = -g.euler_characteristic / 2
    areas = [16 * checks.mesh_area(*checks.patch_mesh(key, n, n)[:2]) for n in (16, 32, 64)]
    exact = sheet_area()
    errors = [a - exact for a in areas]
    assert 3.8 < errors[0] / errors[1] < 4.2 and 3.8 < errors[1] / errors[2] < 4.2
    extrapolated = (4 * areas[2] - areas[1]) / 3
    a0_mesh = sheets * extrapolated / g.weierstrass_lattice_parameter ** 2
    assert a0_mesh == pytest.approx(g.area_over_a2, rel=5e-7)


def test_patch_meshes_differ_between_surfaces():
    """P, D, G are different surfaces on the same ω grid (the areas agree only in the limit)."""
    p, d, g = (checks.patch_mesh(key, 8, 8)[0] for key in "pdg")
    assert np.abs(p - d).max() > 0.1 and np.abs(p - g).max() > 0.1


def test_curvature_maximum_sets_the_film_limit():
    """|K| = 4|ζ⁸ − 14ζ⁴ + 1|/(1 + |ω|²)⁴ on a fine grid of the unit disk (the outside follows
    by ω -> 1/ω̄) is at most 4, reached at ω = 0: the focal distance 1/2 behind
    film_thickness_limit."""
    r, t = np.meshgrid(np.linspace(0, 1, 801), np.linspace(0, 2 * np.pi, 801))
    w = r * np.exp(1j * t)
    curvature = 4 * np.abs(w ** 8 - 14 * w ** 4 + 1) / (1 + np.abs(w) ** 2) ** 4
    assert curvature.max() == pytest.approx(4.0, abs=1e-12)
    for key in "pdg":
        a = cubic_geometry(key).weierstrass_lattice_parameter
        assert film_thickness_limit(key) == pytest.approx(0.5 / a, rel=1e-15)


@pytest.mark.parametrize("key", "pdg")
def test_film_formula_against_patch_volume(key):
    """φ_film(L/a) = 2A₀(L/a) + (4π/3)χ(L/a)³ against the volume of the film over the
    triangulated patch (∫ A(t) dt of the offset meshes), at ℓ = 0.3 (Weierstrass units; 60%
    of the focal distance), Richardson on the 32 and 64 grids.

    Measured agreement 7e-8 to 4e-7; tolerance 2e-6. The cubic term is ~7% of φ there, so
    the formula without it is far outside the tolerance.
    """
    g = cubic_geometry(key)
    a = g.weierstrass_lattice_parameter
    ell = 0.3
    sheets = -g.euler_characteristic / 2
    volumes = [checks.parallel_volume(*checks.patch_mesh(key, n, n), ell) for n in (32, 64)]
    phi_mesh = sheets * 16 * (4 * volumes[1] - volumes[0]) / 3 / a ** 3
    x = ell / a
    assert film_volume_fraction(key, x) == pytest.approx(phi_mesh, rel=2e-6)
    assert abs(2 * g.area_over_a2 * x / phi_mesh - 1) > 0.05


@pytest.mark.parametrize("key", "pdg")
def test_film_inverse_and_limits(key):
    """The inverse recovers L/a to rounding; φ(0) = 0; slope 2A₀ at 0 (thin-film limit, from a
    central difference, exact for the odd cubic up to h² · (4π/3)|χ| ~ 1e-11); outside the
    range a one-line OutOfRangeError."""
    limit = film_thickness_limit(key)
    for x in (0.0, 1e-6, 0.3 * limit, limit):
        assert film_thickness_over_a(key, film_volume_fraction(key, x)) == pytest.approx(
            x, rel=1e-13, abs=1e-16)
    h = 1e-6
    slope = (film_volume_fraction(key, h) - film_volume_fraction(key, 0.0)) / h
    assert slope == pytest.approx(2 * cubic_geometry(key).area_over_a2, rel=1e-10)
    for bad in (-1e-3, 1.01 * limit, math.nan):
        with pytest.raises(OutOfRangeError):
            film_volume_fraction(key, bad)
    with pytest.raises(OutOfRangeError) as info:
        film_thickness_over_a(key, 0.99)
    assert "\n" not in str(info.value)
