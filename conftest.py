"""pytest configuration shared by the doctests in phasefit/ and the tests in tests/."""

import os

# "-n auto" runs one test process per core; a BLAS that starts its own thread per core in each
# of them oversubscribes the machine (measured: twice the CPU time for the same wall time).
# Set before matplotlib brings in numpy, which reads these once.
for _name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_name, "1")

import matplotlib  # noqa: E402

matplotlib.use("Agg")

# Running the module would call the CLI.
collect_ignore = ["phasefit/__main__.py"]
