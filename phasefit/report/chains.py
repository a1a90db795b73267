"""The chain files of a report: ``chains/<stem>.csv`` and the ArviZ posterior ``chains/<stem>.nc``.

Both are written from one table, :data:`CHAIN_VARIABLES`: the CSV's columns after ``step``
and ``walker`` and the variables of the netCDF file's ``posterior`` group are its rows, in
its order. A sampled quantity added to the model is one more row (a coordinate of the chain
and its units); a chain without that coordinate leaves the row out of both files.

The netCDF file is an ArviZ InferenceData file (netCDF4/HDF5 groups, ArviZ's layout): group
``posterior`` with one variable per row of the table, group ``sample_stats`` with ``lp``,
the walkers' log-probabilities; every variable has dims ``(chain, draw)``, chain = emcee
walker, draw = kept step after burn-in, so that ``posterior[name][w, s]`` is the CSV's value
at ``walker = w, step = s``. Read it with ``arviz.from_netcdf(path)`` (tested with ArviZ 0.23) or
``xarray.open_dataset(path, group="posterior")``. It is written with h5netcdf (imported
only here, only when a file is written), part of the ``phasefit[arviz]`` extra.
"""

import contextlib
import importlib.util
from dataclasses import dataclass, field

import numpy as np

from .._version import __version__
from ..errors import PhasefitError

__all__ = ["ChainVariable", "CHAIN_VARIABLES", "chain_variables", "write_chain_csv",
           "write_inference_data", "arviz_missing", "require_arviz", "ARVIZ_INSTALL",
           "posterior_files_entry", "resolve_arviz"]

#: What to run to get the ArviZ posterior files.
ARVIZ_INSTALL = 'pip install "phasefit[arviz]"'
#: The modules the ArviZ posterior file needs: ArviZ to read it (the reason for the file),
#: h5netcdf to write it.
_ARVIZ_MODULES = ("arviz", "h5netcdf")


@dataclass(frozen=True)
class ChainVariable:
    """One sampled quantity as the chain files store it.

    Attributes
    ----------
    name : str
        CSV column and posterior variable name (units in the name where they are not 1).
    coordinate : int
        Index of the chain coordinate it is read from (the chain is ``(steps, walkers, D)``).
    transform : callable
        ``(steps, walkers) coordinate array -> (steps, walkers) values``.
    csv_format : str
        ``numpy.savetxt`` format of the CSV column.
    dtype : str
        numpy dtype of the posterior variable.
    attrs : dict
        netCDF attributes of the posterior variable: ``units`` (always), ``long_name``,
        ``description``.
    """

    name: str
    coordinate: int
    transform: object
    csv_format: str
    dtype: str
    attrs: dict = field(default_factory=dict)

    def values(self, chain):
        """This quantity over the chain: ``(steps, walkers)``."""
        return self.transform(chain[..., self.coordinate]).astype(self.dtype)


def _second_apolar(x):
    return x > 0


#: The sampled quantities: ω0 and the assignment from the signed coordinate x = ±ω0 (sign:
#: which labyrinth is apolar), a in nm. A later model's H·a is one more row here.
CHAIN_VARIABLES = (
    ChainVariable("omega0", 0, np.abs, "%.12g", "float64",
                  {"units": "1", "long_name": "omega0",
                   "description": "family parameter omega0 of Fogden (1996), |x| of the "
                                  "chain coordinate x = +-omega0"}),
    ChainVariable("second_labyrinth_apolar", 0, _second_apolar, "%d", "int8",
                  {"units": "1", "long_name": "second labyrinth apolar",
                   "description": "1: the apolar chains fill the second-listed labyrinth "
                                  "(S'' or T; x > 0), 0: the first (S' or H')"}),
    ChainVariable("a_nm", 1, np.asarray, "%.12g", "float64",
                  {"units": "nm", "long_name": "lattice constant a",
                   "description": "lattice constant a of the cell"}),
)


def chain_variables(chain):
    """The rows of :data:`CHAIN_VARIABLES` that ``chain`` (``(steps, walkers, D)``) has."""
    return tuple(v for v in CHAIN_VARIABLES if v.coordinate < chain.shape[-1])


def write_chain_csv(path, chain):
    """Write ``chain`` (``(steps, walkers, D)``) as CSV: one row per kept step and walker,
    ``step, walker`` then the columns of :func:`chain_variables`."""
    steps, walkers, _ = chain.shape
    step, walker = np.meshgrid(np.arange(steps), np.arange(walkers), indexing="ij")
    columns = chain_variables(chain)
    table = np.column_stack([step.ravel(), walker.ravel()]
                            + [v.values(chain).ravel() for v in columns])
    np.savetxt(path, table, fmt=["%d", "%d"] + [v.csv_format for v in columns],
               delimiter=",", header=",".join(["step", "walker"] + [v.name for v in columns]),
               comments="")


def arviz_missing():
    """The modules of the ``phasefit[arviz]`` extra that are not installed (a tuple; empty
    when the ArviZ posterior file can be written). Looks them up without importing them."""
    return tuple(m for m in _ARVIZ_MODULES if importlib.util.find_spec(m) is None)


def require_arviz(option="--arviz"):
    """Raise :class:`PhasefitError` (one line naming the install command) unless the ArviZ
    posterior file can be written."""
    missing = arviz_missing()
    if missing:
        raise PhasefitError(f"{option}: the ArviZ posterior files need {', '.join(missing)}, "
                            f"which {'is' if len(missing) == 1 else 'are'} not installed: "
                            f"{ARVIZ_INSTALL}")


def _emcee_version():
    try:
        from importlib.metadata import version

        return version("emcee")
    except Exception:  # noqa: BLE001 - metadata missing: the attribute says so
        return "unknown"


@contextlib.contextmanager
def _signals_held():
    """SIGINT and SIGTERM held back while HDF5 writes and closes the file (tens of ms), then
    delivered: an interrupt inside HDF5's close left an h5netcdf File whose finalizer raised
    it again, a traceback on stderr beside "phasefit: interrupted". Where signals cannot be
    blocked (no ``pthread_sigmask``), nothing is held."""
    import signal

    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


def write_inference_data(path, chain, log_prob, attrs):
    """Write one run as an ArviZ InferenceData netCDF file.

    Parameters
    ----------
    path : str or Path
        The ``.nc`` file (created or replaced).
    chain : (steps, walkers, D) ndarray
        Kept walker positions after burn-in (x = ±ω0, a in nm, ...).
    log_prob : (steps, walkers) ndarray
        Log-probability (natural log, up to a constant) at those positions.
    attrs : dict
        Attributes of both groups (str, int or float values), beside ``phasefit_version``,
        ``inference_library`` and ``inference_library_version``, e.g. ``family``,
        ``sample``, ``seed``.

    Notes
    -----
    Groups ``posterior`` (one variable per :func:`chain_variables` row, its ``attrs`` as
    netCDF attributes) and ``sample_stats`` (``lp``), each with the coordinate variables
    ``chain`` and ``draw``; dims ``(chain, draw)`` = (walker, kept step), ArviZ's order: the
    arrays are the chain transposed. Written with h5netcdf directly (netCDF4 on HDF5, what
    ArviZ's own ``to_netcdf`` writes), uncompressed: compression halved the size but doubled
    the time, and the file is smaller than the CSV without it
    (``benchmarks/arviz_files.py``).
    """
    import h5netcdf

    chain = np.asarray(chain)
    log_prob = np.asarray(log_prob, dtype=float)
    steps, walkers, _ = chain.shape
    if log_prob.shape != (steps, walkers):
        raise ValueError(f"log_prob has shape {log_prob.shape}, expected {(steps, walkers)}")
    common = {"phasefit_version": __version__, "inference_library": "emcee",
              "inference_library_version": _emcee_version(), **attrs}
    posterior = [(v.name, v.values(chain).T, v.attrs) for v in chain_variables(chain)]
    lp = [("lp", log_prob.T, {"units": "1", "long_name": "log-probability",
                               "description": "log posterior density of the walker's "
                                              "position, up to a constant"})]
    with _signals_held(), h5netcdf.File(path, "w") as f:
        for group, variables in (("posterior", posterior), ("sample_stats", lp)):
            g = f.create_group(group)
            g.dimensions = {"chain": walkers, "draw": steps}
            g.create_variable("chain", ("chain",), data=np.arange(walkers)).attrs[
                "description"] = "emcee walker"
            g.create_variable("draw", ("draw",), data=np.arange(steps)).attrs[
                "description"] = "kept step after burn-in"
            for name, values, var_attrs in variables:
                v = g.create_variable(name, ("chain", "draw"), data=np.ascontiguousarray(values))
                v.attrs.update(var_attrs)
            g.attrs.update(common)


def posterior_files_entry(written, why_not=None):
    """The ``posterior_files`` entry of summary.json: whether the ArviZ files were written
    and, if not, why (one sentence for the whole report).

    Parameters
    ----------
    written : bool
        Whether every run's ``chains/<stem>_<family>.nc`` was written.
    why_not : str, optional
        Why not (e.g. the extra is missing, or ``--no-arviz``).
    """
    entry = {"format": "ArviZ InferenceData (netCDF4), read with arviz.from_netcdf",
             "path": "chains/<sample>_<family>.nc", "written": bool(written)}
    if not written:
        entry["reason"] = why_not or "not requested"
    return entry


def resolve_arviz(requested, option="--arviz"):
    """Whether to write the ArviZ posterior files, and summary.json's ``posterior_files``.

    Parameters
    ----------
    requested : bool or None
        True: they must be written (raises :class:`PhasefitError` naming the install command
        when the ``phasefit[arviz]`` extra is missing; checked before any sampling). False:
        not written. None (the default of ``assess`` and :func:`.folder.write_report`):
        written when the extra is installed, else not, and the entry says why.
    option : str
        How the request is named in messages (``--arviz``, ``--no-arviz``, ``arviz=True``).

    Returns
    -------
    (bool, dict)
        Whether to write them, and the :func:`posterior_files_entry`.
    """
    if requested is False:
        return False, posterior_files_entry(False, f"not requested ({option})")
    if requested:
        require_arviz(option)
        return True, posterior_files_entry(True)
    missing = arviz_missing()
    if missing:
        return False, posterior_files_entry(
            False, f"{', '.join(missing)} not installed ({ARVIZ_INSTALL} adds them)")
    return True, posterior_files_entry(True)
