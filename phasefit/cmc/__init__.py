"""Constant-mean-curvature (CMC) companions of the S'-S'' and H'-T minimal surfaces.

Two independent solvers of one problem — the surfaces of constant mean curvature H in the
minimal member's cell (fixed a and c), with H·a > 0 when the mean-curvature vector points into
the second-listed labyrinth (S'' resp. T):

* the exact-mesh solver: area at fixed labyrinth volume on the exact piece mesh of
  :func:`phasefit.mesh.piece_mesh` (:mod:`.mesh_problem`), Newton with exact sparse Hessians and
  pseudo-arclength steps (:mod:`.mesh_newton`), whole branches with their folds
  (:mod:`.mesh_branch`), one companion at a given H·a or φ (:mod:`.mesh_solve`) and
  Richardson-extrapolated reference points (:mod:`.mesh_reference`);
* the Fourier level-set solver: a level function whose zero set has constant H
  (:mod:`.fourier_problem`), Gauss-Newton on ∫ (H − H0)² dA (:mod:`.fourier_solve`), arclength
  branches and companions of a given topology (:mod:`.fourier_branch`), the folds, pinches and
  dA/dV_T = 2H along a branch (:mod:`.fourier_folds`), and the necks where a surface pinches,
  crossed onto the branch of the next topology (:mod:`.pinches`).

The shipped tables of the exact-mesh companions over (ω0, H·a) with their folds in H
(:mod:`.tables`, instant vectorised lookups: :func:`cmc_table`) are built by :mod:`.table_build`.

The level-set machinery (bases, quadrature, topology, curvature) is :mod:`phasefit.levelsets`.
"""

from .fourier_branch import (ARC_MIN_WIDTH, END_NO_CONVERGENCE, NECK_LIMIT, PATH_TERMS, Arc,
                             BranchPoint, classify_state, cmc_branch, companion, follow_arc,
                             no_convergence_message)
from .fourier_folds import Fold, branch_folds, crossings, identity_errors
from .fourier_problem import (DEFAULT_TERMS, SPREAD_BOUND, CMCState, curvature_jacobian,
                              starting_series, with_coefficients)
from .fourier_solve import S_C, S_H, S_PHI, solve_cmc
from .mesh_branch import BranchExtremum, DiscreteBranch, DiscreteBranchPoint, discrete_branch
from .mesh_reference import ReferencePoint, reference_points
from .mesh_solve import COMPANION_EDGE_LENGTH, DiscreteCMC, discrete_cmc
from .tables import EDGE_KIND_WORDS, CMCTable, cmc_table, cmc_table_filename, read_cmc_table, write_cmc_table
from .table_build import TABLE_PHI_TARGET, TABLE_SIGMA_REL_TARGET, build_cmc_table
from .pinches import Neck, cross_neck, narrowest_neck, neck_at, necks, open_neck

__all__ = [
    "NECK_LIMIT", "PATH_TERMS", "BranchPoint", "classify_state", "cmc_branch", "companion",
    "follow_arc", "ARC_MIN_WIDTH", "Arc", "END_NO_CONVERGENCE", "no_convergence_message",
    "Fold", "branch_folds", "crossings", "identity_errors",
    "DEFAULT_TERMS", "SPREAD_BOUND", "CMCState", "curvature_jacobian", "starting_series",
    "with_coefficients", "S_C", "S_H", "S_PHI", "solve_cmc",
    "BranchExtremum", "DiscreteBranch", "DiscreteBranchPoint", "discrete_branch",
    "ReferencePoint", "reference_points", "COMPANION_EDGE_LENGTH", "DiscreteCMC", "discrete_cmc",
    "CMCTable", "EDGE_KIND_WORDS", "cmc_table", "cmc_table_filename", "read_cmc_table", "write_cmc_table",
    "build_cmc_table", "TABLE_PHI_TARGET", "TABLE_SIGMA_REL_TARGET",
    "Neck", "cross_neck", "narrowest_neck", "neck_at", "necks", "open_neck",
]
