"""Geometry commands: ``family`` (ω0 families and the cubic P, D, G), ``table``, ``landmarks``,
``omega0``, ``tables`` and ``figures``."""

import sys
from pathlib import Path

from ..errors import PhasefitError
from ..families import CUBIC_SURFACES, FAMILIES, SURFACE_NAMES, get_family, get_surface
from ..minimal import QUANTITIES, compute_member
from .argument_types import OMEGA0_HELP, finite_float, positive_int, ranged_int, seed_value
from .output import UNITS_NOTE, json_float, print_json

_LABELS = {
    "omega0": "omega0", "c_over_a": "c/a", "z_a": "Z_A", "x_b": "X_B", "y_c": "Y_C",
    "y_d": "Y_D", "y_e": "Y_E", "area_piece": "S_p (a = 1)", "sigma": "sigma = S/V^(2/3)",
    "phi": "phi (second labyrinth)",
}

_CUBIC_LABELS = {
    "area_over_a2": "A0 = S/a^2", "euler_characteristic": "chi (Euler characteristic)",
    "genus": "genus = 1 - chi/2", "sigma": "sigma = S/V^(2/3)", "phi": "phi (each labyrinth)",
}


def _cmd_family(args):
    surface = get_surface(args.family)
    if surface.key in CUBIC_SURFACES:
        return _cubic_family(surface, args)
    if args.omega0 is None:
        raise PhasefitError(f"{surface.name} needs --omega0, in [{surface.omega0_min}, "
                            f"{surface.omega0_max}]")
    fam = surface
    member = compute_member(fam, args.omega0)
    d = {k: (float(v) if k != "family" else v) for k, v in member.as_dict().items()}
    if args.json:
        print_json(d)
        return 0
    print(f"{fam.name} ({fam.lattice}, {fam.space_group}, No. {fam.space_group_number}); "
          f"phi = volume fraction of the {fam.labyrinths[1]} labyrinth")
    for k in ("omega0",) + QUANTITIES:
        print(f"  {_LABELS[k]:<24} {d[k]:.12g}")
    print(f"  ({UNITS_NOTE})")
    return 0


def _cubic_family(surface, args):
    from ..minimal import CUBIC_QUANTITIES, cubic_geometry

    if args.omega0 is not None:
        raise PhasefitError(f"the cubic {surface.name} surface ({surface.space_group}) has no "
                            f"omega0; leave out --omega0")
    geometry = cubic_geometry(surface)
    d = geometry.as_dict()
    # c/a of the genus-4 output, here exactly 1: the keys that apply are kept side by side.
    d = {"family": d.pop("family"), "name": d.pop("name"), "c_over_a": 1.0, **d}
    if args.json:
        print_json(d)
        return 0
    print(f"{surface.long_name} ({surface.name}; cubic, {surface.space_group}, No. "
          f"{surface.space_group_number}); Bonnet association angle "
          f"{geometry.bonnet_angle_deg:.10g} deg (D 0, P 90)")
    for k in CUBIC_QUANTITIES:
        value = d[k]
        print(f"  {_CUBIC_LABELS[k]:<28} {value:.12g}" if isinstance(value, float)
              else f"  {_CUBIC_LABELS[k]:<28} {value}")
    print("  (per conventional cubic cell of edge a: S its surface area, V = a^3 its volume;\n"
          "   all quantities dimensionless)")
    return 0


def _cmd_table(args):
    from ..minimal import load_table

    fam = get_family(args.family)
    frame = load_table(fam).to_frame()
    if args.csv:
        frame.to_csv(sys.stdout, index=False, float_format="%.17g")
    else:
        print(f"{fam.name} table ({len(frame)} members; {UNITS_NOTE})")
        print(frame.to_string(index=False, float_format=lambda v: f"{v:.8f}"))
    return 0


def _cmd_landmarks(args):
    from ..minimal import landmarks

    fam = get_family(args.family)
    lm = landmarks(fam)
    if args.json:
        print_json(lm.as_dict())
        return 0
    print(f"{fam.name} landmarks ({UNITS_NOTE})")
    for name, ext in (("c/a maximum", lm.c_over_a_max), ("sigma local minimum", lm.sigma_min),
                      ("sigma local maximum", lm.sigma_max)):
        print(f"  {name:<22} {ext.value:.10f} at omega0 = {ext.omega0:.10f}")
    print(f"  {'phi = 1/2':<22} at omega0 = {lm.phi_half_omega0:.10f}")
    return 0


def _cmd_omega0(args):
    from ..minimal import omega0_for_c_over_a

    fam = get_family(args.family)
    sol = omega0_for_c_over_a(fam, args.c_over_a)
    if args.json:
        print_json({k: json_float(v) for k, v in sol.items()})
        return 0
    print(f"{fam.name} members with c/a = {args.c_over_a:g}:")
    for side in ("left", "right"):
        w = sol[side]
        text = f"{w:.12g}" if w is not None else "none inside the accurate omega0 range"
        print(f"  {side:<6} branch  omega0 = {text}")
    return 0


def _checked_places(args, data_package, filename):
    """Where rebuilt tables go, checked before any work: the :class:`ReportFolder` of
    ``--out`` (None with ``--into-package``) and the folder the files land in."""
    from ..atomic import check_file_place
    from ..report import ReportFolder

    if args.out is not None:
        folder = ReportFolder(args.out, args.force, what="tables folder").check()
        return folder, folder.out
    out = _package_data_dir(data_package)
    for key in FAMILIES:
        check_file_place(out / filename(key), args.force, "table file")
    return None, out


def _rebuild(args, data_package, filename, nodes, label, build, write):
    """Shared body of the table-rebuilding commands: check the outputs before any work, show
    progress, build both families, then write; the written paths with their results.

    ``--out FOLDER`` is a folder of phasefit's own, written as a report folder is (staged,
    manifest, lock, renamed into place when both tables are written). ``--into-package``
    replaces each installed file whole or not at all (the package folder also holds code, so
    it is never replaced as a whole)."""
    from tqdm import tqdm

    if args.out is None and not args.into_package:
        # Rewriting the installed package's data changes every later result: never by
        # default, only when asked for by name.
        raise PhasefitError(f"pass --out FOLDER to write new tables there, or --into-package "
                            f"to replace the installed ones in {_package_data_dir(data_package)}")
    if args.out is not None and args.into_package:
        raise PhasefitError("--out and --into-package exclude each other")
    if args.out == "":
        raise PhasefitError("--out: expected a folder name, got an empty string")
    folder, out = _checked_places(args, data_package, filename)

    def built():
        for key in FAMILIES:
            with tqdm(total=nodes, desc=f"{FAMILIES[key].name} {label}", unit="member",
                      file=sys.stderr, disable=args.quiet) as bar:
                yield key, build(key, progress=lambda _w: bar.update())

    written = []
    if folder is not None:
        with folder.staging({"command": f"tables {args.tables_command}"}):
            for key, result in built():
                write(result, folder.path(filename(key)))
                written.append((out / filename(key), result))
        return written
    results = list(built())            # both built before either installed file changes
    for key, result in results:
        write(result, out / filename(key))             # atomic: whole or not at all
        written.append((out / filename(key), result))
    return written


def _cmd_tables_build(args):
    if args.cmc:
        return _cmd_tables_build_cmc(args)
    from ..minimal import DEFAULT_NODES, build_table, table_filename, write_table

    for path, table in _rebuild(args, "phasefit.minimal.data", table_filename, DEFAULT_NODES,
                                "table", build_table, write_table):
        print(f"wrote {path} ({DEFAULT_NODES} members, estimated max relative error "
              f"{table.provenance['max_relative_error_estimate']:.1e})")
    return 0


def _cmd_tables_distances(args):
    from ..mesh import (
        DISTANCE_TABLE_NODES,
        build_distance_table,
        distance_table_filename,
        write_distance_table,
    )

    for path, _ in _rebuild(args, "phasefit.mesh.data", distance_table_filename,
                            DISTANCE_TABLE_NODES, "distances", build_distance_table,
                            lambda res, p: write_distance_table(*res, p)):
        print(f"wrote {path} ({DISTANCE_TABLE_NODES} members; lengths in units of a)")
    return 0


def _cmd_tables_build_cmc(args):
    """``tables build --cmc``: the CMC tables of both families from the exact-mesh solver,
    resumable through the cache folder; both files are written at the end."""
    import time

    from tqdm import tqdm

    from ..cmc import build_cmc_table, write_cmc_table
    from ..cmc import cmc_table_filename

    if args.out is None and not args.into_package:
        raise PhasefitError(f"pass --out FOLDER to write new CMC tables there, or "
                            f"--into-package to replace the installed ones in "
                            f"{_package_data_dir('phasefit.cmc.data')}")
    if args.out is not None and args.into_package:
        raise PhasefitError("--out and --into-package exclude each other")
    if args.out == "" or args.cache == "":
        raise PhasefitError("--out/--cache: expected a folder name, got an empty string")
    # The places are checked before the minutes of solving, as for the other tables.
    folder, out = _checked_places(args, "phasefit.cmc.data", cmc_table_filename)
    targets = [(key, out / cmc_table_filename(key)) for key in FAMILIES]
    cache = Path(args.cache)
    cpu0, wall0 = time.process_time(), time.perf_counter()
    tables = []
    for key, path in targets:
        with tqdm(total=1, desc=f"{FAMILIES[key].name} CMC table", unit="solve",
                  file=sys.stderr, disable=args.quiet) as bar:
            def progress(done, total, cached, bar=bar):
                bar.total = total
                bar.update(done - bar.n)
                if cached:
                    bar.set_postfix_str("from the cache", refresh=False)
            table, _ = build_cmc_table(key, cache / key, refine_rounds=args.refine_rounds,
                                       progress=progress)
        tables.append((path, table))
    if folder is not None:
        with folder.staging({"command": "tables build --cmc"}):
            for path, table in tables:
                write_cmc_table(table, folder.path(path.name))
    else:
        for path, table in tables:          # both built before either installed file changes
            write_cmc_table(table, path, overwrite=True)
    def accuracy(x):          # None: no held-out omega0 could be solved
        return "not measured" if x is None else f"{x:.1e}"

    for path, table in tables:
        p = table.provenance
        print(f"wrote {path} ({len(table.omega0)} omega0 x {len(table.xi)} xi x 2 sides, omega0 "
              f"in [{p['omega0_min']:g}, {p['omega0_max']:g}]; held-out accuracy: phi "
              f"{accuracy(p['phi_accuracy'])} (target {p['phi_target']:.0e}), sigma "
              f"{accuracy(p['sigma_rel_accuracy'])} relative (target "
              f"{p['sigma_rel_target']:.0e}); build CPU {p['build_cpu_seconds'] / 60:.1f} min "
              f"in all)")
    print(f"this run: {(time.process_time() - cpu0) / 60:.1f} min CPU, "
          f"{(time.perf_counter() - wall0) / 60:.1f} min wall (solves found in {cache} were "
          f"not repeated)")
    return 0


def _cmd_tables_check_cmc(args):
    """``tables check --cmc``: the shipped CMC tables against fresh exact-mesh solves."""
    from ..cmc import cmc_table, discrete_cmc
    from ..cmc import TABLE_PHI_TARGET, TABLE_SIGMA_REL_TARGET

    import numpy as np

    rng = np.random.default_rng(args.seed)
    samples = 2 if args.samples is None else args.samples
    ok = True
    for key in FAMILIES:
        table = cmc_table(key)
        worst_phi = worst_sigma = 0.0
        for _ in range(samples):
            w = float(rng.uniform(table.omega0_min, table.omega0_max))
            lo, hi = table.fold_h_times_a(w)
            xi = float(rng.uniform(0.05, 0.8))       # up to H·a = 0.96 of the edge
            edge = lo if rng.random() < 0.5 else hi
            h = edge * (2 * xi - xi * xi)
            r = discrete_cmc(key, w, h_times_a=h, edge_length=0.007)
            dphi = abs(table.phi(w, h) - r.phi_extrapolated)
            dsig = abs(table.sigma(w, h) / r.sigma_extrapolated - 1)
            worst_phi, worst_sigma = max(worst_phi, dphi), max(worst_sigma, dsig)
            print(f"{FAMILIES[key].name}: omega0 {w:.6f} H·a {h:+.5f}: table - solve: phi "
                  f"{dphi:.1e}, sigma {dsig:.1e} relative")
        good = worst_phi <= TABLE_PHI_TARGET and worst_sigma <= TABLE_SIGMA_REL_TARGET
        ok &= good
        print(f"{FAMILIES[key].name}: worst phi {worst_phi:.1e} (target "
              f"{TABLE_PHI_TARGET:.0e}), sigma {worst_sigma:.1e} relative (target "
              f"{TABLE_SIGMA_REL_TARGET:.0e})")
    print("OK" if ok else "FAILED: table error above target")
    return 0 if ok else 1


def _package_data_dir(package):
    from importlib import resources

    return Path(str(resources.files(package)))


def _cmd_tables_check(args):
    if args.cmc:
        return _cmd_tables_check_cmc(args)
    from ..minimal import check_tables

    report = check_tables(samples=200 if args.samples is None else args.samples,
                          seed=args.seed)
    ok = True
    for key, res in report.items():
        print(f"{FAMILIES[key].name}: {args.samples or 200} random members, omega0 in "
              f"[{res['omega0_min']:g}, {res['omega0_max']:g}]; worst relative interpolation "
              f"error {res['worst_relative_error']:.2e} ({res['worst_column']} at omega0 = "
              f"{res['worst_omega0']:.6f}); target {res['target']:.0e}")
        ok &= res["worst_relative_error"] <= res["target"]
    print("OK" if ok else "FAILED: interpolation error above target")
    return 0 if ok else 1


def _cmd_figures(args):
    import matplotlib

    matplotlib.use("Agg")
    from ..report import write_paper_figures

    for path in write_paper_figures(args.out, overwrite=args.force):
        print(f"wrote {path}")
    return 0


def register(sub, parser_class, family_help):
    """Add this module's commands to the subparsers ``sub``."""
    s = sub.add_parser("family", help="exact geometry of one family member, or of the cubic "
                       "P, D or G surface")
    s.add_argument("family", help="family or cubic surface: " + ", ".join(SURFACE_NAMES))
    s.add_argument("--omega0", type=finite_float, help=OMEGA0_HELP + "; required for ss and ht, "
                   "refused for p, d, g")
    s.add_argument("--json", action="store_true", help="print one JSON object")
    s.set_defaults(func=_cmd_family)

    s = sub.add_parser("table", help="print the shipped family table")
    s.add_argument("family", help=family_help)
    s.add_argument("--csv", action="store_true", help="CSV with full precision")
    s.set_defaults(func=_cmd_table)

    s = sub.add_parser("landmarks", help="c/a maximum, sigma extrema, phi = 1/2")
    s.add_argument("family", help=family_help)
    s.add_argument("--json", action="store_true", help="print one JSON object")
    s.set_defaults(func=_cmd_landmarks)

    s = sub.add_parser("omega0", help="the two omega0 for a given c/a")
    s.add_argument("family", help=family_help)
    s.add_argument("--c-over-a", type=finite_float, required=True, dest="c_over_a",
                   help="cell ratio c/a")
    s.add_argument("--json", action="store_true", help="print one JSON object")
    s.set_defaults(func=_cmd_omega0)

    s = sub.add_parser("tables", help="rebuild or check the shipped tables")
    tsub = s.add_subparsers(dest="tables_command", required=True, parser_class=parser_class)
    b = tsub.add_parser("build", help="recompute both tables from scratch")
    b.add_argument("--out", help="write the new tables into this folder")
    b.add_argument("--into-package", action="store_true", dest="into_package",
                   help="replace the tables installed with phasefit (instead of --out)")
    b.add_argument("--force", action="store_true", help="replace an existing --out folder "
                   "(only one phasefit wrote) or the installed tables")
    b.add_argument("--quiet", action="store_true", help="no progress bar")
    b.add_argument("--cmc", action="store_true",
                   help="build the CMC tables (phasefit/cmc/data/*_cmc.csv) with the "
                   "exact-mesh solver instead (about 15 min of CPU; resumable via --cache)")
    b.add_argument("--cache", default="phasefit-cmc-cache",
                   help="with --cmc: folder of the finished solves; a build that stopped "
                   "continues from it (default ./phasefit-cmc-cache)")
    b.add_argument("--refine-rounds", type=ranged_int(0, 4, "a number of rounds"), default=2,
                   dest="refine_rounds",
                   help="with --cmc: how often a gap of the omega0 grid whose held-out "
                   "midpoint misses the accuracy targets is halved (0 to 4, default 2)")
    b.set_defaults(func=_cmd_tables_build)
    d = tsub.add_parser("distances", help="recompute the labyrinth distance tables (minutes)")
    d.add_argument("--out", help="write the new tables into this folder")
    d.add_argument("--into-package", action="store_true", dest="into_package",
                   help="replace the tables installed with phasefit (instead of --out)")
    d.add_argument("--force", action="store_true", help="replace an existing --out folder "
                   "(only one phasefit wrote) or the installed tables")
    d.add_argument("--quiet", action="store_true", help="no progress bar")
    d.set_defaults(func=_cmd_tables_distances)
    c = tsub.add_parser("check", help="compare the splines with exact members")
    c.add_argument("--samples", type=positive_int, default=None,
                   help="random members per family (default 200; with --cmc 2 companions, "
                   "about 10 s each)")
    c.add_argument("--cmc", action="store_true",
                   help="check the CMC tables against fresh exact-mesh solves instead")
    c.add_argument("--seed", type=seed_value, default=0, help="random seed, >= 0")
    c.set_defaults(func=_cmd_tables_check)

    s = sub.add_parser("figures", help="redraw figures 4-7 of Fogden (1996) as PNG")
    s.add_argument("--out", required=True, help="output folder (the four PNG files and "
                   "phasefit-manifest.json; staged and renamed into place when complete)")
    s.add_argument("--force", action="store_true", help="replace an existing --out folder "
                   "(only one phasefit wrote)")
    s.set_defaults(func=_cmd_figures)
