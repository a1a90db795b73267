"""Command-line interface: a thin layer over the library.

Each subcommand parses its options, calls one library function and prints the result.
:class:`~phasefit.errors.PhasefitError` becomes a one-line message on stderr and exit status 2.
"""

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from .._version import __version__
from ..errors import PhasefitError
from ..families import FAMILIES, FAMILY_NAMES, get_family
from ..minimal.geometry import QUANTITIES, compute_member

__all__ = ["main"]

_UNITS_NOTE = "all quantities dimensionless; lengths in units of the lattice constant a"

_LABELS = {
    "omega0": "omega0", "c_over_a": "c/a", "z_a": "Z_A", "x_b": "X_B", "y_c": "Y_C",
    "y_d": "Y_D", "y_e": "Y_E", "area_piece": "S_p (a = 1)", "sigma": "sigma = S/V^(2/3)",
    "phi": "phi (second labyrinth)",
}


def _json_float(x):
    return None if x is None or (isinstance(x, float) and math.isnan(x)) else float(x)


def _print_json(obj):
    print(json.dumps(obj, indent=2))


def _cmd_family(args):
    fam = get_family(args.family)
    member = compute_member(fam, args.omega0)
    d = {k: (float(v) if k != "family" else v) for k, v in member.as_dict().items()}
    if args.json:
        _print_json(d)
        return 0
    print(f"{fam.name} ({fam.lattice}, {fam.space_group}, No. {fam.space_group_number}); "
          f"phi = volume fraction of the {fam.labyrinths[1]} labyrinth")
    for k in ("omega0",) + QUANTITIES:
        print(f"  {_LABELS[k]:<24} {d[k]:.12g}")
    print(f"  ({_UNITS_NOTE})")
    return 0


def _cmd_table(args):
    from ..minimal.tables import load_table

    fam = get_family(args.family)
    frame = load_table(fam).to_frame()
    if args.csv:
        frame.to_csv(sys.stdout, index=False, float_format="%.17g")
    else:
        print(f"{fam.name} table ({len(frame)} members; {_UNITS_NOTE})")
        print(frame.to_string(index=False, float_format=lambda v: f"{v:.8f}"))
    return 0


def _cmd_landmarks(args):
    from ..minimal.landmarks import landmarks

    fam = get_family(args.family)
    lm = landmarks(fam)
    if args.json:
        _print_json(lm.as_dict())
        return 0
    print(f"{fam.name} landmarks ({_UNITS_NOTE})")
    for name, ext in (("c/a maximum", lm.c_over_a_max), ("sigma local minimum", lm.sigma_min),
                      ("sigma local maximum", lm.sigma_max)):
        print(f"  {name:<22} {ext.value:.10f} at omega0 = {ext.omega0:.10f}")
    print(f"  {'phi = 1/2':<22} at omega0 = {lm.phi_half_omega0:.10f}")
    return 0


def _cmd_omega0(args):
    from ..minimal.landmarks import omega0_for_c_over_a

    fam = get_family(args.family)
    sol = omega0_for_c_over_a(fam, args.c_over_a)
    if args.json:
        _print_json({k: _json_float(v) for k, v in sol.items()})
        return 0
    print(f"{fam.name} members with c/a = {args.c_over_a:g}:")
    for side in ("left", "right"):
        w = sol[side]
        text = f"{w:.12g}" if w is not None else "none inside the accurate omega0 range"
        print(f"  {side:<6} branch  omega0 = {text}")
    return 0


def _rebuild(args, data_package, filename, nodes, label, build, write):
    """Shared body of the table-rebuilding commands: refuse to overwrite, show progress,
    write each file atomically (never a half-written table)."""
    from tqdm import tqdm

    out = Path(args.out) if args.out else _package_data_dir(data_package)
    out.mkdir(parents=True, exist_ok=True)
    targets = [(key, out / filename(key)) for key in FAMILIES]
    existing = [str(p) for _, p in targets if p.exists()]
    if existing and not args.force:
        raise PhasefitError(f"{', '.join(existing)} already exist(s); pass --force to overwrite")
    for key, path in targets:
        with tqdm(total=nodes, desc=f"{FAMILIES[key].name} {label}", unit="member",
                  file=sys.stderr, disable=args.quiet) as bar:
            result = build(key, progress=lambda _w: bar.update())
        tmp = path.with_name(path.name + ".tmp")
        write(result, tmp)
        tmp.replace(path)
        yield path, result


def _cmd_tables_build(args):
    from ..minimal.tables import DEFAULT_NODES, build_table, table_filename, write_table

    for path, table in _rebuild(args, "phasefit.minimal.data", table_filename, DEFAULT_NODES, "table", build_table,
                                write_table):
        print(f"wrote {path} ({DEFAULT_NODES} members, estimated max relative error "
              f"{table.provenance['max_relative_error_estimate']:.1e})")
    return 0


def _cmd_tables_distances(args):
    from ..mesh.distances import (DISTANCE_TABLE_NODES, build_distance_table,
                            distance_table_filename, write_distance_table)

    for path, _ in _rebuild(args, "phasefit.mesh.data", distance_table_filename, DISTANCE_TABLE_NODES, "distances",
                            build_distance_table, lambda res, p: write_distance_table(*res, p)):
        print(f"wrote {path} ({DISTANCE_TABLE_NODES} members; lengths in units of a)")
    return 0


def _package_data_dir(package):
    from importlib import resources

    return Path(str(resources.files(package)))


def _cmd_tables_check(args):
    from ..minimal.tables import check_tables

    report = check_tables(samples=args.samples, seed=args.seed)
    ok = True
    for key, res in report.items():
        print(f"{FAMILIES[key].name}: {args.samples} random members, omega0 in "
              f"[{res['omega0_min']:g}, {res['omega0_max']:g}]; worst relative interpolation "
              f"error {res['worst_relative_error']:.2e} ({res['worst_column']} at omega0 = "
              f"{res['worst_omega0']:.6f}); target {res['target']:.0e}")
        ok &= res["worst_relative_error"] <= res["target"]
    print("OK" if ok else "FAILED: interpolation error above target")
    return 0 if ok else 1


def _cmd_figures(args):
    import matplotlib

    matplotlib.use("Agg")
    from ..report.figures import write_paper_figures

    for path in write_paper_figures(args.out, overwrite=args.force):
        print(f"wrote {path}")
    return 0


def _cmd_assess(args):
    from tqdm import tqdm

    from ..inference.assess import AssessOptions, assess_sample
    from ..report.summary import assessment_json, check_output_folder, format_sample, write_report
    from ..inference.samples import read_samples

    options = AssessOptions(threshold=args.threshold, walkers=args.walkers,
                            max_steps=args.max_steps, seed=args.seed)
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


def _cmd_surface(args):
    from ..mesh.export import write_mesh
    from ..mesh.meshing import MAX_TRIANGLES, cell_mesh, estimated_triangles, piece_mesh
    from ..inference.samples import LENGTH_UNITS

    fam = get_family(args.family)
    if args.unit.strip().lower() not in LENGTH_UNITS:
        raise PhasefitError(f"unknown unit {args.unit!r}; expected nm or A (angstrom)")
    if args.a is not None and not args.a > 0:
        raise PhasefitError(f"--a must be a positive length, got {args.a:g}")
    if args.a is None and args.unit != "nm":
        raise PhasefitError("--unit needs --a (without --a the lengths are in units of a)")
    if args.piece and args.cells != [1, 1, 1]:
        raise PhasefitError("--piece and --cells exclude each other")
    out = Path(args.out)
    if out.exists() and not args.force:
        raise PhasefitError(f"{out} already exists; pass --force to overwrite")
    cells = 1 if args.piece else int(np.prod(args.cells))
    estimate = estimated_triangles(fam, args.omega0, args.edge_length, cells)
    if estimate > MAX_TRIANGLES:
        raise PhasefitError(f"that mesh would have about {estimate:.2g} triangles (limit "
                            f"{MAX_TRIANGLES:.0e}); use fewer --cells or a larger --edge-length")
    mesh = piece_mesh(fam, args.omega0, args.edge_length)
    if not args.piece:
        mesh = cell_mesh(mesh, tuple(args.cells))
    unit = "a"
    if args.a is not None:
        mesh = mesh.scaled(args.a, args.unit)
        unit = args.unit
    write_mesh(mesh, out, overwrite=args.force)
    what = "basic piece" if args.piece else f"{' x '.join(map(str, args.cells))} unit cell(s)"
    print(f"wrote {out}: {fam.name} omega0 = {mesh.omega0:g}, {what}, {len(mesh.vertices)} "
          f"vertices, {len(mesh.faces)} triangles; lengths in {'units of a' if unit == 'a' else unit}"
          f" (a = {mesh.a:g}, c = {mesh.c:.6g}); face normals point into the "
          f"{fam.labyrinths[1]} labyrinth")
    return 0


def _cmd_render(args):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..mesh.render import render_member

    out = Path(args.out)
    if out.suffix.lower() != ".png":
        raise PhasefitError(f"{out}: the picture is written as PNG; use a .png file name")
    if out.exists() and not args.force:
        raise PhasefitError(f"{out} already exists; pass --force to overwrite")
    fam = get_family(args.family)
    fig = render_member(fam, args.omega0)
    fig.savefig(out, dpi=120, metadata={"Software": None})
    plt.close(fig)
    print(f"wrote {out}: {fam.name} omega0 = {args.omega0:g}, the piece in its prism and "
          f"2 x 2 x 1 unit cells seen along c; lengths in units of a")
    return 0


def _probability(text):
    value = _finite_float(text)
    if not 0 < value < 1:
        raise argparse.ArgumentTypeError(f"expected a probability in (0, 1), got {text!r}")
    return value


def _positive_int(text):
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 1, got {text!r}")
    return value


def _seed(text):
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 0, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 0, got {text!r}")
    return value


def _edge_length(text):
    value = _finite_float(text)
    if not 0 < value <= 0.5:
        raise argparse.ArgumentTypeError(f"expected an edge length in (0, 0.5] (units of a), "
                                         f"got {text!r}")
    return value


def _walkers(text):
    value = _positive_int(text)
    if value < 8 or value % 2:
        raise argparse.ArgumentTypeError(f"expected an even number of walkers >= 8, got {text!r}")
    return value


def _finite_float(text):
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"not a finite number: {text!r}")
    return value


class _UsageError(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    """argparse whose errors reach :func:`main` as exceptions (one line, exit status 2)."""

    def error(self, message):
        raise _UsageError(message)


def build_parser():
    """The argument parser of the ``phasefit`` command."""
    p = _Parser(prog="phasefit", description="Minimal-surface models of lyotropic "
                "intermediate phases: the S'-S'' (P4/mmm) and H'-T (P6/mmm) families.")
    p.add_argument("--version", action="version", version=f"phasefit {__version__}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    fam_help = "family: " + ", ".join(FAMILY_NAMES)

    s = sub.add_parser("family", help="exact geometry of one family member")
    s.add_argument("family", help=fam_help)
    s.add_argument("--omega0", type=_finite_float, required=True, help="family parameter in (0, 1)")
    s.add_argument("--json", action="store_true", help="print one JSON object")
    s.set_defaults(func=_cmd_family)

    s = sub.add_parser("table", help="print the shipped family table")
    s.add_argument("family", help=fam_help)
    s.add_argument("--csv", action="store_true", help="CSV with full precision")
    s.set_defaults(func=_cmd_table)

    s = sub.add_parser("landmarks", help="c/a maximum, sigma extrema, phi = 1/2")
    s.add_argument("family", help=fam_help)
    s.add_argument("--json", action="store_true", help="print one JSON object")
    s.set_defaults(func=_cmd_landmarks)

    s = sub.add_parser("omega0", help="the two omega0 for a given c/a")
    s.add_argument("family", help=fam_help)
    s.add_argument("--c-over-a", type=_finite_float, required=True, dest="c_over_a",
                   help="cell ratio c/a")
    s.add_argument("--json", action="store_true", help="print one JSON object")
    s.set_defaults(func=_cmd_omega0)

    s = sub.add_parser("tables", help="rebuild or check the shipped tables")
    tsub = s.add_subparsers(dest="tables_command", required=True, parser_class=_Parser)
    b = tsub.add_parser("build", help="recompute both tables from scratch")
    b.add_argument("--out", help="write into this folder instead of the package")
    b.add_argument("--force", action="store_true", help="overwrite existing table files")
    b.add_argument("--quiet", action="store_true", help="no progress bar")
    b.set_defaults(func=_cmd_tables_build)
    d = tsub.add_parser("distances", help="recompute the labyrinth distance tables (minutes)")
    d.add_argument("--out", help="write into this folder instead of the package")
    d.add_argument("--force", action="store_true", help="overwrite existing table files")
    d.add_argument("--quiet", action="store_true", help="no progress bar")
    d.set_defaults(func=_cmd_tables_distances)
    c = tsub.add_parser("check", help="compare the splines with exact members")
    c.add_argument("--samples", type=_positive_int, default=200, help="random members per family")
    c.add_argument("--seed", type=_seed, default=0, help="random seed, >= 0")
    c.set_defaults(func=_cmd_tables_check)

    s = sub.add_parser("assess", help="judge measured samples (CSV) against both families")
    s.add_argument("file", help="CSV file, one sample per row (see data/examples/template.csv)")
    s.add_argument("--json", action="store_true", help="print the results as JSON on stdout")
    s.add_argument("--out", help="report folder (default reports/<input stem>/)")
    s.add_argument("--force", action="store_true", help="overwrite an existing report folder")
    s.add_argument("--seed", type=_seed, default=0, help="random seed, >= 0 (default 0)")
    s.add_argument("--no-plots", action="store_true", help="skip the figures (batch work)")
    s.add_argument("--keep-going", action="store_true",
                   help="assess the valid rows even if some rows are bad (exit status 1)")
    s.add_argument("--unit", default="nm", help="length unit of rows without a 'unit' value: "
                   "nm (default) or A")
    s.add_argument("--threshold", type=_probability, default=0.05,
                   help="p-value below which a family is judged inconsistent (default 0.05)")
    s.add_argument("--walkers", type=_walkers, default=64, help="emcee walkers, even, >= 8 "
                   "(default 64)")
    s.add_argument("--max-steps", type=_positive_int, default=20000, dest="max_steps",
                   help="cap on the kept steps per run (default 20000)")
    s.set_defaults(func=_cmd_assess)

    s = sub.add_parser("surface", help="exact triangle mesh of a member (STL, OBJ or PLY)")
    s.add_argument("family", help=fam_help)
    s.add_argument("--omega0", type=_finite_float, required=True, help="family parameter in (0, 1)")
    s.add_argument("--a", type=_finite_float, help="cell length a (default: lengths in units of a)")
    s.add_argument("--unit", default="nm", help="unit of --a: nm (default) or A")
    s.add_argument("--cells", type=_positive_int, nargs=3, default=[1, 1, 1],
                   metavar=("NX", "NY", "NZ"), help="block of unit cells (default 1 1 1)")
    s.add_argument("--piece", action="store_true", help="only the basic piece in its prism")
    s.add_argument("--edge-length", type=_edge_length, default=None, dest="edge_length",
                   help="target triangle edge length in units of a (default 0.004)")
    s.add_argument("--out", required=True, help="output file: .stl, .obj or .ply")
    s.add_argument("--force", action="store_true", help="overwrite an existing file")
    s.set_defaults(func=_cmd_surface)

    s = sub.add_parser("render", help="picture of the piece in its prism and of a block of cells")
    s.add_argument("family", help=fam_help)
    s.add_argument("--omega0", type=_finite_float, required=True, help="family parameter in (0, 1)")
    s.add_argument("--out", required=True, help="output PNG file")
    s.add_argument("--force", action="store_true", help="overwrite an existing file")
    s.set_defaults(func=_cmd_render)

    s = sub.add_parser("figures", help="redraw figures 4-7 of Fogden (1996) as PNG")
    s.add_argument("--out", required=True, help="output folder")
    s.add_argument("--force", action="store_true", help="overwrite existing files")
    s.set_defaults(func=_cmd_figures)
    return p


def main(argv=None) -> int:
    """Run the ``phasefit`` command with ``argv`` (default: ``sys.argv[1:]``)."""
    try:
        args = build_parser().parse_args(argv)
        return args.func(args)
    except (PhasefitError, _UsageError) as exc:
        print(f"phasefit: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        # The reader (e.g. `head`) stopped early: exit quietly, as command-line tools do.
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except OSError as exc:
        where = f" {exc.filename}" if exc.filename else ""
        print(f"phasefit: error: cannot write or read{where}: {exc.strerror or exc}", file=sys.stderr)
        return 2
