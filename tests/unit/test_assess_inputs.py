"""No input reaches a traceback (extreme numbers, the row splitter, numbers, encodings and
seeds), and spreadsheet CSV quirks and small messages, each through the CLI."""

import json

import pytest

from phasefit.cli.main import main
from phasefit.inference import (
    AssessOptions,
    Sample,
    SampleFailure,
    assess_one,
    read_samples,
    sample_seed,
)

HEADER = "sample,lattice,a,a_err,c,c_err,phi_apolar,phi_err"
GOOD = "G1,tetragonal,10.0,0.05,7.5,0.05,0.45,0.02"
FAST = ["--no-plots", "--max-steps", "20", "--walkers", "8"]


def assess(capsys, tmp_path, body, *extra, encoding="utf-8", raw=None):
    path = tmp_path / "in.csv"
    if raw is not None:
        path.write_bytes(raw)
    else:
        path.write_text(body, encoding=encoding, newline="")
    out = tmp_path / "report"
    code = main(["assess", str(path), "--out", str(out), *FAST, *extra])
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    return code, captured.out, captured.err, out


# -- numbers outside what the model represents -------------------------------------------------
@pytest.mark.parametrize("cells, fragments", [
    ("1e308,1e306,1e308,1e306", ["'a'", "outside the lengths", "1e+308 nm"]),       # Overflow
    ("1e-308,1e-309,1e-308,1e-309", ["'a'", "outside the lengths"]),                 # LinAlgError
    ("10.0,1e-10,7.5,1e-10", ["'a_err'", "below 1e-06"]),                            # IndexError
    ("10.0,1e-12,7.5,1e-12", ["'a_err'", "below 1e-06"]),
    ("10.0,1e-8,7.8264,1e-8", ["'a_err'", "below 1e-06"]),       # c/a just above the maximum
    ("10.0,0.05,1e-6,1e-7", ["'c'", "outside the lengths"]),  # "initial walker positions"
    ("10.0,0.05,0.005,1e-4", ["c/a = 0.0005", "outside the range"]),
])
def test_numbers_beyond_the_model_are_row_errors(capsys, tmp_path, cells, fragments):
    code, out, err, report = assess(capsys, tmp_path, f"{HEADER}\nB1,tetragonal,{cells},0.45,"
                                    f"0.02\n")
    assert code == 2 and out == "" and not report.exists()
    assert "line 2 (sample 'B1')" in err
    for fragment in fragments:
        assert fragment in err, fragment


def test_phi_error_floor_and_chain_carbons_bound(capsys, tmp_path):
    code, _, err, _ = assess(capsys, tmp_path, f"{HEADER}\nB1,tetragonal,10,0.05,7.5,0.05,0.45,"
                             f"1e-10\n")
    assert code == 2 and "'phi_err'" in err and "below 1e-06" in err
    code, _, err, _ = assess(capsys, tmp_path, f"{HEADER},chain_carbons\n{GOOD},1e15\n")
    assert code == 2 and "'chain_carbons'" in err and "at most 40" in err


def test_keep_going_reports_the_hopeless_row_and_completes_the_others(capsys, tmp_path):
    # Formerly one such row killed a whole --keep-going batch.
    body = (f"{HEADER}\n{GOOD}\nB1,tetragonal,1e308,1e306,1e308,1e306,0.45,0.02\n"
            f"G2,hexagonal,10.0,0.05,7.5,0.05,0.45,0.02\n")
    code, out, err, report = assess(capsys, tmp_path, body, "--keep-going")
    assert code == 1
    assert "line 3 (sample 'B1')" in err and "1 bad row(s) skipped" in err
    assert "sample G1" in out and "sample G2" in out and "sample B1" not in out
    summary = json.loads((report / "summary.json").read_text())
    assert [s["sample"] for s in summary["samples"]] == ["G1", "G2"]
    assert [r["sample"] for r in summary["skipped_rows"]] == ["B1"]


def test_a_failing_sample_is_isolated():
    # The library route: a sample that bypassed the file checks fails alone, as a value.
    hopeless = Sample("X", 2, "tetragonal", ("ss",), 1e308, 1e306, 1e308, 1e306, 0.0, 0.45,
                      0.02, "phi_apolar")
    result = assess_one(hopeless, AssessOptions(walkers=8, max_steps=20))
    assert isinstance(result, SampleFailure) and "outside the lengths" in result.message


@pytest.mark.parametrize("steps", ["1", "2", "19"])
def test_too_few_steps_is_a_usage_error(capsys, tmp_path, steps):
    path = tmp_path / "in.csv"
    path.write_text(f"{HEADER}\n{GOOD}\n")
    code = main(["assess", str(path), "--out", str(tmp_path / "r"), "--max-steps", steps])
    err = capsys.readouterr().err
    assert code == 2 and "at least 20 steps" in err and "Traceback" not in err


# -- the row splitter --------------------------------------------------------------------------
def test_quoted_newline_is_an_error_on_the_right_line(capsys, tmp_path):
    body = f'{HEADER}\n{GOOD}\n"B\n1",tetragonal,10,0.05,7.5,0.05,0.45,0.02\nX,tetragonal,abc,0.05,7.5,0.05,0.45,0.02\n'
    code, _, err, _ = assess(capsys, tmp_path, body)
    assert code == 2
    assert "line 3 (sample 'B\\n1')" in err and "U+000A" in err
    assert "line 5 (sample 'X')" in err             # not line 4: the quoted record spans 3-4


@pytest.mark.parametrize("char", ["\u2028", "\x85", "\x0c"])
def test_line_separators_inside_a_quoted_name_do_not_split_the_row(capsys, tmp_path, char):
    body = f'{HEADER}\n"B{char}1",tetragonal,10,0.05,7.5,0.05,0.45,0.02\n{GOOD}\n'
    code, out, err, report = assess(capsys, tmp_path, body, "--keep-going")
    assert code == 1 and f"U+{ord(char):04X}" in err and "line 2" in err
    summary = json.loads((report / "summary.json").read_text())
    assert [s["sample"] for s in summary["samples"]] == ["G1"]   # no phantom sample "1"


# -- numbers, encodings, seeds -----------------------------------------------------------------
@pytest.mark.parametrize("text", ["1_2.0149", "１０.0", "10.0\u0663", "0x10", "1e", "."])
def test_only_plain_ascii_numbers(capsys, tmp_path, text):
    code, _, err, _ = assess(capsys, tmp_path, f'{HEADER}\nB1,tetragonal,"{text}",0.05,7.5,0.05,'
                             f'0.45,0.02\n')
    assert code == 2 and "'a'" in err and "expected a number" in err


def test_utf16_is_named(capsys, tmp_path):
    for encoding in ("utf-16", "utf-16-le"):
        code, _, err, _ = assess(capsys, tmp_path, f"{HEADER}\n{GOOD}\n", encoding=encoding)
        assert code == 2 and "UTF-16" in err and "UTF-8" in err


def test_a_samples_result_depends_on_its_name_not_its_row(capsys, tmp_path):
    other = "G0,tetragonal,11.0,0.05,8.0,0.05,0.40,0.02"
    code, _, _, report = assess(capsys, tmp_path, f"{HEADER}\n{GOOD}\n")
    first = (report / "chains" / "G1_ss.csv").read_bytes()
    code, _, _, report = assess(capsys, tmp_path, f"{HEADER}\n{other}\n{GOOD}\n", "--force")
    assert code == 0 and (report / "chains" / "G1_ss.csv").read_bytes() == first
    assert sample_seed(0, "G1") != sample_seed(0, "G0") != sample_seed(1, "G0")


# -- CSV quirks and small messages -------------------------------------------------------------
def test_spreadsheet_quirks(capsys, tmp_path):
    # Two trailing empty header cells (and empty cells under them) are not columns.
    code, _, err, _ = assess(capsys, tmp_path, f"{HEADER},,\n{GOOD},,\n")
    assert code == 0, err
    # A `sep=,` first line is a spreadsheet's hint, not the header.
    code, _, err, _ = assess(capsys, tmp_path, f"sep=,\n{HEADER}\n{GOOD}\n", "--force")
    assert code == 0, err
    samples, errors = read_samples(tmp_path / "in.csv")
    assert errors == [] and samples[0].line == 3
    # An unnamed column in the middle is still an error, with its position.
    code, _, err, _ = assess(capsys, tmp_path, f"sample,,lattice\nG1,x,tetragonal\n")
    assert code == 2 and "column 2 has no name" in err


def test_empty_lattice_cell_says_missing(capsys, tmp_path):
    code, _, err, _ = assess(capsys, tmp_path, f"{HEADER}\nB1,,10,0.05,7.5,0.05,0.45,0.02\n")
    assert code == 2 and "column 'lattice': missing value" in err and "''" not in err


def test_no_trace_plot_advice_without_plots(capsys, tmp_path):
    # "check the trace plot" was once printed under --no-plots. The MCMC-grid warning is
    # forced here (the difference set above its tolerance) so that the advice has a place.
    from phasefit.inference import assess_sample
    from phasefit.report import format_sample

    code, out, _, report = assess(capsys, tmp_path, f"{HEADER}\n{GOOD}\n")
    assert code == 0 and "trace plot" not in out
    assert "trace plot" not in (report / "summary.md").read_text()
    sample = read_samples_text(tmp_path, f"{HEADER}\n{GOOD}\n")
    res = assess_sample(sample, AssessOptions(walkers=8, max_steps=20, calibration_sims=20))
    d = res.results[0].diagnostics
    d["grid_max_abs_diff"] = d["grid_tolerance"] + 0.1
    with_plots, without = format_sample(res, plots=True), format_sample(res, plots=False)
    assert "differs from the exact grid posterior" in without and "trace plot" not in without
    assert "see the trace plot" in with_plots


def read_samples_text(tmp_path, body):
    path = tmp_path / "one.csv"
    path.write_text(body, encoding="utf-8")
    samples, errors = read_samples(path)
    assert errors == []
    return samples[0]


def test_omega0_help_and_c_over_a_maximum_digits(capsys):
    with pytest.raises(SystemExit):
        main(["surface", "--help"])
    assert "[0.0001, 0.9999]" in capsys.readouterr().out
    code = main(["omega0", "ss", "--c-over-a", "0.782634"])
    err = capsys.readouterr().err
    assert code == 2
    measured, maximum = err.split("c/a = ")[1].split(" exceeds the S'-S'' maximum ")
    assert measured != maximum.split(" ")[0]        # not "0.782634 exceeds ... 0.782634"


def test_tables_build_never_rewrites_the_package_by_default(capsys):
    # Formerly `tables build --force` without --out rewrote the installed tables.
    for command in ("build", "distances"):
        code = main(["tables", command, "--force", "--quiet"])
        err = capsys.readouterr().err
        assert code == 2 and "--into-package" in err and "--out" in err


def test_summary_md_links_and_table_survive_any_sample_name(capsys, tmp_path):
    # A '|' in a name once split its table row, and a non-ASCII name linked to a
    # heading anchor that GitHub spells differently. Every link must reach an anchor that
    # exists, and every table row keep its cells (6 in the overview, 8 per family).
    import re

    from phasefit.report.summary import OVERVIEW_COLUMNS

    names = ["x|y", "Å1", "a[b]", "s/1", "s1"]
    rows = [GOOD.replace("G1", '"' + n + '"' if "," in n else n, 1) for n in names]
    code, _, err, report = assess(capsys, tmp_path, HEADER + "\n" + "\n".join(rows) + "\n")
    assert code == 0, err
    md = (report / "summary.md").read_text(encoding="utf-8")
    anchors = set(re.findall(r'<a id="([^"]+)"></a>', md))
    links = re.findall(r"\]\(#([^)]+)\)", md)
    assert len(anchors) == len(names) and set(links) == anchors
    table = [line for line in md.splitlines() if line.startswith("| [")]
    assert len(table) == 2 * len(names)
    for i, line in enumerate(table):
        cells = len(OVERVIEW_COLUMNS) if i < len(names) else 8
        assert len(re.split(r"(?<!\\)\|", line)) - 2 == cells, line
