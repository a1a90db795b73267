"""Local worker processes whose death is noticed: the one pool of ``assess`` and ``index``.

:func:`in_processes` runs a function over items on ``jobs`` fresh interpreters ("spawn":
never a fork of this threaded process) with :class:`concurrent.futures.ProcessPoolExecutor`,
keeping only a few items in flight (memory does not grow with the batch). A worker that dies
(killed, out of memory, a crash in native code) breaks the pool; the run then ends with
:class:`~phasefit.errors.WorkerDiedError` naming the worker and its signal, the other workers
are ended, and nothing waits forever. Workers ignore SIGINT: Ctrl-C reaches the whole process
group and the parent alone handles it (ending the workers), so no worker prints a traceback.
"""

import os
import signal
import time
from collections import deque

from .errors import WorkerDiedError

__all__ = ["in_processes", "max_jobs", "chunks"]


def max_jobs():
    """The largest ``--jobs`` of any command: 4 x the cores of this machine."""
    return 4 * (os.cpu_count() or 1)


def _init(initializer, initargs):
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if initializer is not None:
        initializer(*initargs)


def _chunk(fn, items):
    return [fn(item) for item in items]


def chunks(items, size):
    """``items`` in lists of ``size`` (the last one shorter), lazily."""
    chunk = []
    for item in items:
        chunk.append(item)
        if len(chunk) == size:
            yield chunk
            chunk = []
    if chunk:
        yield chunk


def _death(processes, settle=10.0):
    """The message for a broken pool: which worker died, and of what.

    The pool breaks as soon as a worker's pipes close, which the kernel does before the
    worker becomes a reapable zombie: wait (at most ``settle`` seconds) for an exit status
    that names the cause, or for every worker's, or a loaded machine finds none.
    """
    deadline = time.monotonic() + settle
    while True:
        codes = [(pid, p.exitcode) for pid, p in processes.items()]
        # The pool ends the survivors with SIGTERM once one has died: prefer any other cause.
        cause = [(pid, c) for pid, c in codes if c not in (None, 0, -signal.SIGTERM)]
        if cause or all(c is not None for _, c in codes) or time.monotonic() >= deadline:
            break
        time.sleep(0.01)
    dead = cause or [(pid, c) for pid, c in codes if c not in (None, 0)]
    if not dead:
        return "a worker process died"
    pid, code = dead[0]
    if code < 0:
        return f"worker process {pid} died (signal {-code})"
    return f"worker process {pid} died (exit status {code})"


def in_processes(fn, items, jobs, ordered=True, chunk=1, initializer=None, initargs=()):
    """Yield ``fn(item)`` for every item, computed on ``jobs`` local processes.

    Parameters
    ----------
    fn : picklable callable
    items : iterable
        Consumed lazily: at most ``2 * jobs`` chunks are in flight.
    jobs : int
        Worker processes (at least 2; callers run ``jobs == 1`` in their own process).
    ordered : bool
        Results in the order of ``items`` (True) or as they finish.
    chunk : int
        Items sent to a worker at once (fewer round trips for many small items).
    initializer, initargs
        Run once in each worker (after SIGINT is set to be ignored).

    Raises
    ------
    WorkerDiedError
        A worker process died; the other workers are ended first.
    """
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    from concurrent.futures.process import BrokenProcessPool
    import multiprocessing

    pool = ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("spawn"),
                               initializer=_init, initargs=(initializer, initargs))
    processes = {}
    clean = False
    try:
        pending = chunks(items, max(1, int(chunk)))
        flight = deque()

        def died():
            processes.update(getattr(pool, "_processes", None) or {})
            return WorkerDiedError(_death(processes))

        def submit():
            for part in pending:
                try:
                    flight.append(pool.submit(_chunk, fn, part))
                except BrokenProcessPool:       # broken between two results: same ending
                    raise died() from None
                except OSError:
                    # A pool that a dead worker broke may already have closed its wake-up
                    # pipe ("handle is closed"): the same ending, if a worker did die.
                    processes.update(getattr(pool, "_processes", None) or {})
                    if any(p.exitcode not in (None, 0) for p in processes.values()):
                        raise died() from None
                    raise
                processes.update(getattr(pool, "_processes", None) or {})
                return True
            return False

        for _ in range(2 * jobs):
            if not submit():
                break
        while flight:
            if ordered:
                done = flight.popleft()
            else:
                finished, _ = wait(flight, return_when=FIRST_COMPLETED)
                done = next(f for f in flight if f in finished)
                flight.remove(done)
            try:
                results = done.result()
            except BrokenProcessPool:
                raise died() from None
            submit()
            yield from results
        clean = True
    finally:
        if not clean:
            # An error, an interrupt or a consumer that stopped early: end the workers now
            # (their results are not wanted), then let the pool tidy up.
            processes.update(getattr(pool, "_processes", None) or {})
            for process in processes.values():
                if process.exitcode is None:
                    process.terminate()
        pool.shutdown(wait=True, cancel_futures=True)
