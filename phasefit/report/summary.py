"""Reports of an assessment: terminal text, JSON, and the content of the report folder
(written by :mod:`.folder`).

The folder holds ``chains/<sample>_<family>.csv`` (every kept walker position after burn-in:
step, walker, ω0, ``second_labyrinth_apolar`` = 1 when k = 1, a in nm; load with
``pandas.read_csv``) and, unless ``--no-plots``, the figures (``plots/``, including a picture
of the best-fitting member's surface), each written as its sample finishes; then
``summary.json`` and ``summary.md``; last the manifest. Nothing is overwritten without
``force``; see :mod:`.folder` for how the folder is written.
"""

import hashlib
import json
from importlib import resources

from .._version import __version__
from ..families import FAMILIES, get_family
from ..minimal import table_filename

__all__ = ["format_sample", "assessment_json", "provenance"]

UNIT = "nm"
#: Largest MCMC-grid difference accepted without a warning (issue #3: mode probabilities
#: within 0.02).
GRID_TOLERANCE = 0.02


def _fmt(q, digits=4):
    if q is None:
        return "-"
    return f"{q['median']:.{digits}g} (+{q['q84'] - q['median']:.2g} / -{q['median'] - q['q16']:.2g})"


def _mode_line(m, fam):
    lab = fam.labyrinths[1 if m["apolar_labyrinth"] == "second" else 0]
    med = "-" if m["omega0_median"] is None else f"{m['omega0_median']:.4f}"
    return (f"    {m['branch']:<5} branch, apolar = {lab:<4}  P = {m['probability']:.3f} "
            f"(grid {m['probability_grid']:.3f})  omega0 median {med}")


def format_sample(assessment, threshold=0.05, plots=True):
    """Readable text block for one sample (lengths in nm); ``plots``: whether the report
    has figures to point to."""
    s = assessment.sample
    lines = [f"sample {s.sample} (line {s.line}; lattice {s.lattice}): a = {s.a:.4g} +/- "
             f"{s.a_err:.2g} nm, c = {s.c:.4g} +/- {s.c_err:.2g} nm, c/a = {s.c / s.a:.4f}, "
             f"phi_apolar = {s.phi_apolar:.4f} +/- {s.phi_err:.2g}"]
    if assessment.verdict is not None:
        lines.append(f"  {assessment.verdict.upper()}: {assessment.reason}")
        return "\n".join(lines)
    for r in assessment.results:
        fam = get_family(r.family)
        d = r.diagnostics
        pk = r.packing
        lines += [
            f"  {fam.name} ({fam.space_group}): {r.verdict.upper()} (p = {r.p_value:.3g}, "
            f"threshold {threshold:g})",
            f"    {r.reason}",
            f"    omega0 = {_fmt(r.omega0['dominant_mode'])} in the most probable mode "
            f"(P = {r.omega0['dominant_mode']['probability']:.3f}); all modes pooled "
            f"{_fmt(r.omega0)}; P(apolar = {fam.labyrinths[1]}) = "
            f"{r.p_second_apolar:.3f}",
            "  modes (MCMC, exact grid in brackets):",
            *[_mode_line(m, fam) for m in r.modes],
            f"    predicted (medians): c/a = {r.c_over_a:.4f}, phi_apolar = {r.phi_apolar:.4f}, "
            f"sigma = S/V^(2/3) = {r.sigma:.4f}",
            "  packing (median, 16-84 % range):",
            f"    cell volume V           {_fmt(pk['cell_volume'])} nm^3",
            f"    interface area S/cell   {_fmt(pk['interface_area_per_cell'])} nm^2",
            f"    apolar volume           {_fmt(pk['apolar_volume'])} nm^3",
            f"    apolar thickness t      {_fmt(pk['apolar_thickness'])} nm",
        ]
        if "max_distance_apolar" in pk:
            lines.append(f"    largest distance to the surface in the apolar labyrinth "
                         f"{_fmt(pk['max_distance_apolar'])} nm")
        if "area_per_molecule" in pk:
            lines += [
                f"    area per molecule       {_fmt(pk['area_per_molecule'])} nm^2 "
                f"({pk['chain_volume']['source']})",
                f"    t / l_max               {_fmt(pk['thickness_over_chain_length'])}",
                f"    chains fill the apolar labyrinth? "
                f"{pk['chains_fill_apolar_labyrinth']['statement']}",
            ]
        conv = "converged" if d["converged"] else "NOT CONVERGED - treat with caution"
        lines.append(f"  sampler: {d['n_walkers']} walkers x {d['n_steps']} steps (burn-in "
                     f"{d['burn_in']}), tau = {max(d['tau'].values()):.1f}, acceptance "
                     f"{d['acceptance']:.2f}, {conv}; largest MCMC-grid difference "
                     f"{d['grid_max_abs_diff']:.3f}")
        if not d["converged"]:
            lines.append(f"  WARNING: chain shorter than {d['tau_multiple']:g} autocorrelation "
                         f"times; raise --max-steps")
        if d["grid_max_abs_diff"] > GRID_TOLERANCE:
            lines.append(f"  WARNING: MCMC and exact grid posterior differ by "
                         f"{d['grid_max_abs_diff']:.3f} (more than {GRID_TOLERANCE}); prefer the "
                         f"grid's mode probabilities"
                         f"{' and check the trace plot' if plots else ''}")
    lg = assessment.bayes_factor_log10
    if lg is not None:
        favoured = "S'-S''" if lg > 0 else "H'-T"
        lines.append(f"  Bayes factor S'-S'' : H'-T = 10^{lg:.2f} (favours {favoured}; exact "
                     f"grid evidence)")
    return "\n".join(lines)


def _sha256(text):
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def provenance(options, input_path=None):
    """Version, tables (file and hash) and options of a run.

    No date: the same input and seed give byte-identical results; the date of a report is in
    its manifest (:data:`phasefit.report.folder.MANIFEST`)."""
    tables = {}
    for key in FAMILIES:
        text = (resources.files("phasefit.minimal.data") / table_filename(key)).read_text(encoding="utf-8")
        meta = json.loads(text.splitlines()[0][2:])
        tables[key] = {"file": f"phasefit/minimal/data/{table_filename(key)}", "sha256": _sha256(text),
                       "created": meta.get("created")}
    return {"phasefit_version": __version__, "input": str(input_path) if input_path else None,
            "tables": tables, "seed": options.seed, "threshold": options.threshold,
            "walkers": options.walkers, "tau_multiple": options.tau_multiple,
            "max_steps": options.max_steps}


def assessment_json(assessments, options, input_path=None, skipped=()):
    """The JSON object of issue #3: ``phasefit_version``, ``unit``, ``samples`` (+ provenance)."""
    out = {"phasefit_version": __version__, "unit": UNIT,
           "samples": [a.as_dict() for a in assessments],
           "provenance": provenance(options, input_path)}
    if skipped:
        out["skipped_rows"] = [{"line": e.line, "sample": e.sample, "error": str(e)}
                               for e in skipped]
    return out


def _markdown(assessments, data, threshold, plots=True):
    lines = ["# phasefit assessment", "",
             f"phasefit {__version__}; lengths in nm, volumes nm^3, areas nm^2; input "
             f"`{data['provenance']['input']}`; seed {data['provenance']['seed']}; "
             f"p-value threshold {threshold:g}.", "",
             "| sample | family | verdict | p | omega0, most probable mode (median, 16-84 %) | "
             "P(mode) | P(second apolar) | c/a | phi_apolar | sigma | t (nm) |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for a in assessments:
        if a.verdict is not None:
            lines.append(f"| {a.sample.sample} | - | {a.verdict} | - | - | - | - | - | - | - | - |")
            continue
        for r in a.results:
            o, t = r.omega0["dominant_mode"], r.packing["apolar_thickness"]
            lines.append(
                f"| {a.sample.sample} | {get_family(r.family).name} | {r.verdict} | "
                f"{r.p_value:.3g} | {o['median']:.4f} ({o['q16']:.4f}-{o['q84']:.4f}), "
                f"{o['branch']} branch, apolar {o['apolar_labyrinth']} | {o['probability']:.3f} | "
                f"{r.p_second_apolar:.3f} | {r.c_over_a:.4f} | {r.phi_apolar:.4f} | "
                f"{r.sigma:.4f} | {t['median']:.3f} |")
    if data.get("skipped_rows"):
        lines += ["", f"**{len(data['skipped_rows'])} row(s) of the input were not assessed "
                      f"(--keep-going):**", ""]
        lines += [f"- line {e['line']}: {e['error']}" for e in data["skipped_rows"]]
    lines += ["", "## Details", ""]
    for a in assessments:
        lines += ["```", format_sample(a, threshold, plots), "```", ""]
    lines += ["## Provenance", "", "```json", json.dumps(data["provenance"], indent=2), "```", ""]
    return "\n".join(lines)


def _write_plots(assessments, path_for, stems):
    """Write each sample's figures to ``path_for("<name>.png")`` (the report folder's
    ``plots/``), file names from ``stems`` (sample name -> safe unique stem)."""
    import matplotlib.pyplot as plt

    from ..mesh import render_member
    from .plots import plot_corner, plot_omega0_modes, plot_plane, plot_trace

    written = []

    def save(fig, name):
        path = path_for(name)
        fig.savefig(path, dpi=110, metadata={"Software": None}, bbox_inches="tight")
        plt.close(fig)
        written.append(path)

    for a in assessments:
        sid = stems[a.sample.sample]
        save(plot_plane(a), f"{sid}_plane.png")
        for r in a.results:
            save(plot_omega0_modes(r, a.sample.sample), f"{sid}_{r.family}_omega0.png")
            save(plot_corner(r, a.sample.sample), f"{sid}_{r.family}_corner.png")
            save(plot_trace(r, a.sample.sample), f"{sid}_{r.family}_trace.png")
            # The best-fitting member itself (minimum chi2), piece and block of cells.
            save(render_member(r.family, r.best_fit["omega0"]), f"{sid}_{r.family}_surface.png")
    return written
