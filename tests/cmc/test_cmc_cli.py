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
def test_default_companion_is_the_mesh_solver_within_its_stated_accuracy(capsys, family, h):
    code = main(["cmc", family, "--omega0", MEMBERS[family], "--h-times-a", h, "--json"])
    out = json.loads(capsys.readouterr().out)
    ref = next(r for r in reference_rows(family) if r["h_times_a"] == h)
    assert code == 0 and out["solver"] == "mesh" and out["converged"]
    # Stated accuracy of the default (0.007 a and 0.014 a, Richardson in h²): φ within 2e-5
    # and σ within 1e-5 relative; measured 1.0e-5 / 3e-8 (ht +0.1) and 9e-7 / 2e-7 (ss −0.1).
    assert out["phi"] == pytest.approx(float(ref["phi"]), abs=2e-5)
    assert out["sigma"] == pytest.approx(float(ref["sigma"]), rel=1e-5)
    assert out["h_times_a"] == pytest.approx(float(h), abs=1e-12)
    # The welded unit cell of the solved piece is genus 4 (χ = −6 per cell), type B.
    assert (out["chi_per_cell"], out["label"]) == (-6, "B")
    assert 0 < out["phi_error_estimate"] < 1e-3


@pytest.mark.parametrize("extra", [["--scan", "0", "0.1"], ["--h-times-a", "0.1", "--label", "M1"],
                                   ["--h-times-a", "0.1", "--cell", "constant-phi"]])
def test_mesh_solver_refuses_what_only_the_fourier_solver_does(capsys, extra):
    code = main(["cmc", "ht", "--omega0", "0.5", "--solver", "mesh", *extra])
    err = capsys.readouterr().err
    assert code == 2 and "needs --solver fourier" in err and len(err.splitlines()) == 1
