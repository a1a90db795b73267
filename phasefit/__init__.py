"""phasefit: judge lyotropic intermediate phases against the S'-S'' and H'-T minimal surfaces.

The public API:

* :func:`compute_member` - exact geometry of one family member (c/a, vertex ordinates,
  area, σ, φ);
* :func:`load_table` - the shipped family tables with spline interpolants;
* :func:`landmarks`, :func:`omega0_for_c_over_a` - the family landmarks and the inverse map;
* :func:`get_family` - family metadata from any accepted name.
"""

from ._version import __version__

from .errors import DataFormatError, OutOfRangeError, PhasefitError, UnknownFamilyError
from .families import FAMILIES, Family, get_family
from .minimal.geometry import QUANTITIES, MemberGeometry, compute_member
from .minimal.landmarks import Landmarks, landmarks, omega0_for_c_over_a
from .minimal.tables import GeometryTable, build_table, load_table

__all__ = [
    "__version__", "PhasefitError", "UnknownFamilyError", "OutOfRangeError", "DataFormatError",
    "FAMILIES", "Family", "get_family", "QUANTITIES", "MemberGeometry", "compute_member",
    "Landmarks", "landmarks", "omega0_for_c_over_a", "GeometryTable", "build_table", "load_table",
]
