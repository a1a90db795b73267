"""Assessing many samples: each in isolation, in this process, on local processes, or on a
Dask distributed cluster, with the same numbers whichever way.

Every sample's seed comes from the run seed and the sample's name alone
(:func:`sample_seed`), so a sample's result does not depend on its row, on the other rows,
on ``jobs`` or on the scheduler. Each sample is assessed in isolation (:func:`assess_one`):
a :class:`~phasefit.errors.PhasefitError`, or any numerical failure, becomes a
:class:`SampleFailure` for that sample only. :func:`assess_many` yields results as they
finish, keeping only a few samples in flight, so memory does not grow with the batch.
"""

import hashlib
from dataclasses import dataclass

import numpy as np

from ..errors import PhasefitError
from ..processes import in_processes
from .assess import AssessOptions, assess_sample

__all__ = ["sample_seed", "assess_one", "assess_many", "SampleFailure"]


@dataclass(frozen=True)
class SampleFailure:
    """A sample that could not be assessed (the others go on)."""

    sample: object
    message: str


def sample_seed(run_seed, name):
    """Seed of one sample: from the run seed and the sample's name (UTF-8), nothing else."""
    digest = hashlib.sha256(name.encode("utf-8", "surrogatepass")).digest()
    entropy = [int(run_seed), int.from_bytes(digest[:16], "big")]
    return int(np.random.SeedSequence(entropy).generate_state(1)[0])


def assess_one(sample, options=AssessOptions()):
    """Assess one sample in isolation: its assessment, or a :class:`SampleFailure`."""
    try:
        with np.errstate(all="ignore"):
            return assess_sample(sample, options, seed=sample_seed(options.seed, sample.sample))
    except PhasefitError as exc:
        return SampleFailure(sample, str(exc))
    except (ArithmeticError, ValueError, IndexError, np.linalg.LinAlgError) as exc:
        # Validation at the entry should leave nothing to get here; if something does, the
        # row is reported and the batch goes on.
        return SampleFailure(sample, f"numerical failure while assessing this sample "
                                     f"({type(exc).__name__}: {exc}); the input passed the "
                                     f"checks, so please report it with this row")


_FINISH = None     # a worker process's ``finish`` (set once, by the pool's initializer)


def _init_worker(finish):
    global _FINISH
    _FINISH = finish


def _finished(result, finish):
    if finish is None or isinstance(result, SampleFailure):
        return result
    return finish(result)


def _indexed(args):
    index, sample, options = args
    return index, _finished(assess_one(sample, options), _FINISH)


def assess_many(samples, options=AssessOptions(), jobs=1, scheduler=None, finish=None):
    """Assess ``samples``, yielding ``(index, outcome)`` as each finishes.

    ``outcome`` is a :class:`SampleFailure`, or ``finish(assessment)`` (the assessment itself
    without ``finish``). ``finish`` (picklable) runs in the process that assessed the sample
    on this machine (e.g. to write its files there, so the writing scales with ``jobs``),
    and here for samples from a Dask cluster.

    Parameters
    ----------
    samples : sequence of Sample
        Validated samples.
    options : AssessOptions
        Settings (``options.seed`` is the run seed).
    jobs : int
        Local worker processes (1: in this process); not used with ``scheduler``. A worker
        that dies raises :class:`~phasefit.errors.WorkerDiedError`.
    scheduler : str, optional
        Address of a running Dask distributed scheduler (``tcp://host:8786``) to run the
        samples on instead (needs the ``phasefit[dask]`` extra).

    The order of the results is that of completion; the numbers do not depend on it.
    """
    if scheduler is not None:
        for index, result in _on_dask(samples, options, scheduler):
            yield index, _finished(result, finish)
    elif jobs <= 1:
        for index, sample in enumerate(samples):
            yield index, _finished(assess_one(sample, options), finish)
    else:
        # Worker processes that die end the run (WorkerDiedError), never hang it.
        tasks = ((i, s, options) for i, s in enumerate(samples))
        yield from in_processes(_indexed, tasks, jobs, ordered=False,
                                initializer=_init_worker, initargs=(finish,))


#: Seconds to wait for a Dask scheduler's answer, the connection and the handshake together.
CONNECT_TIMEOUT = 10.0


def _connect(client_class, address, timeout=CONNECT_TIMEOUT):
    """A Dask client of the scheduler at ``address``, or PhasefitError within ``timeout``.

    ``Client(timeout=...)`` bounds the TCP connection but not the handshake after it: a peer
    that accepts the connection and never answers as a scheduler (an HTTP server, say) held
    it forever. The client is made in a daemon thread, so a peer that never answers leaves
    nothing behind that keeps the process alive.
    """
    import threading

    made = {}

    def make():
        try:
            made["client"] = client_class(address, timeout=timeout)
        except Exception as exc:          # reported below, in the caller's thread
            made["error"] = exc

    thread = threading.Thread(target=make, daemon=True, name="dask-connect")
    thread.start()
    thread.join(timeout + 2.0)
    if "client" in made:
        return made["client"]
    why = made.get("error") or f"no answer as a Dask scheduler within {timeout:g} s"
    raise PhasefitError(f"cannot reach the Dask scheduler at {address}: {why}")


def _on_dask(samples, options, address):
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise PhasefitError("--scheduler needs Dask distributed: pip install "
                            "'phasefit[dask]'") from None
    client = _connect(Client, address)
    try:
        # Twice as many samples in flight as the cluster has threads (at least 2): every
        # worker busy, and only a bounded number of results waiting here.
        window = max(2, 2 * sum(client.nthreads().values()))
        pending = iter(enumerate(samples))
        futures = as_completed()
        index_of = {}

        def submit_next():
            for index, sample in pending:
                future = client.submit(assess_one, sample, options, pure=False)
                index_of[future.key] = index
                futures.add(future)
                return True
            return False

        for _ in range(window):
            if not submit_next():
                break
        for future in futures:
            result = future.result()
            index = index_of.pop(future.key)
            future.release()
            submit_next()
            yield index, result
    finally:
        client.close()
