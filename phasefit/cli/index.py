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


def _series_axis(names):
    """x values of a series: the number in every sample name if each has one, else the order."""
    nums = []
    for name in names:
        found = re.findall(r"[-+]?\d+(?:\.\d+)?", name)
        if not found:
            return None, "file order"
        nums.append(float(found[-1]))
    if len(set(nums)) != len(nums):
        return None, "file order"
    return nums, "number in the sample name"


#: A series longer than this gets the series figure only, not figures per sample.
MANY_SAMPLES = 20
#: Text that stands for the samples' records in the JSON document until they are copied in.
_SAMPLES_MARK = "\x00samples\x00"


def _record_text(record):
    """One sample's record as ``json.dumps(payload, indent=2)`` writes it inside the
    ``samples`` list (4 spaces deeper than on its own)."""
    return "\n".join("    " + line for line in json.dumps(record, indent=2).splitlines())


def _write_json(fh, head, spool, count, tail=None):
    """Write ``json.dumps({**head, "samples": records, **tail}, indent=2)`` to ``fh``, the
    ``count`` records copied from ``spool`` (:func:`_record_text` joined by ``,\n``), so
    that no list of all records is held."""
    import shutil

    text = json.dumps({**head, "samples": _SAMPLES_MARK, **(tail or {})}, indent=2)
    before, after = text.split(json.dumps(_SAMPLES_MARK), 1)
    fh.write(before)
    if count:
        fh.write("[\n")
        spool.seek(0)
        shutil.copyfileobj(spool, fh)
        fh.write("\n  ]")
    else:
        fh.write("[]")
    fh.write(after)


class _Report:
    """The report folder written one sample at a time: peaks.csv and fitted_peaks.csv rows
    and each sample's figures as its result comes, index.json and series.png at the end.

    Figure names come from :func:`~phasefit.report.file_stems` (distinct for any two sample
    names, at most 80 characters). Only the series figure's few numbers per sample are
    kept (:class:`~phasefit.scattering.SeriesPoint`).
    """

    def __init__(self, folder, checked):
        import csv

        import matplotlib

        matplotlib.use("Agg")
        from ..report import file_stems

        self.folder = folder
        self.count = len(checked)
        self.many = self.count > MANY_SAMPLES   # a long series: the series figure only
        stems = file_stems([c.sample for c in checked])
        self.figures = {}
        for c in ([] if self.many else checked):
            stem = stems[c.sample]
            self.figures[c.sample] = ([f"{stem}_indexing.png"]
                                      + ([f"{stem}_profile.png"] if c.is_profile else []))
        self.points = []
        self._peaks_file = open(folder.path("peaks.csv"), "w", newline="", encoding="utf-8")
        self._peaks = csv.writer(self._peaks_file)
        # q_err: the error the indexing used, the peak's own with --q-rel-error in quadrature
        self._peaks.writerow(["sample", "lattice", "q_nm^-1", "q_err_nm^-1", "h", "k", "l",
                              "q_calc_nm^-1", "residual_sigma"])
        self._fitted_file = self._fitted = None

    def add(self, r):
        """Write the rows and figures of one result (nothing of it is kept but its
        :class:`~phasefit.scattering.SeriesPoint`)."""
        import csv

        import matplotlib.pyplot as plt
        import numpy as np

        from ..scattering import plot_indexing, plot_profile, series_point, spreadsheet_cell

        cell = spreadsheet_cell
        ix = r.indexing
        s = ix.best
        for i in range(len(ix.q)):
            if s is not None and s.indexed[i]:
                h = list(s.hkl[i])
                self._peaks.writerow([cell(ix.sample), s.lattice.name, f"{ix.q[i]:.6g}",
                                      f"{ix.q_err[i]:.3g}", *h, f"{s.q_calc[i]:.6g}",
                                      f"{(ix.q[i] - s.q_calc[i]) / ix.q_err[i]:.2f}"])
            else:
                self._peaks.writerow([cell(ix.sample), "", f"{ix.q[i]:.6g}",
                                      f"{ix.q_err[i]:.3g}", "", "", "", "", ""])
        f = r.fitted
        if f is not None:
            if self._fitted is None:
                self._fitted_file = open(self.folder.path("fitted_peaks.csv"), "w",
                                         newline="", encoding="utf-8")
                self._fitted = csv.writer(self._fitted_file)
                self._fitted.writerow(["sample", "q_nm^-1", "q_err_nm^-1", "fwhm_nm^-1",
                                       "fwhm_err_nm^-1", "area", "area_err", "eta", "flags",
                                       "kind", "indexed_input"])

            def number(x, form):          # a broad feature is not fitted: empty, not nan
                return format(x, form) if np.isfinite(x) else ""

            for i in range(len(f)):
                self._fitted.writerow([cell(ix.sample), f"{f.q[i]:.6g}",
                                       number(f.q_err[i], ".3g"), f"{f.fwhm[i]:.4g}",
                                       number(f.fwhm_err[i], ".3g"), number(f.area[i], ".4g"),
                                       number(f.area_err[i], ".3g"), number(f.eta[i], ".3f"),
                                       f.flags[i], f.kind[i], int(f.bragg[i])])
        meta = {"Software": None}
        if not self.many:
            names = self.figures[ix.sample]
            fig = plot_indexing(r)
            fig.savefig(self.folder.path(names[0]), dpi=110, metadata=meta)
            plt.close(fig)
            if r.task.is_profile:
                fig = plot_profile(r)
                fig.savefig(self.folder.path(names[1]), dpi=110, metadata=meta)
                plt.close(fig)
        if self.count > 1:
            self.points.append(series_point(r))

    def finish(self, head, spool):
        """index.json (``head``, the spooled records and the figure names), the CSV files
        closed, and series.png for more than one sample."""
        import matplotlib.pyplot as plt

        from ..scattering import plot_series

        with open(self.folder.path("index.json"), "w", encoding="utf-8") as fh:
            _write_json(fh, head, spool, self.count, {"files": self.figures})
        self.close()
        if self.count > 1:
            x, label = _series_axis([p.sample for p in self.points])
            fig = plot_series(self.points, x, label)
            fig.savefig(self.folder.path("series.png"), dpi=110, metadata={"Software": None})
            plt.close(fig)

    def close(self):
        for fh in (self._peaks_file, self._fitted_file):
            if fh is not None and not fh.closed:
                fh.close()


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
    import contextlib
    import shutil
    import tempfile

    from ..report import OutputFile, ReportFolder
    from ..scattering import (CRITERION, analyse_stream, assess_row, check_inputs,
                              check_q_range, parse_lattices, sample_record, summary_text,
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
    # Every input checked before any output (first pass); a profile's arrays are not kept:
    # the second pass reads each again in its turn, so memory is flat in the series' length.
    checked = check_inputs(args.inputs, args.q_unit, args.wavelength, q_range,
                           args.sigma_from_scatter)
    for note in input_notes(checked):
        # stderr: notes never mix with --json output on stdout.
        print(printable(f"phasefit: note: {note}"), file=sys.stderr)
    cell_range = tuple(args.cell_range)
    head = {"unit": "nm", "q_unit": "1/nm", "criterion": CRITERION,
            "lattices": [lat.name for lat in lattices], "q_rel_error": args.q_rel_error,
            "cell_range_nm": list(cell_range), "coexistence": bool(args.coexistence)}
    run_info = {"command": "index", "inputs": [str(i) for i in args.inputs],
                "lattice": args.lattice, "min_snr": args.min_snr, "jobs": args.jobs,
                "coexistence": bool(args.coexistence),
                "q_rel_error": args.q_rel_error, "cell_range_nm": list(cell_range),
                "q_unit": args.q_unit, "q_range": None if q_range is None else list(q_range),
                "wavelength_nm": args.wavelength,
                "sigma_from_scatter": args.sigma_from_scatter}
    count = len(checked)
    rows = []
    with contextlib.ExitStack() as stack:
        # Each sample's JSON record (and terminal text) waits in a temporary file, not in
        # memory, until every sample is done: nothing reaches stdout if a later one fails.
        records = stack.enter_context(tempfile.TemporaryFile("w+", encoding="utf-8"))
        texts = (None if args.json else
                 stack.enter_context(tempfile.TemporaryFile("w+", encoding="utf-8")))
        report = None
        if folder is not None:
            stack.enter_context(folder.staging(run_info))
            report = _Report(folder, checked)
            stack.callback(report.close)
        # The bar goes to stderr and only on a terminal, so it never mixes with --json output.
        results = analyse_stream(checked, [lat.name for lat in lattices], args.min_snr,
                                 args.jobs, q_rel_error=args.q_rel_error,
                                 cell_range=cell_range, coexistence=args.coexistence,
                                 q_unit=args.q_unit, wavelength=args.wavelength,
                                 q_range=q_range, sigma_from_scatter=args.sigma_from_scatter)
        # No enumerate(): its cached (k, r) tuple would keep r alive while the next is made.
        first = True
        for r in results:
            records.write(("" if first else ",\n") + _record_text(sample_record(r)))
            first = False
            if texts is not None:
                # names from files: no ESC reaches the terminal
                texts.write(printable(summary_text(r)) + "\n")
            if to_assess is not None:
                row = assess_row(r.indexing)
                if row:
                    rows.append(row)
            if report is not None:
                report.add(r)
            del r                 # its arrays go before the next sample is read
        if args.json:
            _write_json(sys.stdout, head, records, count)
            sys.stdout.write("\n")
        else:
            texts.seek(0)
            shutil.copyfileobj(texts, sys.stdout)
            print("lengths in nm, q in 1/nm; " + CRITERION)
        if to_assess is not None:
            with to_assess.staging():
                write_assess_rows(to_assess.stage, rows, overwrite=True)
            if not args.json:
                open_rows = [row["sample"] for row in rows if row["a"] is None]
                undecided = (f"; {len(open_rows)} undecided ({', '.join(open_rows[:5])}"
                             f"{', ...' if len(open_rows) > 5 else ''}) without a cell: "
                             f"assess them with {' '.join(f'--peaks {p}' for p in args.inputs)}"
                             f", which judges each family on its own cell"
                             if open_rows else "")
                print(f"wrote {to_assess.out}: {len(rows)} tetragonal/hexagonal/cubic "
                      f"sample(s) for assess (fill in phi_apolar or phi_polar and phi_err)"
                      f"{undecided}")
        if report is not None:
            report.finish(head, records)
    if folder is not None and not args.json:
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
