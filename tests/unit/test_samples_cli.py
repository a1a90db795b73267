"""Bad input to `phasefit assess`: each case through the CLI, with file, line and column."""

import json

import pytest

from phasefit.cli.main import main
from phasefit.inference.samples_csv import read_samples, tanford_chain
from phasefit.scattering import LATTICES

HEADER = "sample,lattice,a,a_err,c,c_err,phi_apolar,phi_err"
GOOD = "G1,tetragonal,10.0,0.05,7.5,0.05,0.45,0.02"


def write(tmp_path, text, name="in.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


def assess(capsys, tmp_path, path, *extra):
    out = tmp_path / "report"
    code = main(["assess", str(path), "--out", str(out), "--no-plots", *extra])
    captured = capsys.readouterr()
    return code, captured.out, captured.err, out


@pytest.mark.parametrize("body, fragments", [
    (f"{HEADER}\nB1,tetragonal,abc,0.05,7.5,0.05,0.45,0.02", ["line 2", "'B1'", "'a'", "expected a number", "'abc'"]),
    (f"{HEADER}\nB1,tetragonal,-10,0.05,7.5,0.05,0.45,0.02", ["line 2", "'a'", "> 0"]),
    (f"{HEADER}\nB1,tetragonal,10,0.05,7.5,0,0.45,0.02", ["line 2", "'c_err'", "> 0"]),
    (f"{HEADER}\nB1,tetragonal,10,0.05,7.5,0.05,1.2,0.02", ["'phi_apolar'", "(0, 1)"]),
    (f"{HEADER}\nB1,tetragonal,10,0.05,7.5,0.05,0,0.02", ["'phi_apolar'", "(0, 1)"]),
    (f"{HEADER}\nB1,tetragonal,10,0.05,,0.05,0.45,0.02", ["'c'", "missing value"]),
    (f"{HEADER}\nB1,tetragonal,10,0.05,7.5,0.05,0.45,nan", ["'phi_err'", "finite"]),
    (f"{HEADER}\nB1,tetragnal,10,0.05,7.5,0.05,0.45,0.02", ["'lattice'", "did you mean 'tetragonal'"]),
    (f"{HEADER}\n{GOOD}\nG1,hexagonal,10,0.05,7.5,0.05,0.45,0.02", ["line 3", "duplicate id 'G1'", "line 2"]),
    (f"{HEADER}\nB1,tetragonal,10,0.05,7.5,0.05,0.45", ["line 2", "expected 8", "found 7"]),
    (f"{HEADER},unit\nB1,tetragonal,10,0.05,7.5,0.05,0.45,0.02,furlong", ["'unit'", "furlong", "nm"]),
    (f"{HEADER},ac_corr\nB1,tetragonal,10,0.05,7.5,0.05,0.45,0.02,1.5", ["'ac_corr'", "(-1, 1)"]),
    (f"{HEADER},chain_volume\nB1,tetragonal,10,0.05,7.5,0.05,0.45,0.02,0.4", ["'chain_length'", "missing"]),
    (f"{HEADER},chain_carbons\nB1,tetragonal,10,0.05,7.5,0.05,0.45,0.02,12.5", ["'chain_carbons'", "whole number"]),
])
def test_bad_row(capsys, tmp_path, body, fragments):
    path = write(tmp_path, body + "\n")
    code, out, err, report = assess(capsys, tmp_path, path)
    assert code == 2 and out == ""
    assert str(path) in err
    for fragment in fragments:
        assert fragment in err, fragment
    assert "Traceback" not in err
    assert not report.exists()          # nothing written by default


@pytest.mark.parametrize("body, fragments", [
    ("", ["empty"]),
    ("sample,lattice,a,a_err,c,c_err,phi_apolar,phi_er\n" + GOOD, ["line 1", "'phi_er'", "did you mean 'phi_err'"]),
    ("sample,lattice,a,a_err,c,phi_apolar,phi_err\nB,tetragonal,1,1,1,0.4,0.1", ["line 1", "missing column", "'c_err'"]),
    (HEADER + ",phi_polar\n" + GOOD + ",0.55", ["exactly one", "phi_apolar", "phi_polar"]),
    (HEADER + "\n", ["no samples"]),
])
def test_bad_file(capsys, tmp_path, body, fragments):
    path = write(tmp_path, body)
    code, out, err, report = assess(capsys, tmp_path, path)
    assert code == 2 and out == ""
    for fragment in fragments:
        assert fragment in err, fragment
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert not report.exists()


def test_missing_binary_and_folder_inputs(capsys, tmp_path):
    cases = [(tmp_path / "nope.csv", "no such file"),
             (write(tmp_path, "", "x.bin"), "empty"),
             (tmp_path, "folder")]
    binary = tmp_path / "data.csv"
    binary.write_bytes(b"\x89PNG\r\n\x1a\n\0\0\0IHDR")
    cases.append((binary, "not a text CSV"))
    for path, fragment in cases:
        code, _, err, _ = assess(capsys, tmp_path, path)
        assert code == 2 and fragment in err and "Traceback" not in err


def test_unknown_unit_option(capsys, tmp_path):
    path = write(tmp_path, f"{HEADER}\n{GOOD}\n")
    code, _, err, _ = assess(capsys, tmp_path, path, "--unit", "inch")
    assert code == 2 and "unknown unit 'inch'" in err


def test_far_too_large_c_over_a_is_judged_not_crashed(capsys, tmp_path):
    # Regression: c/a = 7.5 (an Å/nm mix-up, say) put every starting walker on the edge of
    # the prior of a and emcee refused the degenerate ensemble with a traceback. The failure
    # was at the start: a short run and 100 simulations (p >= 1/101) judge it.
    path = write(tmp_path, f"{HEADER}\nX,unknown,10,0.05,75,0.05,0.4,0.02\n")
    code, out, err, _ = assess(capsys, tmp_path, path, "--json", "--max-steps", "300",
                               "--calibration-sims", "100")
    assert code == 0 and "Traceback" not in err
    verdicts = [r["verdict"] for r in json.loads(out)["samples"][0]["results"]]
    assert verdicts == ["inconsistent", "inconsistent"]


@pytest.mark.parametrize("row, fragment", [
    ("E,tetragonal,10,0.05,7.5,0.05,0.45,5", "below 0.5"),
    ("E,tetragonal,10,50,7.5,0.05,0.45,0.02", "smaller than a"),
])
def test_meaningless_errors_are_rejected(capsys, tmp_path, row, fragment):
    code, _, err, _ = assess(capsys, tmp_path, write(tmp_path, f"{HEADER}\n{row}\n"))
    assert code == 2 and fragment in err


def test_other_tetragonal_space_group_is_not_applicable(capsys, tmp_path):
    path = write(tmp_path, f"{HEADER}\nI1,I4/mmm,10,0.05,7.5,0.05,0.45,0.02\n")
    code, out, _, _ = assess(capsys, tmp_path, path, "--json")
    assert code == 0 and json.loads(out)["samples"][0]["verdict"] == "not applicable"


def test_keep_going_assesses_the_good_rows(capsys, tmp_path):
    path = write(tmp_path, f"{HEADER}\n{GOOD}\nB2,tetragonal,10,-1,7.5,0.05,0.45,0.02\n")
    code, out, err, report = assess(capsys, tmp_path, path, "--keep-going", "--json")
    assert code == 1
    data = json.loads(out)
    assert [s["sample"] for s in data["samples"]] == ["G1"]
    assert data["skipped_rows"][0]["line"] == 3 and "'a_err'" in data["skipped_rows"][0]["error"]
    assert "line 3" in err and (report / "summary.json").exists()


def test_report_folder_is_not_overwritten(capsys, tmp_path):
    path = write(tmp_path, f"{HEADER}\n{GOOD}\n")
    assert assess(capsys, tmp_path, path)[0] == 0
    before = (tmp_path / "report" / "summary.json").read_text()
    code, _, err, report = assess(capsys, tmp_path, path, "--seed", "5")
    assert code == 2 and "--force" in err
    assert (report / "summary.json").read_text() == before


def test_extra_columns_are_ignored_but_misspellings_and_semicolons_are_errors(capsys, tmp_path):
    path = write(tmp_path, f"{HEADER},notes\n{GOOD},first batch\n")
    code, _, err, _ = assess(capsys, tmp_path, path)
    assert code == 0 and "ignoring column(s) 'notes'" in err
    path = write(tmp_path, HEADER.replace(",", ";") + "\n" + GOOD.replace(",", ";") + "\n", "semi.csv")
    code, _, err, _ = assess(capsys, tmp_path, path)
    assert code == 2 and "semicolons" in err


def test_units_angstrom_and_polar_fraction_are_converted(tmp_path):
    path = write(tmp_path, "sample,lattice,a,a_err,c,c_err,phi_polar,phi_err,unit,chain_carbons\n"
                           "A1,hexagonal,85,0.5,67,0.5,0.45,0.02,Å,12\n")
    (s,), errors = read_samples(path)
    assert not errors
    assert (s.a, s.a_err, s.c) == pytest.approx((8.5, 0.05, 6.7))
    assert s.phi_apolar == pytest.approx(0.55) and s.phi_given == "phi_polar"
    # Tanford (1972): C12 chain 350.2 Å³ and 16.68 Å.
    assert (s.chain_volume, s.chain_length) == pytest.approx(tanford_chain(12))
    assert tanford_chain(12) == pytest.approx((0.3502, 1.668))


def test_other_lattices_are_not_applicable(capsys, tmp_path):
    path = write(tmp_path, f"{HEADER}\nC1,cubic,10,0.05,10,0.05,0.5,0.02\n"
                           f"R1,R-3m,10,0.05,30,0.05,0.5,0.02\n")
    code, out, _, _ = assess(capsys, tmp_path, path, "--json")
    data = json.loads(out)
    assert code == 0
    for s in data["samples"]:
        assert s["verdict"] == "not applicable" and s["reason"].startswith("neither family")
        assert s["results"] == []


def _index_names():
    """Every lattice name `phasefit index` prints: the names in its text and JSON, the
    symbols in its JSON, and 'name (symbol)' as its verdict writes a decided lattice."""
    for lat in LATTICES:
        yield from ((lat.name, lat), (lat.symbol, lat), (f"{lat.name} ({lat.symbol})", lat))


def test_every_lattice_name_index_prints_is_read_with_its_meaning(tmp_path):
    # Reference: the candidate table of `index` (phasefit.scattering.LATTICES): a name means
    # S'-S'' exactly when its space group is P4/mmm, H'-T when it is P6/mmm, and else
    # neither (I4/mmm, R-3m, the cubics, the 2D and 1D lattices).
    names = list(_index_names())
    # A cubic cell has one length: c = a for the cubic lattices.
    rows = [f'N{i},"{name}",10,0.05,{10 if lat.metric == "cubic" else 7.5},0.05,0.45,0.02'
            for i, (name, lat) in enumerate(names)]
    samples, errors = read_samples(write(tmp_path, "\n".join([HEADER, *rows]) + "\n"))
    assert not errors
    expected = {"P4/mmm": ("ss",), "P6/mmm": ("ht",)}
    for s, (name, lat) in zip(samples, names):
        assert s.lattice == name
        assert s.families == expected.get(lat.symbol, ()), name
        assert lat.symbol in s.lattice_meaning, name


def test_body_centred_tetragonal_is_not_applicable_and_says_why(capsys, tmp_path):
    # 'tetragonal-I' is how `index` names I4/mmm (body-centred), not the P4/mmm of S'-S''.
    path = write(tmp_path, f"{HEADER}\nI2,tetragonal-I,10,0.05,7.5,0.05,0.45,0.02\n"
                           f"R2,rhombohedral,10,0.05,30,0.05,0.5,0.02\n")
    code, out, err, _ = assess(capsys, tmp_path, path, "--json")
    assert code == 0, err
    first, second = json.loads(out)["samples"]
    assert first["verdict"] == second["verdict"] == "not applicable"
    assert "body-centred tetragonal (I4/mmm)" in first["reason"]
    assert "primitive tetragonal P4/mmm" in first["reason"]
    assert "rhombohedral (R-3m" in second["reason"]


@pytest.mark.parametrize("word, hints", [
    ("tet", ["'tetragonal' (P4/mmm)", "'tetragonal-I' (I4/mmm)"]),
    ("hex", ["'hexagonal' (P6/mmm)", "'hex2d' (p6mm)"]),
    ("foo", []),
])
def test_unknown_lattice_names_are_row_errors(capsys, tmp_path, word, hints):
    # Abbreviations are not guessed ('hex' may be the 3D P6/mmm or the 2D columnar p6mm).
    path = write(tmp_path, f"{HEADER}\n{GOOD}\nB1,{word},10,0.05,7.5,0.05,0.45,0.02\n")
    code, out, err, report = assess(capsys, tmp_path, path)
    assert code == 2 and out == "" and not report.exists()
    line = next(t for t in err.splitlines() if "line 3" in t)
    assert "(sample 'B1')" in line and "column 'lattice'" in line
    assert f"unrecognised lattice {word!r}" in line
    for hint in hints:
        assert hint in line, hint
    assert ("did you mean" in line) == bool(hints)


def test_units_in_the_header_are_read(tmp_path):
    # Reference: 1 Å = 0.1 nm. The header's unit applies to its column only; the others
    # follow the row's unit (nm by default).
    path = write(tmp_path, "sample,lattice,a (nm),a_err (nm),c [Å],c_err [Å],phi_apolar,"
                           "phi_err,chain_volume (Å^3),chain_length (A)\n"
                           "X,tetragonal,10,0.05,75,0.5,0.45,0.02,350,16.7\n")
    (s,), errors = read_samples(path)
    assert not errors
    assert (s.a, s.a_err, s.c, s.c_err) == pytest.approx((10.0, 0.05, 7.5, 0.05))
    assert (s.chain_volume, s.chain_length) == pytest.approx((0.35, 1.67))


@pytest.mark.parametrize("header, row, fragments", [
    (HEADER.replace(",a,", ",a (furlong),"), GOOD, ["line 1", "'a (furlong)'", "unknown length unit"]),
    (HEADER.replace("phi_apolar", "phi_apolar (%)"), GOOD, ["'phi_apolar (%)'", "takes no unit"]),
    (HEADER.replace(",a,", ",a (nm),") + ",unit", GOOD + ",A", ["line 2", "'unit'", "contradicts", "'a (nm)'"]),
    (HEADER.replace("phi_apolar", "phi"), GOOD, ["found 0", "column 'phi' is not read",
                                                 "did you mean 'phi_apolar'", "'phi_polar'"]),
    (HEADER.replace("lattice", "lattice_type"), GOOD, ["missing column 'lattice'",
                                                       "'lattice_type' is not read"]),
])
def test_header_units_and_lookalike_columns(capsys, tmp_path, header, row, fragments):
    path = write(tmp_path, f"{header}\n{row}\n")
    code, out, err, report = assess(capsys, tmp_path, path)
    assert code == 2 and out == "" and not report.exists() and "Traceback" not in err
    for fragment in fragments:
        assert fragment in err, fragment


def test_a_cell_outside_lyotropic_sizes_gets_a_note_naming_the_unit_mix_up(capsys, tmp_path):
    # a = 100, c = 75 without a unit are read as nm; lyotropic cells' largest length is
    # 2-50 nm (LYOTROPIC_CELL_NM), and the same numbers in Å (10 nm, 7.5 nm) are inside it.
    from phasefit.inference.samples_csv import LYOTROPIC_CELL_NM

    lo, hi = LYOTROPIC_CELL_NM
    assert not lo <= 100 <= hi and lo <= 10 <= hi
    path = write(tmp_path, f"{HEADER}\nX,tetragonal,100,0.5,75,0.5,0.45,0.02\n{GOOD}\n")
    code, out, err, _ = assess(capsys, tmp_path, path, "--json", "--max-steps", "20",
                               "--walkers", "8", "--calibration-sims", "20")
    assert code == 0, err
    x, g = json.loads(out)["samples"]
    assert x["measured"]["a"] == 100 and x["results"]          # noted, not refused
    (note,) = x["notes"]
    assert "were the numbers in Å (a = 10 nm, c = 7.5 nm)?" in note and "unit A" in note
    assert g["notes"] == []
    assert "line 2 (sample 'X')" in err and "were the numbers in Å" in err
    # The other way round: 10 and 7.5 given in Å are 1 nm and 0.75 nm.
    path = write(tmp_path, f"{HEADER},unit\nY,tetragonal,10,0.05,7.5,0.05,0.45,0.02,A\n", "a.csv")
    (s,), _ = read_samples(path)
    assert "were the numbers in nm (a = 10 nm, c = 7.5 nm)?" in s.notes[0]
    # The range is the one --help states.
    with pytest.raises(SystemExit):
        main(["assess", "--help"])
    assert f"{lo:g}-{hi:g} nm" in " ".join(capsys.readouterr().out.split())
