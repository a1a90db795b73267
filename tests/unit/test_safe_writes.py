"""Every command that writes, and the library's writers, write whole or not at all.

Each test reproduces a way an output was once damaged: a write through a symbolic link, a
user's folder filled or replaced, a file truncated by a failed write, a traceback on an early
Ctrl-C. The assertion is the safe outcome: the link's target, the user's files and the
previous output untouched, no temporary file left, one line on stderr.

A failing disk is real, not simulated: the writing process runs under a file-size limit
(``RLIMIT_FSIZE``, which applies to root too, unlike a read-only folder): a write past it
fails with EFBIG ("File too large") exactly where a full disk fails with ENOSPC.
"""

import json
import os
import resource
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from phasefit.cli.main import main
from phasefit.errors import PhasefitError

#: Bytes a limited process may write into one file; every output below is larger.
FILE_SIZE_LIMIT = 4096
SURFACE = ["surface", "ss", "--omega0", "0.5", "--edge-length", "0.2"]


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def one_line_error(code, err, needle):
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    assert needle in err, err


def leftovers(folder):
    return sorted(p.name for p in folder.iterdir() if ".tmp-" in p.name or ".old-" in p.name)


def _limit_file_size():
    resource.setrlimit(resource.RLIMIT_FSIZE, (FILE_SIZE_LIMIT, FILE_SIZE_LIMIT))


def run_limited(args, cwd):
    """Run ``args`` in a process that cannot write more than FILE_SIZE_LIMIT bytes into a
    file (Python ignores SIGXFSZ, so the write fails with EFBIG instead of killing it)."""
    return subprocess.run(args, cwd=cwd, capture_output=True, text=True,
                          preexec_fn=_limit_file_size, timeout=120)


def snapshot(folder):
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if p.is_file()}


# -- the library's writers ------------------------------------------------------------------
def test_library_writers_leave_the_previous_file_when_a_write_fails(tmp_path):
    # Formerly write_mesh, write_table, write_distance_table and write_assess_rows opened the
    # file itself for writing: a failed write left it truncated (the first 4096 bytes here).
    names = ["x.stl", "ss.csv", "distances_ss.csv", "rows.csv"]
    for name in names:
        (tmp_path / name).write_bytes(b"previous content\n")
    script = textwrap.dedent("""
        import json, sys
        import numpy as np
        from phasefit.errors import PhasefitError
        from phasefit.mesh import piece_mesh, write_distance_table, write_mesh
        from phasefit.mesh.distances import DISTANCE_COLUMNS
        from phasefit.minimal import load_table, write_table
        from phasefit.scattering import write_assess_rows

        many = 2000
        writers = {
            "x.stl": lambda p: write_mesh(piece_mesh("ss", 0.5, 0.05), p, overwrite=True),
            "ss.csv": lambda p: write_table(load_table("ss"), p),
            "distances_ss.csv": lambda p: write_distance_table(
                {k: np.linspace(0.01, 0.99, many) for k in ("omega0",) + DISTANCE_COLUMNS},
                {"what": "test"}, p),
            "rows.csv": lambda p: write_assess_rows(p, [
                {"sample": f"S{i}", "lattice": "tetragonal", "a": 10.0, "a_err": 0.05,
                 "c": 7.5, "c_err": 0.05, "unit": "nm"} for i in range(many)], overwrite=True),
        }
        errors = {}
        for name, write in writers.items():
            try:
                write(name)
                errors[name] = None
            except PhasefitError as exc:
                errors[name] = str(exc)
        print(json.dumps(errors))
    """)
    done = run_limited([sys.executable, "-c", script], tmp_path)
    assert done.returncode == 0, done.stderr
    errors = json.loads(done.stdout)
    for name in names:
        assert errors[name] is not None and "File too large" in errors[name], (name, errors)
        assert "previous file was left as it was" in errors[name]
        assert (tmp_path / name).read_bytes() == b"previous content\n", name
    assert leftovers(tmp_path) == []


def test_write_mesh_never_writes_through_a_symlink(tmp_path):
    from phasefit.mesh import piece_mesh, write_mesh

    mesh = piece_mesh("ss", 0.5, 0.2)
    target = tmp_path / "elsewhere.stl"
    link = tmp_path / "x.stl"
    link.symlink_to(target)                               # dangling: formerly created target
    with pytest.raises(PhasefitError, match="symbolic link"):
        write_mesh(mesh, link, overwrite=True)
    assert not target.exists()
    target.write_bytes(b"precious")                       # now a link to a file
    with pytest.raises(PhasefitError, match="symbolic link"):
        write_mesh(mesh, link, overwrite=True)
    assert target.read_bytes() == b"precious" and link.is_symlink()
    assert leftovers(tmp_path) == []


def test_write_mesh_replaces_a_file_whole(tmp_path):
    # The new file is complete and a fresh inode (renamed over the old one, not rewritten in
    # place); its permissions are an ordinary file's, not the temporary file's 0600.
    from phasefit.mesh import piece_mesh, write_mesh

    path = tmp_path / "x.ply"
    path.write_bytes(b"old")
    before = path.stat().st_ino
    write_mesh(piece_mesh("ss", 0.5, 0.2), path, overwrite=True)
    assert path.read_bytes().startswith(b"ply\n")
    assert path.stat().st_ino != before
    umask = os.umask(0)
    os.umask(umask)
    assert path.stat().st_mode & 0o777 == 0o666 & ~umask
    with pytest.raises(PhasefitError, match="already exists"):
        write_mesh(piece_mesh("ss", 0.5, 0.2), path)


# -- single files from the commands ----------------------------------------------------------
FILE_OUTPUTS = {
    "surface --out": [*SURFACE, "--out"],
    "render --out": ["render", "ss", "--omega0", "0.5", "--out"],
    "topology --out": ["topology", "p4mmm", "--out"],
    "topology --pictures": ["topology", "p4mmm", "--pictures"],
    "series --out": ["series", "ss", "--omega0", "0.5", "--terms", "3", "--out"],
}


@pytest.mark.parametrize("command", list(FILE_OUTPUTS))
def test_file_outputs_never_write_through_a_symlink(capsys, tmp_path, command):
    suffix = ".stl" if command.startswith("surface") else ".png"
    target = tmp_path / f"elsewhere{suffix}"
    link = tmp_path / f"out{suffix}"
    link.symlink_to(target)
    code, _, err = run(capsys, *FILE_OUTPUTS[command], link, "--force")
    one_line_error(code, err, "symbolic link")
    assert not target.exists()
    target.write_bytes(b"precious")
    code, _, err = run(capsys, *FILE_OUTPUTS[command], link, "--force")
    one_line_error(code, err, "symbolic link")
    assert target.read_bytes() == b"precious"


def test_to_assess_never_writes_through_a_symlink(capsys, tmp_path):
    peaks = tmp_path / "p.csv"
    peaks.write_text("sample,q,q_err,unit\nA,1.0,0.01,nm^-1\nA,1.414,0.01,nm^-1\n")
    target = tmp_path / "elsewhere.csv"
    target.write_text("precious")
    link = tmp_path / "rows.csv"
    link.symlink_to(target)
    code, _, err = run(capsys, "index", peaks, "--to-assess", link, "--force")
    one_line_error(code, err, "symbolic link")
    assert target.read_text() == "precious"


def test_surface_under_a_full_disk_keeps_the_previous_file(capsys, tmp_path):
    out = tmp_path / "x.stl"
    assert run(capsys, *SURFACE, "--out", out)[0] == 0
    before = out.read_bytes()
    assert len(before) > FILE_SIZE_LIMIT
    done = run_limited([sys.executable, "-m", "phasefit", *SURFACE, "--a", "10", "--out", out,
                        "--force"], tmp_path)
    one_line_error(done.returncode, done.stderr, "File too large")
    assert out.read_bytes() == before
    assert leftovers(tmp_path) == []


# -- folders from the commands ---------------------------------------------------------------
FOLDER_OUTPUTS = {
    "figures": ["figures", "--out"],
    "tables build": ["tables", "build", "--quiet", "--out"],
    "tables distances": ["tables", "distances", "--quiet", "--out"],
    "cmc": ["cmc", "ss", "--omega0", "0.5", "--h-times-a", "0.1", "--out"],
}


@pytest.mark.parametrize("command", list(FOLDER_OUTPUTS))
def test_folder_outputs_refuse_links_and_user_folders_before_any_work(capsys, tmp_path,
                                                                      command):
    # Formerly these wrote into whatever --out named (after minutes of work for the tables
    # and cmc): through a symlinked folder, and over a user's files of the same names.
    argv = FOLDER_OUTPUTS[command]
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (elsewhere / "mine.txt").write_text("mine")
    link = tmp_path / "link"
    link.symlink_to(elsewhere, target_is_directory=True)
    dangling = tmp_path / "dangling"
    dangling.symlink_to(tmp_path / "nowhere", target_is_directory=True)
    for out in (link, dangling):
        started = time.process_time()
        code, _, err = run(capsys, *argv, out, "--force")
        one_line_error(code, err, "symbolic link")
        assert time.process_time() - started < 2.0          # refused before any work
    assert sorted(p.name for p in elsewhere.iterdir()) == ["mine.txt"]
    assert not (tmp_path / "nowhere").exists()
    user = tmp_path / "user"
    user.mkdir()
    # A user's own file with the name of an output: never overwritten, even with --force.
    (user / "ss.csv").write_text("mine")
    (user / "fig4_c_over_a.png").write_text("mine")
    (user / "cmc.json").write_text("mine")
    code, _, err = run(capsys, *argv, user)
    one_line_error(code, err, "already exists and is not empty")
    code, _, err = run(capsys, *argv, user, "--force")
    one_line_error(code, err, "no phasefit-manifest.json")
    assert {p.name: p.read_text() for p in user.iterdir()} == {
        "ss.csv": "mine", "fig4_c_over_a.png": "mine", "cmc.json": "mine"}
    code, _, err = run(capsys, *argv, ".", "--force")
    one_line_error(code, err, "current folder")


def test_figures_under_a_full_disk_keep_the_previous_folder(capsys, tmp_path):
    # Formerly `figures --out F --force` rewrote F's files one by one: a failed write left a
    # truncated fig4 beside the old figures. Now the previous folder is untouched.
    out = tmp_path / "figs"
    assert run(capsys, "figures", "--out", out)[0] == 0
    before = snapshot(out)
    manifest = json.loads(before["phasefit-manifest.json"])
    assert sorted(manifest["files"]) == sorted(n for n in before if n.endswith(".png"))
    assert all(len(data) > FILE_SIZE_LIMIT for n, data in before.items() if n.endswith(".png"))
    done = run_limited([sys.executable, "-m", "phasefit", "figures", "--out", out, "--force"],
                       tmp_path)
    assert done.returncode == 2 and "Traceback" not in done.stderr, done.stderr
    assert len(done.stderr.strip().splitlines()) == 1 and "File too large" in done.stderr
    assert snapshot(out) == before
    assert leftovers(tmp_path) == []


# -- Ctrl-C in the first moments of a command ------------------------------------------------
#: The console entry's own two lines (`from phasefit.cli import main; sys.exit(main())`),
#: after a line on stderr, so that the delays below count from the entry (Python's own
#: start-up before it is outside phasefit: see docs/reports.md). The first ~20 ms after it
#: are the import of phasefit.cli itself, kept light (the last test).
ENTRY = ("import sys; sys.stderr.write('entry\\n'); sys.stderr.flush(); "
         "from phasefit.cli import main; sys.exit(main())")
#: `python -m phasefit` the same way.
MODULE = ("import runpy, sys; sys.stderr.write('entry\\n'); sys.stderr.flush(); "
          "runpy.run_module('phasefit', run_name='__main__', alter_sys=True)")


def interrupted_run(code, argv, delay, cwd):
    """Start ``code`` with ``argv``, send SIGINT ``delay`` s after its first line; the exit
    status and stderr."""
    p = subprocess.Popen([sys.executable, "-c", code, *map(str, argv)], cwd=cwd,
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        assert p.stderr.readline() == "entry\n"
        time.sleep(delay)
        p.send_signal(signal.SIGINT)
        err = p.stderr.read()
        return p.wait(timeout=60), err
    finally:
        p.kill()
        p.stderr.close()


@pytest.mark.parametrize("entry, delays", [
    (ENTRY, [0.02, 0.05, 0.1, 0.2, 0.3, 0.5]),
    (MODULE, [0.02, 0.1, 0.3]),
], ids=["console-entry", "python-m"])
def test_early_ctrl_c_is_one_line_and_130(tmp_path, entry, delays):
    # Formerly `phasefit.cli` imported numpy, scipy and every command module before main()
    # ran: a Ctrl-C in the first ~0.3 s printed a KeyboardInterrupt traceback (numpy turned
    # some into an ImportError traceback), and one during shutdown killed the process with
    # SIGINT (status -2). The surface command loads numpy, scipy, trimesh and Triangle.
    out = tmp_path / "x.stl"
    out.write_bytes(b"previous")
    statuses = []
    for delay in delays:
        status, err = interrupted_run(entry, [*SURFACE, "--out", out, "--force"], delay,
                                      tmp_path)
        assert "Traceback" not in err and "KeyboardInterrupt" not in err, (delay, err)
        assert status in (130, 0), (delay, status, err)
        if status == 130:
            assert err.strip().splitlines()[-1] == "phasefit: interrupted", (delay, err)
            assert out.read_bytes() == b"previous"          # an interrupt replaces nothing
        statuses.append(status)
        assert [p.name for p in tmp_path.iterdir() if ".tmp-" in p.name] == []
    assert 130 in statuses                # the early delays did interrupt the command


def test_an_ignored_sigint_stays_ignored(tmp_path):
    # A job started in the background by a shell script inherits SIGINT ignored; Python
    # keeps it so, and phasefit's own Ctrl-C handling must not undo that.
    p = subprocess.Popen([sys.executable, "-c", ENTRY, *SURFACE, "--out", tmp_path / "x.stl"],
                         cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                         text=True, preexec_fn=lambda: signal.signal(signal.SIGINT,
                                                                     signal.SIG_IGN))
    with p.stderr:
        assert p.stderr.readline() == "entry\n"
        for _ in range(5):
            time.sleep(0.1)
            p.send_signal(signal.SIGINT)
        err = p.stderr.read()
    assert p.wait(timeout=60) == 0 and "interrupted" not in err, err
    assert (tmp_path / "x.stl").read_bytes().startswith(b"phasefit")      # the STL header


def test_into_package_refuses_before_any_work(capsys, tmp_path, monkeypatch):
    # --into-package replaces each installed table whole (phasefit.atomic); it needs --force
    # for the existing files and never writes through a link placed among them.
    import phasefit.cli.geometry as geometry

    (tmp_path / "ss.csv").write_text("installed")
    (tmp_path / "ht.csv").symlink_to(tmp_path / "elsewhere.csv")
    monkeypatch.setattr(geometry, "_package_data_dir", lambda package: tmp_path)
    code, _, err = run(capsys, "tables", "build", "--quiet", "--into-package")
    one_line_error(code, err, "already exists; pass --force")
    code, _, err = run(capsys, "tables", "build", "--quiet", "--into-package", "--force")
    one_line_error(code, err, "symbolic link")
    assert (tmp_path / "ss.csv").read_text() == "installed"
    assert not (tmp_path / "elsewhere.csv").exists()


def test_import_phasefit_cli_loads_nothing_but_itself():
    # The console entry imports phasefit.cli before main() can catch Ctrl-C: that import must
    # stay this light, and the public API must still be there on first use.
    code = ("import sys; before = set(sys.modules); import phasefit.cli; "
            "new = sorted(set(sys.modules) - before); "
            "import phasefit, phasefit.minimal as m; "
            "same = all(getattr(phasefit, n) is getattr(m, n) for n in "
            "('compute_member', 'load_table', 'QUANTITIES', 'omega0_for_c_over_a')); "
            "print(new, same, all(hasattr(phasefit, n) for n in phasefit.__all__))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True)
    assert done.stdout.strip() == "['phasefit', 'phasefit.cli', 'phasefit.cli.main'] True True"
