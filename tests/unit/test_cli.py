"""The command-line contract, run in-process through main([...])."""

import json

import pytest

from phasefit import QUANTITIES, compute_member
from phasefit.cli.main import main


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_family_json_keys_and_values(capsys):
    code, out, _ = run(capsys, "family", "S'-S''", "--omega0", "0.5", "--json")
    assert code == 0
    d = json.loads(out)
    assert list(d) == ["family", "omega0", *QUANTITIES]
    assert d["family"] == "ss" and d["omega0"] == 0.5
    m = compute_member("ss", 0.5)
    assert all(d[k] == float(getattr(m, k)) for k in QUANTITIES)


def test_family_table_is_readable_and_states_units(capsys):
    code, out, _ = run(capsys, "family", "191", "--omega0", "0.4")
    assert code == 0
    assert "H'-T" in out and "c/a" in out and "dimensionless" in out


def test_table_csv_has_contract_columns(capsys):
    code, out, _ = run(capsys, "table", "hexagonal", "--csv")
    lines = out.strip().splitlines()
    assert code == 0
    assert lines[0].split(",") == ["omega0", *QUANTITIES]
    assert len(lines) == 1 + 601


def test_landmarks_json(capsys):
    code, out, _ = run(capsys, "landmarks", "P4/mmm", "--json")
    d = json.loads(out)
    assert code == 0
    for key in ("c_over_a_max", "sigma_min", "sigma_max"):
        assert set(d[key]) == {"omega0", "value"}
    assert 0.6 < d["phi_half_omega0"] < 0.7


def test_omega0_json_inverts_c_over_a(capsys):
    code, out, _ = run(capsys, "omega0", "ss", "--c-over-a", "0.7", "--json")
    d = json.loads(out)
    assert code == 0 and set(d) == {"left", "right"}
    for w in d.values():
        assert abs(compute_member("ss", w).c_over_a - 0.7) < 1e-12


@pytest.mark.parametrize("argv, fragment", [
    (["family", "cubic", "--omega0", "0.5"], "valid names"),
    (["family", "ss", "--omega0", "0"], "(0, 1)"),
    (["family", "ss", "--omega0", "1"], "(0, 1)"),
    (["family", "ss", "--omega0", "-0.3"], "(0, 1)"),
    (["family", "ss", "--omega0", "0.99999"], "accuracy target"),
    (["family", "ht", "--omega0", "nan"], "not a finite number"),
    (["family", "ht", "--omega0", "half"], "not a number"),
    (["omega0", "ss", "--c-over-a", "0.9"], "exceeds"),
    (["omega0", "ht", "--c-over-a", "-1"], "positive"),
    (["landmarks", "R-3m", "--json"], "valid names"),
])
def test_bad_input_one_line_error(capsys, argv, fragment):
    code, out, err = run(capsys, *argv)
    assert code == 2 and out == ""
    assert fragment in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_missing_subcommand_and_option(capsys):
    code, _, err = run(capsys, "family", "ss")
    assert code == 2 and err.startswith("phasefit: error:")


def test_no_command_prints_usage(capsys):
    # `phasefit` alone once printed nothing useful; now the usage and every command.
    code, out, err = run(capsys)
    assert code == 2 and out == ""
    assert err.startswith("usage: phasefit")
    for command in ("family", "assess", "surface", "tables"):
        assert command in err


def test_tables_build_out_and_no_overwrite(tmp_path, capsys):
    code, out, _ = run(capsys, "tables", "build", "--out", str(tmp_path), "--quiet")
    assert code == 0 and (tmp_path / "ss.csv").exists() and (tmp_path / "ht.csv").exists()
    before = (tmp_path / "ss.csv").read_text()
    code, _, err = run(capsys, "tables", "build", "--out", str(tmp_path), "--quiet")
    assert code == 2 and "--force" in err
    assert (tmp_path / "ss.csv").read_text() == before


def test_tables_check_reports_worst_error(capsys):
    code, out, _ = run(capsys, "tables", "check", "--samples", "20")
    assert code == 0 and "worst relative interpolation error" in out and "OK" in out


def test_figures_written_and_not_overwritten(tmp_path, capsys):
    code, out, _ = run(capsys, "figures", "--out", str(tmp_path))
    names = sorted(p.name for p in tmp_path.iterdir() if p.suffix == ".png")
    assert code == 0
    assert names == ["fig4_c_over_a.png", "fig5_vertices.png", "fig6_sigma.png", "fig7_phi.png"]
    # A folder of phasefit's own: the figures and the manifest listing them, nothing else.
    manifest = json.loads((tmp_path / "phasefit-manifest.json").read_text())
    assert sorted(manifest["files"]) == names and manifest["command"] == "figures"
    assert sorted(p.name for p in tmp_path.iterdir()) == names + ["phasefit-manifest.json"]
    # Real pictures, not just PNG headers: decodable, of a plausible size, and not blank.
    import matplotlib.image as mpimg

    for n in names:
        img = mpimg.imread(tmp_path / n)
        assert img.shape[0] > 200 and img.shape[1] > 200 and img[..., :3].std() > 0.05, n
    code, _, err = run(capsys, "figures", "--out", str(tmp_path))
    assert code == 2 and "--force" in err


def test_unwritable_and_invalid_outputs_give_one_line_errors(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    for argv in (["tables", "build", "--out", str(blocker), "--quiet"],
                 ["figures", "--out", str(blocker / "sub")],
                 ["tables", "check", "--samples", "0"]):
        code, out, err = run(capsys, *argv)
        assert code == 2, argv
        assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
