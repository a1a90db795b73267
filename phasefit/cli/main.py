"""The ``phasefit`` command: parser and dispatch.

Each command module (:mod:`.geometry`, :mod:`.assess`, :mod:`.surface`) registers its
subcommands; each subcommand parses its options, calls the library and prints the result.
:class:`~phasefit.errors.PhasefitError` becomes a one-line message on stderr and exit status 2;
Ctrl-C becomes "phasefit: interrupted" and exit status 130; a worker process that died
becomes one line and exit status 1.
Only the modules a command needs are imported, so ``phasefit --help`` stays fast; the command
modules themselves are imported inside :func:`main`, so a Ctrl-C while numpy and scipy load is
one line too.
"""

import sys

__all__ = ["main", "build_parser"]


class _UsageError(Exception):
    pass


def _parser_class():
    """argparse's parser whose errors reach :func:`main` as exceptions (one line, exit status
    2); made on first use, so that importing this module imports nothing."""
    import argparse

    global _Parser
    if _Parser is None:
        class Parser(argparse.ArgumentParser):
            def error(self, message):
                raise _UsageError(message)

        _Parser = Parser
    return _Parser


_Parser = None


def build_parser():
    """The argument parser of the ``phasefit`` command."""
    # Here, not at the top: `import phasefit.cli` stays light, so that main() is running (and
    # turns Ctrl-C into one line) before numpy and scipy are loaded.
    from .._version import __version__
    from ..families import FAMILY_NAMES
    from . import assess, cmc, geometry, index, levelsets, surface

    parser_class = _parser_class()
    p = parser_class(prog="phasefit", description="Minimal-surface models of lyotropic "
                     "intermediate phases: the S'-S'' (P4/mmm) and H'-T (P6/mmm) families; "
                     "the cubic P, D and G surfaces (phasefit family p|d|g).")
    p.add_argument("--version", action="version", version=f"phasefit {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=parser_class)
    family_help = "family: " + ", ".join(FAMILY_NAMES)
    for module in (geometry, assess, surface, index, levelsets, cmc):
        module.register(sub, parser_class, family_help)
    return p


def main(argv=None) -> int:
    """Run the ``phasefit`` command with ``argv`` (default: ``sys.argv[1:]``); the exit
    status.

    Ctrl-C at any moment of the run, from the first import of the command's modules to the
    last line printed, is "phasefit: interrupted" and 130. Called for the command line itself
    (``argv`` None: the ``phasefit`` console entry, ``python -m phasefit``), Ctrl-C is ignored
    once the status is decided, so the interpreter's own shutdown prints no traceback.
    """
    interrupt = {"seen": False, "previous": None}
    try:
        interrupt["previous"] = _note_interrupts(interrupt)
        return _run(argv)
    except KeyboardInterrupt:
        # Also while the command's modules (numpy, scipy, ...) are still being imported.
        print("phasefit: interrupted", file=sys.stderr)
        return 130
    except BaseException:
        if interrupt["seen"]:
            # Some extension modules turn a Ctrl-C during their import into another error
            # (numpy: an ImportError naming the module it was loading): still an interrupt.
            print("phasefit: interrupted", file=sys.stderr)
            return 130
        raise
    finally:
        _after_run(argv, interrupt["previous"])


def _note_interrupts(interrupt):
    """SIGINT raises KeyboardInterrupt, as Python's default handler does, and is noted in
    ``interrupt``; the previous handler, or None when SIGINT is left alone: outside the main
    thread, and when it is not Python's default (ignored, as for a job started in the
    background by a shell script, or a caller's own handler)."""
    import _signal          # built in: no Python-level import (signal.py loads enum)

    def handler(signum, frame):
        interrupt["seen"] = True
        raise KeyboardInterrupt

    if _signal.getsignal(_signal.SIGINT) is not _signal.default_int_handler:
        return None
    try:
        return _signal.signal(_signal.SIGINT, handler)
    except ValueError:           # not the main thread
        return None


def _after_run(argv, previous):
    import _signal

    if previous is None:
        return
    # The command line's status is decided: a late Ctrl-C could only interrupt the
    # interpreter's shutdown (a traceback from Python itself). In a caller's process the
    # caller's handler comes back.
    _signal.signal(_signal.SIGINT, _signal.SIG_IGN if argv is None else previous)


def _run(argv):
    import signal

    from ..errors import PhasefitError, WorkerDiedError
    from .output import printable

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
    import signal

    def handler(signum, frame):
        raise _Terminated()

    try:
        return signal.signal(signal.SIGTERM, handler)
    except ValueError:           # not the main thread: leave the signal alone
        return None
