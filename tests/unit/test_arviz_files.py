"""The ArviZ posterior files of ``phasefit assess`` (chains/<sample>_<family>.nc).

References: the chains CSV written beside each file (the same chain, printed with 12
significant digits, so the two agree to 5e-12 relative: ``rtol=1e-11``); the model's own
log-probability at the chain's positions (``lp``, recomputed: it must equal emcee's stored
value to rounding, ``rtol=1e-12``); and, for the layout, a synthetic chain whose every value
names its own step and walker.
"""

import json
import sys
import warnings

import numpy as np
import pytest

from phasefit.cli.main import main
from phasefit.report import CHAIN_VARIABLES, ChainVariable, write_chain_csv, write_inference_data

HEADER = "sample,lattice,a,a_err,c,c_err,phi_apolar,phi_err"
FAST = ["--no-plots", "--max-steps", "30", "--walkers", "8", "--calibration-sims", "20",
        "--seed", "3"]


def _arviz():
    """ArviZ, imported quietly (0.2x warns about its coming 1.0 on import, and the suite
    turns warnings into errors); the test is skipped where the extra is missing."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FutureWarning)
        return pytest.importorskip("arviz")


def _csv(tmp_path, rows):
    path = tmp_path / "in.csv"
    path.write_text(HEADER + "\n" + "\n".join(rows) + "\n", encoding="utf-8")
    return path


def _assess(capsys, *argv):
    code = main(["assess", *map(str, argv)])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_nc_holds_the_csv_chain_with_groups_dims_and_attrs(capsys, tmp_path):
    az = _arviz()
    import pandas as pd

    rep = tmp_path / "rep"
    path = _csv(tmp_path, ["S1,tetragonal,10.97,0.03,8.60,0.03,0.476,0.01"])
    code, _, err = _assess(capsys, path, "--out", rep, "--arviz", *FAST)
    assert code == 0, err
    files = json.loads((rep / "summary.json").read_text())["files"]["S1"]
    manifest = json.loads((rep / "phasefit-manifest.json").read_text())["files"]
    for family in ("ss",):
        nc, csv = f"chains/S1_{family}.nc", f"chains/S1_{family}.csv"
        assert nc in files and nc in manifest and manifest[nc] == (rep / nc).stat().st_size
        idata = az.from_netcdf(rep / nc)
        post, stats = idata.posterior, idata.sample_stats
        assert set(post.data_vars) == {"omega0", "second_labyrinth_apolar", "a_nm"}
        assert set(stats.data_vars) == {"lp"}
        table = pd.read_csv(rep / csv)
        walkers, steps = table.walker.max() + 1, table.step.max() + 1
        assert walkers == 8
        for ds in (post, stats):
            assert dict(ds.sizes) == {"chain": walkers, "draw": steps}
            assert ds.attrs["family"] == family and ds.attrs["sample"] == "S1"
            assert ds.attrs["phasefit_version"] and int(ds.attrs["run_seed"]) == 3
            assert int(ds.attrs["seed"]) > 0
        for name in post.data_vars:
            assert post[name].dims == ("chain", "draw")
            # CSV rows run step-major, walker-minor: reshape to (step, walker), transpose.
            expected = table[name].to_numpy().reshape(steps, walkers).T
            np.testing.assert_allclose(post[name].values, expected, rtol=1e-11, atol=0)
        assert post["a_nm"].attrs["units"] == "nm" and post["omega0"].attrs["units"] == "1"
        assert set(np.unique(post["second_labyrinth_apolar"].values)) <= {0, 1}
        assert np.all(np.isfinite(stats["lp"].values))


def test_lp_is_the_model_log_probability_at_the_draws(tmp_path):
    # An independent route to lp: the model itself at the stored positions.
    from phasefit.inference import AssessOptions, assess_family
    from phasefit.inference.assess import _observation
    from phasefit.inference.likelihood import FamilyModel
    from phasefit.inference.samples_csv import Sample

    az = _arviz()
    sample = Sample(sample="b", line=2, lattice="ss", families=("ss",), a=10.0, a_err=0.05,
                    c=7.0, c_err=0.05, ac_corr=0.0, phi_apolar=0.5, phi_err=0.02,
                    phi_given="phi_apolar")
    options = AssessOptions(walkers=8, max_steps=30, calibration_sims=10)
    r = assess_family(sample, "ss", options, seed=11)
    path = tmp_path / "b_ss.nc"
    write_inference_data(path, r.chain, r.log_prob, {"family": "ss", "sample": "b"})
    idata = az.from_netcdf(path)
    x = np.where(idata.posterior["second_labyrinth_apolar"].values == 1, 1.0, -1.0) * \
        idata.posterior["omega0"].values
    theta = np.stack([x.ravel(), idata.posterior["a_nm"].values.ravel()], axis=-1)
    model = FamilyModel("ss", _observation(sample))
    np.testing.assert_allclose(idata.sample_stats["lp"].values.ravel(),
                               model.log_probability(theta), rtol=1e-12, atol=1e-12)


def test_layout_puts_each_walker_on_a_chain_and_each_step_on_a_draw(tmp_path):
    xr = pytest.importorskip("xarray")
    pytest.importorskip("h5netcdf")
    steps, walkers = 5, 3
    s, w = np.meshgrid(np.arange(steps), np.arange(walkers), indexing="ij")
    # x = +-(0.1 + step/100 + walker/1000): every value names its step and walker.
    x = (0.1 + s / 100 + w / 1000) * np.where(w % 2 == 0, 1, -1)
    chain = np.stack([x, 10 + s + w / 10], axis=-1)
    write_inference_data(tmp_path / "c.nc", chain, -(s + 10.0 * w), {"sample": "c"})
    post = xr.open_dataset(tmp_path / "c.nc", group="posterior", engine="h5netcdf")
    stats = xr.open_dataset(tmp_path / "c.nc", group="sample_stats", engine="h5netcdf")
    for walker in range(walkers):
        for step in range(steps):
            point = {"chain": walker, "draw": step}
            assert post["omega0"].isel(point).item() == pytest.approx(
                0.1 + step / 100 + walker / 1000, abs=1e-15)
            assert post["second_labyrinth_apolar"].isel(point).item() == (walker % 2 == 0)
            assert post["a_nm"].isel(point).item() == pytest.approx(10 + step + walker / 10)
            assert stats["lp"].isel(point).item() == -(step + 10.0 * walker)
    post.close()
    stats.close()


def test_a_new_chain_variable_reaches_both_files(tmp_path, monkeypatch):
    # A later model samples a third coordinate (e.g. H*a): one row of the table adds it to
    # the CSV and to the posterior group; a chain without it leaves it out of both.
    xr = pytest.importorskip("xarray")
    pytest.importorskip("h5netcdf")
    import phasefit.report.chains as chains

    extra = ChainVariable("h_times_a", 2, np.asarray, "%.12g", "float64", {"units": "1"})
    monkeypatch.setattr(chains, "CHAIN_VARIABLES", CHAIN_VARIABLES + (extra,))
    rng = np.random.default_rng(0)
    chain = rng.uniform(0.1, 0.9, size=(4, 2, 3))
    write_chain_csv(tmp_path / "c.csv", chain)
    write_inference_data(tmp_path / "c.nc", chain, np.zeros((4, 2)), {})
    header = (tmp_path / "c.csv").read_text().splitlines()[0]
    assert header == "step,walker,omega0,second_labyrinth_apolar,a_nm,h_times_a"
    with xr.open_dataset(tmp_path / "c.nc", group="posterior", engine="h5netcdf") as post:
        np.testing.assert_array_equal(post["h_times_a"].values, chain[..., 2].T)
    write_chain_csv(tmp_path / "d.csv", chain[..., :2])
    assert (tmp_path / "d.csv").read_text().splitlines()[0] == \
        "step,walker,omega0,second_labyrinth_apolar,a_nm"


def test_arviz_requested_but_missing_is_one_line_and_exit_2(capsys, tmp_path, monkeypatch):
    # None in sys.modules is how Python marks a module that cannot be imported.
    monkeypatch.setitem(sys.modules, "arviz", None)
    rep = tmp_path / "rep"
    code, out, err = _assess(capsys, _csv(tmp_path, ["S1,tetragonal,10,0.05,7.5,0.05,0.45,0.02"]),
                             "--out", rep, "--arviz", *FAST)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and 'pip install "phasefit[arviz]"' in err
    assert "Traceback" not in err and not rep.exists()


def test_without_the_extra_no_nc_and_one_note_in_the_report(capsys, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "arviz", None)
    rep = tmp_path / "rep"
    rows = [f"S{i},tetragonal,10,0.05,7.5,0.05,0.45,0.02" for i in (1, 2)]
    code, _, err = _assess(capsys, _csv(tmp_path, rows), "--out", rep, *FAST)
    assert code == 0, err
    assert sorted(p.name for p in (rep / "chains").iterdir()) == ["S1_ss.csv", "S2_ss.csv"]
    entry = json.loads((rep / "summary.json").read_text())["posterior_files"]
    assert entry["written"] is False and entry["reason"].startswith("arviz")
    assert 'not installed (pip install "phasefit[arviz]"' in entry["reason"]
    md = (rep / "summary.md").read_text()
    assert md.count("no ArviZ posterior files") == 1          # once, not per sample
    assert err.count("no ArviZ posterior files") == 1


def test_no_arviz_writes_no_nc_even_with_the_extra(capsys, tmp_path):
    rep = tmp_path / "rep"
    code, _, err = _assess(capsys, _csv(tmp_path, ["S1,tetragonal,10,0.05,7.5,0.05,0.45,0.02"]),
                           "--out", rep, "--no-arviz", *FAST)
    assert code == 0, err
    assert [p.name for p in (rep / "chains").iterdir()] == ["S1_ss.csv"]
    entry = json.loads((rep / "summary.json").read_text())["posterior_files"]
    assert entry["written"] is False and entry["reason"] == "not requested (--no-arviz)"
