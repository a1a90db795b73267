"""The ``phasefit`` command: parser and dispatch.

Each command module (:mod:`.geometry`, :mod:`.assess`, :mod:`.surface`) registers its
subcommands; each subcommand parses its options, calls the library and prints the result.
:class:`~phasefit.errors.PhasefitError` becomes a one-line message on stderr and exit status 2.
Only the modules a command needs are imported, so ``phasefit --help`` stays fast.
"""

import argparse
import sys

from .._version import __version__
from ..errors import PhasefitError
from ..families import FAMILY_NAMES
from . import assess, geometry, levelsets, surface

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
                "intermediate phases: the S'-S'' (P4/mmm) and H'-T (P6/mmm) families.")
    p.add_argument("--version", action="version", version=f"phasefit {__version__}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    family_help = "family: " + ", ".join(FAMILY_NAMES)
    for module in (geometry, assess, surface, levelsets):
        module.register(sub, _Parser, family_help)
    return p


def main(argv=None) -> int:
    """Run the ``phasefit`` command with ``argv`` (default: ``sys.argv[1:]``)."""
    try:
        args = build_parser().parse_args(argv)
        return args.func(args)
    except (PhasefitError, _UsageError) as exc:
        print(f"phasefit: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        # The reader (e.g. `head`) stopped early: exit quietly, as command-line tools do.
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except OSError as exc:
        where = f" {exc.filename}" if exc.filename else ""
        print(f"phasefit: error: cannot write or read{where}: {exc.strerror or exc}", file=sys.stderr)
        return 2
