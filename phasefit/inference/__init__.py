"""Judging measured samples against the families.

Reading and validating the samples CSV (:mod:`.samples`), the statistical model with its exact
grid posterior (:mod:`.likelihood`), the emcee ensemble sampler (:mod:`.sampler`), the calibrated p-value (:mod:`.calibration`), and the
assessment of one sample: verdict, modes, packing (:mod:`.assess`).
"""

from .assess import (
    VERDICTS,
    AssessOptions,
    FamilyResult,
    SampleAssessment,
    assess_family,
    assess_sample,
    evidence_in_words,
)
from .calibration import bootstrap_p_value
from .likelihood import (
    MODES,
    OMEGA0_PRIORS,
    FamilyModel,
    GridPosterior,
    ModeProposal,
    Observation,
    with_model_error,
)
from .samples import (
    COLUMNS,
    LENGTH_UNITS,
    RowError,
    Sample,
    SampleFile,
    read_samples,
    tanford_chain,
)

__all__ = [
    "VERDICTS", "AssessOptions", "FamilyResult", "SampleAssessment", "assess_family",
    "assess_sample", "evidence_in_words", "bootstrap_p_value", "MODES", "FamilyModel", "GridPosterior", "ModeProposal", "Observation", "OMEGA0_PRIORS", "with_model_error",
    "COLUMNS", "LENGTH_UNITS", "RowError", "Sample", "SampleFile", "read_samples", "tanford_chain",
]
