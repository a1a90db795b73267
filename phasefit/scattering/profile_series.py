"""Indexing many samples: one task per peak list or profile, optionally on several processes.

Each task is self-contained (the data, the candidate names, the detection threshold) and its
result is plain data, so a series of thousands of profiles spreads over processes with
:func:`phasefit.processes.in_processes` (a worker that dies ends the run with one line);
results come back in input order.

Two routes: :func:`read_tasks` then :func:`analyse_all` holds every task and result;
:func:`check_inputs` then :func:`analyse_stream` (what ``phasefit index`` uses) checks every
input first, then reads, analyses and yields one sample at a time, so that memory stays flat
in the number of profiles. Both give the same numbers.
"""

from collections import deque
from dataclasses import dataclass

import numpy as np

from ..errors import PhasefitError
from ..processes import in_processes
from .indexing import CELL_RANGE_NM, Q_REL_ERROR, index_peaks
from .io import expand_inputs, is_peak_list, read_peak_list, read_profile
from .lattices import get_lattice
from .peaks import fit_peaks

__all__ = ["Task", "Result", "CheckedInput", "analyse", "analyse_all", "analyse_stream",
           "check_inputs", "read_tasks"]


@dataclass
class Task:
    """One sample to index: a peak list (q, q_err) or a profile (q, I, sigma), q in 1/nm."""

    sample: str
    q: np.ndarray
    q_err: np.ndarray = None
    I: np.ndarray = None
    sigma: np.ndarray = None
    hkl_user: list = None
    source: str = ""
    #: How the input was read (``Profile.meta`` / ``PeakList.meta``): sigma_estimated,
    #: masked_bins, q_range, ...
    meta: dict = None

    @property
    def is_profile(self):
        return self.I is not None


@dataclass
class Result:
    """The outcome of one task: the indexing and, for a profile, the fitted peaks."""

    task: Task
    indexing: object
    fitted: object = None


def analyse(task, lattice_names, min_snr=5.0, q_rel_error=Q_REL_ERROR, cell_range=CELL_RANGE_NM,
            coexistence=False):
    """Fit the peaks of a profile (if it is one) and index them against ``lattice_names``.

    A profile's peaks cut by the end of the data (``edge``) and its broad features are not
    indexed; ``q_rel_error``, ``cell_range`` and ``coexistence`` are those of
    :func:`~phasefit.scattering.index_peaks`.
    """
    lattices = tuple(get_lattice(n) for n in lattice_names)
    settings = {"q_rel_error": q_rel_error, "cell_range": cell_range,
                "coexistence": coexistence}
    if not task.is_profile:
        # A peak list cut to a q range was measured there: lines outside are not unobserved.
        q_range = (task.meta or {}).get("q_range")
        return Result(task, index_peaks(task.q, task.q_err, lattices, task.sample,
                                        q_range=None if q_range is None else tuple(q_range),
                                        hkl_user=task.hkl_user, **settings))
    fitted = fit_peaks(task.q, task.I, task.sigma, min_snr=min_snr)
    use = fitted.bragg
    q_range = (float(task.q[0]), float(task.q[-1]))
    ix = index_peaks(fitted.q[use], fitted.q_err[use], lattices, task.sample, q_range=q_range,
                     **settings)
    return Result(task, ix, fitted)


def _run(args):
    task, names, min_snr, settings = args
    return analyse(task, names, min_snr, **settings)


def analyse_all(tasks, lattice_names, min_snr=5.0, jobs=1, progress=True,
                q_rel_error=Q_REL_ERROR, cell_range=CELL_RANGE_NM, coexistence=False):
    """Analyse ``tasks`` (in order) on ``jobs`` processes with a tqdm progress bar.

    Parameters
    ----------
    tasks : list of Task
    lattice_names : sequence of str
    min_snr : float
    jobs : int
        Worker processes (1: in this process).
    progress : bool
        Show a progress bar on stderr (only for more than one task).
    q_rel_error, cell_range, coexistence
        As for :func:`~phasefit.scattering.index_peaks`.

    Returns
    -------
    list of Result
    """
    from tqdm import tqdm

    names = tuple(lattice_names)
    # disable=None: the bar only on a terminal, so logs and pipes stay clean.
    quiet = not progress or len(tasks) < 2
    bar = tqdm(total=len(tasks), unit="sample", disable=True if quiet else None, desc="indexing")
    settings = {"q_rel_error": q_rel_error, "cell_range": cell_range,
                "coexistence": coexistence}
    args = [(t, names, min_snr, settings) for t in tasks]
    out = []
    try:
        if jobs <= 1 or len(tasks) < 2:
            for a in args:
                out.append(_run(a))
                bar.update()
        else:
            # Worker processes that die end the run (WorkerDiedError), never hang it.
            chunk = max(1, min(32, len(args) // (4 * jobs)))
            for r in in_processes(_run, args, jobs, ordered=True, chunk=chunk):
                out.append(r)
                bar.update()
    finally:
        bar.close()
    return out


def read_tasks(inputs, q_unit=None, wavelength=None, q_range=None, sigma_from_scatter=False):
    """Read peak lists and profiles (files or folders) into one :class:`Task` per sample.

    Parameters
    ----------
    inputs : sequence of str or Path
        Peak-list CSV files, profiles, or folders of them.
    q_unit : str, optional
        q unit (``nm^-1`` or ``A^-1``) of profiles whose header does not name it and of peak
        lists without a unit column or a unit in the q column's name.
    wavelength : float, optional
        Wavelength (nm) of profiles in 2theta.
    q_range : (float, float), optional
        (QMIN, QMAX) in 1/nm: profiles are cut to it before their peaks are fitted, peak
        lists keep the peaks inside it.
    sigma_from_scatter : bool
        Profiles' sigma estimated from the scatter of I, not taken from the files.

    Raises
    ------
    PhasefitError
        Unreadable input (file, line and column named) or a sample name given twice.
    """
    tasks = []
    for path in expand_inputs(inputs):
        if is_peak_list(path):
            for pl in read_peak_list(path, q_unit, q_range):
                tasks.append(Task(pl.sample, pl.q, pl.q_err, hkl_user=pl.hkl, source=str(path),
                                  meta=pl.meta))
        else:
            pr = read_profile(path, q_unit, wavelength, q_range, sigma_from_scatter)
            tasks.append(Task(pr.sample, pr.q, I=pr.I, sigma=pr.sigma, source=str(path),
                              meta=pr.meta))
    seen = {}
    for t in tasks:
        if t.sample in seen:
            raise PhasefitError(f"sample {t.sample!r} appears twice ({seen[t.sample]} and "
                                f"{t.source}); sample names must be unique")
        seen[t.sample] = t.source
    return tasks


@dataclass
class CheckedInput:
    """One sample found valid by :func:`check_inputs`, without its profile's arrays.

    ``task`` holds a peak list's :class:`Task` (its few peaks); a profile's is None and the
    file is read again by :func:`analyse_stream` when its turn comes.
    """

    sample: str
    source: str
    meta: dict
    is_profile: bool
    task: Task = None


@dataclass(frozen=True)
class _ReadOptions:
    """How inputs are read (the arguments of :func:`read_tasks` after ``inputs``)."""

    q_unit: str = None
    wavelength: float = None
    q_range: tuple = None
    sigma_from_scatter: bool = False


def check_inputs(inputs, q_unit=None, wavelength=None, q_range=None, sigma_from_scatter=False):
    """Read and check every input, as :func:`read_tasks`, keeping only what is small.

    The first of two passes: every input is checked (any error raised here, before a single
    output is written), but a profile's q, I and sigma are dropped as soon as it has been
    read; :func:`analyse_stream` reads it again. Memory stays flat in the number of
    profiles; peak lists are kept (a few peaks each, packed in arrays).

    Parameters and errors as for :func:`read_tasks`.

    Returns
    -------
    list of CheckedInput
        In input order; ``meta`` and ``source`` as the tasks of :func:`read_tasks` have them.
    """
    checked = []
    seen = {}
    for path in expand_inputs(inputs):
        if is_peak_list(path):
            found = [CheckedInput(pl.sample, str(path), pl.meta, False,
                                  Task(pl.sample, pl.q, pl.q_err, hkl_user=pl.hkl,
                                       source=str(path), meta=pl.meta))
                     for pl in read_peak_list(path, q_unit, q_range)]
        else:
            pr = read_profile(path, q_unit, wavelength, q_range, sigma_from_scatter)
            found = [CheckedInput(pr.sample, str(path), pr.meta, True)]
            del pr                        # the arrays go; the file is read again in its turn
        for c in found:
            if c.sample in seen:
                raise PhasefitError(f"sample {c.sample!r} appears twice ({seen[c.sample]} and "
                                    f"{c.source}); sample names must be unique")
            seen[c.sample] = c.source
        checked.extend(found)
    return checked


def _load(checked, options):
    """The :class:`Task` of a checked input; a profile read again from its file."""
    if not checked.is_profile:
        return checked.task
    pr = read_profile(checked.source, options.q_unit, options.wavelength, options.q_range,
                      options.sigma_from_scatter)
    return Task(pr.sample, pr.q, I=pr.I, sigma=pr.sigma, source=checked.source, meta=pr.meta)


def _stream_args(pending, names, min_snr, settings, options):
    # Taken off the queue as consumed: no task outlives its turn in this generator.
    while pending:
        item = pending.popleft()
        task = _load(item, options)
        item.task = None
        del item
        yield task, names, min_snr, settings
        del task


def analyse_stream(checked, lattice_names, min_snr=5.0, jobs=1, progress=True,
                   q_rel_error=Q_REL_ERROR, cell_range=CELL_RANGE_NM, coexistence=False,
                   q_unit=None, wavelength=None, q_range=None, sigma_from_scatter=False):
    """Analyse checked inputs one at a time, yielding each :class:`Result` in input order.

    The second pass after :func:`check_inputs`: a profile is read again just before its
    analysis, and nothing here keeps a task or a result once the next one is asked for, so
    memory stays flat in the number of samples as long as the caller keeps only what it
    needs of each result. The numbers are those of :func:`analyse_all` on :func:`read_tasks`.

    Parameters
    ----------
    checked : list of CheckedInput
        From :func:`check_inputs`; emptied as it is consumed (the peak lists' tasks are let
        go one by one).
    lattice_names, min_snr, jobs, progress, q_rel_error, cell_range, coexistence
        As for :func:`analyse_all`.
    q_unit, wavelength, q_range, sigma_from_scatter
        As given to :func:`check_inputs` (the profiles are read again with them).

    Raises
    ------
    PhasefitError
        A profile that changed between the two passes and no longer reads; a worker that
        died (:class:`~phasefit.errors.WorkerDiedError`).
    """
    from tqdm import tqdm

    names = tuple(lattice_names)
    total = len(checked)
    quiet = not progress or total < 2
    bar = tqdm(total=total, unit="sample", disable=True if quiet else None, desc="indexing")
    settings = {"q_rel_error": q_rel_error, "cell_range": cell_range,
                "coexistence": coexistence}
    options = _ReadOptions(q_unit, wavelength, q_range, sigma_from_scatter)
    pending = checked if isinstance(checked, deque) else deque(checked)
    if pending is not checked:
        checked.clear()
    args = _stream_args(pending, names, min_snr, settings, options)
    try:
        if jobs <= 1 or total < 2:
            for a in args:
                result = _run(a)
                del a
                bar.update()
                yield result
                del result
        else:
            chunk = max(1, min(32, total // (4 * jobs)))
            for result in in_processes(_run, args, jobs, ordered=True, chunk=chunk):
                bar.update()
                yield result
                del result
    finally:
        bar.close()
