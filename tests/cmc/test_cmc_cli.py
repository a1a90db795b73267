"""`phasefit cmc` through main([...]): the exact-mesh solver by default, the Fourier one on demand.

Reference: tests/data/cmc_reference.csv, the exact-mesh solver on meshes of 0.01, 0.005 and
0.0025 a with h² extrapolation (own error ≤ 6e-6 in φ at these points). The Fourier solver is
held to the same file in test_fourier_solver.py, so the two solvers are held to each other.
"""

import json

import pytest

from phasefit.cli import main

from . import reference_rows

MEMBERS = {"ht": "0.526452772191", "ss": "0.771393713348"}


@pytest.mark.parametrize("family, h", [("ht", "0.10"), ("ss", "-0.10")])
def test_default_companion_is_the_mesh_solver_within_its_stated_accuracy(capsys, tmp_path,
                                                                         family, h):
    folder = tmp_path / "companion"
    code = main(["cmc", family, "--omega0", MEMBERS[family], "--h-times-a", h, "--json",
                 "--out", str(folder)])
    out = json.loads(capsys.readouterr().out)
    # --out is a folder of phasefit's own: the printed result, the cell mesh and the
    # manifest listing both (tests/unit/test_safe_writes.py: links and user folders refused).
    assert json.loads((folder / "cmc.json").read_text()) == out
    assert (folder / "cell.stl").stat().st_size > 84                 # header, count, faces
    manifest = json.loads((folder / "phasefit-manifest.json").read_text())
    assert sorted(manifest["files"]) == ["cell.stl", "cmc.json"]
    assert manifest["command"] == "cmc" and manifest["h_times_a"] == float(h)
    assert sorted(p.name for p in folder.iterdir()) == ["cell.stl", "cmc.json",
                                                        "phasefit-manifest.json"]
    ref = next(r for r in reference_rows(family) if r["h_times_a"] == h)
    assert code == 0 and out["solver"] == "mesh"
    # phi is the h² extrapolation x + (x − x_coarse)/3 of the finer mesh's x, whose error
    # estimate is |x − x_coarse|/3: the two differ by exactly that estimate.
    assert abs(out["phi"] - out["phi_finest_mesh"]) == pytest.approx(
        out["phi_finest_mesh_error_estimate"], rel=1e-9)
    # Accuracy target of the default (docs/cmc.md): φ within 2e-5 of the refined reference
    # (measured here 1.0e-5 for ht +0.1 and 9e-7 for ss −0.1; the finer mesh alone is off by
    # 1.3e-5 and 3.1e-5). σ: the reference's own error is up to 1.6e-6 relative; measured 3e-8
    # and 2e-7.
    assert out["phi"] == pytest.approx(float(ref["phi"]), abs=2e-5)
    assert out["sigma"] == pytest.approx(float(ref["sigma"]), rel=2e-6)
    # The welded unit cell of the solved piece is genus 4 (χ = −6 per cell), type B.
    assert (out["chi_per_cell"], out["label"]) == (-6, "B")


@pytest.mark.parametrize("extra, message", [
    (["--scan", "0", "0.1"], "needs --solver fourier"),
    (["--h-times-a", "0.1", "--label", "M1"], "needs --solver fourier"),
    (["--h-times-a", "0.1", "--cell", "constant-phi"], "needs --solver fourier"),
    (["--h-times-a", "0.1", "--terms", "24"], "needs --solver fourier"),
    (["--h-times-a", "0.1", "--ds", "0.2"], "needs --solver fourier"),
])
def test_mesh_solver_refuses_what_only_the_fourier_solver_does(capsys, extra, message):
    code = main(["cmc", "ht", "--omega0", "0.5", "--solver", "mesh", *extra])
    err = capsys.readouterr().err
    assert code == 2 and message in err and len(err.splitlines()) == 1


def test_fourier_solver_refuses_the_mesh_edge_length(capsys):
    code = main(["cmc", "ht", "--omega0", "0.5", "--h-times-a", "0.1", "--solver", "fourier",
                 "--edge-length", "0.01"])
    err = capsys.readouterr().err
    assert code == 2 and "--edge-length is an option of the exact-mesh solver" in err


def test_help_states_the_solver_default_edge_length(capsys):
    # The help text is built without importing the solver (fast `phasefit --help`), so it
    # spells the default out: it must be the solver's own.
    from phasefit.cmc import COMPANION_EDGE_LENGTH

    with pytest.raises(SystemExit):
        main(["cmc", "--help"])
    out = " ".join(capsys.readouterr().out.split())
    assert f"default {COMPANION_EDGE_LENGTH:g}, phasefit.cmc.COMPANION_EDGE_LENGTH" in out
