"""The ``index`` command: peak lists or 1D profiles -> lattice, constants and verdict."""

import argparse
import json
import re
import sys

from ..errors import PhasefitError
from ..scattering import CELL_RANGE_NM, Q_REL_ERROR
from .argument_types import finite_float, jobs_value, ranged_float
from .output import printable


#: The range of --min-snr.
MIN_SNR_RANGE = (1.0, 1e4)
#: A file's sigma more than this factor from the scatter of its I gets a note.
SIGMA_MISMATCH = 3.0
#: The largest --q-rel-error: beyond 5 % of q no lattice is told from another.
Q_REL_ERROR_MAX = 0.05


def _series_axis(results):
    """x values of a series: the number in every sample name if each has one, else the order."""
    nums = []
    for r in results:
        found = re.findall(r"[-+]?\d+(?:\.\d+)?", r.indexing.sample)
        if not found:
            return None, "file order"
        nums.append(float(found[-1]))
    if len(set(nums)) != len(nums):
        return None, "file order"
    return nums, "number in the sample name"


def _write_report(folder, results, payload):
    """index.json, peaks.csv, fitted_peaks.csv (profiles) and the figures, into the staged
    report ``folder``; figure names from :func:`~phasefit.report.file_stems` (distinct for
    any two sample names, at most 80 characters)."""
    import csv

    import matplotlib
    import numpy as np

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..report import file_stems
    from ..scattering import plot_indexing, plot_profile, plot_series, spreadsheet_cell

    many = len(results) > 20          # a long series: the series figure, not one per sample
    stems = file_stems([r.indexing.sample for r in results])
    figures = {}
    for r in ([] if many else results):
        stem = stems[r.indexing.sample]
        names = [f"{stem}_indexing.png"] + ([f"{stem}_profile.png"] if r.task.is_profile else [])
        figures[r.indexing.sample] = names
    with open(folder.path("index.json"), "w", encoding="utf-8") as fh:
        json.dump({**payload, "files": figures}, fh, indent=2)
    cell = spreadsheet_cell
    with open(folder.path("peaks.csv"), "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        # q_err: the error the indexing used, the peak's own with --q-rel-error in quadrature
        w.writerow(["sample", "lattice", "q_nm^-1", "q_err_nm^-1", "h", "k", "l",
                    "q_calc_nm^-1", "residual_sigma"])
        for r in results:
            ix = r.indexing
            s = ix.best
            for i in range(len(ix.q)):
                if s is not None and s.indexed[i]:
                    h = list(s.hkl[i])
                    w.writerow([cell(ix.sample), s.lattice.name, f"{ix.q[i]:.6g}",
                                f"{ix.q_err[i]:.3g}", *h, f"{s.q_calc[i]:.6g}",
                                f"{(ix.q[i] - s.q_calc[i]) / ix.q_err[i]:.2f}"])
                else:
                    w.writerow([cell(ix.sample), "", f"{ix.q[i]:.6g}", f"{ix.q_err[i]:.3g}",
                                "", "", "", "", ""])
    fitted = [r for r in results if r.fitted is not None]
    if fitted:
        with open(folder.path("fitted_peaks.csv"), "w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            w.writerow(["sample", "q_nm^-1", "q_err_nm^-1", "fwhm_nm^-1", "fwhm_err_nm^-1",
                        "area", "area_err", "eta", "flags", "kind", "indexed_input"])

            def number(x, form):          # a broad feature is not fitted: empty, not nan
                return format(x, form) if np.isfinite(x) else ""

            for r in fitted:
                f = r.fitted
                for i in range(len(f)):
                    w.writerow([cell(r.indexing.sample), f"{f.q[i]:.6g}",
                                number(f.q_err[i], ".3g"), f"{f.fwhm[i]:.4g}",
                                number(f.fwhm_err[i], ".3g"), number(f.area[i], ".4g"),
                                number(f.area_err[i], ".3g"), number(f.eta[i], ".3f"),
                                f.flags[i], f.kind[i], int(f.bragg[i])])
    meta = {"Software": None}
    for r in ([] if many else results):
        names = figures[r.indexing.sample]
        fig = plot_indexing(r)
        fig.savefig(folder.path(names[0]), dpi=110, metadata=meta)
        plt.close(fig)
        if r.task.is_profile:
            fig = plot_profile(r)
            fig.savefig(folder.path(names[1]), dpi=110, metadata=meta)
            plt.close(fig)
    if len(results) > 1:
        x, label = _series_axis(results)
        fig = plot_series(results, x, label)
        fig.savefig(folder.path("series.png"), dpi=110, metadata=meta)
        plt.close(fig)


def input_notes(tasks):
    """One line per input file read with help: sigma estimated, masked bins skipped."""
    notes = []
    for t in tasks:
        meta = t.meta or {}
        ratio = meta.get("sigma_over_scatter")
        if meta.get("sigma_estimated") and ratio is None:
            notes.append(f"sigma not in {t.source}: estimated from the scatter of I")
        elif meta.get("sigma_estimated"):
            notes.append(f"{t.source}: sigma estimated from the scatter of I "
                         f"(--sigma-from-scatter; the file's sigma is {ratio:.2g} times it)")
        elif ratio is not None and not 1 / SIGMA_MISMATCH <= ratio <= SIGMA_MISMATCH:
            # Peak significance counts in the file's sigma: say so when it is far from the
            # noise the data show, and how to use the latter instead.
            notes.append(f"{t.source}: its sigma is {ratio:.2g} times the scatter of I between "
                         f"neighbouring points; peak significance (--min-snr) counts in the "
                         f"file's sigma; --sigma-from-scatter uses the scatter instead")
        if meta.get("masked_bins"):
            notes.append(f"{t.source}: {meta['masked_bins']} masked bins (NaN/inf I or "
                         f"sigma <= 0) skipped")
    return notes


def _wavelength(text):
    from ..scattering import parse_wavelength

    try:
        return parse_wavelength(text)
    except PhasefitError as exc:
        raise argparse.ArgumentTypeError(str(exc).removeprefix("--wavelength: ")) from None


def _cmd_index(args):
    from ..report import OutputFile, ReportFolder
    from ..scattering import (CRITERION, analyse_all, assess_row, check_q_range,
                              parse_lattices, read_tasks, sample_record, summary_text,
                              write_assess_rows)

    lattices = parse_lattices(args.lattice)
    if not args.cell_range[0] < args.cell_range[1]:
        raise PhasefitError(f"--cell-range: MIN must be below MAX, got "
                            f"{args.cell_range[0]:g} {args.cell_range[1]:g}")
    q_range = check_q_range(args.q_range)
    # Every check that can fail comes before any work: the outputs, then every input.
    folder = ReportFolder(args.out, args.force).check() if args.out is not None else None
    to_assess = None
    if args.to_assess is not None:
        to_assess = OutputFile(args.to_assess, args.force, "--to-assess").check()
        if folder is not None and folder.out.resolve() in to_assess.out.resolve().parents:
            raise PhasefitError(f"--to-assess {to_assess.out} lies inside the report folder "
                                f"{folder.out}, which is replaced as a whole; write it "
                                f"elsewhere")
    # Every input read before any output.
    tasks = read_tasks(args.inputs, args.q_unit, args.wavelength, q_range,
                       args.sigma_from_scatter)
    for note in input_notes(tasks):
        # stderr: notes never mix with --json output on stdout.
        print(printable(f"phasefit: note: {note}"), file=sys.stderr)
    # The bar goes to stderr and only on a terminal, so it never mixes with --json output.
    cell_range = tuple(args.cell_range)
    results = analyse_all(tasks, [lat.name for lat in lattices], args.min_snr, args.jobs,
                          q_rel_error=args.q_rel_error, cell_range=cell_range,
                          coexistence=args.coexistence)
    payload = {"unit": "nm", "q_unit": "1/nm", "criterion": CRITERION,
               "lattices": [lat.name for lat in lattices], "q_rel_error": args.q_rel_error,
               "cell_range_nm": list(cell_range), "coexistence": bool(args.coexistence),
               "samples": [sample_record(r) for r in results]}
    if args.json:
        print(json.dumps(payload, indent=2))
    else:
        for r in results:
            print(printable(summary_text(r)))      # names from files: no ESC reaches the terminal
        print("lengths in nm, q in 1/nm; " + CRITERION)
    if to_assess is not None:
        rows = [row for row in (assess_row(r.indexing) for r in results) if row]
        with to_assess.staging():
            write_assess_rows(to_assess.stage, rows, overwrite=True)
        if not args.json:
            open_rows = [row["sample"] for row in rows if row["a"] is None]
            undecided = (f"; {len(open_rows)} undecided ({', '.join(open_rows[:5])}"
                         f"{', ...' if len(open_rows) > 5 else ''}) without a cell: assess "
                         f"them with {' '.join(f'--peaks {p}' for p in args.inputs)}, which judges "
                         f"each family on its own cell" if open_rows else "")
            print(f"wrote {to_assess.out}: {len(rows)} tetragonal/hexagonal/cubic sample(s) for "
                  f"assess (fill in phi_apolar or phi_polar and phi_err){undecided}")
    if folder is not None:
        run_info = {"command": "index", "inputs": [str(i) for i in args.inputs],
                    "lattice": args.lattice, "min_snr": args.min_snr, "jobs": args.jobs,
                    "coexistence": bool(args.coexistence),
                    "q_rel_error": args.q_rel_error, "cell_range_nm": list(cell_range),
                    "q_unit": args.q_unit, "q_range": None if q_range is None else list(q_range),
                    "wavelength_nm": args.wavelength,
                    "sigma_from_scatter": args.sigma_from_scatter}
        with folder.staging(run_info):
            _write_report(folder, results, payload)
        if not args.json:
            print(f"wrote report {folder.out}/ (index.json, peaks.csv, fitted_peaks.csv for "
                  f"profiles, figures, manifest)")
    return 0


def register(sub, parser_class, family_help):
    """Add the ``index`` command to the subparsers ``sub``."""
    s = sub.add_parser("index", help="index scattering peaks (peak lists or 1D profiles) "
                       "against candidate lattices")
    s.add_argument("inputs", nargs="+", metavar="INPUT",
                   help="peak-list CSV (sample, q or d, q_err or d_err, unit or a unit in the "
                        "column name such as q_nm^-1), 1D profile files (q or 2theta, I, "
                        "optionally sigma; NaN/inf or sigma <= 0 bins skipped) or folders of "
                        "profiles")
    s.add_argument("--lattice", default="all",
                   help="candidates: comma-separated names or all (default): tetragonal, "
                        "hexagonal, lamellar, hex2d, rect2d, cubic-Ia3d, cubic-Pn3m, "
                        "cubic-Im3m, cubic-Pm3n, cubic-Fd3m, rhombohedral, tetragonal-I")
    s.add_argument("--json", action="store_true", help="print the results as JSON")
    s.add_argument("--out", help="write a report folder (index.json, peaks.csv, figures, "
                   "phasefit-manifest.json); staged and renamed into place when complete")
    s.add_argument("--jobs", type=jobs_value, default=1, help="worker processes, 1 to 4 x the "
                   "cores of this machine (default 1)")
    s.add_argument("--to-assess", metavar="FILE",
                   help="write assess input rows for samples indexed tetragonal or hexagonal; "
                   "an undecided sample with such a candidate gets a row without a cell "
                   "(lattice unknown when both are candidates), for assess --peaks")
    s.add_argument("--q-unit", help="q unit of profiles whose header does not name it, and "
                   "of peak lists without a unit column or a unit in the q column's name: "
                   "nm^-1 or A^-1")
    s.add_argument("--q-range", nargs=2, type=finite_float, metavar=("QMIN", "QMAX"),
                   help="use only q in [QMIN, QMAX], in 1/nm whatever the input's unit: "
                   "profiles are cut before their peaks are fitted, peak lists keep the peaks "
                   "inside (0 < QMIN < QMAX)")
    s.add_argument("--sigma-from-scatter", action="store_true",
                   help="estimate profiles' sigma(I) from the scatter of I between neighbouring "
                   "points instead of taking the file's sigma column (which still marks "
                   "masked bins); for files whose sigma is not the noise of I")
    s.add_argument("--wavelength", type=_wavelength, metavar="LAMBDA",
                   help="wavelength of profiles in 2theta (header 2theta, 2th_deg, tth), "
                   "with its unit: 0.15406nm or 1.5406A; q = 4 pi sin(theta) / lambda")
    s.add_argument("--min-snr", type=ranged_float(MIN_SNR_RANGE[0], MIN_SNR_RANGE[1],
                                                  "a signal-to-noise ratio"),
                   default=5.0, help=f"peak detection threshold in profiles: prominence / "
                   f"sigma, in [{MIN_SNR_RANGE[0]:g}, {MIN_SNR_RANGE[1]:g}] (default 5; below "
                   f"1 the noise itself is found as peaks)")
    s.add_argument("--q-rel-error", type=ranged_float(0.0, Q_REL_ERROR_MAX,
                                                      "a relative error"),
                   default=Q_REL_ERROR, metavar="E",
                   help=f"relative systematic error of measured peak positions, added in "
                   f"quadrature to each peak's own error (default {Q_REL_ERROR:g}, i.e. "
                   f"{100 * Q_REL_ERROR:g} %% of q; 0 trusts the given errors alone; at most "
                   f"{Q_REL_ERROR_MAX:g})")
    s.add_argument("--cell-range", type=ranged_float(0.1, 1e4, "a length in nm"), nargs=2,
                   metavar=("MIN", "MAX"), default=list(CELL_RANGE_NM),
                   help=f"least and largest cell length (nm) of a candidate, each in "
                   f"[0.1, 1e4] (default {CELL_RANGE_NM[0]:g} {CELL_RANGE_NM[1]:g}, the "
                   f"lengths of lyotropic mesophases)")
    s.add_argument("--coexistence", action="store_true",
                   help="also score pairs of coexisting phases (Ia3d + Pn3m, a cubic or hex2d "
                   "phase with a lamellar one, ...) on the same evidence scale; a pair is "
                   "reported when it beats the best single lattice by 6 (some ten times "
                   "slower)")
    s.add_argument("--force", action="store_true", help="replace an existing report folder "
                   "(only one phasefit wrote) and an existing --to-assess file")
    s.set_defaults(func=_cmd_index)
