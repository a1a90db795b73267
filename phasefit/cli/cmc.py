"""``phasefit cmc``: constant-mean-curvature companions of a member at its fixed c/a.

One companion at a given H·a comes from the exact-mesh solver by default (seconds, with its
Richardson error estimate); the Fourier level-set solver does what only it can: branches
(``--scan``), companions of another topology across a pinch (``--label``) and the cell at
constant φ (``--cell constant-phi``).
"""

import json

from ..errors import PhasefitError
from .argument_types import OMEGA0_HELP, finite_float, positive_int, ranged_float, ranged_int
from .output import json_float, print_json

#: |H·a| beyond which no companion exists (the surface would have to be a sphere of radius
#: well under the cell); the range of --h-times-a and --scan.
H_MAX = 10.0
#: Most arclength steps of --steps (each a Newton solve of seconds).
MAX_STEPS = 10000


def _as_dict(fam, omega0, point, terms):
    s = point.state
    return {"family": fam.key, "omega0": omega0, "c_over_a": s.c_over_a,
            "h_times_a": s.h_times_a, "terms": terms, "h_spread": json_float(s.h_spread),
            "phi": s.phi, "sigma": s.sigma, "chi_per_cell": point.chi_per_cell,
            "label": point.label, "converged": s.converged, "solver": "fourier"}


def _solver(args):
    """The solver a request needs: the exact mesh for one companion at fixed c/a, unless an
    option only the Fourier solver has is given. Options of the other solver are refused."""
    fourier_only = [name for name, given in (("--scan", args.scan is not None),
                                             ("--label", args.label is not None),
                                             ("--cell constant-phi", args.cell != "fixed"),
                                             ("--terms", args.terms is not None),
                                             ("--ds", args.ds is not None),
                                             ("--steps", args.steps is not None))
                    if given]
    solver = args.solver or ("fourier" if fourier_only else "mesh")
    if solver == "mesh" and fourier_only:
        raise PhasefitError(f"{', '.join(fourier_only)} needs --solver fourier (the exact-mesh "
                            "solver gives one companion at fixed c/a on the minimal member's "
                            "branch)")
    if solver == "fourier" and args.edge_length is not None:
        raise PhasefitError("--edge-length is an option of the exact-mesh solver (--solver "
                            "mesh), not of the Fourier one (its resolution is --terms)")
    return solver


def _mesh_companion(args, fam, out):
    """One companion by the exact-mesh solver: print (and with --out write) it; exit status."""
    from tqdm import tqdm

    from ..cmc import COMPANION_EDGE_LENGTH, discrete_cmc
    from ..levelsets import topology_label
    from ..mesh import cell_mesh, euler_characteristic, write_mesh

    edge = COMPANION_EDGE_LENGTH if args.edge_length is None else args.edge_length
    bar = tqdm(total=2, desc=f"{fam.name} CMC (exact mesh)", unit="mesh",
               disable=None if args.json else False)
    try:
        c = discrete_cmc(fam.key, args.omega0, h_times_a=args.h_times_a, edge_length=edge,
                         progress=lambda: bar.update())
    finally:
        bar.close()
    cell = cell_mesh(c.mesh)
    chi = int(euler_characteristic(cell))
    # The vertices move on fixed lines and a triangle that would turn over ends the
    # continuation, so both sides keep the minimal member's connectivity (labyrinths).
    label = topology_label(fam.space_group, chi, 3, 3)
    # Newton converged to its residual or discrete_cmc raised; the residual is reported.
    result = {"family": fam.key, "omega0": args.omega0, "c_over_a": c.c_over_a,
              "h_times_a": c.h_times_a, "terms": None, "h_spread": None,
              "phi": c.phi_extrapolated, "sigma": c.sigma_extrapolated, "chi_per_cell": chi,
              "label": label, "converged": True, "solver": "mesh", "edge_length": edge,
              "phi_finest_mesh": c.phi, "sigma_finest_mesh": c.sigma,
              "phi_finest_mesh_error_estimate": c.phi_error,
              "sigma_finest_mesh_error_estimate": c.sigma_error,
              "residual": c.residual,
              "curvature_percentiles_times_a": [float(x) for x in c.curvature_spread]}
    if args.json:
        print_json(result)
    else:
        lo, mid, hi = c.curvature_spread
        print(f"{fam.name} omega0 = {args.omega0:g}, c/a = {c.c_over_a:.6g} (fixed), exact-mesh "
              f"solver (edge lengths {edge:g} a and {2 * edge:g} a, Richardson in h²); H in "
              f"units of 1/a, positive towards {fam.labyrinths[1]}")
        print(f"  H·a {c.h_times_a:+.5f}  phi({fam.labyrinths[1]}) {c.phi_extrapolated:.7f}  "
              f"sigma {c.sigma_extrapolated:.7f}  chi/cell {chi}  {label}")
        measured = ("; at this edge length the extrapolated values agree with refined meshes "
                    "to ~2e-5 in phi (docs/cmc.md)" if edge == COMPANION_EDGE_LENGTH else "")
        print(f"  finer mesh alone: phi {c.phi:.7f} (Richardson estimate of its error "
              f"{c.phi_error:.1e}), sigma {c.sigma:.7f} ({c.sigma_error:.1e}){measured}")
        print(f"  cotangent H·a at the vertices (5/50/95 %): {lo:+.4f} {mid:+.4f} {hi:+.4f}")
    if out is not None:
        with out.staging(_run_info(args)):
            out.write_text("cmc.json", json.dumps(result, indent=2) + "\n")
            write_mesh(cell, out.path("cell.stl"))
        out = out.out
        if not args.json:
            print(f"wrote {out}/cmc.json and {out}/cell.stl (the unit cell's companion, "
                  "lengths in units of a)")
    return 0


def _out_dir(args):
    """The checked ``--out`` folder (a :class:`phasefit.report.ReportFolder`: staged,
    manifest, lock, renamed into place when complete), or None; checked before any solving."""
    from ..report import ReportFolder

    if args.out is None:
        return None
    return ReportFolder(args.out, args.force, what="cmc folder").check()


def _run_info(args):
    """The run's options for the folder's manifest."""
    keys = ("family", "omega0", "h_times_a", "scan", "label", "steps", "ds", "cell", "solver",
            "edge_length", "terms")
    return {"command": "cmc", **{k: getattr(args, k, None) for k in keys}}


def _line(fam, point):
    s = point.state
    spread = f"{s.h_spread:.2%}" if not s.minimal else "undefined (H = 0)"
    return (f"H·a {s.h_times_a:+.5f}  phi({fam.labyrinths[1]}) {s.phi:.7f}  sigma {s.sigma:.7f}  "
            f"H spread {spread} (std·a {s.h_std_times_a:.1e})  chi/cell {point.chi_per_cell}  "
            f"{point.label}  {'converged' if s.converged else 'NOT converged'}")


def _cmd_cmc(args):
    from tqdm import tqdm

    from ..families import get_family
    from ..cmc import DEFAULT_TERMS, END_NO_CONVERGENCE, NECK_LIMIT, branch_folds, cmc_branch, \
        companion, crossings, identity_errors, no_convergence_message, solve_cmc, starting_series
    from ..levelsets import region_labels

    fam = get_family(args.family)
    if not 0.0 < args.omega0 < 1.0:
        raise PhasefitError(f"--omega0 must lie in (0, 1), got {args.omega0:g}")
    if (args.h_times_a is None) == (args.scan is None):
        raise PhasefitError("give --h-times-a H (one companion) or --scan HMIN HMAX (a branch)")
    if _solver(args) == "mesh":
        return _mesh_companion(args, fam, _out_dir(args))
    if args.label is not None:
        labels = sorted(set(region_labels(fam.space_group)) | {"B"})
        if args.h_times_a is None or args.cell != "fixed":
            raise PhasefitError("--label goes with --h-times-a at fixed c/a (the default "
                                "--cell)")
        if args.label not in labels:
            raise PhasefitError(f"unknown --label {args.label!r}; the types are "
                                f"{', '.join(labels)}")
    if args.ds is None:
        args.ds = 0.5
    if not 0.01 <= args.ds <= 2.0:
        raise PhasefitError(f"--ds must lie in [0.01, 2], got {args.ds:g}")
    if args.terms is None:
        args.terms = DEFAULT_TERMS[fam.key]
    if args.terms > 120:
        raise PhasefitError("at most 120 Fourier terms")
    out = _out_dir(args)
    series = starting_series(fam, args.omega0, args.terms)
    if args.scan is not None:
        h_min, h_max = sorted(args.scan)
        steps = args.steps or 20
    else:
        h_min, h_max = min(0.0, args.h_times_a), max(0.0, args.h_times_a)
        steps = 40
    bar = tqdm(desc=f"{fam.name} CMC steps", unit="step", disable=None if args.json else False)

    def tick(point):
        bar.set_postfix_str(f"H·a {point.state.h_times_a:+.3f} {point.label}", refresh=False)
        bar.update()

    cell = args.cell.replace("-", "_")
    if args.label is not None:
        state, path = companion(series, args.h_times_a, args.label, steps=args.steps or 60,
                                ds=args.ds, progress=tick)
        bar.close()
        return _report_one(args, fam, series, cell, state, path[-1].arclength, out, path)
    # one companion without --label: the member's own topology (no pinch crossed)
    points = cmc_branch(series, h_min, h_max, steps=steps, ds=args.ds,
                        progress=tick, cell=cell,
                        stop_at_h_fold=args.scan is None,
                        neck_limit=None if args.scan is None else NECK_LIMIT)
    bar.close()
    if args.scan is None:
        target = args.h_times_a
        chain = [p for p in points if p.arclength == 0 or (p.arclength > 0) == (target > 0)]
        chain = sorted(chain, key=lambda p: abs(p.arclength))
        start = None
        for a, b in zip(chain, chain[1:]):
            if (a.state.h_times_a - target) * (b.state.h_times_a - target) <= 0:
                start = a if abs(a.state.h_times_a - target) < abs(b.state.h_times_a - target) \
                    else b
                break
        if target == 0.0:
            start = chain[0]
        toward = 1.0 if target > 0 else -1.0
        if start is None and points.ends.get(toward) == END_NO_CONVERGENCE:
            raise PhasefitError(f"no companion with H·a = {target:g} reached: "
                                + no_convergence_message(points, args.ds, args.terms))
        if start is None:
            reach = max((p.state.h_times_a for p in chain), key=lambda h: abs(h))
            where = (f"at c/a = {series.c_over_a:.6g}" if cell == "fixed"
                     else f"at phi = {points[0].state.phi:.6f}")
            raise PhasefitError(f"no companion with H·a = {target:g} on this branch {where}: "
                                f"H·a turns back at about {reach:+.3f} (a fold, or the last "
                                "step that converged); see --scan"
                                + (" and --cell constant-phi" if cell == "fixed" else ""))
        if target == 0.0:
            state = start.state
        else:
            state = solve_cmc(start.state.series, h_times_a=target, cell=cell,
                              phi=chain[0].state.phi if cell != "fixed" else None)
        return _report_one(args, fam, series, cell, state, start.arclength, out)
    folds = branch_folds(points)
    identity = identity_errors(points)
    rows = [_as_dict(fam, args.omega0, p, args.terms) | {"arclength": p.arclength,
                                                          "area_per_cell": p.state.area,
                                                          "segment": p.segment}
            for p in points]
    ends = {("negative" if d < 0 else "positive"): why for d, why in points.ends.items()}
    if args.json:
        print_json({"points": rows, "folds": [f.__dict__ for f in folds],
                    "identity_max_error": max((e for _, e in identity), default=None),
                    "arc_ends": ends})
    else:
        print(f"{fam.name} omega0 = {args.omega0:g}, {_cell_text(cell, series, points[0].state)}"
              f", {args.terms} Fourier terms; H in units of 1/a, positive towards "
              f"{fam.labyrinths[1]}")
        for a, b in crossings(points):
            print("  " + _crossing_line(a, b))
        for p in points:
            print("  " + _line(fam, p))
        for f in folds:
            print(f"  fold: {f.quantity} {f.kind} at H·a = {f.h_times_a:+.4f}, phi = {f.phi:.6f}")
        if identity:
            print(f"  dA/dV = 2H along the branch: largest relative error "
                  f"{max(e for _, e in identity):.2e} over {len(identity)} steps")
        if END_NO_CONVERGENCE in ends.values():
            print("  the branch ends early: " + no_convergence_message(points, args.ds,
                                                                       args.terms))
    if out is not None:
        with out.staging(_run_info(args)):
            _write_branch(out.path("branch.csv"), rows)
            _plot_branch(out.path("branch.png"), fam, points, series.c_over_a)
        out = out.out
        if not args.json:
            print(f"wrote {out}/branch.csv and {out}/branch.png")
    return 0


def _report_one(args, fam, series, cell, state, arclength, out, path=()):
    """Print (and with --out write) one companion; the exit status."""
    from ..cmc import SPREAD_BOUND, BranchPoint, classify_state, crossings

    chi, plus, minus, label = classify_state(state)
    point = BranchPoint(state, chi, label, plus, minus, arclength)
    result = _as_dict(fam, args.omega0, point, args.terms)
    if args.json:
        print_json(result)
    else:
        print(f"{fam.name} omega0 = {args.omega0:g}, {_cell_text(cell, series, state)}, "
              f"{args.terms} Fourier terms; H in units of 1/a, positive towards "
              f"{fam.labyrinths[1]}; spread bound {SPREAD_BOUND:.0%}")
        if path:
            print(f"  path: {len(path)} points from the minimal member with "
                  f"{len(path[0].state.series.terms)} terms, types "
                  f"{' -> '.join(_types(path))}")
            for a, b in crossings(path):
                print("  " + _crossing_line(a, b))
        print("  " + _line(fam, point))
    if out is not None:
        with out.staging(_run_info(args)):
            out.write_text("cmc.json", json.dumps(result, indent=2) + "\n")
            _write_coefficients(out.path("coefficients.csv"), state.series)
            _picture(out.path("surface.png"), fam, point)
        out = out.out
        if not args.json:
            print(f"wrote {out}/cmc.json, {out}/coefficients.csv (level function: "
                  f"plus side = {fam.labyrinths[1]}, lengths in units of a) and "
                  f"{out}/surface.png (2 x 2 x 1 cells)")
    return 0 if state.converged else 1


def _types(points):
    seen = []
    for p in points:
        if not seen or seen[-1] != p.label:
            seen.append(p.label)
    return seen


def _crossing_line(before, after):
    return (f"pinch crossed at H·a {before.state.h_times_a:+.4f}: {before.label} "
            f"(phi {before.state.phi:.5f}) -> {after.label} (phi {after.state.phi:.5f})")


def _cell_text(cell, series, state):
    if cell == "fixed":
        return f"c/a = {series.c_over_a:.6g} (fixed)"
    return f"phi = {state.phi:.6f} held, c/a free (now {state.c_over_a:.6g})"


def _picture(path, fam, point):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..levelsets import render_block

    s = point.state
    fig = render_block(s.series, title=(
        f"{fam.name} CMC companion: H·a = {s.h_times_a:+.3f} (positive towards "
        f"{fam.labyrinths[1]}), c/a = {s.c_over_a:.4f}, {point.label}, chi/cell "
        f"{point.chi_per_cell}\n{fam.labyrinths[1]} (plus side) orange, "
        f"{fam.labyrinths[0]} blue; " + (f"std(H)·a {s.h_std_times_a:.1e}" if s.minimal
                                        else f"H spread {s.h_spread:.2%}")))
    fig.savefig(path, dpi=110, metadata={"Software": None})
    plt.close(fig)


def _write_coefficients(path, series):
    import csv

    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["h", "k", "l", "k_norm_times_a", "coefficient"])
        w.writerow([0, 0, 0, 0.0, repr(series.constant)])
        for t, c in zip(series.terms, series.coefficients):
            w.writerow([*t.hkl, repr(t.norm), repr(float(c))])


def _write_branch(path, rows):
    import csv

    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


def _plot_branch(path, fam, points, c_over_a):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    h = [p.state.h_times_a for p in points]
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(6, 6), sharex=True)
    # one line per segment: the step across a pinch is a jump between branches
    for seg in sorted({p.segment for p in points}):
        run = [p for p in points if p.segment == seg]
        hs = [p.state.h_times_a for p in run]
        a1.plot(hs, [p.state.phi for p in run], "o-", color=f"C{seg}")
        a2.plot(hs, [p.state.sigma for p in run], "o-", color=f"C{seg}")
    a1.set_ylabel(f"phi ({fam.labyrinths[1]})")
    a2.set_ylabel("sigma = S/V^(2/3)")
    a2.set_xlabel("H a (positive towards " + fam.labyrinths[1] + ")")
    if any(p.state.c_over_a != c_over_a for p in points):
        a3 = a2.twinx()
        a3.plot(h, [p.state.c_over_a for p in points], "s--", color="grey")
        a3.set_ylabel("c/a (grey)")
    for p in points:
        a1.annotate(p.label, (p.state.h_times_a, p.state.phi), fontsize=7,
                    color="k" if p.state.converged else "r")
    a1.set_title(f"{fam.name} CMC companions from c/a = {c_over_a:.4g}\n(red labels: not "
                 "converged; a new colour after each pinch crossed)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110, metadata={"Software": None})
    plt.close(fig)


def _cmd_cmc_table(args):
    """One companion from the shipped CMC table: no solve, microseconds."""
    from ..cmc import cmc_table
    from ..families import get_family

    fam = get_family(args.family)
    table = cmc_table(fam.key)
    phi = table.phi(args.omega0, args.h_times_a)           # refuses out-of-region requests
    sigma = table.sigma(args.omega0, args.h_times_a)
    lo, hi = table.fold_h_times_a(args.omega0)
    kinds = table.edge_kind(args.omega0)
    phi_acc, sigma_acc, edge_acc = table.accuracy(args.omega0)
    # accuracies: measured at the held-out ω0 of this ω0's gap (the table's worst beside)
    result = {"family": fam.key, "omega0": args.omega0,
              "c_over_a": table.c_over_a_at(args.omega0), "h_times_a": args.h_times_a,
              "phi": phi, "sigma": sigma, "fold_h_times_a": [lo, hi],
              "phi_accuracy": json_float(phi_acc), "sigma_rel_accuracy": json_float(sigma_acc),
              "source": "table", "edge_kind": list(kinds),
              "fold_h_times_a_accuracy": json_float(edge_acc),
              "phi_accuracy_worst": json_float(table.phi_accuracy),
              "sigma_rel_accuracy_worst": json_float(table.sigma_rel_accuracy)}
    if args.json:
        print_json(result)
        return 0
    from ..cmc import EDGE_KIND_WORDS as words

    print(f"{fam.name} omega0 = {args.omega0:g}, c/a = {result['c_over_a']:.6g} (fixed), from "
          f"the shipped CMC table; H in units of 1/a, positive towards {fam.labyrinths[1]}")
    print(f"  H·a {args.h_times_a:+.5f}  phi({fam.labyrinths[1]}) {phi:.7f}  sigma {sigma:.7f}")
    print(f"  tabled H·a at this omega0: [{lo:+.5f} ({words[kinds[0]]}), {hi:+.5f} "
          f"({words[kinds[1]]})]")
    print(f"  table accuracy here (fresh exact-mesh branches at the held-out omega0 of this "
          f"gap): phi {phi_acc:.1e}, sigma {sigma_acc:.1e} relative, ends {edge_acc:.1e} in "
          f"H·a (worst over the table: phi {table.phi_accuracy:.1e}, sigma "
          f"{table.sigma_rel_accuracy:.1e}; targets 2e-5, 1e-5)")
    return 0


def register(sub, parser_class, family_help):
    """Add ``cmc`` and ``cmc-table`` to the subparsers ``sub``."""
    s = sub.add_parser("cmc-table", help="a CMC companion from the shipped table (instant)")
    s.add_argument("family", help=family_help)
    s.add_argument("--omega0", type=finite_float, required=True,
                   help="omega0 of the minimal member whose cell (c/a) is kept; the table's "
                   "range: phasefit.cmc.cmc_table(family).omega0_min/max (docs/cmc.md)")
    s.add_argument("--h-times-a", type=finite_float, required=True, dest="h_times_a",
                   help="mean curvature H·a (positive: the surface bulges around the "
                   "second-listed labyrinth), between the folds the command reports")
    s.add_argument("--json", action="store_true", help="print JSON")
    s.set_defaults(func=_cmd_cmc_table)

    s = sub.add_parser("cmc", help="constant-mean-curvature companions of a member at its "
                       "fixed c/a")
    s.add_argument("family", help=family_help)
    s.add_argument("--omega0", type=finite_float, required=True, help=OMEGA0_HELP)
    s.add_argument("--h-times-a", type=ranged_float(-H_MAX, H_MAX, "H·a"), dest="h_times_a",
                   help=f"mean curvature H·a of the companion, in [-{H_MAX:g}, {H_MAX:g}] "
                   f"(positive: the surface bulges around the second-listed labyrinth)")
    s.add_argument("--scan", type=ranged_float(-H_MAX, H_MAX, "H·a"), nargs=2,
                   metavar=("HMIN", "HMAX"), help=f"follow the branch by arclength while HMIN "
                   f"<= H·a <= HMAX, each in [-{H_MAX:g}, {H_MAX:g}]")
    s.add_argument("--label", metavar="TYPE",
                   help="with --h-times-a: the companion of this topology type (e.g. M1, the "
                   "triangular mesh), followed from the minimal member along its branch and "
                   "across pinches")
    s.add_argument("--steps", type=ranged_int(1, MAX_STEPS, "a number of steps"), default=None,
                   help=f"at most this many steps (1 to {MAX_STEPS}) in each direction of "
                   f"--scan (default 20), or along the path of --label (default 60)")
    s.add_argument("--ds", type=finite_float, default=None,
                   help="fourier solver: largest arclength step in the scaled (phi/0.01, "
                   "H a/0.1) plane, in [0.01, 2] (default 0.5; steps are shortened where the "
                   "branch bends)")
    s.add_argument("--cell", choices=("fixed", "constant-phi"), default="fixed",
                   help="hold c/a (default), or hold the minimal member's phi and let c/a "
                   "vary")
    s.add_argument("--solver", choices=("mesh", "fourier"), default=None,
                   help="mesh: the exact-mesh solver, one companion at --h-times-a in seconds "
                   "with its error estimate (the default for that); fourier: Fourier level "
                   "surfaces, needed for --scan, --label and --cell constant-phi (minutes)")
    s.add_argument("--edge-length", type=ranged_float(0.002, 0.05, "an edge length (units of a)"),
                   default=None,
                   help="mesh solver: edge length of the finer mesh, units of a, in "
                   "[0.002, 0.05] (default 0.007, phasefit.cmc.COMPANION_EDGE_LENGTH; the "
                   "coarser one has twice it)")
    s.add_argument("--terms", type=positive_int, default=None,
                   help="fourier solver: terms of the level function (default 24 for ht, 36 "
                   "for ss)")
    s.add_argument("--json", action="store_true", help="print JSON")
    s.add_argument("--out", help="write the result into this folder")
    s.add_argument("--force", action="store_true", help="replace an existing --out folder "
                   "(only one phasefit wrote)")
    s.set_defaults(func=_cmd_cmc)
