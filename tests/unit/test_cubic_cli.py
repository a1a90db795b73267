"""The cubic surfaces P, D, G on the command line and in the family-name handling."""

import json

import pytest

from phasefit import UnknownFamilyError, cubic_geometry, get_family, get_surface
from phasefit.cli.main import main


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("name, key", [
    ("p", "p"), ("P", "p"), ("Im3m", "p"), ("Im-3m", "p"), ("229", "p"),
    ("d", "d"), ("Pn3m", "d"), ("pn-3m", "d"), ("224", "d"), ("diamond", "d"),
    ("g", "g"), ("G", "g"), ("Ia3d", "g"), ("IA-3D", "g"), ("230", "g"), ("gyroid", "g"),
])
def test_cubic_aliases(name, key):
    assert get_surface(name).key == key


@pytest.mark.parametrize("name", ["ss", "191", "H'-T"])
def test_get_surface_keeps_the_omega0_families(name):
    assert get_surface(name) is get_family(name)


@pytest.mark.parametrize("name", ["p", "Ia3d", "gyroid"])
def test_get_family_refuses_cubic_names_in_one_line(name):
    with pytest.raises(UnknownFamilyError) as info:
        get_family(name)
    message = str(info.value)
    assert "\n" not in message and "no omega0" in message and "ss or ht" in message


def test_family_json(capsys):
    code, out, err = run(capsys, "family", "gyroid", "--json")
    assert code == 0 and err == ""
    d = json.loads(out)
    for key in ("family", "name", "area_over_a2", "euler_characteristic", "sigma", "phi",
                "space_group", "genus", "c_over_a"):
        assert key in d
    g = cubic_geometry("g")
    assert (d["family"], d["name"], d["space_group"], d["space_group_number"]) == (
        "g", "G", "Ia-3d", 230)
    assert d["area_over_a2"] == g.area_over_a2 and abs(d["area_over_a2"] - 3.0914) < 1e-4
    assert (d["euler_characteristic"], d["genus"], d["phi"], d["c_over_a"]) == (-8, 5, 0.5, 1.0)
    assert d["sigma"] == d["area_over_a2"]


@pytest.mark.parametrize("name, chi", [("P", -4), ("Pn3m", -2), ("g", -8)])
def test_family_text_states_units(capsys, name, chi):
    code, out, _ = run(capsys, "family", name)
    assert code == 0
    assert "dimensionless" in out and "edge a" in out
    assert f"chi (Euler characteristic)   {chi}" in out


@pytest.mark.parametrize("argv, fragment", [
    (["family", "p", "--omega0", "0.5"], "has no omega0"),
    (["family", "gyroid", "--omega0", "0.5", "--json"], "has no omega0"),
    (["family", "ss"], "needs --omega0"),
    (["family", "cubic"], "valid names"),
    (["landmarks", "g"], "no omega0"),
    (["table", "d"], "no omega0"),
    (["omega0", "p", "--c-over-a", "0.7"], "no omega0"),
    (["surface", "Im3m", "--omega0", "0.5", "--out", "never.stl"], "no omega0"),
    (["render", "gyroid", "--omega0", "0.5", "--out", "never.png"], "no omega0"),
    (["series", "d", "--omega0", "0.5"], "no omega0"),
    (["cmc", "p", "--omega0", "0.5", "--h-times-a", "0.1"], "no omega0"),
])
def test_commands_refuse_in_one_line(capsys, tmp_path, monkeypatch, argv, fragment):
    monkeypatch.chdir(tmp_path)
    code, out, err = run(capsys, *argv)
    assert code == 2 and out == ""
    assert fragment in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []
