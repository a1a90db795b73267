"""pytest configuration shared by the doctests in phasefit/ and the tests in tests/."""

import matplotlib

matplotlib.use("Agg")

# Running the module would call the CLI.
collect_ignore = ["phasefit/__main__.py"]
