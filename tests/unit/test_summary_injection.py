"""User-given text reaching summary.md is Markdown/HTML-escaped: row
errors of --keep-going, the lattice value and the input file name, as sample names were."""

import re

from phasefit.cli.main import main

HEADER = "sample,lattice,a,a_err,c,c_err,phi_apolar,phi_err"
FAST = ["--no-plots", "--max-steps", "20", "--walkers", "8", "--calibration-sims", "10"]


def test_row_errors_lattice_and_file_name_are_escaped(capsys, tmp_path):
    path = tmp_path / "in`x<i>.csv"
    path.write_text(HEADER + "\n"
                    "S1,tetragonal,10.0,0.05,7.5,0.05,0.45,0.02\n"
                    "<b>bad row</b>,tetragonal,abc,0.05,7.5,0.05,0.45,0.02\n"
                    '"N1","<img src=x onerror=alert(1)>\n```\n<script>",10,0.05,7.5,0.05,0.45,0.02\n')
    out = tmp_path / "r"
    code = main(["assess", str(path), "--out", str(out), "--keep-going", *FAST])
    err = capsys.readouterr().err
    assert code == 1, err
    md = (out / "summary.md").read_text()
    # Outside the code fences (literal text there), no user HTML is left unescaped.
    prose = re.sub(r"(?ms)^(`{3,})[^\n]*\n.*?^\1$", "", md)
    assert not re.search(r"(?<!\\)<(b|i|img|script)\b", prose), prose
    assert r"\<b\>bad row\</b\>" in md
    assert "in\\`x\\<i\\>.csv" in md
    # No line of user text starts a code fence that the summary did not open itself.
    fences = [line for line in md.splitlines() if re.match(r"^`{3,}", line)]
    assert len(fences) % 2 == 0 and all(f.startswith("```") for f in fences)
