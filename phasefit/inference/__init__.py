"""Judging measured samples against the families.

Reading and validating the samples CSV (:mod:`.samples_csv`), the statistical model with its exact
grid posterior (:mod:`.likelihood`), the emcee ensemble sampler (:mod:`.mcmc`), the
calibrated p-value (:mod:`.calibration`), the CMC model of curved interfaces
(:mod:`.cmc_model`), what to measure next (:mod:`.next_measurement`), the
assessment of one sample: verdict, modes, packing (:mod:`.assess`; a cubic sample's monolayer
and film models: :mod:`.cubic_model`), and of many samples,
locally or on a Dask cluster (:mod:`.batch`).
"""

from .assess import (LIMITS, VERDICTS, AssessOptions, FamilyResult, SampleAssessment,
                     assess_family, assess_sample, check_options, check_sample,
                     evidence_in_words, number_beside_threshold, p_value_text, ratio_text,
                     value_with_error)
from .batch import SampleFailure, assess_many, assess_one, sample_seed
from .calibration import bootstrap_p_value
from .cmc_model import CMCFamilyModel, CMCGridPosterior, bayes_factor_cmc_vs_minimal
from .cubic_model import CubicResult, assess_cubic, cubic_comparison
from .likelihood import (MODES, OMEGA0_PRIORS, FamilyModel, GridPosterior, ModeProposal,
                         Observation, with_model_error)
from .samples_csv import (CELL_COLUMNS, COLUMNS, LENGTH_UNITS, RowError, Sample, SampleFile,
                      read_samples, tanford_chain, with_peak_cells)

__all__ = [
    "LIMITS", "VERDICTS", "AssessOptions", "FamilyResult", "SampleAssessment", "assess_family",
    "assess_sample", "check_options", "check_sample", "evidence_in_words", "ratio_text",
    "value_with_error", "p_value_text", "number_beside_threshold",
    "SampleFailure", "CMCFamilyModel", "CMCGridPosterior", "bayes_factor_cmc_vs_minimal",
    "assess_many", "assess_one", "sample_seed", "bootstrap_p_value", "MODES", "OMEGA0_PRIORS",
    "FamilyModel", "GridPosterior", "ModeProposal", "Observation", "with_model_error",
    "COLUMNS", "LENGTH_UNITS", "RowError", "Sample", "SampleFile", "read_samples",
    "tanford_chain", "CELL_COLUMNS", "with_peak_cells", "CubicResult", "assess_cubic",
    "cubic_comparison",
]
