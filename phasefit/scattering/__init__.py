"""From scattering data to the lattice: peak lists and profiles, candidate lattices, indexing.

Modules: :mod:`.lattices` (candidates, reflection conditions, lines), :mod:`.peaks` (finding
and fitting profile peaks), :mod:`.indexing` (search, refinement, ranking, verdict),
:mod:`.io` (reading peak lists and profiles, writing ``assess`` rows), :mod:`.profile_series`
(batches on several processes), :mod:`.ratios` (line ratios, lines that tell rivals apart),
:mod:`.results` (JSON records, text), :mod:`.plots`
(figures), :mod:`.synthetic` (known-cell test data). Lengths in nm, q in 1/nm.
"""

from .indexing import (
    CELL_RANGE_NM,
    DECISION_DELTA,
    Q_REL_ERROR,
    Indexing,
    Solution,
    effective_errors,
    index_peaks,
    refine,
)
from .io import (
    PeakList,
    Profile,
    check_q_range,
    expand_inputs,
    is_peak_list,
    parse_wavelength,
    read_peak_list,
    read_profile,
    spreadsheet_cell,
    write_assess_rows,
)
from .lattices import (
    LATTICE_NAMES,
    LATTICES,
    Lattice,
    absent,
    get_lattice,
    lines,
    parse_lattices,
)
from .peaks import FittedPeaks, estimate_sigma, fit_peaks, pseudo_voigt
from .plots import plot_indexing, plot_profile, plot_series
from .results import (CRITERION, SeriesPoint, assess_row, cubic_cells, family_cells,
                      sample_record, series_point, summary_text)
from .profile_series import (CheckedInput, Result, Task, analyse, analyse_all, analyse_stream,
                             check_inputs, read_tasks)
from .synthetic import measured_like_profile, synthetic_peaks, synthetic_profile

__all__ = ["CELL_RANGE_NM", "Q_REL_ERROR", "effective_errors", "DECISION_DELTA", "Indexing",
           "Solution", "index_peaks", "refine", "PeakList",
           "Profile", "check_q_range", "estimate_sigma", "expand_inputs", "is_peak_list",
           "parse_wavelength", "read_peak_list", "read_profile", "spreadsheet_cell",
           "write_assess_rows", "LATTICE_NAMES", "LATTICES", "Lattice", "absent", "get_lattice",
           "lines", "parse_lattices", "FittedPeaks", "fit_peaks", "pseudo_voigt",
           "plot_indexing", "plot_profile", "plot_series", "CRITERION", "assess_row",
           "family_cells", "sample_record", "summary_text", "Result", "Task", "analyse",
           "analyse_all", "read_tasks", "synthetic_peaks", "synthetic_profile",
           "measured_like_profile", "cubic_cells", "SeriesPoint", "series_point",
           "CheckedInput", "analyse_stream", "check_inputs"]
