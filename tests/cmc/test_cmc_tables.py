"""The shipped CMC tables (phasefit/cmc/data/*_cmc.csv) and ``phasefit cmc-table``.

References, each independent of the table's interpolation:

* H = 0: the exact minimal member (phasefit.minimal.compute_member, boundary integrals) and
  the minimal tables (within ~1e-13 of it);
* tests/data/cmc_reference.csv: the exact-mesh solver on meshes of 0.01, 0.005 and 0.0025 a
  with h² extrapolation (own error ≤ 1.9e-5 in φ, ≤ 1.6e-6 relative in σ), at two members
  that are no table nodes;
* the fold in H of H'-T at ω0 = 0.47 from ``discrete_branch`` on other meshes (0.02 and
  0.04 a, h² extrapolated);
* a fresh ``discrete_cmc`` solve on coarser meshes (0.014 and 0.028 a) at a point that is no
  node;
* ``node_values`` on a synthetic branch whose answer is known in closed form.

The tolerances of the table against solves are the table's own measured accuracy for the
ω0 gap in question (``CMCTable.accuracy``, from fresh branches at held-out ω0), plus the
reference's stated error: the tests hold the table to what it states, which next to the c/a
maximum is far from the 2e-5 target (docs/cmc.md).
"""

import json

import numpy as np
import pytest

from phasefit.cli import main
from phasefit.cmc import cmc_table, discrete_branch, discrete_cmc
from phasefit.errors import OutOfRangeError, PhasefitError
from phasefit.minimal import compute_member, load_table

from . import reference_rows

MEMBERS = {"ht": 0.526452772191, "ss": 0.771393713348}


@pytest.mark.parametrize("family", ["ss", "ht"])
def test_at_h_zero_the_table_is_the_minimal_member(family):
    table = cmc_table(family)
    omegas = np.linspace(table.omega0_min, table.omega0_max, 201)
    phi = table.phi(omegas, 0.0)
    sigma = table.sigma(omegas, np.zeros(201))
    # Target 1e-8 (the ξ = 0 rows hold the exact member; the changes Δφ, σ/σ0 − 1 are
    # interpolated and vanish there). Reference: the minimal tables' splines (within ~1e-13
    # of the exact members, tests/accuracy/test_tables.py) and, at two ω0, the exact member.
    minimal = load_table(family)
    assert np.max(np.abs(phi - minimal.spline("phi")(omegas))) < 1e-8
    assert np.max(np.abs(sigma / minimal.spline("sigma")(omegas) - 1)) < 1e-8
    for w in (table.omega0_min, 0.5 * (table.omega0_min + table.omega0_max)):
        m = compute_member(family, w)
        assert abs(table.phi(w, 0.0) - m.phi) < 1e-8
        assert abs(table.sigma(w, 0.0) / m.sigma - 1) < 1e-8


@pytest.mark.parametrize("family", ["ss", "ht"])
def test_table_against_the_refined_reference_points(family):
    table = cmc_table(family)
    omega0 = MEMBERS[family]
    lo, hi = table.fold_h_times_a(omega0)
    rows = [r for r in reference_rows(family) if lo <= float(r["h_times_a"]) <= hi]
    assert len(rows) >= 8
    h = np.array([float(r["h_times_a"]) for r in rows])
    phi, sigma = table.phi(omega0, h), table.sigma(omega0, h)
    # Tolerance: the table's values are the 0.007/0.014 a extrapolation of the solver, which
    # is within 2.2e-5 in φ and 2e-6 relative in σ of this reference (docs/cmc.md, measured
    # at H·a = −0.1, 0.1, 0.2), plus the table's own accuracy measured at the held-out ω0 of
    # this gap (its provenance), plus the reference's own error (up to 1.9e-5).
    phi_acc, sigma_acc, _ = table.accuracy(omega0)
    tol_phi = 2.2e-5 + phi_acc + max(float(r["phi_error"]) for r in rows)
    tol_sigma = 2e-6 + sigma_acc + max(
        float(r["sigma_error"]) / float(r["sigma"]) for r in rows)
    assert np.max(np.abs(phi - [float(r["phi"]) for r in rows])) < tol_phi
    assert np.max(np.abs(sigma / [float(r["sigma"]) for r in rows] - 1)) < tol_sigma


def test_fold_line_against_discrete_branch():
    table = cmc_table("ht")
    omega0 = table.omega0_min               # H'-T ω0 = 0.47: the fold in H at H·a ≈ −0.036
    lo, hi = table.fold_h_times_a(omega0)
    assert table.edge_kind(omega0)[0] == "fold"
    folds = []
    for h in (0.02, 0.04):
        # the side where V_T first shrinks holds the fold in H at this member
        b = discrete_branch("ht", omega0, edge_length=h, sides=("negative",), s_limit=0.9,
                            rebase=False)
        folds.append(next(e for e in b.extrema if e.kind == "h_min"))
    ext_h = folds[0].h_times_a + (folds[0].h_times_a - folds[1].h_times_a) / 3
    ext_phi = folds[0].phi + (folds[0].phi - folds[1].phi) / 3
    # Other meshes (0.02 and 0.04 a against the table's 0.007 and 0.014 a), the same h²
    # extrapolation. The meshes are different triangulations, so the extrapolation is a guide,
    # not a bound: measured, this pair's fold lies 4.6e-4 in H·a from the table's, and the pair
    # 0.01/0.02 a 4.6e-4 on the other side (the 0.02 a mesh's own h² correction is 1.5e-3).
    # Tolerance 1e-3 in H·a; φ, σ at the fold likewise (measured 5e-5 and 1e-5 relative).
    assert abs(folds[0].h_times_a - ext_h) > 1e-3            # the extrapolation does matter
    assert lo == pytest.approx(ext_h, abs=1e-3)
    assert table.phi(omega0, lo) == pytest.approx(ext_phi, abs=3e-4)   # at a node: no
    # interpolation in ω0
    assert table.sigma(omega0, lo) == pytest.approx(
        folds[0].sigma + (folds[0].sigma - folds[1].sigma) / 3, rel=5e-5)


def test_a_fresh_solve_off_the_nodes():
    table = cmc_table("ss")
    omega0, h = 0.7, 0.08
    r = discrete_cmc("ss", omega0, h_times_a=h, edge_length=0.014)
    # The fresh solve on meshes twice as coarse as the table's (0.014 and 0.028 a): its
    # Richardson estimate times 4 (h² scaling) bounds how far its extrapolation can be from
    # the table's, plus the table's held-out accuracy.
    phi_acc, sigma_acc, _ = table.accuracy(omega0)
    tol = 4 * max(r.phi_error, 1e-6) + phi_acc
    assert abs(table.phi(omega0, h) - r.phi_extrapolated) < tol
    assert abs(table.sigma(omega0, h) / r.sigma_extrapolated - 1) < (
        4 * max(r.sigma_error, 1e-7) / r.sigma + sigma_acc)


def test_vectorised_equals_pointwise():
    table = cmc_table("ht")
    rng = np.random.default_rng(3)
    w = rng.uniform(table.omega0_min, table.omega0_max, 40)
    lo, hi = table.fold_h_times_a(w)
    h = lo + (hi - lo) * rng.uniform(0, 1, 40)
    assert np.array_equal(table.phi(w, h), [table.phi(a, b) for a, b in zip(w, h)])
    grid = table.phi(w[:, None], np.zeros((1, 5)))            # broadcast like numpy
    assert grid.shape == (40, 5) and np.array_equal(grid[:, 3], table.phi(w, 0.0))


@pytest.mark.parametrize("omega0, h, words", [
    (0.3, 0.0, "covers omega0 in"),
    (0.8, 5.0, "covers H·a in"),
    (0.8, -5.0, "covers H·a in"),
])
def test_out_of_region_refused(omega0, h, words):
    with pytest.raises(OutOfRangeError, match=words):
        cmc_table("ss").phi(omega0, h)


def test_just_beyond_the_fold_and_the_cap_refused():
    table = cmc_table("ht")
    lo, hi = table.fold_h_times_a(table.omega0_min)
    table.phi(table.omega0_min, lo)                   # the fold itself is tabled
    with pytest.raises(PhasefitError, match="first fold in H"):
        table.phi(table.omega0_min, lo - 1e-3)
    with pytest.raises(PhasefitError, match="build's limit"):
        table.phi(MEMBERS["ht"], 0.101)


def test_cli_answers_from_the_table(capsys):
    code = main(["cmc-table", "ht", "--omega0", "0.526452772191", "--h-times-a", "-0.05",
                 "--json"])
    out = json.loads(capsys.readouterr().out)
    table = cmc_table("ht")
    assert code == 0
    assert set(out) >= {"family", "omega0", "c_over_a", "h_times_a", "phi", "sigma",
                        "fold_h_times_a", "phi_accuracy", "sigma_rel_accuracy", "source"}
    assert out["source"] == "table" and out["family"] == "ht"
    assert out["phi"] == table.phi(0.526452772191, -0.05)
    assert out["c_over_a"] == pytest.approx(0.8, abs=1e-9)
    assert out["fold_h_times_a"] == list(table.fold_h_times_a(0.526452772191))
    assert out["phi_accuracy"] == table.accuracy(0.526452772191)[0]
    assert out["phi_accuracy_worst"] == table.phi_accuracy >= out["phi_accuracy"]


@pytest.mark.parametrize("args", [["--omega0", "0.2", "--h-times-a", "0"],
                                  ["--omega0", "0.6", "--h-times-a", "3"]])
def test_cli_out_of_region_is_one_line_and_exit_2(capsys, args):
    code = main(["cmc-table", "ss", *args])
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1 and "CMC table" in err


def _synthetic_branch(h):
    """A branch with a known answer: H·a = 0.2 s + 0.2 s² (a fold in H at s = −0.5,
    H·a = −0.05), φ = 0.5 + 0.01 s + 0.003 s², σ = 2.5 + 0.001 s², and a mesh error
    1.0·h² in φ and H·a and 0.5·h² in σ (exactly what the h² extrapolation removes)."""
    def point(s):
        return [s, 0.2 * s + 0.2 * s * s + h * h, 0.5 + 0.01 * s + 0.003 * s * s + h * h,
                2.5 + 0.001 * s * s + 0.5 * h * h]
    pos = [point(s) for s in np.arange(0.0, 0.4001, 0.02)]
    neg = [point(-s) for s in np.arange(0.0, 0.5201, 0.02)]
    return {"family": "ht", "omega0": 0.6, "positive": {"points": pos, "fold": None,
                                                       "end": "|H·a| > 0.13"},
            "negative": {"points": neg, "fold": point(-0.5), "end": "fold in H"}}


def test_node_values_extrapolate_at_fixed_xi():
    from phasefit.cmc.table_build import XI_NODES, node_values

    v = node_values(_synthetic_branch(0.007), _synthetic_branch(0.014), XI_NODES)
    g = 2 * XI_NODES - XI_NODES ** 2
    # lower side: the fold (exact after extrapolation), ξ relative to it
    assert v["lo"]["kind"] == "fold" and v["lo"]["edge"] == pytest.approx(-0.05, abs=1e-12)
    h = -0.05 * g
    s = (-0.2 + np.sqrt(np.maximum(0.04 + 0.8 * h, 0))) / 0.4   # the root before the fold
    # exact to the cubic splines' rounding (they reproduce these quadratics exactly)
    assert np.allclose(v["lo"]["phi"], 0.5 + 0.01 * s + 0.003 * s * s, atol=1e-10)
    assert np.allclose(v["lo"]["sigma"], 2.5 + 0.001 * s * s, atol=1e-10)
    # upper side: beyond the cap |H·a| = 0.1, so the table stops there
    assert v["hi"]["kind"] == "limit" and v["hi"]["edge"] == 0.1
    s = (-0.2 + np.sqrt(0.04 + 0.8 * 0.1 * g)) / 0.4
    assert np.allclose(v["hi"]["phi"], 0.5 + 0.01 * s + 0.003 * s * s, atol=1e-10)
    # the fine mesh's own error estimate |x(h) − x(2h)|/3, from each mesh's φ at the node's
    # H·a (where its H·a error h² moves the root)
    def phi_on(h):
        r = (-0.2 + np.sqrt(0.04 + 0.8 * (0.1 * g - h * h))) / 0.4
        return 0.5 + 0.01 * r + 0.003 * r * r + h * h
    assert np.allclose(v["hi"]["phi_error"], np.abs(phi_on(0.007) - phi_on(0.014)) / 3,
                       atol=1e-12)
    assert np.allclose(v["hi"]["phi_fine"], phi_on(0.007), atol=1e-10)


def test_written_table_reads_back_and_is_never_overwritten_unasked(tmp_path):
    # write_cmc_table -> read_cmc_table gives the same interpolant (the CSV carries every
    # digit: repr of floats); an existing file is replaced only when asked, and never through
    # a link.
    from phasefit.cmc import cmc_table, read_cmc_table, write_cmc_table
    from phasefit.errors import PhasefitError

    table = cmc_table("ss")
    path = tmp_path / "ss_cmc.csv"
    write_cmc_table(table, path)
    again = read_cmc_table(path)
    w, h = np.array([0.65, 0.8, 0.9]), np.array([-0.05, 0.02, 0.08])
    assert np.array_equal(again.phi(w, h), table.phi(w, h))
    assert np.array_equal(again.sigma(w, h), table.sigma(w, h))
    with pytest.raises(PhasefitError, match="already exists"):
        write_cmc_table(table, path)
    link = tmp_path / "link.csv"
    link.symlink_to(path)
    with pytest.raises(PhasefitError):
        write_cmc_table(table, link, overwrite=True)
    write_cmc_table(table, path, overwrite=True)
    assert [p.name for p in tmp_path.iterdir() if ".tmp" in p.name] == []
