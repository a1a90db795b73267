"""``index`` writes as ``assess`` does: its own folders, staged and locked.

--jobs is capped; --out is a staged, manifest-owned, locked report folder with distinct file
names; --to-assess is an atomically replaced file; CSV text cells are spreadsheet-safe.
"""

import csv
import errno
import json
import os

import pytest

from phasefit.cli.main import main
from phasefit.report import MANIFEST

from .test_index_cli import SPECS, peak_csv, run


def test_jobs_are_capped_before_any_work(capsys, tmp_path):
    path = peak_csv(tmp_path, SPECS[:1])
    code, out, err = run(capsys, path, "--jobs", "100000")
    assert code == 2 and "--jobs" in err and "at most" in err and err.count("\n") == 1


def test_force_refuses_a_folder_of_user_files(capsys, tmp_path):
    path = peak_csv(tmp_path, SPECS[:1])
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "index.json").write_text("my own notes")
    code, _, err = run(capsys, path, "--out", mine, "--force")
    assert code == 2 and "not a report folder phasefit wrote" in err
    assert (mine / "index.json").read_text() == "my own notes"


def test_current_folder_and_symlinked_out_are_refused(capsys, tmp_path, monkeypatch):
    path = peak_csv(tmp_path, SPECS[:1])
    monkeypatch.chdir(tmp_path)
    code, _, err = run(capsys, path, "--out", ".", "--force")
    assert code == 2 and "current folder" in err
    (tmp_path / "real").mkdir()
    (tmp_path / "link").symlink_to(tmp_path / "real")
    code, _, err = run(capsys, path, "--out", tmp_path / "link")
    assert code == 2 and "symbolic link" in err
    assert list((tmp_path / "real").iterdir()) == []


def test_rerun_with_force_replaces_the_report_with_a_manifest(capsys, tmp_path):
    path = peak_csv(tmp_path, SPECS[:2])
    out = tmp_path / "r"
    assert run(capsys, path, "--out", out)[0] == 0
    manifest = json.loads((out / MANIFEST).read_text())
    on_disk = {p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()}
    assert on_disk == set(manifest["files"]) | {MANIFEST}
    assert manifest["command"] == "index"
    assert run(capsys, path, "--out", out, "--force")[0] == 0
    assert not [p for p in tmp_path.iterdir() if ".tmp-" in p.name]


def test_a_failed_write_leaves_the_previous_report_intact(capsys, tmp_path, monkeypatch):
    path = peak_csv(tmp_path, SPECS[:2])
    out = tmp_path / "r"
    assert run(capsys, path, "--out", out)[0] == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    import phasefit.scattering as scattering

    def full_disk(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(scattering, "plot_series", full_disk)
    other = peak_csv(tmp_path, SPECS[1:3], name="other.csv")     # a different report
    code, _, err = run(capsys, other, "--out", out, "--force")
    assert code == 2 and "No space left" in err and err.count("\n") == 1
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert not [p for p in tmp_path.iterdir() if ".tmp-" in p.name]


def test_a_second_run_on_a_locked_folder_is_refused(capsys, tmp_path):
    from filelock import FileLock

    path = peak_csv(tmp_path, SPECS[:1])
    out = tmp_path / "r"
    with FileLock(str(tmp_path / ".r.lock")):
        code, _, err = run(capsys, path, "--out", out)
    assert code == 2 and "another phasefit run is writing" in err
    assert not out.exists()


def test_colliding_and_long_names_get_distinct_figures(capsys, tmp_path):
    long = "x" * 300
    path = peak_csv(tmp_path, [("a/b", "hexagonal", (9.0, 7.0), 9),
                               ("a_b", "hexagonal", (9.0, 7.0), 9),
                               (long, "hexagonal", (9.0, 7.0), 9)])
    out = tmp_path / "r"
    code, _, err = run(capsys, path, "--out", out)
    assert code == 0, err
    files = json.loads((out / "index.json").read_text())["files"]
    names = [n for sample in ("a/b", "a_b", long) for n in files[sample]]
    assert len(set(names)) == 3
    for name in names:
        assert (out / name).is_file() and len(name) < 100


def test_csv_cells_are_spreadsheet_safe_and_assess_reads_the_name_back(capsys, tmp_path):
    path = peak_csv(tmp_path, [("=HYPERLINK(1)", "tetragonal", (10.0, 13.0), 10),
                               ("@T", "tetragonal", (10.0, 13.0), 10)])
    out, rows = tmp_path / "r", tmp_path / "rows.csv"
    code, _, err = run(capsys, path, "--out", out, "--to-assess", rows)
    assert code == 0, err
    with open(out / "peaks.csv", newline="") as fh:
        cells = {r["sample"] for r in csv.DictReader(fh)}
    assert cells == {"'=HYPERLINK(1)", "'@T"}
    with open(rows, newline="") as fh:
        written = [r["sample"] for r in csv.DictReader(fh)]
    assert sorted(written) == ["'=HYPERLINK(1)", "'@T"]
    from phasefit.inference import read_samples

    filled = rows.read_text().replace(",nm,,,", ",nm,0.45,0.02,")
    rows.write_text(filled)
    samples, errors = read_samples(rows)
    assert sorted(s.sample for s in samples) == ["=HYPERLINK(1)", "@T"]


def test_to_assess_is_never_written_through_a_symlink(capsys, tmp_path):
    path = peak_csv(tmp_path, SPECS[:1])
    target = tmp_path / "elsewhere.csv"
    link = tmp_path / "rows.csv"
    link.symlink_to(target)                    # dangling
    code, _, err = run(capsys, path, "--to-assess", link)
    assert code == 2 and "symbolic link" in err and not target.exists()
    target.write_text("precious")
    code, _, err = run(capsys, path, "--to-assess", link, "--force")
    assert code == 2 and target.read_text() == "precious"


def test_to_assess_replaced_atomically_a_failure_keeps_the_old_file(capsys, tmp_path,
                                                                    monkeypatch):
    path = peak_csv(tmp_path, SPECS[:1])
    rows = tmp_path / "rows.csv"
    assert run(capsys, path, "--to-assess", rows)[0] == 0
    before = rows.read_bytes()
    import phasefit.scattering as scattering

    def full_disk(path, rows, overwrite=False):
        with open(path, "w") as fh:
            fh.write("sample,lat")                 # a part written, then the disk is full
        raise OSError(errno.ENOSPC, "No space left on device", str(path))

    monkeypatch.setattr(scattering, "write_assess_rows", full_disk)
    code, _, err = run(capsys, path, "--to-assess", rows, "--force")
    assert code == 2 and "No space left" in err
    assert rows.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir() if p.name.startswith(".rows")) == \
        [".rows.csv.lock"]
    assert os.path.exists(rows)
