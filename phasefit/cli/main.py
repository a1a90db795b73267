"""The ``phasefit`` command: parser and dispatch.

Each command module (:mod:`.geometry`, :mod:`.assess`, :mod:`.surface`) registers its
subcommands; each subcommand parses its options, calls the library and prints the result.
:class:`~phasefit.errors.PhasefitError` becomes a one-line message on stderr and exit status 2;
Ctrl-C becomes "phasefit: interrupted" and exit status 130; a worker process that died
becomes one line and exit status 1.
Only the modules a command needs are imported, so ``phasefit --help`` stays fast.
"""

import argparse
import signal
import sys

from .._version import __version__
from ..errors import PhasefitError, WorkerDiedError
from ..families import FAMILY_NAMES
from . import assess, cmc, geometry, index, levelsets, surface
from .output import printable

__all__ = ["main", "build_parser"]


class _UsageError(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    """argparse whose errors reach :func:`main` as exceptions (one line, exit status 2)."""

    def error(self, message):
        raise _UsageError(message)


def build_parser():
    """The argument parser of the ``phasefit`` command."""
    p = _Parser(prog="phasefit", description="Minimal-surface models of lyotropic "
                "intermediate phases: the S'-S'' (P4/mmm) and H'-T (P6/mmm) families; the "
                "cubic P, D and G surfaces (phasefit family p|d|g).")
    p.add_argument("--version", action="version", version=f"phasefit {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    family_help = "family: " + ", ".join(FAMILY_NAMES)
    for module in (geometry, assess, surface, index, levelsets, cmc):
        module.register(sub, _Parser, family_help)
    return p


def main(argv=None) -> int:
    """Run the ``phasefit`` command with ``argv`` (default: ``sys.argv[1:]``)."""
    previous = _on_sigterm()
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        if args.command is None:
            # No command: the usage and the list of commands, as `git` does (exit status 2).
            parser.print_help(sys.stderr)
            return 2
        return args.func(args)
    except KeyboardInterrupt:
        # Ctrl-C: one line and the shell's status for SIGINT; any report being written was
        # discarded (the previous one, if any, is untouched).
        print("phasefit: interrupted", file=sys.stderr)
        return 130
    except _Terminated:
        print("phasefit: terminated", file=sys.stderr)
        return 143
    except WorkerDiedError as exc:
        # Not the input's fault: exit status 1; any report being written was discarded.
        print(printable(f"phasefit: error: {exc}; nothing was replaced"), file=sys.stderr)
        return 1
    except (PhasefitError, _UsageError) as exc:
        print(printable(f"phasefit: error: {exc}"), file=sys.stderr)
        return 2
    except BrokenPipeError:
        # The reader (e.g. `head`) stopped early: exit quietly, as command-line tools do.
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except OSError as exc:
        where = f" {exc.filename}" if exc.filename else ""
        print(printable(f"phasefit: error: cannot write or read{where}: "
                        f"{exc.strerror or exc}"), file=sys.stderr)
        return 2
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


class _Terminated(BaseException):
    """SIGTERM as an exception, so that a report being written is discarded as on Ctrl-C."""


def _on_sigterm():
    def handler(signum, frame):
        raise _Terminated()

    try:
        return signal.signal(signal.SIGTERM, handler)
    except ValueError:           # not the main thread: leave the signal alone
        return None
