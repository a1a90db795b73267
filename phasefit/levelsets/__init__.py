"""§3 of the paper: Fourier level surfaces, their topology diagram and mean curvature.

Symmetry-adapted cosine bases of P6/mmm and P4/mmm (:mod:`.fourier`), the level surface
f = 0 in one primitive cell — mesh, area, σ, volume fractions, Euler characteristic and
side connectivity (:mod:`.surface`) —, the three-term topology diagram from Morse theory
(:mod:`.topology`), the mean curvature of a level surface (:mod:`.curvature`) and pictures
of one surface per region (:mod:`.pictures`), Fourier level functions of the exact
surfaces with their error (:mod:`.series`), spectrally accurate area, volume and surface
integrals of a level surface (:mod:`.quadrature`), the necks where a surface pinches
(:mod:`.necks`) and the constant-mean-curvature companions (:mod:`.cmc`).
scikit-image, scipy and matplotlib are imported only inside the functions that need them.
"""

from .cmc import (DEFAULT_TERMS, NECK_LIMIT, PATH_TERMS, S_C, S_H, S_PHI, SPREAD_BOUND,
                  BranchPoint, CMCState, Fold, branch_folds, classify_state, cmc_branch,
                  companion, cross_neck, crossings, curvature_jacobian, follow_arc,
                  identity_errors, solve_cmc, starting_series)
from .curvature import (CurvatureDistribution, cotangent_mean_curvature, curvature_distribution,
                        mean_curvature, numerator_g, patch_average, to_labyrinth_convention,
                        vertex_normals)
from .discrete_cmc import (BranchExtremum, DiscreteBranch, DiscreteBranchPoint, DiscreteCMC,
                           ReferencePoint, discrete_branch, discrete_cmc, reference_points)
from .fourier import (GROUPS, FourierSeries, SpaceGroup, Term, cosine_basis, get_group,
                      lattice_images, point_group, three_term_series)
from .necks import Neck, narrowest_neck, neck_at, necks, open_neck
from .pictures import SIDE_COLOURS, draw_level_surface, render_block, render_regions
from .series import (BAND, ExactSamples, SeriesError, distance_to_level, exact_samples,
                     fit_level_function, plot_series_errors, series_errors)
from .surface import (DIMENSION_NAMES, CellSamples, LevelMesh, SurfaceSummary, analyse_surface,
                      cubical_euler, periodic_mesh, sample_cell, side_components, volume_fraction)
from .quadrature import SurfaceQuadrature, closest_points, surface_quadrature, symmetric_grid
from .topology import (EXACT_EDGE_PATTERN, REGIONS, SS_EXTRA_STAR, Classification, CriticalPoint,
                       boundary_lines, classify, critical_points, edge_pattern, label_grid,
                       plot_diagram, region_labels, representative_points, ss_four_term_series,
                       topology_label)

__all__ = [
    "DEFAULT_TERMS", "NECK_LIMIT", "PATH_TERMS", "S_C", "S_H", "S_PHI", "SPREAD_BOUND", "BranchPoint", "CMCState", "Fold",
    "branch_folds", "classify_state", "cmc_branch", "companion", "cross_neck", "crossings",
    "follow_arc",
    "Neck", "narrowest_neck", "neck_at", "necks", "open_neck",
    "curvature_jacobian", "identity_errors", "solve_cmc", "starting_series",
    "SurfaceQuadrature", "closest_points", "surface_quadrature", "symmetric_grid", "topology_label",
    "BranchExtremum", "DiscreteBranch", "DiscreteBranchPoint", "DiscreteCMC", "ReferencePoint",
    "discrete_branch", "discrete_cmc", "reference_points",
    "BAND", "ExactSamples", "SeriesError", "distance_to_level", "exact_samples",
    "fit_level_function", "plot_series_errors", "series_errors",
    "SIDE_COLOURS", "draw_level_surface", "render_block", "render_regions",
    "CurvatureDistribution", "cotangent_mean_curvature", "curvature_distribution",
    "mean_curvature", "numerator_g", "patch_average", "to_labyrinth_convention", "vertex_normals",
    "GROUPS", "FourierSeries", "SpaceGroup", "Term", "cosine_basis", "get_group", "lattice_images",
    "point_group",
    "three_term_series", "DIMENSION_NAMES", "CellSamples", "LevelMesh", "SurfaceSummary",
    "analyse_surface", "cubical_euler", "periodic_mesh", "sample_cell", "side_components",
    "volume_fraction",
    "EXACT_EDGE_PATTERN", "REGIONS", "SS_EXTRA_STAR", "Classification", "CriticalPoint",
    "boundary_lines", "classify", "critical_points", "edge_pattern", "label_grid", "plot_diagram",
    "region_labels", "representative_points", "ss_four_term_series",
]
