"""Constant-mean-curvature (CMC) companions of the S'-S'' and H'-T minimal surfaces.

Two independent solvers of the same problem — the surfaces of constant mean curvature H at the
minimal member's cell (fixed a and c), with H·a > 0 when the mean-curvature vector points into
the second-listed labyrinth (S'' resp. T):

* the exact-mesh solver (:mod:`.mesh_solve`): area at fixed labyrinth volume on the exact
  piece mesh of :func:`phasefit.mesh.piece_mesh`, Newton with exact sparse Hessians, branches
  through folds and Richardson-extrapolated reference points;
* the Fourier level-set solver (:mod:`.fourier_solve`): a level function f = Σ a_j t_j whose
  zero set has constant H, by Gauss-Newton on ∫ (H − H0)² dA; arclength branches and the
  crossing of a pinch onto the branch of the next topology (:mod:`.necks`).

The level-set machinery (bases, quadrature, topology) is :mod:`phasefit.levelsets`.
"""

from .fourier_solve import (DEFAULT_TERMS, NECK_LIMIT, PATH_TERMS, S_C, S_H, S_PHI, SPREAD_BOUND,
                            BranchPoint, CMCState, Fold, branch_folds, classify_state, cmc_branch,
                            companion, cross_neck, crossings, curvature_jacobian, follow_arc,
                            identity_errors, solve_cmc, starting_series)
from .mesh_solve import (BranchExtremum, DiscreteBranch, DiscreteBranchPoint, DiscreteCMC,
                         ReferencePoint, discrete_branch, discrete_cmc, reference_points)
from .necks import Neck, narrowest_neck, neck_at, necks, open_neck

__all__ = [
    "DEFAULT_TERMS", "NECK_LIMIT", "PATH_TERMS", "S_C", "S_H", "S_PHI", "SPREAD_BOUND",
    "BranchPoint", "CMCState", "Fold", "branch_folds", "classify_state", "cmc_branch",
    "companion", "cross_neck", "crossings", "curvature_jacobian", "follow_arc",
    "identity_errors", "solve_cmc", "starting_series",
    "BranchExtremum", "DiscreteBranch", "DiscreteBranchPoint", "DiscreteCMC", "ReferencePoint",
    "discrete_branch", "discrete_cmc", "reference_points",
    "Neck", "narrowest_neck", "neck_at", "necks", "open_neck",
]
