"""Text and Markdown of a sample's cubic-surface results (monolayer and film per surface, and
the Bayes-factor table across them), in the layout of the genus-4 families' blocks."""

__all__ = ["cubic_text_lines", "cubic_markdown_lines", "cubic_overview_cells",
           "cubic_table_rows"]


def _fmt(q, digits=4):
    if q is None:
        return "-"
    return (f"{q['median']:.{digits}g} (+{q['q84'] - q['median']:.2g} / "
            f"-{q['median'] - q['q16']:.2g})")


def _md_q(q, digits=4):
    if q is None:
        return "-"
    return f"{q['median']:.{digits}g} ({q['q16']:.{digits}g} to {q['q84']:.{digits}g})"


def _packing_lines(pk, pad):
    lines = []
    for label, key, unit in (("film half-thickness L", "L", "nm"),
                             ("cell volume V", "cell_volume", "nm^3"),
                             ("interface area S/cell", "interface_area_per_cell", "nm^2"),
                             ("mean labyrinth width", "mean_labyrinth_width", "nm"),
                             ("apolar volume", "apolar_volume", "nm^3"),
                             ("apolar thickness t", "apolar_thickness", "nm"),
                             ("area per molecule", "area_per_molecule", "nm^2"),
                             ("t / l_max", "thickness_over_chain_length", "")):
        if key in pk:
            lines.append(f"{pad}{label:<24}{_fmt(pk[key])} {unit}".rstrip())
    if "chains_fill_apolar_labyrinth" in pk:
        lines.append(f"{pad}chains fill the apolar region? "
                     f"{pk['chains_fill_apolar_labyrinth']['statement']}")
    return lines


def _title(r):
    s = r.surface
    return f"{s.name} surface ({s.space_group}), {r.model}"


def cubic_text_lines(assessment, threshold=0.05):
    """The terminal lines of the sample's cubic results (none without them)."""
    lines = []
    for r in assessment.cubic_results:
        lines += [f"  {_title(r)}: {r.verdict.upper()} ({r.p_value_source}: p = "
                  f"{r.p_value:.3g}; threshold {threshold:g})", f"    {r.reason}"]
        if r.cell_from_peaks:
            c = r.cell_from_peaks
            lines.append(f"    cell from the peaks, indexed as {c['lattice']}: a = "
                         f"{c['a']:.4g} +/- {c['a_err']:.2g} nm; ln peak evidence "
                         f"{c['log_peak_evidence']:.2f}")
        if r.verdict == "inconsistent":
            lines.append(f"  CONDITIONAL ON A REJECTED MODEL: the numbers below describe the "
                         f"{r.model} on {r.surface.name} as it would be, not the sample.")
        if r.model == "monolayer":
            lines += ["    packing (median, 16-84 % range):",
                      *_packing_lines(r.packing, "      ")]
            continue
        lines.append(f"    prior: L uniform on [0, {r.film_thickness_limit_over_a:.4f} a] "
                     f"(the film formula's validity), each assignment 1/2; other prior: "
                     f"uniform in phi_film")
        for m in r.modes:
            lines += [f"    {m['assignment']}: P = {m['probability']:.3f} (uniform-phi_film "
                      f"prior {m['probability_other_prior']:.3f}); L = {_fmt(m['L_nm'])} nm, "
                      f"L/a = {_fmt(m['L_over_a'])}, phi_film = {_fmt(m['phi_film'])}; "
                      f"min chi2 {m['chi2_min']:.2f}, p = {m['p_value']:.3g}",
                      *_packing_lines(m["packing"], "      ")]
    comp = assessment.cubic_comparison
    if comp:
        lines += cubic_table_rows(comp, "  ")
    return lines


def cubic_table_rows(comp, pad):
    """The Bayes-factor table across the cubic candidates, as text lines."""
    from ..inference import evidence_in_words, ratio_text

    peaks = " with the peak evidence" if comp["includes_peak_evidence"] else ""
    lines = [f"{pad}cubic candidates (exact evidence{peaks}; {comp['prior']}):"]
    for row in sorted(comp["candidates"], key=lambda row: -row["probability"]):
        lg = row["log10_bayes_factor_best_to_this"]
        odds = ("best" if lg == 0 else
                f"best : this = {ratio_text(lg)}, {evidence_in_words(10.0 ** min(lg, 300))}")
        lines.append(f"{pad}  {row['surface']} {row['model']:<9} {row['verdict']:<12} "
                     f"ln Z = {row['log_evidence']:.3f}  P = {row['probability']:.3f} "
                     f"(other prior {row['probability_other_prior']:.3f})  {odds}")
    for pair in comp["monolayer_vs_film"]:
        words = pair["withheld"] or f"{pair['evidence']} evidence"
        flag = "FLAGGED: > x2" if pair["flagged"] else "within x2"
        lines.append(f"{pad}  {pair['surface']}: Bayes factor monolayer : film = 10^"
                     f"{pair['log10_bayes_factor_monolayer_film']:.2f}, {pair['odds']} for "
                     f"the {pair['favoured']}: {words} (Kass & Raftery); other film prior "
                     f"10^{pair['log10_bayes_factor_other_prior']:.2f}, {flag}")
    if comp["note"]:
        lines.append(f"{pad}  note: {comp['note']}")
    return lines


def cubic_overview_cells(assessment):
    """(best candidate text, Bayes text) of the overview row for a sample with cubic
    results only."""
    comp = assessment.cubic_comparison
    best = comp["best_consistent"]
    if best is None:
        return "- (no candidate consistent)", "-"
    pairs = {p["family"]: p for p in comp["monolayer_vs_film"]}
    pair = pairs.get(best["family"])
    bayes = "-" if pair is None else (
        f"{best['surface']} monolayer : film {pair['odds']} for the {pair['favoured']}: "
        f"{pair['withheld'] or pair['evidence'] + ' evidence'}")
    return f"{best['surface']} {best['model']} ({best['probability']:.3f})", bayes


def cubic_markdown_lines(assessment, threshold=0.05):
    """summary.md lines of the sample's cubic results."""
    lines = []
    for r in assessment.cubic_results:
        lines += [f"### {_title(r)}: **{r.verdict.upper()}**", "", f"{r.reason}.", "",
                  f"p = {r.p_value:.3g} ({r.p_value_source}; threshold {threshold:g}).", ""]
        if r.verdict == "inconsistent":
            lines += [f"> **Conditional on a rejected model.** The data reject the {r.model} "
                      f"on {r.surface.name}.", ""]
        groups = ([("monolayer", r.packing)] if r.model == "monolayer" else
                  [(m["assignment"], m["packing"]) for m in r.modes])
        if r.model == "film":
            lines += ["| assignment | P | P (uniform-φ_film prior) | L (nm) | L/a | φ_film | "
                      "min χ² | p |", "|---|---|---|---|---|---|---|---|"]
            lines += [f"| {m['assignment']} | {m['probability']:.3f} | "
                      f"{m['probability_other_prior']:.3f} | {_md_q(m['L_nm'])} | "
                      f"{_md_q(m['L_over_a'])} | {_md_q(m['phi_film'])} | "
                      f"{m['chi2_min']:.2f} | {m['p_value']:.3g} |" for m in r.modes]
            lines.append("")
        keys = [k for k in ("L", "cell_volume", "interface_area_per_cell",
                            "mean_labyrinth_width", "apolar_volume", "apolar_thickness",
                            "area_per_molecule", "thickness_over_chain_length")
                if any(k in pk for _, pk in groups)]
        lines += ["| quantity | " + " | ".join(name for name, _ in groups) + " |",
                  "|---|" + "---|" * len(groups)]
        lines += [f"| {k} | " + " | ".join(_md_q(pk.get(k)) for _, pk in groups) + " |"
                  for k in keys]
        if any("chains_fill_apolar_labyrinth" in pk for _, pk in groups):
            lines.append("| chains fill the apolar region? | " + " | ".join(
                pk.get("chains_fill_apolar_labyrinth", {}).get("verdict", "-")
                for _, pk in groups) + " |")
        lines.append("")
    comp = assessment.cubic_comparison
    if comp:
        lines += [line.strip() for line in cubic_table_rows(comp, "")] + [""]
    return lines
