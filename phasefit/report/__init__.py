"""What a person reads: terminal text, JSON and summary.md (:mod:`.summary`), the report
folder with its staging, manifest, lock and file names (:mod:`.folder`), the chain files
(CSV and the ArviZ InferenceData netCDF, :mod:`.chains`), the report's plots
(:mod:`.plots`), and the paper's figures 4-7 (:mod:`.paper_figures`). matplotlib and corner are
imported only inside the plotting functions.
"""

from .chains import (
    ARVIZ_INSTALL,
    CHAIN_VARIABLES,
    ChainVariable,
    arviz_missing,
    posterior_files_entry,
    require_arviz,
    resolve_arviz,
    write_chain_csv,
    write_inference_data,
)
from .paper_figures import write_paper_figures
from .plots import plot_corner, plot_omega0_modes, plot_plane, plot_trace
from .folder import (
    MANIFEST,
    OutputFile,
    ReportFolder,
    SampleWriter,
    SpilledList,
    check_output_folder,
    file_stems,
    write_report,
    write_sample_files,
    write_summary,
)
from .summary import UNIT, assessment_json, format_sample, overview_lines, overview_row

__all__ = [
    "write_paper_figures", "plot_corner", "plot_omega0_modes", "plot_plane", "plot_trace", "UNIT",
    "assessment_json", "check_output_folder", "format_sample", "write_report", "MANIFEST",
    "ReportFolder", "OutputFile", "SampleWriter", "SpilledList", "file_stems",
    "write_sample_files", "write_summary",
    "overview_lines", "overview_row", "ARVIZ_INSTALL", "CHAIN_VARIABLES", "ChainVariable",
    "arviz_missing", "posterior_files_entry", "require_arviz", "resolve_arviz", "write_chain_csv",
    "write_inference_data",
]
