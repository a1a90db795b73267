"""The three-term topology diagram: Morse classification checked region by region and across
every boundary by the independent voxel/mesh classification of :mod:`phasefit.levelsets.surface`.
"""

import json

import numpy as np
import pytest

from phasefit.cli import main
from phasefit.levelsets import (
    EXACT_EDGE_PATTERN,
    REGIONS,
    analyse_surface,
    boundary_lines,
    classify,
    edge_pattern,
    label_grid,
    region_labels,
    representative_points,
    ss_four_term_series,
    three_term_series,
)

GROUPS = ["p6mmm", "p4mmm"]


def _voxel(group, alpha, beta, spacing=0.03, c_over_a=0.8):
    s = three_term_series(group, alpha, beta, c_over_a)
    return analyse_surface(s, s.lattice(), spacing=spacing)


def _agrees(c, v):
    return (v.consistent and v.chi_mesh == c.chi_per_cell
            and (v.plus_dim, v.minus_dim) == (c.side_plus_dim, c.side_minus_dim))


@pytest.mark.parametrize("group", GROUPS)
def test_every_region_verified_by_voxels(group):
    points = representative_points(group)
    assert sorted(points) == sorted(region_labels(group)) and len(points) == 8
    for label, (a, b) in points.items():
        c = classify(group, a, b)
        assert c.label == label
        assert _agrees(c, _voxel(group, a, b, spacing=0.04)), (label, a, b)


def _boundary_crossings(group, delta=0.12, clearance=0.3):
    """(α, β_below, β_above) across each boundary line, once per pair of regions it separates,
    where no other line is within ``clearance`` in β."""
    lines = boundary_lines(group)
    seen, out = set(), []
    for t, s in lines:
        for a in np.linspace(0.15, 3.9, 76):
            b = t + s * a
            others = [abs(b - (t2 + s2 * a)) for t2, s2 in lines if (t2, s2) != (t, s)]
            if min(others) < clearance:
                continue
            lo, hi = classify(group, a, b - delta).label, classify(group, a, b + delta).label
            if lo != hi and (t, s, lo, hi) not in seen:
                seen.add((t, s, lo, hi))
                out.append((a, b - delta, b + delta, lo, hi))
    return out


@pytest.mark.parametrize("group", GROUPS)
def test_topology_changes_exactly_at_the_boundaries(group):
    crossings = _boundary_crossings(group)
    # every pair of neighbouring regions with room around it, including the 'none' boundaries
    # (the narrow T2 triangle of P6/mmm is tested below with a finer grid)
    pairs = {frozenset((lo, hi)) for *_, lo, hi in crossings}
    assert len(pairs) >= 9
    for a, b_lo, b_hi, lo, hi in crossings:
        for b in (b_lo, b_hi):
            c = classify(group, a, b)
            v = _voxel(group, a, b, spacing=0.025)
            if c.label == "none":
                assert not v.exists
            else:
                assert _agrees(c, v), (group, a, b, c, v)


def test_narrow_t2_triangle_p6mmm():
    # T2 lives for 0 < α < 1/4 between β = −3/2 + α and −1 − α: at α = 0.05, (−1.45, −1.05).
    a = 0.05
    for b, label in [(-1.50, "G2"), (-1.40, "T2"), (-1.10, "T2"), (-1.0, "B")]:
        c = classify("p6mmm", a, b)
        assert c.label == label
        assert _agrees(c, _voxel("p6mmm", a, b, spacing=0.02)), (b, label)


def test_p4mmm_three_terms_have_no_genus_4_region():
    # genus 4 per cell is χ = −6; the Morse χ of every region of the diagram:
    chis = {lab: classify("p4mmm", *p).chi_per_cell
            for lab, p in representative_points("p4mmm").items()}
    assert -6 not in chis.values()
    assert chis["P"] == -4                       # the genus-3 (Schwarz P type) region
    assert classify("p6mmm", *representative_points("p6mmm")["B"]).chi_per_cell == -6


def test_four_terms_give_the_ss_topology():
    s = ss_four_term_series(0.7)
    v = analyse_surface(s, s.lattice(), spacing=0.03)
    assert v.consistent and v.chi_mesh == -6 and (v.plus_dim, v.minus_dim) == (3, 3)
    assert edge_pattern(s, "p4mmm", 0.7) == EXACT_EDGE_PATTERN
    assert [t.hkl for t in s.terms] == [(1, 0, 0), (0, 0, 1), (1, 1, 0)]


def test_type_b_meets_the_prism_edges_as_the_exact_ht_surface():
    # Paper: "Type B corresponds to the H'-T minimal surface" — checked by the prism edges the
    # surface meets (the paper's own criterion) with T on the plus side, at several points.
    a, b = representative_points("p6mmm")["B"]
    for alpha, beta in [(a, b), (0.5, -0.8), (1.5, 0.3)]:
        assert classify("p6mmm", alpha, beta).label == "B"
        assert edge_pattern(three_term_series("p6mmm", alpha, beta, 0.8), "p6mmm",
                            0.8) == EXACT_EDGE_PATTERN
    # ...and the genus-3 P4/mmm region does not match the S'-S'' pattern
    a, b = representative_points("p4mmm")["P"]
    assert edge_pattern(three_term_series("p4mmm", a, b, 0.7), "p4mmm", 0.7) != EXACT_EDGE_PATTERN


@pytest.mark.parametrize("group", GROUPS)
def test_label_grid_matches_classify_and_negative_alpha(group):
    rng = np.random.default_rng(3)
    A, B = rng.uniform(-4, 4, 300), rng.uniform(-7, 7, 300)
    grid = label_grid(group, A, B)
    for a, b, lab in zip(A, B, grid):
        assert classify(group, a, b).label == lab
        assert classify(group, -a, b).label == lab


def test_none_and_critical():
    assert classify("p6mmm", 1.0, 4.5).label == "none"           # above max 3 + α
    assert classify("p6mmm", 1.0, -2.6).label == "none"          # below min −3/2 − α
    assert classify("p6mmm", 1.0, 0.0).label == "critical"       # β = −1 + α
    assert classify("p4mmm", 0.0, 0.5).label == "T1"             # prisms at α = 0
    assert set(REGIONS["p6mmm"][k][0] for k in REGIONS["p6mmm"]) == \
        {"B", "T1", "T2", "G1", "G2", "M1", "M2", "L"}


def test_cli_json_keys_and_spellings(capsys):
    for name in ["p6mmm", "P6/mmm", "191"]:
        assert main(["topology", name, "--alpha", "1.5", "--beta", "0.3", "--json"]) == 0
        d = json.loads(capsys.readouterr().out)
        assert d == {"group": "p6mmm", "alpha": 1.5, "beta": 0.3, "label": "B",
                     "chi_per_cell": -6, "side_plus_dim": 3, "side_minus_dim": 3}
    for name in ["p4mmm", "P4/mmm", "123"]:
        assert main(["topology", name, "--alpha", "1", "--beta", "9", "--json"]) == 0
        d = json.loads(capsys.readouterr().out)
        assert d["group"] == "p4mmm" and d["label"] == "none" and d["chi_per_cell"] is None


def test_cli_figure_and_errors(tmp_path, capsys):
    out = tmp_path / "fig.png"
    assert main(["topology", "p6mmm", "--out", str(out)]) == 0
    assert out.stat().st_size > 10_000 and out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main(["topology", "p6mmm", "--out", str(out)]) == 2       # no overwrite
    assert "already exists" in capsys.readouterr().err
    pics = tmp_path / "fig9.png"
    assert main(["topology", "P4/mmm", "--pictures", str(pics)]) == 0
    assert pics.stat().st_size > 10_000
    assert main(["topology", "Fm-3m", "--alpha", "1", "--beta", "0"]) == 2
    assert main(["topology", "p6mmm", "--alpha", "1"]) == 2
    assert main(["topology", "p6mmm"]) == 2
    err = capsys.readouterr().err
    assert "unknown space group" in err and "--alpha" in err
