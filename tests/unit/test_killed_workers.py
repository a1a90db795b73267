"""A worker process that dies ends the run (one line, exit status 1), never hangs it.

Real processes: ``phasefit assess|index --jobs 2`` runs as a subprocess, and one of its
worker processes is killed with SIGKILL (``os.kill``). The run must end on its own with
"worker process N died (signal 9); nothing was replaced", remove its stage and leave the
previous report as it was.
"""

import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.skipif(not Path("/proc/self/stat").exists(),
                                reason="finds the worker processes in /proc")

HEADER = "sample,lattice,a,a_err,c,c_err,phi_apolar,phi_err"


def workers_of(pid):
    """PIDs of the worker processes of ``pid``: its children but the resource tracker."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
            cmdline = (entry / "cmdline").read_bytes()
        except OSError:
            continue
        ppid = int(stat.rsplit(")", 1)[1].split()[1])
        if ppid == pid and b"resource_tracker" not in cmdline:
            found.append(int(entry.name))
    return found


def kill_a_worker(argv, cwd):
    proc = subprocess.Popen([sys.executable, "-m", "phasefit", *argv], cwd=cwd,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60
        while not (found := workers_of(proc.pid)):
            assert proc.poll() is None, proc.stderr.read()
            assert time.monotonic() < deadline, "no worker process appeared"
            time.sleep(0.02)
        victim = found[0]
        os.kill(victim, signal.SIGKILL)
        _, err = proc.communicate(timeout=60)       # a hang fails here
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    return proc.returncode, err, victim


def snapshot(folder):
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in folder.rglob("*")
            if p.is_file()}


def check_ended(code, err, victim, tmp_path, out, before):
    lines = err.strip().splitlines()
    assert code == 1, err
    match = re.fullmatch(r"phasefit: error: worker process (\d+) died \(signal 9\); nothing "
                         r"was replaced", lines[-1])
    assert match and int(match.group(1)) == victim, err
    assert "Traceback" not in err
    assert snapshot(out) == before                             # the previous report intact
    assert not [p for p in tmp_path.iterdir() if ".tmp-" in p.name]     # the stage removed


def test_assess_ends_when_a_worker_is_killed(tmp_path):
    rows = [f"S{i},tetragonal,10.{i},0.05,7.5,0.05,0.45,0.02" for i in range(16)]
    (tmp_path / "in.csv").write_text(HEADER + "\n" + "\n".join(rows[:1]) + "\n")
    fast = ["--no-plots", "--max-steps", "20", "--walkers", "8", "--calibration-sims", "10"]
    done = subprocess.run([sys.executable, "-m", "phasefit", "assess", "in.csv", "--out", "r",
                           *fast], cwd=tmp_path, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    before = snapshot(tmp_path / "r")
    (tmp_path / "in.csv").write_text(HEADER + "\n" + "\n".join(rows) + "\n")
    code, err, victim = kill_a_worker(["assess", "in.csv", "--out", "r", "--force", "--no-plots",
                                       "--jobs", "2"], tmp_path)
    check_ended(code, err, victim, tmp_path, tmp_path / "r", before)


def test_index_ends_when_a_worker_is_killed(tmp_path):
    from phasefit.scattering import synthetic_profile

    folder = tmp_path / "series"
    folder.mkdir()
    q = np.linspace(0.3, 2.0, 1400)
    rng = np.random.default_rng(0)
    ql = np.array([0.5, 0.7, 0.9, 1.3])
    for i in range(24):
        I, s = synthetic_profile(q, ql * (1 + 0.001 * i), np.full(4, 2.0), np.full(4, 0.012),
                                 0.5, (0.5, 2.0), 0.02, rng)
        body = "\n".join(f"{x:.6f} {y:.6g} {z:.4g}" for x, y, z in zip(q, I, s))
        (folder / f"run_{i}.dat").write_text("# q_nm^-1 I sigma\n" + body + "\n")
    first = subprocess.run([sys.executable, "-m", "phasefit", "index", "series/run_0.dat",
                            "--out", "r"], cwd=tmp_path, capture_output=True, text=True)
    assert first.returncode == 0, first.stderr
    before = snapshot(tmp_path / "r")
    code, err, victim = kill_a_worker(["index", "series", "--out", "r", "--force", "--jobs",
                                       "2"], tmp_path)
    check_ended(code, err, victim, tmp_path, tmp_path / "r", before)


class LateZombie:
    """A stand-in for a killed ``multiprocessing.Process``: its pipes are closed (the pool
    is broken) but the kernel has not yet made it a zombie, so ``exitcode`` reads None for
    the first few looks, as on a loaded machine."""

    def __init__(self, code, looks):
        self.code, self.looks = code, looks

    @property
    def exitcode(self):
        self.looks -= 1
        return None if self.looks > 0 else self.code


def test_the_dead_worker_is_named_even_when_its_exit_status_comes_late():
    from phasefit.processes import _death

    processes = {101: LateZombie(-signal.SIGTERM, 2), 202: LateZombie(-signal.SIGKILL, 30)}
    assert _death(processes) == "worker process 202 died (signal 9)"
