"""The ``assess`` command: judge measured samples against both families."""

import argparse
import shutil
import sys
from pathlib import Path

from .._version import __version__
from ..errors import PhasefitError
from .argument_types import (finite_float, jobs_value, positive_int, probability,
                             scheduler_address, seed_value, steps, walkers)


def _model_error(text):
    """An absolute model error: a finite number in [0, 1) (dimensionless)."""
    value = finite_float(text)
    if not 0 <= value < 1:
        raise argparse.ArgumentTypeError(f"expected a model error in [0, 1) (dimensionless, "
                                         f"absolute), got {text!r}")
    return value


def _with_peaks(samples, errors, args):
    """Index the peaks in ``args.peaks`` (one or more sources) and give each sample its
    families' own cells.

    Returns the samples to go on with; a row without peaks, or with a family whose lattice
    does not index them, becomes a row error naming the sample. A sample's peaks come from
    one source: a sample named in two of them is an error (its peaks are not merged).
    """
    from ..inference import RowError, with_peak_cells
    from ..scattering import LATTICE_NAMES, analyse_all, cubic_cells, family_cells, read_tasks

    try:
        tasks = read_tasks(args.peaks)
    except PhasefitError as exc:
        raise PhasefitError(f"--peaks: {exc}") from None
    peaks = ", ".join(map(str, args.peaks))
    source = {t.sample: t.source for t in tasks}
    indexed = {r.indexing.sample: r.indexing
               for r in analyse_all(tasks, LATTICE_NAMES, jobs=args.jobs)}
    out, overridden, used = [], [], set()
    for sample in samples:
        if not sample.applicable:          # not applicable: nothing is judged on a cell
            out.append(sample)
            continue
        where = f"{args.file}, line {sample.line} (sample {sample.sample!r})"
        ix = indexed.get(sample.sample)
        if ix is None:
            errors.append(RowError(sample.line, sample.sample, f"{where}, --peaks {peaks}: "
                                   f"no peaks for this sample (the peaks name "
                                   f"{len(indexed)} sample(s); names must match exactly)"))
            continue
        used.add(sample.sample)
        best = ix.best.lattice.name if ix.best else None
        cells = {name: {**cell, "best_lattice": best}
                 for name, cell in {**family_cells(ix), **cubic_cells(ix)}.items()}
        try:
            judged = with_peak_cells(sample, cells, source[sample.sample])
        except PhasefitError as exc:
            errors.append(RowError(sample.line, sample.sample, f"{where}, {exc}"))
            continue
        if sample.a is not None:
            overridden.append(sample.sample)
        out.append(judged)
    if overridden:
        print(f"phasefit: note: --peaks: the a, a_err, c, c_err, ac_corr values of "
              f"{len(overridden)} row(s) ({', '.join(map(repr, overridden[:5]))}"
              f"{', ...' if len(overridden) > 5 else ''}) are not used: each family is judged "
              f"on its own cell indexed from the peaks", file=sys.stderr)
    unused = [name for name in indexed if name not in used]
    if unused:
        print(f"phasefit: note: --peaks: {len(unused)} peak sample(s) not among the rows "
              f"judged ({', '.join(map(repr, unused[:5]))}{', ...' if len(unused) > 5 else ''})",
              file=sys.stderr)
    return out


def _cmd_assess(args):
    from tqdm import tqdm

    from ..inference import (
        AssessOptions,
        RowError,
        SampleFailure,
        assess_many,
        check_options,
        check_sample,
        read_samples,
    )
    from ..report import (
        ReportFolder,
        resolve_arviz,
        SampleWriter,
        SpilledList,
        file_stems,
        format_sample,
        overview_lines,
        overview_row,
        write_summary,
    )

    options = AssessOptions(threshold=args.threshold, walkers=args.walkers,
                            max_steps=args.max_steps, seed=args.seed,
                            omega0_prior=args.omega0_prior,
                            model_error_c_over_a=args.model_error_c_over_a,
                            model_error_phi=args.model_error_phi,
                            calibration_sims=args.calibration_sims)
    check_options(options)
    # Every check that can fail comes before any sampling: the file, the folder, the rows.
    parsed = read_samples(args.file, default_unit=args.unit,
                          cell_from_peaks=args.peaks is not None)
    out = Path("reports") / Path(args.file).stem if args.out is None else args.out
    folder = ReportFolder(out, args.force).check()
    arviz, posterior_files = resolve_arviz(
        args.arviz, "--arviz" if args.arviz else "--no-arviz")
    samples, errors = parsed
    if parsed.ignored_columns:
        print(f"phasefit: note: ignoring column(s) {', '.join(map(repr, parsed.ignored_columns))}"
              f" of {args.file}", file=sys.stderr)
    if args.peaks is not None:
        samples = _with_peaks(samples, errors, args)
    for sample in samples:
        for note in sample.notes:
            print(f"phasefit: note: {args.file}, line {sample.line} (sample "
                  f"{sample.sample!r}): {note}", file=sys.stderr)
    valid = []
    for sample in samples:
        try:
            check_sample(sample)
            valid.append(sample)
        except PhasefitError as exc:
            errors.append(RowError(sample.line, sample.sample, f"{args.file}, line "
                                   f"{sample.line} (sample {sample.sample!r}), {exc}"))
    samples = valid
    errors.sort(key=lambda e: e.line)
    for err in errors:
        print(f"phasefit: error: {err}", file=sys.stderr)
    if errors and not args.keep_going:
        print(f"phasefit: {len(errors)} bad row(s); nothing was assessed or written (fix them, "
              f"or pass --keep-going to assess the other rows)", file=sys.stderr)
        return 2
    if not samples:
        raise PhasefitError(f"{args.file}: no valid sample to assess")
    stems = file_stems([s.sample for s in samples])
    if not args.no_plots:
        import matplotlib

        matplotlib.use("Agg")

    # Samples are written as they finish (chains to disk, then dropped from memory); the
    # text is printed in file order; the folder is renamed into place only at the end.
    done, failed, files, overview = {}, [], {}, []
    next_to_print = 0
    run_info = {"command": "assess", "input": str(args.file), "seed": args.seed,
                "jobs": args.jobs, "scheduler": args.scheduler,
                **({"peaks": ", ".join(map(str, args.peaks))} if args.peaks is not None
                   else {})}
    with folder.staging(run_info):
        if not args.json:
            print(f"phasefit {__version__} assessment of {args.file} (lengths in nm; seed "
                  f"{args.seed})\n", flush=True)
        # Finished samples wait on disk, in file order, for the summary.
        assessments = SpilledList(folder.stage / ".assessments.pickle")
        # Each sample's files are written by the process that assessed it (a worker with
        # --jobs), which then drops its chains; the paths come back for the manifest.
        writer = SampleWriter(str(folder.stage), stems, plots=not args.no_plots, arviz=arviz,
                              run_seed=args.seed)
        results = assess_many(samples, options, jobs=args.jobs, scheduler=args.scheduler,
                              finish=writer)
        for index, outcome in tqdm(results, total=len(samples), desc="assessing",
                                   unit="sample", file=sys.stderr, disable=None):
            sample = samples[index]
            if isinstance(outcome, SampleFailure):
                message = (f"{args.file}, line {sample.line} (sample {sample.sample!r}), "
                           f"{outcome.message}")
                if not args.keep_going:
                    raise PhasefitError(message + "; nothing was written (pass --keep-going "
                                        "to report such rows and assess the others)")
                print(f"phasefit: error: {message}", file=sys.stderr)
                failed.append(RowError(sample.line, sample.sample, message))
                done[index] = None
            else:
                done[index], files[sample.sample] = outcome
                folder.record(files[sample.sample])
            while next_to_print in done:
                finished = done.pop(next_to_print)
                if finished is not None:
                    assessments.append(finished)
                    if not args.json:
                        print(format_sample(finished, args.threshold,
                                            plots=not args.no_plots) + "\n", flush=True)
                        overview.append(overview_row(finished))
                next_to_print += 1
        if overview:
            print("\n".join(overview_lines(overview, args.threshold)) + "\n", flush=True)
        skipped = sorted(errors + failed, key=lambda e: e.line)
        files = {s.sample: files[s.sample] for s in samples if s.sample in files}  # file order
        write_summary(folder, assessments, options, args.file, skipped, files,
                      plots=not args.no_plots, stems=stems, posterior_files=posterior_files)
        if args.json:        # the summary's JSON, streamed from the file just written
            with open(folder.stage / "summary.json", encoding="utf-8") as fh:
                shutil.copyfileobj(fh, sys.stdout)
            sys.stdout.flush()
        assessments.delete()
        written = folder.files()
    parts = ["summary.md", "summary.json"] + [f"{d}/" for d in ("chains", "plots")
                                              if any(f.startswith(f"{d}/") for f in written)]
    print(f"report: {folder.out}/ ({len(written) + 1} files: {', '.join(parts)}, manifest)",
          file=sys.stderr)
    if args.arviz is None and not arviz:
        print(f"phasefit: note: no ArviZ posterior files (chains/*.nc): "
              f"{posterior_files['reason']}", file=sys.stderr)
    if skipped:
        print(f"phasefit: {len(skipped)} bad row(s) skipped (--keep-going)", file=sys.stderr)
        return 1
    return 0


def register(sub, parser_class, family_help):
    """Add this module's commands to the subparsers ``sub``."""
    s = sub.add_parser("assess", help="judge measured samples (CSV) against both families")
    s.add_argument("file", help="CSV file, one sample per row (see data/examples/template.csv)")
    s.add_argument("--peaks", metavar="PEAKS", action="append",
                   help="peak-list CSV (as for 'index'; or profile files' folder): each "
                   "sample's peaks (matched by name) are indexed, and each family is judged "
                   "on its own lattice's cell (a, c, errors, correlation) with the peak "
                   "evidence in the Bayes factor; the CSV's a, c columns may then be absent "
                   "(values given are not used). May be given more than once (e.g. a q list "
                   "and a d list): the sources are read together, each sample's peaks from "
                   "the one source that names it (a sample in two sources is an error)")
    s.add_argument("--json", action="store_true", help="print the results as JSON on stdout")
    s.add_argument("--out", help="report folder (default reports/<input stem>/)")
    s.add_argument("--force", action="store_true",
                   help="replace an existing report folder (only one phasefit wrote)")
    s.add_argument("--seed", type=seed_value, default=0, help="random seed, >= 0 (default 0)")
    s.add_argument("--no-plots", action="store_true", help="skip the figures (batch work)")
    posterior = s.add_mutually_exclusive_group()
    posterior.add_argument("--arviz", action="store_true", default=None,
                           help="write each run's ArviZ InferenceData file "
                           "chains/<sample>_<family>.nc beside its CSV (needs "
                           "'pip install \"phasefit[arviz]\"'); the default writes them "
                           "whenever that extra is installed")
    posterior.add_argument("--no-arviz", action="store_false", dest="arviz",
                           help="no ArviZ files, even with the extra installed")
    s.add_argument("--keep-going", action="store_true",
                   help="assess the valid rows even if some rows are bad (exit status 1)")
    s.add_argument("--unit", default="nm", help="length unit of rows without a 'unit' value: "
                   "nm (default) or A; a cell whose largest length lies outside 2-50 nm "
                   "(lyotropic cells) gets a note naming a likely nm/A mix-up")
    s.add_argument("--threshold", type=probability, default=0.05,
                   help="p-value below which a family is judged inconsistent (default 0.05)")
    s.add_argument("--walkers", type=walkers, default=64, help="emcee walkers, even, >= 8 "
                   "(default 64)")
    s.add_argument("--max-steps", type=steps, default=20000, dest="max_steps",
                   help="cap on the kept steps per run (default 20000)")
    s.add_argument("--jobs", type=jobs_value, default=1, help="samples assessed at once on "
                   "this many local processes (default 1); results do not depend on it")
    s.add_argument("--scheduler", metavar="ADDRESS", type=scheduler_address,
                   help="run the samples on an existing Dask distributed cluster: "
                   "tcp://HOST:PORT, PORT 1-65535 (e.g. tcp://host:8786; needs phasefit[dask]; "
                   "10 s to connect)")
    s.add_argument("--omega0-prior", choices=("uniform", "logit"), default="uniform",
                   dest="omega0_prior",
                   help="prior of omega0 on [1e-4, 0.9999]: uniform (default) or uniform in "
                   "logit(omega0); every report also shows the other prior's mode "
                   "probabilities and Bayes factor")
    s.add_argument("--model-error-c-over-a", type=_model_error, default=0.0, metavar="E",
                   dest="model_error_c_over_a",
                   help="absolute model error of c/a, added in quadrature (a real interface "
                   "has finite thickness and non-zero mean curvature; default 0)")
    s.add_argument("--model-error-phi", type=_model_error, default=0.0, metavar="E",
                   dest="model_error_phi",
                   help="absolute model error of phi_apolar, added in quadrature (default 0)")
    s.add_argument("--calibration-sims", type=positive_int, default=1000, metavar="N",
                   dest="calibration_sims",
                   help="bootstrap simulations per sample and family for the calibrated "
                   "p-value (default 1000: Monte Carlo error 0.007 at p = 0.05)")
    s.set_defaults(func=_cmd_assess, arviz=None)
