"""Judging measured samples against the families.

Reading and validating the samples CSV (:mod:`.samples`), the statistical model with its exact
grid posterior (:mod:`.likelihood`), the emcee ensemble sampler (:mod:`.sampler`), and the
assessment of one sample: verdict, modes, packing (:mod:`.assess`), and of many samples,
locally or on a Dask cluster (:mod:`.batch`).
"""

from .assess import (
    LIMITS,
    VERDICTS,
    AssessOptions,
    FamilyResult,
    SampleAssessment,
    assess_family,
    assess_sample,
    check_options,
    check_sample,
)
from .batch import SampleFailure, assess_many, assess_one, sample_seed
from .likelihood import MODES, FamilyModel, GridPosterior, ModeProposal, Observation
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
    "assess_sample", "MODES", "FamilyModel", "GridPosterior", "ModeProposal", "Observation",
    "LIMITS", "check_options", "check_sample", "SampleFailure", "assess_many", "assess_one",
    "sample_seed", "COLUMNS", "LENGTH_UNITS", "RowError", "Sample", "SampleFile", "read_samples", "tanford_chain",
]
