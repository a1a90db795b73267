"""The ``assess`` command: judge measured samples against both families."""

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from .._version import __version__
from ..errors import PhasefitError
from .arguments import finite_float, positive_int, probability, seed_value, walkers


def _model_error(text):
    """An absolute model error: a finite number in [0, 1) (dimensionless)."""
    value = finite_float(text)
    if not 0 <= value < 1:
        raise argparse.ArgumentTypeError(f"expected a model error in [0, 1) (dimensionless, "
                                         f"absolute), got {text!r}")
    return value


def _cmd_assess(args):
    from tqdm import tqdm

    from ..inference import AssessOptions, assess_sample, read_samples
    from ..report import (
        assessment_json,
        check_output_folder,
        format_sample,
        write_report,
    )

    options = AssessOptions(threshold=args.threshold, walkers=args.walkers,
                            max_steps=args.max_steps, seed=args.seed,
                            omega0_prior=args.omega0_prior,
                            model_error_c_over_a=args.model_error_c_over_a,
                            model_error_phi=args.model_error_phi,
                            calibration_sims=args.calibration_sims)
    parsed = read_samples(args.file, default_unit=args.unit)
    samples, errors = parsed
    if parsed.ignored_columns:
        print(f"phasefit: note: ignoring column(s) {', '.join(map(repr, parsed.ignored_columns))}"
              f" of {args.file}", file=sys.stderr)
    for err in errors:
        print(f"phasefit: error: {err}", file=sys.stderr)
    if errors and not args.keep_going:
        print(f"phasefit: {len(errors)} bad row(s); nothing was assessed or written (fix them, "
              f"or pass --keep-going to assess the other rows)", file=sys.stderr)
        return 2
    if not samples:
        raise PhasefitError(f"{args.file}: no valid sample to assess")
    out = Path(args.out) if args.out else Path("reports") / Path(args.file).stem
    check_output_folder(out, args.force)          # fail before the sampling, not after

    seeds = np.random.SeedSequence(args.seed).spawn(len(samples))
    assessments = []
    for sample, seed in tqdm(list(zip(samples, seeds)), desc="assessing", unit="sample",
                             file=sys.stderr, disable=None):
        assessments.append(assess_sample(sample, options, seed=int(seed.generate_state(1)[0])))
    if args.json:
        print(json.dumps(assessment_json(assessments, options, args.file, errors), indent=2))
    else:
        print(f"phasefit {__version__} assessment of {args.file} (lengths in nm; seed "
              f"{args.seed})\n")
        for a in assessments:
            print(format_sample(a, args.threshold) + "\n")
    if not args.no_plots:
        import matplotlib

        matplotlib.use("Agg")
    written = write_report(assessments, out, options, args.file, plots=not args.no_plots,
                           force=True, skipped=errors)
    print(f"report: {out}/ ({len(written)} files: summary.md, summary.json, chains/"
          f"{', plots/' if not args.no_plots else ''})", file=sys.stderr)
    if errors:
        print(f"phasefit: {len(errors)} bad row(s) skipped (--keep-going)", file=sys.stderr)
        return 1
    return 0


def register(sub, parser_class, family_help):
    """Add this module's commands to the subparsers ``sub``."""
    s = sub.add_parser("assess", help="judge measured samples (CSV) against both families")
    s.add_argument("file", help="CSV file, one sample per row (see data/examples/template.csv)")
    s.add_argument("--json", action="store_true", help="print the results as JSON on stdout")
    s.add_argument("--out", help="report folder (default reports/<input stem>/)")
    s.add_argument("--force", action="store_true", help="overwrite an existing report folder")
    s.add_argument("--seed", type=seed_value, default=0, help="random seed, >= 0 (default 0)")
    s.add_argument("--no-plots", action="store_true", help="skip the figures (batch work)")
    s.add_argument("--keep-going", action="store_true",
                   help="assess the valid rows even if some rows are bad (exit status 1)")
    s.add_argument("--unit", default="nm", help="length unit of rows without a 'unit' value: "
                   "nm (default) or A")
    s.add_argument("--threshold", type=probability, default=0.05,
                   help="p-value below which a family is judged inconsistent (default 0.05)")
    s.add_argument("--walkers", type=walkers, default=64, help="emcee walkers, even, >= 8 "
                   "(default 64)")
    s.add_argument("--max-steps", type=positive_int, default=20000, dest="max_steps",
                   help="cap on the kept steps per run (default 20000)")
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
    s.set_defaults(func=_cmd_assess)
