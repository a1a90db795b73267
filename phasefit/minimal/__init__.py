"""The exact S'-S'' and H'-T minimal-surface families, and the cubic P, D and G surfaces.

Weierstrass kernels (:mod:`.weierstrass`), Gauss-Legendre rules (:mod:`.gauss_rules`), one member's
geometry from boundary integrals (:mod:`.geometry`), independent cross-check routes
(:mod:`.crosscheck`), landmarks and the inverse map c/a -> ω0 (:mod:`.landmarks`), and the
shipped spline tables (:mod:`.tables`, package data in ``minimal/data/``); the cubic surfaces
(:mod:`.cubic`, with independent routes in :mod:`.cubic_checks`).
"""

from .geometry import (
                       ARCS,
                       DEFAULT_ORDER,
                       QUANTITIES,
                       MemberBoundary,
                       MemberGeometry,
                       cell_lengths,
                       check_omega0,
                       compute_member,
                       surface_points,
)
from .cubic import (
                       CUBIC_DEFAULT_ORDER,
                       CUBIC_QUANTITIES,
                       CubicGeometry,
                       cubic_geometry,
                       cubic_lattice_parameters,
                       film_thickness_limit,
                       film_thickness_over_a,
                       film_volume_fraction,
                       sheet_area,
)
from .cubic_checks import CUBE_FRAME, bonnet_angle_rad, patch_mesh
from .landmarks import Extremum, Landmarks, landmarks, omega0_for_c_over_a
from .gauss_rules import gauss_legendre
from .tables import (
                       DEFAULT_NODES,
                       INTERPOLATION_TARGET,
                       GeometryTable,
                       build_table,
                       check_tables,
                       load_table,
                       read_table,
                       table_filename,
                       write_table,
)
from .weierstrass import sheet_R, weierstrass_vector

__all__ = [
    "ARCS", "DEFAULT_ORDER", "QUANTITIES", "MemberBoundary", "MemberGeometry", "cell_lengths",
    "check_omega0", "compute_member", "surface_points", "Extremum", "Landmarks", "landmarks",
    "omega0_for_c_over_a", "gauss_legendre", "DEFAULT_NODES", "INTERPOLATION_TARGET",
    "GeometryTable", "build_table", "check_tables", "load_table", "read_table", "table_filename",
    "write_table", "sheet_R", "weierstrass_vector", "CUBIC_DEFAULT_ORDER", "CUBIC_QUANTITIES",
    "CubicGeometry", "cubic_geometry", "cubic_lattice_parameters", "film_thickness_limit",
    "film_thickness_over_a", "film_volume_fraction", "sheet_area", "CUBE_FRAME",
    "bonnet_angle_rad", "patch_mesh",
]
