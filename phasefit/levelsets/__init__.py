"""§3 of the paper: Fourier level surfaces, their topology diagram and mean curvature.

Symmetry-adapted cosine bases of P6/mmm and P4/mmm (:mod:`.fourier`), the level surface
f = 0 in one primitive cell — mesh, area, σ, volume fractions, Euler characteristic and
side connectivity (:mod:`.surface`) —, the three-term topology diagram from Morse theory
(:mod:`.topology`), the mean curvature of a level surface (:mod:`.curvature`) and pictures
of one surface per region (:mod:`.pictures`), Fourier level functions of the exact
surfaces with their error (:mod:`.exact_series`) and spectrally accurate area, volume and surface
integrals of a level surface (:mod:`.quadrature`). The constant-mean-curvature companions
built on them are :mod:`phasefit.cmc`.
scikit-image, scipy and matplotlib are imported only inside the functions that need them.
"""

from .curvature import (CurvatureDistribution, cotangent_mean_curvature, curvature_distribution,
                        mean_curvature, numerator_g, patch_average, to_labyrinth_convention,
                        vertex_normals)
from .fourier import (GROUPS, FourierSeries, SpaceGroup, Term, cosine_basis, get_group,
                      lattice_images, point_group, three_term_series)
from .pictures import SIDE_COLOURS, draw_level_surface, render_block, render_regions
from .exact_series import (BAND, ExactSamples, SeriesError, distance_to_level, exact_samples,
                     fit_level_function, plot_series_errors, series_errors)
from .surface import (DIMENSION_NAMES, CellSamples, LevelMesh, SurfaceSummary, analyse_surface,
                      cubical_euler, periodic_mesh, sample_cell, side_components, volume_fraction)
from .quadrature import (DEFAULT_WIDTH, MIN_WIDTH, SPACING, SurfaceQuadrature, closest_points,
                         fitting_quadrature, surface_quadrature, symmetric_grid)
from .topology import (EXACT_EDGE_PATTERN, REGIONS, SS_EXTRA_STAR, Classification, CriticalPoint,
                       boundary_lines, classify, critical_points, edge_pattern, label_grid,
                       plot_diagram, region_labels, representative_points, ss_four_term_series,
                       topology_label)

__all__ = [
    "CurvatureDistribution", "cotangent_mean_curvature", "curvature_distribution",
    "mean_curvature", "numerator_g", "patch_average", "to_labyrinth_convention", "vertex_normals",
    "GROUPS", "FourierSeries", "SpaceGroup", "Term", "cosine_basis", "get_group", "lattice_images",
    "point_group", "three_term_series",
    "SIDE_COLOURS", "draw_level_surface", "render_block", "render_regions",
    "BAND", "ExactSamples", "SeriesError", "distance_to_level", "exact_samples",
    "fit_level_function", "plot_series_errors", "series_errors",
    "DIMENSION_NAMES", "CellSamples", "LevelMesh", "SurfaceSummary", "analyse_surface",
    "cubical_euler", "periodic_mesh", "sample_cell", "side_components", "volume_fraction",
    "DEFAULT_WIDTH", "MIN_WIDTH", "SPACING", "SurfaceQuadrature", "closest_points",
    "fitting_quadrature", "surface_quadrature", "symmetric_grid",
    "EXACT_EDGE_PATTERN", "REGIONS", "SS_EXTRA_STAR", "Classification", "CriticalPoint",
    "boundary_lines", "classify", "critical_points", "edge_pattern", "label_grid", "plot_diagram",
    "region_labels", "representative_points", "ss_four_term_series", "topology_label",
]
