"""`assess --jobs N` and `--scheduler ADDRESS`: the same bytes as one process.

The reference is the run with ``--jobs 1`` (samples in this process, in file order): a
sample's seed comes from the run seed and its name only, so local worker processes and a
real Dask ``LocalCluster`` must reproduce its chains and summary exactly.
"""

import time

import pytest

from phasefit.cli.main import main
from phasefit.report import arviz_missing

HEADER = "sample,lattice,a,a_err,c,c_err,phi_apolar,phi_err"
ROWS = ["S1,tetragonal,10.0,0.05,7.5,0.05,0.45,0.02",
        "H1,hexagonal,9.0,0.05,7.0,0.05,0.40,0.02",
        "U1,unknown,11.0,0.06,8.0,0.05,0.50,0.02",
        "S2,tetragonal,10.5,0.05,6.5,0.05,0.35,0.02"]
FAST = ["--no-plots", "--max-steps", "20", "--walkers", "8", "--seed", "5"]


def report(capsys, tmp_path, name, *extra):
    path = tmp_path / "in.csv"
    path.write_text(HEADER + "\n" + "\n".join(ROWS) + "\n")
    out = tmp_path / name
    code = main(["assess", str(path), "--out", str(out), *FAST, *extra])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    files = {p.relative_to(out).as_posix(): p.read_bytes() for p in out.rglob("*")
             if p.is_file() and p.name != "phasefit-manifest.json"}
    return files, captured.out


def test_jobs_2_gives_the_bytes_of_jobs_1(capsys, tmp_path):
    one, text_one = report(capsys, tmp_path, "one", "--jobs", "1")
    two, text_two = report(capsys, tmp_path, "two", "--jobs", "2")
    assert len([f for f in one if f.startswith("chains/") and f.endswith(".csv")]) == 5
    # (U1: both families), and with the phasefit[arviz] extra each CSV's ArviZ file:
    # netCDF files too are the same bytes whatever process wrote them.
    assert len([f for f in one if f.endswith(".nc")]) == (0 if arviz_missing() else 5)
    assert one == two
    assert text_one == text_two            # printed in file order, whatever finished first


def test_dask_local_cluster_gives_the_bytes_of_a_local_run(capsys, tmp_path):
    distributed = pytest.importorskip("distributed")
    local, _ = report(capsys, tmp_path, "local")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        remote, _ = report(capsys, tmp_path, "dask", "--scheduler", cluster.scheduler_address)
    assert local == remote


def test_a_peer_that_is_no_scheduler_is_one_line_not_a_hang(tmp_path):
    # An HTTP server on the loopback accepts the connection and never answers Dask's
    # handshake; Client(timeout=...) alone waited forever there. A subprocess: the stuck
    # connection attempt stays behind in a daemon thread until its process ends.
    import subprocess
    import sys
    import threading
    from http.server import SimpleHTTPRequestHandler, ThreadingHTTPServer

    from phasefit.inference.batch import CONNECT_TIMEOUT

    # a thread per connection: the one Dask opens waits forever, and must not block shutdown
    server = ThreadingHTTPServer(("127.0.0.1", 0), SimpleHTTPRequestHandler)
    server.daemon_threads = True
    threading.Thread(target=server.serve_forever, daemon=True).start()
    path = tmp_path / "in.csv"
    path.write_text(HEADER + "\n" + ROWS[0] + "\n")
    try:
        start = time.monotonic()
        done = subprocess.run([sys.executable, "-m", "phasefit", "assess", str(path), "--out",
                               str(tmp_path / "r"), *FAST, "--scheduler",
                               f"tcp://127.0.0.1:{server.server_port}"],
                              capture_output=True, text=True, timeout=CONNECT_TIMEOUT + 60)
        took = time.monotonic() - start
    finally:
        server.shutdown()
        server.server_close()
    assert done.returncode == 2 and "no answer as a Dask scheduler" in done.stderr, done.stderr
    assert len(done.stderr.strip().splitlines()) == 1
    assert took < CONNECT_TIMEOUT + 30                # bounded, not a hang
    assert not (tmp_path / "r").exists()


def test_unreachable_scheduler_is_one_line(capsys, tmp_path):
    path = tmp_path / "in.csv"
    path.write_text(HEADER + "\n" + ROWS[0] + "\n")
    code = main(["assess", str(path), "--out", str(tmp_path / "r"), *FAST,
                 "--scheduler", "tcp://127.0.0.1:9"])
    err = capsys.readouterr().err
    assert code == 2 and "cannot reach the Dask scheduler" in err
    assert not (tmp_path / "r").exists()
