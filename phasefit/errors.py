"""Exceptions raised by phasefit.

Every error a user can cause derives from :class:`PhasefitError`; the CLI turns these into a
one-line message and a non-zero exit status.
"""

__all__ = ["PhasefitError", "UnknownFamilyError", "OutOfRangeError", "DataFormatError",
           "WorkerDiedError"]


class PhasefitError(Exception):
    """Base class of all errors phasefit raises on purpose."""


class UnknownFamilyError(PhasefitError, ValueError):
    """A family name that matches neither S'-S'' nor H'-T."""


class OutOfRangeError(PhasefitError, ValueError):
    """A parameter outside the range where phasefit meets its accuracy target.

    Raised, for example, for an ``omega0`` outside the accurate range of the exact computation
    or outside a shipped table, and for a c/a ratio above the family's maximum.
    """


class DataFormatError(PhasefitError, ValueError):
    """Input data (a file or a table) that does not have the expected form."""


class WorkerDiedError(PhasefitError):
    """A local worker process died (killed, out of memory, a crash): the run ends, exit
    status 1, and nothing is replaced."""
