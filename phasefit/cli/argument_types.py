"""Argument types of the command-line options (argparse ``type=`` callables), help texts."""

import argparse
import math

__all__ = ["OMEGA0_HELP", "finite_float", "positive_int", "probability", "seed_value",
           "edge_length", "walkers", "steps", "jobs_value", "ranged_float", "ranged_int",
           "scheduler_address"]

#: The --omega0 help: the range actually served (the families' accurate range), not (0, 1).
OMEGA0_HELP = "family parameter omega0, in [0.0001, 0.9999] (the accurate range)"


def finite_float(text):
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"not a finite number: {text!r}")
    return value


def _whole_number(text, least, unreadable="expected a whole number"):
    """``text`` as an int >= ``least`` (exact: Python integers), or the argparse error."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{unreadable}, got {text!r}") from None
    if value < least:
        raise argparse.ArgumentTypeError(f"expected a whole number >= {least}, got {text!r}")
    return value


def positive_int(text):
    return _whole_number(text, 1)


def probability(text):
    value = finite_float(text)
    if not 0 < value < 1:
        raise argparse.ArgumentTypeError(f"expected a probability in (0, 1), got {text!r}")
    return value


def seed_value(text):
    return _whole_number(text, 0, "expected a whole number >= 0")


def edge_length(text):
    value = finite_float(text)
    if not 0 < value <= 0.5:
        raise argparse.ArgumentTypeError(f"expected an edge length in (0, 0.5] (units of a), "
                                         f"got {text!r}")
    return value


def walkers(text):
    value = positive_int(text)
    if value < 8 or value % 2:
        raise argparse.ArgumentTypeError(f"expected an even number of walkers >= 8, got {text!r}")
    return value


def steps(text):
    value = positive_int(text)
    if value < 20:
        raise argparse.ArgumentTypeError(f"expected at least 20 steps (a shorter chain has no "
                                         f"measurable autocorrelation time), got {text!r}")
    return value


def jobs_value(text):
    """--jobs of every command: 1 to 4 x the cores of this machine."""
    from ..processes import max_jobs

    value = positive_int(text)
    if value > max_jobs():
        raise argparse.ArgumentTypeError(f"expected at most {max_jobs()} jobs on this machine "
                                         f"(4 x its cores), got {text!r}")
    return value


def ranged_float(low, high, what="a number", low_open=False):
    """An argparse type: a finite number in [low, high] (``(low, high]`` with
    ``low_open``); the range is in the message (and should be in the option's help)."""
    left = "(" if low_open else "["

    def parse(text):
        value = finite_float(text)
        if not ((low < value) if low_open else (low <= value)) or not value <= high:
            raise argparse.ArgumentTypeError(f"expected {what} in {left}{low:g}, {high:g}], "
                                             f"got {text!r}")
        return value

    parse.__name__ = "number"
    return parse


def ranged_int(low, high, what="a whole number"):
    """An argparse type: a whole number in [low, high] (exact: Python integers)."""

    def parse(text):
        value = _whole_number(text, -math.inf)
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"expected {what} in [{low}, {high}], got "
                                             f"{text!r}")
        return value

    parse.__name__ = "whole number"
    return parse


def scheduler_address(text):
    """--scheduler: ``tcp://HOST:PORT`` (a Dask distributed scheduler), checked before any
    connection: HOST a host name, an IPv4 address or a bracketed IPv6 address, PORT 1-65535.
    Other protocols (tls, ucx, inproc, ...) need settings phasefit does not take."""
    import re

    match = re.fullmatch(r"tcp://(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9](?:[A-Za-z0-9.-]{0,251}"
                         r"[A-Za-z0-9])?):([0-9]{1,5})", text)
    if match is None or not 1 <= int(match.group(2)) <= 65535:
        shown = text if len(text) <= 60 else text[:60] + "..."
        raise argparse.ArgumentTypeError(f"expected a Dask scheduler address tcp://HOST:PORT "
                                         f"(PORT 1-65535), got {shown!r}")
    return text
