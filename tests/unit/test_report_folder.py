"""The report folder is phasefit's own, through the CLI.

Each test reproduces a way a report folder was once damaged or a run failed late; the
assertion is the safe outcome: the user's files untouched, the previous report intact, one
clear message.
"""

import json
import re
import signal
import subprocess
import sys
import time

import pytest

from phasefit.cli.main import main
from phasefit.report import MANIFEST, arviz_missing, file_stems

HEADER = "sample,lattice,a,a_err,c,c_err,phi_apolar,phi_err"
FAST = ["--no-plots", "--max-steps", "20", "--walkers", "8"]
#: Beside each chains CSV, its ArviZ file when the phasefit[arviz] extra is installed (the
#: default of assess then writes it).
POSTERIOR = () if arviz_missing() else (".nc",)


def row(name, c="7.5"):
    return f"{name},tetragonal,10.0,0.05,{c},0.05,0.45,0.02"


def csv(tmp_path, names, file="in.csv"):
    path = tmp_path / file
    path.write_text(HEADER + "\n" + "\n".join(row(n) for n in names) + "\n", encoding="utf-8")
    return path


def run(capsys, *argv):
    code = main(["assess", *map(str, argv)])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def snapshot(folder):
    return {p.relative_to(folder).as_posix(): p.read_bytes()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def leftovers(parent):
    return sorted(p.name for p in parent.iterdir() if ".tmp-" in p.name or ".old-" in p.name)


def test_force_refuses_a_folder_of_user_files(capsys, tmp_path):
    # Formerly `mkdir u; echo mine > u/summary.md; assess --out u --force` replaced it.
    user = tmp_path / "u"
    user.mkdir()
    (user / "summary.md").write_text("mine")
    code, out, err = run(capsys, csv(tmp_path, ["S1"]), "--out", user, "--force", *FAST)
    assert code == 2 and out == ""
    assert "no phasefit-manifest.json" in err and "not a report folder phasefit wrote" in err
    assert (user / "summary.md").read_text() == "mine"
    assert sorted(p.name for p in user.iterdir()) == ["summary.md"]


def test_force_refuses_the_current_and_the_home_folder(capsys, tmp_path, monkeypatch):
    # Formerly `--out . --force` replaced ./summary.md and ./summary.json.
    monkeypatch.chdir(tmp_path)
    (tmp_path / "summary.md").write_text("mine")
    path = csv(tmp_path, ["S1"])
    code, _, err = run(capsys, path, "--out", ".", "--force", *FAST)
    assert code == 2 and "current folder" in err
    home = tmp_path / "home"
    home.mkdir()
    monkeypatch.setenv("HOME", str(home))
    code, _, err = run(capsys, path, "--out", home, "--force", *FAST)
    assert code == 2 and "home folder" in err
    assert (tmp_path / "summary.md").read_text() == "mine"
    assert not (tmp_path / "summary.json").exists() and list(home.iterdir()) == []


def test_symlinks_in_a_report_folder_are_refused_not_followed(capsys, tmp_path):
    # Symlinks rep/summary.md -> ../outside/precious.txt and rep/chains -> ../outside;
    # even a manifest that lists those names does not make them replaceable.
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "precious.txt").write_text("precious")
    rep = tmp_path / "rep"
    rep.mkdir()
    (rep / "summary.md").symlink_to("../outside/precious.txt")
    (rep / "chains").symlink_to("../outside")
    (rep / MANIFEST).write_text(json.dumps({"files": {"summary.md": 8, "chains/S1_ss.csv": 1}}))
    code, _, err = run(capsys, csv(tmp_path, ["S1"]), "--out", rep, "--force", *FAST)
    assert code == 2 and "symbolic link" in err
    assert (outside / "precious.txt").read_text() == "precious"
    assert sorted(p.name for p in outside.iterdir()) == ["precious.txt"]


def test_symlinked_or_dangling_out_is_refused_before_sampling(capsys, tmp_path):
    # Formerly a dangling-symlink --out failed only after the whole MCMC.
    link = tmp_path / "dangling"
    link.symlink_to(tmp_path / "nowhere")
    code, out, err = run(capsys, csv(tmp_path, ["S1"]), "--out", link, *FAST)
    assert code == 2 and out == ""          # out empty: no sample was assessed
    assert "symbolic link" in err and not (tmp_path / "nowhere").exists()


def test_empty_out_is_an_error(capsys, tmp_path):
    code, out, err = run(capsys, csv(tmp_path, ["S1"]), "--out", "", *FAST)
    assert code == 2 and out == "" and "--out" in err and "empty" in err


def test_rerun_replaces_the_whole_report_and_is_byte_identical(capsys, tmp_path):
    # Formerly a smaller rerun left the old chains, and the date in summary.json made runs
    # differ. Now the same seed gives byte-identical results; a smaller rerun leaves only
    # its own files.
    rep = tmp_path / "rep"
    big = csv(tmp_path, ["S1", "S2"], "big.csv")
    assert run(capsys, big, "--out", rep, *FAST)[0] == 0
    first = snapshot(rep)
    assert run(capsys, big, "--out", rep, "--force", *FAST)[0] == 0
    second = snapshot(rep)
    assert set(first) == set(second)
    for name in first:
        if name != MANIFEST:                 # the manifest holds the run's date
            assert first[name] == second[name], name
    small = csv(tmp_path, ["S1"], "big.csv")
    assert run(capsys, small, "--out", rep, "--force", *FAST)[0] == 0
    chains = [f"S1_ss{suffix}" for suffix in (".csv", *POSTERIOR)]
    assert sorted(p.name for p in (rep / "chains").iterdir()) == chains
    for name in chains:
        assert (rep / "chains" / name).read_bytes() == first[f"chains/{name}"]
    manifest = json.loads((rep / MANIFEST).read_text())
    assert set(manifest["files"]) == {"summary.json", "summary.md",
                                      *(f"chains/{name}" for name in chains)}
    assert leftovers(tmp_path) == []


def test_a_tampered_report_is_refused_and_left_intact(capsys, tmp_path):
    # Formerly a `chains` regular file made the rewrite fail half-way. Now the run is
    # refused before sampling (a file phasefit did not write), and the report is untouched.
    rep = tmp_path / "rep"
    assert run(capsys, csv(tmp_path, ["S1"]), "--out", rep, *FAST)[0] == 0
    for chain in (rep / "chains").iterdir():
        chain.unlink()
    (rep / "chains").rmdir()
    (rep / "chains").write_text("not a folder")
    before = snapshot(rep)
    code, out, err = run(capsys, csv(tmp_path, ["S1", "S2"]), "--out", rep, "--force", *FAST)
    assert code == 2 and out == "" and "files phasefit did not write (chains)" in err
    assert snapshot(rep) == before and leftovers(tmp_path) == []


def _wait_for(predicate, timeout=60.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(0.05)
    return False


def _staged_chains(parent):
    return [p for d in parent.glob(".rep.tmp-*") for p in d.glob("chains/*.csv")]


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_ctrl_c_one_line_exit_130_previous_report_intact(tmp_path, jobs):
    # Formerly Ctrl-C left a new summary beside old chains and printed a traceback.
    # With --jobs 2 the worker processes must end too, without a word.
    rep = tmp_path / "rep"
    cmd = [sys.executable, "-m", "phasefit", "assess", "--out", str(rep), *FAST]
    assert subprocess.run(cmd + [str(csv(tmp_path, ["S1", "S2"], "old.csv"))],
                          capture_output=True, cwd=tmp_path).returncode == 0
    before = snapshot(rep)
    # More samples than the run reaches before the signal (about 0.2 s each, some 25 s in
    # all): the run must still be going when the first staged chains appear and Ctrl-C
    # follows, and must end within the wait below even if the signal were missed.
    path = csv(tmp_path, [f"S{i}" for i in range(120)])
    # A job started in the background of a non-interactive shell (as CI may run the suite)
    # inherits SIGINT ignored, and Python then never raises KeyboardInterrupt: give the child
    # the default disposition, as a terminal's foreground job has.
    proc = subprocess.Popen(cmd + [str(path), "--force", "--seed", "7", "--jobs", jobs],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            cwd=tmp_path,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        assert _wait_for(lambda: _staged_chains(tmp_path)), "the second run never wrote"
    finally:
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130
    assert err.strip().splitlines() == ["phasefit: interrupted"]
    assert snapshot(rep) == before and leftovers(tmp_path) == []


def test_second_run_on_the_same_folder_is_refused(capsys, tmp_path):
    # Formerly two runs on one --out both exited 0 with interleaved chain files.
    rep = tmp_path / "rep"
    path = csv(tmp_path, [f"S{i}" for i in range(30)])
    # --no-arviz: the chains CSV alone, this test's 30 samples as fast as they can be.
    first = subprocess.Popen([sys.executable, "-m", "phasefit", "assess", str(path), "--out",
                              str(rep), *FAST, "--no-arviz"], stdout=subprocess.DEVNULL,
                             stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    try:
        assert _wait_for(lambda: _staged_chains(tmp_path)), "the first run never wrote"
        code, out, err = run(capsys, path, "--out", rep, "--force", *FAST)
        assert code == 2 and out == ""
        assert "another phasefit run is writing" in err
    finally:
        _, first_err = first.communicate(timeout=120)
    assert first.returncode == 0, first_err
    chains = sorted((rep / "chains").iterdir())
    assert len(chains) == 30
    for chain in chains:                    # whole files, one header each
        lines = chain.read_text().splitlines()
        assert lines[0] == "step,walker,omega0,second_labyrinth_apolar,a_nm"
        assert all(len(line.split(",")) == 5 for line in lines)
        assert sum(line.startswith("step") for line in lines) == 1


def test_colliding_and_long_names_get_distinct_files_listed_in_the_summary(capsys, tmp_path):
    # Formerly names such as `s/1` and `s_1`, or `Å1` and `Ø1`, lost a chain, and a
    # 250-character name failed after the MCMC.
    long = "L" * 250
    names = ["s/1", "s_1", "Å1", "Ø1", long]
    rep = tmp_path / "rep"
    code, _, err = run(capsys, csv(tmp_path, names), "--out", rep, *FAST)
    assert code == 0, err
    chains = sorted(p.name for p in (rep / "chains").glob("*.csv"))
    assert len(chains) == 5 and "s_1_ss.csv" in chains
    files = json.loads((rep / "summary.json").read_text())["files"]
    assert set(files) == set(names)
    listed = [f for name in names for f in files[name]]
    assert len(set(listed)) == 5 * (1 + len(POSTERIOR))
    assert all((rep / f).is_file() for f in listed)


def test_file_stems_are_stable_and_distinct():
    stems = file_stems(["s/1", "s_1", "a", ".hidden", "x" * 300])
    assert stems["s_1"] == "s_1" and stems["a"] == "a"
    assert len(set(stems.values())) == 5
    assert all(len(s) <= 80 and not s.startswith(".") for s in stems.values())
    # s_1 and S_1 meet on a case-insensitive file system: both get their own suffix.
    case = file_stems(["s_1", "S_1"])
    assert case["s_1"].casefold() != case["S_1"].casefold()
    # The suffix depends on the name alone: the same in another batch.
    assert file_stems(["s/1"])["s/1"] == stems["s/1"]


def test_streamed_summary_is_the_one_shot_json(tmp_path):
    # summary.json is written a hundred samples at a time from a list kept on disk; the
    # reference is json.dumps of the whole object, as before streaming.
    import copy
    import dataclasses

    from phasefit.inference import AssessOptions, Sample, assess_one
    from phasefit.report import ReportFolder, SpilledList, assessment_json, write_summary

    options = AssessOptions(walkers=8, max_steps=20)
    base = assess_one(Sample("S", 2, "tetragonal", ("ss",), 10, 0.05, 7.5, 0.05, 0.0, 0.45,
                             0.02, "phi_apolar"), options)
    for r in base.results:
        r.chain = r.draws = r.grid = None
    many = []
    for i in range(230):                   # three chunks, the last one partial
        a = copy.copy(base)
        a.sample = dataclasses.replace(base.sample, sample=f"S{i}", line=i + 2)
        many.append(a)
    files = {a.sample.sample: [f"chains/S{i}_ss.csv"] for i, a in enumerate(many)}
    folder = ReportFolder(tmp_path / "rep").check()
    with folder.staging():
        spilled = SpilledList(folder.stage / ".spill")
        for a in many:
            spilled.append(a)
        write_summary(folder, spilled, options, "in.csv", (), files)
        spilled.delete()
    expected = assessment_json(many, options, "in.csv")
    expected["files"] = files
    assert (tmp_path / "rep" / "summary.json").read_text() == json.dumps(expected, indent=2) + "\n"
    assert sorted(p.name for p in (tmp_path / "rep").iterdir()) == [MANIFEST, "summary.json",
                                                                  "summary.md"]


def test_a_failed_run_into_a_new_tree_leaves_nothing(tmp_path):
    from phasefit.report import ReportFolder

    folder = ReportFolder(tmp_path / "new" / "deep" / "rep").check()
    with pytest.raises(RuntimeError):
        with folder.staging():
            folder.write_text("summary.md", "half")
            raise RuntimeError("the sampling failed")
    assert list(tmp_path.iterdir()) == []
    # The same run succeeding keeps its folders and its lock file beside the report.
    with folder.staging():
        folder.write_text("summary.md", "whole")
    assert sorted(p.name for p in (tmp_path / "new" / "deep").iterdir()) == [".rep.lock", "rep"]


def test_library_write_report_gives_the_cli_folder(capsys, tmp_path):
    # The one-call library route (phasefit.report.write_report) against the CLI: the same
    # samples and seeds give the same summary.json, chains and manifest file list, and a
    # second call without force is refused.
    from phasefit import PhasefitError
    from phasefit.inference import AssessOptions, assess_sample, read_samples, sample_seed
    from phasefit.report import write_report

    path = csv(tmp_path, ["S1", "S2"])
    assert run(capsys, path, "--out", tmp_path / "cli", *FAST)[0] == 0
    options = AssessOptions(walkers=8, max_steps=20)
    samples, _ = read_samples(path)
    assessments = [assess_sample(s, options, seed=sample_seed(0, s.sample)) for s in samples]
    written = write_report(assessments, tmp_path / "lib", options, path, plots=False)
    cli, lib = snapshot(tmp_path / "cli"), snapshot(tmp_path / "lib")
    assert {p.relative_to(tmp_path / "lib").as_posix() for p in written} == set(lib)
    assert set(cli) == set(lib)
    for name in cli:
        if name != MANIFEST:          # the manifest holds the date and the run's options
            assert cli[name] == lib[name], name
    with pytest.raises(PhasefitError, match="exists"):
        write_report(assessments, tmp_path / "lib", options, path, plots=False)


def test_closing_overview_on_the_terminal_and_in_summary_md(capsys, tmp_path):
    # One row per sample; the reference for every cell is the same run's summary.json
    # (verdicts, the leading mode's probability, the Bayes factor's odds and words).
    path = tmp_path / "o.csv"
    path.write_text(f"{HEADER}\n{row('T')}\nU,unknown,10.9,0.03,8.6,0.03,0.4758,0.01\n"
                    f"C,cubic,10,0.05,10,0.05,0.5,0.02\n", encoding="utf-8")
    out = tmp_path / "rep"
    code, text, err = run(capsys, path, "--out", out, "--calibration-sims", "20", *FAST)
    assert code == 0, err
    data = {s["sample"]: s for s in json.loads((out / "summary.json").read_text())["samples"]}
    lines = text.splitlines()
    start = next(i for i, t in enumerate(lines) if t.startswith("overview of 3 sample(s)"))
    header, _, *table = [re.split(r"\s{2,}", t.strip()) for t in lines[start + 1:start + 6]]
    cells = {r[0]: r[1:] for r in table}
    assert header[-1] == "Bayes factor S'-S'' : H'-T" and list(cells) == ["T", "U", "C"]
    u = data["U"]
    st = u["bayes_factor_evidence"].split(" for ")[0]
    def verdict_cell(r):
        # A consistent verdict says how many other candidates pass too (also_consistent).
        n = len(r["also_consistent"] or ())
        if r["verdict"] != "consistent" or not n:
            return r["verdict"]
        return f"consistent (not unique: {n} other{'s' if n > 1 else ''} fit{'' if n > 1 else 's'})"

    assert cells["U"][:3] == ["unknown", *(verdict_cell(r) for r in u["results"])]
    assert any(r["also_consistent"] for r in u["results"])
    assert cells["U"][-1] == f"{u['bayes_factor_odds']}: {st} evidence"
    t_top = max(data["T"]["results"][0]["modes"], key=lambda m: m["probability"])
    assert cells["T"][-2].endswith(f"({t_top['probability']:.3f})")
    assert cells["T"][2] == "-" and cells["C"][1:3] == ["not applicable", "not applicable"]
    md = (out / "summary.md").read_text(encoding="utf-8")
    assert "| sample | lattice | S'-S'' | H'-T | best mode (P) | Bayes factor S'-S'' : H'-T |" in md
    assert f"| {u['bayes_factor_odds']}: {st} evidence |" in md
