"""phasefit: judge lyotropic intermediate phases against the S'-S'' and H'-T minimal surfaces.

The public API:

* :func:`compute_member` - exact geometry of one family member (c/a, vertex ordinates,
  area, σ, φ);
* :func:`load_table` - the shipped family tables with spline interpolants;
* :func:`landmarks`, :func:`omega0_for_c_over_a` - the family landmarks and the inverse map;
* :func:`get_family` - family metadata from any accepted name;
* :func:`cubic_geometry` - exact geometry of the cubic P, D and G surfaces (A₀, χ, genus, σ,
  φ); :func:`get_surface` - a family or a cubic surface from any accepted name.

The subsystems are subpackages, each entered through its ``__init__`` names, with imports
pointing one way down (docs/ARCHITECTURE.md): :mod:`phasefit.cli` -> :mod:`phasefit.report`
-> :mod:`phasefit.inference` -> :mod:`phasefit.mesh` -> :mod:`phasefit.minimal` -> the basics
(:mod:`phasefit.families`, :mod:`phasefit.errors`).
"""

from ._version import __version__
from .errors import DataFormatError, OutOfRangeError, PhasefitError, UnknownFamilyError
from .families import CUBIC_SURFACES, FAMILIES, CubicSurface, Family, get_family, get_surface
from .minimal import (QUANTITIES, CubicGeometry, GeometryTable, Landmarks, MemberGeometry,
                      build_table, compute_member, cubic_geometry, landmarks, load_table,
                      omega0_for_c_over_a)

__all__ = [
    "__version__", "PhasefitError", "UnknownFamilyError", "OutOfRangeError", "DataFormatError",
    "FAMILIES", "Family", "get_family", "QUANTITIES", "MemberGeometry", "compute_member",
    "Landmarks", "landmarks", "omega0_for_c_over_a", "GeometryTable", "build_table", "load_table",
    "CUBIC_SURFACES", "CubicSurface", "get_surface", "CubicGeometry", "cubic_geometry",
]
