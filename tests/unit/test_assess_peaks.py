"""`phasefit assess --peaks`: each family judged on its own indexed cell, with the peak
evidence in the Bayes factor, through the CLI.

The peaks are synthetic: the first lines of a tetragonal cell that is an S'-S'' member
(ω0 = 0.35, a = 10 nm, c = a c/a(ω0)), with the member's φ_apolar, so S'-S'' fits. The
references are computed here by a second route: the indexing itself
(:func:`phasefit.scattering.family_cells` of :func:`phasefit.scattering.index_peaks` on the same
numbers) and the exact grid evidence of each family with that cell
(:class:`phasefit.inference.likelihood.FamilyModel`), which is what ``assess`` reports as the
Bayes factor. Adding the peak term is exact arithmetic, so the reported log10 Bayes factor
must equal the sum to rounding (1e-6 allows for the JSON round trip and the sums of
~1e2-sized logs).
"""

import json

import numpy as np
import pytest

from phasefit import compute_member
from phasefit.cli.main import main
from phasefit.inference.likelihood import FamilyModel, Observation
from phasefit.inference.samples_csv import read_samples
from phasefit.scattering import LATTICES, family_cells, get_lattice, index_peaks, synthetic_peaks
from tests import reference_evidence

FAST = ["--walkers", "16", "--max-steps", "1000", "--calibration-sims", "50", "--no-plots"]
OMEGA0, A = 0.35, 10.0


def _r(x):
    """A float written so that it reads back exactly."""
    return repr(float(x))


def _truth():
    m = compute_member("ss", OMEGA0)
    return m.c_over_a, m.phi         # S'' apolar: φ_apolar = φ of the second labyrinth


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    """The peak list (T1: the tetragonal cell; ONE: a single peak) and the samples CSVs."""
    root = tmp_path_factory.mktemp("peaks")
    ratio, phi = _truth()
    q, e, _, _ = synthetic_peaks(get_lattice("tetragonal"), (A, A * ratio), 10, 0.002,
                                 np.random.default_rng(1))
    lines = ["sample,q,q_err,unit"] + [f"T1,{_r(x)},{_r(y)},nm^-1" for x, y in zip(q, e)]
    lines.append("ONE,1.0,0.002,nm^-1")
    (root / "peaks.csv").write_text("\n".join(lines) + "\n")
    (root / "unknown.csv").write_text(f"sample,lattice,phi_apolar,phi_err\n"
                                      f"T1,unknown,{_r(phi)},0.01\n")
    return root, q, e, phi


def _assess(capsys, path, out, *extra):
    code = main(["assess", str(path), "--out", str(out), *FAST, *extra])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def _log_z(family, cell, phi):
    obs = Observation(cell["a"], cell["a_err"], cell["c"], cell["c_err"], cell["ac_corr"],
                      phi, 0.01)
    return FamilyModel(family, obs).grid_posterior().log_evidence, FamilyModel(family, obs)


@pytest.fixture(scope="module")
def with_peaks(data):
    root, *_ = data
    code = main(["assess", str(root / "unknown.csv"), "--peaks", str(root / "peaks.csv"),
                 "--out", str(root / "rep_peaks"), "--json", *FAST])
    assert code == 0
    return json.loads((root / "rep_peaks" / "summary.json").read_text())["samples"][0]


def test_bayes_factor_adds_the_peak_evidence(data, with_peaks, capsys):
    root, q, e, phi = data
    cells = family_cells(index_peaks(q, e, LATTICES, "T1"))      # the independent route
    tet, hexa = cells["tetragonal"], cells["hexagonal"]
    z_ss, _ = _log_z("ss", tet, phi)
    z_ht, _ = _log_z("ht", hexa, phi)
    expected = (z_ss + tet["log_peak_evidence"] - z_ht - hexa["log_peak_evidence"]) / np.log(10)
    assert with_peaks["log10_bayes_factor_ss_ht"] == pytest.approx(expected, abs=1e-6)
    # The peaks of a tetragonal cell index as hexagonal much worse: the peak term favours
    # S'-S'' by itself.
    assert tet["log_peak_evidence"] - hexa["log_peak_evidence"] > 10

    # Without peaks, the same phi and the tetragonal cell typed into the CSV for both
    # families: the assess output equals the grid route, and is less in favour of S'-S''.
    (root / "cell.csv").write_text(
        f"sample,lattice,a,a_err,c,c_err,ac_corr,phi_apolar,phi_err\n"
        f"T1,unknown,{_r(tet['a'])},{_r(tet['a_err'])},{_r(tet['c'])},{_r(tet['c_err'])},"
        f"{_r(tet['ac_corr'])},{_r(phi)},0.01\n")
    code, _, _ = _assess(capsys, root / "cell.csv", root / "rep_cell")
    assert code == 0
    plain = json.loads((root / "rep_cell" / "summary.json").read_text())["samples"][0]
    z_ht_tet, _ = _log_z("ht", tet, phi)
    assert plain["log10_bayes_factor_ss_ht"] == pytest.approx((z_ss - z_ht_tet) / np.log(10),
                                                              abs=1e-6)
    assert "cell_from_peaks" not in plain["results"][0]
    assert with_peaks["log10_bayes_factor_ss_ht"] > plain["log10_bayes_factor_ss_ht"] + 3


def test_each_family_uses_its_refined_cell(data, with_peaks):
    root, q, e, phi = data
    ix = index_peaks(q, e, LATTICES, "T1")
    refined = {s.lattice.name: s for s in ix.solutions}
    assert with_peaks["measured"]["a"] is None and "peaks" in with_peaks["measured"]["cell_source"]
    for res, lattice in zip(with_peaks["results"], ("tetragonal", "hexagonal")):
        used, sol = res["cell_from_peaks"], refined[lattice]
        assert used["lattice"] == lattice
        for key in ("a", "a_err", "c", "c_err", "ac_corr"):
            assert used[key] == pytest.approx(getattr(sol, key), rel=1e-12, abs=1e-15), key
        # The family was fitted to that cell: its best-fit chi2 is the model's with the cell.
        _, model = _log_z(res["family"], used, phi)
        assert res["best_fit"]["chi2"] == pytest.approx(model.best_fit()["chi2"], rel=1e-9,
                                                        abs=1e-9)
    assert with_peaks["results"][0]["verdict"] == "consistent"


def test_terminal_and_summary_state_the_cell(data, with_peaks):
    root, *_ = data
    md = (root / "rep_peaks" / "summary.md").read_text()
    assert "Cell from the peaks, indexed as tetragonal (P4/mmm): a = " in md
    assert "Cell from the peaks, indexed as hexagonal (P6/mmm): a = " in md
    assert "exact grid evidence with the peak evidence" in md


def test_sample_without_peaks_is_a_row_error(data, capsys):
    root, *_ = data
    path = root / "missing.csv"
    path.write_text("sample,lattice,phi_apolar,phi_err\nNOPE,unknown,0.42,0.01\n")
    code, out, err = _assess(capsys, path, root / "rep_missing", "--peaks",
                             str(root / "peaks.csv"))
    assert code == 2 and out == ""
    assert "line 2 (sample 'NOPE')" in err and "no peaks for this sample" in err
    assert "Traceback" not in err
    assert not (root / "rep_missing").exists()


def test_family_whose_lattice_does_not_index_is_a_row_error(data, capsys):
    root, *_ = data
    path = root / "one.csv"
    path.write_text("sample,lattice,phi_apolar,phi_err\nONE,hexagonal,0.42,0.01\n")
    code, out, err = _assess(capsys, path, root / "rep_one", "--peaks", str(root / "peaks.csv"))
    assert code == 2 and out == ""
    assert "sample 'ONE'" in err and "do not index as hexagonal (P6/mmm)" in err
    assert "H'-T" in err
    assert not (root / "rep_one").exists()


def test_keep_going_assesses_the_others_and_overrides_the_csv_cell(data, capsys):
    root, q, e, phi = data
    path = root / "mixed.csv"
    # T1 with a wrong cell in the CSV (overridden by the peaks), NOPE without peaks.
    path.write_text(f"sample,lattice,a,a_err,c,c_err,phi_apolar,phi_err\n"
                    f"NOPE,tetragonal,,,,,0.42,0.01\n"
                    f"T1,tetragonal,20,0.1,15,0.1,{_r(phi)},0.01\n")
    code, _, err = _assess(capsys, path, root / "rep_mixed", "--peaks", str(root / "peaks.csv"),
                           "--keep-going")
    assert code == 1
    assert "no peaks for this sample" in err and "are not used" in err and "'T1'" in err
    data_out = json.loads((root / "rep_mixed" / "summary.json").read_text())
    assert [s["sample"] for s in data_out["samples"]] == ["T1"]
    assert data_out["skipped_rows"][0]["sample"] == "NOPE"
    cell = data_out["samples"][0]["results"][0]["cell_from_peaks"]
    assert cell["a"] == pytest.approx(family_cells(index_peaks(q, e))["tetragonal"]["a"],
                                      rel=1e-12)


def test_reading_rows_without_a_cell(tmp_path):
    path = tmp_path / "s.csv"
    path.write_text("sample,lattice,a,a_err,c,c_err,phi_apolar,phi_err\n"
                    "E,unknown,,,,,0.4,0.01\nP,unknown,10,0.1,,0.1,0.4,0.01\n")
    samples, errors = read_samples(path, cell_from_peaks=True)
    assert [s.sample for s in samples] == ["E"] and samples[0].a is None
    assert len(errors) == 1 and "'c': missing value" in errors[0].message   # partial cell
    # Without --peaks the cell stays required.
    samples, errors = read_samples(path)
    assert not samples and len(errors) == 2


def test_unreadable_peaks_file_stops_before_anything(data, capsys):
    root, *_ = data
    code, out, err = _assess(capsys, root / "unknown.csv", root / "rep_nofile", "--peaks",
                             str(root / "absent.csv"))
    assert code == 2 and out == "" and "--peaks" in err and "absent.csv" in err
    assert "Traceback" not in err and not (root / "rep_nofile").exists()


def test_plane_plot_marks_each_familys_cell(data):
    """The plane figure puts one measured point per family, at that family's cell's c/a."""
    import matplotlib

    matplotlib.use("Agg")
    from phasefit.inference import SampleAssessment, with_peak_cells
    from phasefit.report.plots import plot_plane

    root, q, e, phi = data
    cells = family_cells(index_peaks(q, e))
    sample = read_samples(root / "unknown.csv", cell_from_peaks=True)[0][0]
    judged = with_peak_cells(sample, cells, "peaks.csv")
    fig = plot_plane(SampleAssessment(sample=judged, results=[]))
    marks = [line.get_ydata()[0] for line in fig.axes[0].lines if line.get_marker() == "+"]
    expected = [cells[n]["c"] / cells[n]["a"] for n in ("tetragonal", "hexagonal")]
    assert marks == pytest.approx(expected, rel=1e-12)


def test_peaks_from_several_sources(data, capsys):
    # T1's peaks as a q list (nm^-1) and the same peaks as T2's d list in Å (d = 2 pi / q,
    # 1 Å = 0.1 nm): with --peaks given twice each sample takes its cell from its own
    # source, and the two cells agree (to the 7 digits of the d list).
    root, q, e, phi = data
    d_list = root / "peaks_d.csv"
    d_list.write_text("sample,d,d_err,unit\n" + "".join(
        f"T2,{20 * np.pi / x:.7f},{20 * np.pi * y / x ** 2:.7f},Å\n" for x, y in zip(q, e)),
        encoding="utf-8")
    path = root / "two.csv"
    path.write_text(f"sample,lattice,phi_apolar,phi_err\nT1,tetragonal,{_r(phi)},0.01\n"
                    f"T2,tetragonal,{_r(phi)},0.01\n")
    code, out, err = _assess(capsys, path, root / "rep_two", "--json", "--peaks",
                             str(root / "peaks.csv"), "--peaks", str(d_list))
    assert code == 0, err
    t1, t2 = (s["results"][0]["cell_from_peaks"] for s in json.loads(out)["samples"])
    assert t1["source"] == str(root / "peaks.csv") and t2["source"] == str(d_list)
    for key in ("a", "c"):
        assert t2[key] == pytest.approx(t1[key], rel=1e-6), key
    # A sample named in two sources: its peaks are not merged; one line, nothing written.
    d_list.write_text(d_list.read_text(encoding="utf-8").replace("T2,", "T1,"), encoding="utf-8")
    code, out, err = _assess(capsys, path, root / "rep_twice", "--peaks",
                             str(root / "peaks.csv"), "--peaks", str(d_list))
    assert code == 2 and out == "" and not (root / "rep_twice").exists()
    assert err.count("\n") == 1 and "--peaks" in err and "'T1' appears twice" in err


# -- the prior on a is shared: it cancels in the Bayes factor -------------------------------
def test_a_prior_is_one_density_whichever_cell_it_is_evaluated_on():
    # Two families judged on cells of different a (7 nm tetragonal, 9 nm hexagonal, as the
    # peaks of one sample index): the prior on a must be the same function of a for both,
    # or its ratio (before: 1/(1.5 a_obs) each, so ln(9/7)) enters the Bayes factor.
    ss = FamilyModel("ss", Observation(7.0, 0.01, 7.8, 0.01, 0.3, 0.45, 0.01))
    ht = FamilyModel("ht", Observation(9.0, 0.01, 7.0, 0.01, -0.2, 0.45, 0.01))
    a = np.array([1e-3, 2.0, 7.0, 9.0, 50.0, 1e6, 5e-4, 2e6])
    assert np.array_equal(ss.log_prior_a(a), ht.log_prior_a(a))
    assert np.all(np.isfinite(ss.log_prior_a(a[:6]))) and np.all(np.isneginf(ss.log_prior_a(a[6:])))
    assert ss._log_prior == ht._log_prior
    # The joint density at the same (ω0, a) differs only by the likelihood, not the prior.
    theta = np.array([[0.4, 8.0], [-0.6, 8.0]])
    for m in (ss, ht):
        log_lik = m.log_probability(theta) - m.log_prior_a(8.0) - m.log_prior_omega0(0.4)
        assert np.all(np.isfinite(log_lik))


def test_bayes_factor_with_peaks_is_the_ratio_of_likelihood_integrals(data, with_peaks):
    # Independent route (tests/reference_evidence.py): each family's evidence on its own
    # indexed cell by quad over ω0, a integrated out by a change of variables, with no a prior
    # (a shared constant cancels). The tetragonal and hexagonal cells of these peaks have
    # different a, so a prior centred on each family's a (as before) shifted log10 B by
    # log10(a_HT / a_SS); a shared prior leaves B the ratio of the likelihood integrals
    # (tolerance 1e-6 in log10: the grid and quad agree to ~1e-11, the JSON rounds).
    _, q, e, phi = data
    cells = family_cells(index_peaks(q, e, LATTICES, "T1"))
    tet, hexa = cells["tetragonal"], cells["hexagonal"]
    assert abs(np.log10(hexa["a"] / tet["a"])) > 0.01     # the centrings differ

    def obs(cell):
        return Observation(cell["a"], cell["a_err"], cell["c"], cell["c_err"], cell["ac_corr"],
                           phi, 0.01)

    ln_b = (reference_evidence.log_evidence("ss", obs(tet)) + tet["log_peak_evidence"]
            - reference_evidence.log_evidence("ht", obs(hexa)) - hexa["log_peak_evidence"])
    assert with_peaks["log10_bayes_factor_ss_ht"] == pytest.approx(ln_b / np.log(10), abs=1e-6)


def test_bayes_factor_without_peaks_is_unchanged_by_the_shared_a_prior():
    # Without --peaks both families see the same measured a, so the former prior, uniform on
    # [a_obs/2, 2 a_obs], was already shared and cancelled: the Bayes factor under it and under
    # the fixed range agree to rounding (both priors hold the whole likelihood of a).
    obs = Observation(10.9709, 0.03, 8.6040, 0.03, 0.0, 0.4758, 0.01)      # example S4
    old = [FamilyModel(f, obs, a_prior_range=(obs.a / 2, 2 * obs.a)).grid_posterior()
           for f in ("ss", "ht")]
    new = [FamilyModel(f, obs).grid_posterior() for f in ("ss", "ht")]
    ln_b_old = old[0].log_evidence - old[1].log_evidence
    ln_b_new = new[0].log_evidence - new[1].log_evidence
    assert ln_b_new == pytest.approx(ln_b_old, abs=1e-10)
    assert np.allclose(old[0].density, new[0].density, rtol=1e-10, atol=0)
