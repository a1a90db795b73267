"""Argument types of the command-line options (argparse ``type=`` callables) and shared help texts."""

import argparse
import math

__all__ = ["OMEGA0_HELP", "finite_float", "positive_int", "probability", "seed_value", "edge_length",
           "walkers", "steps", "jobs_value"]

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


def positive_int(text):
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 1, got {text!r}")
    return value


def probability(text):
    value = finite_float(text)
    if not 0 < value < 1:
        raise argparse.ArgumentTypeError(f"expected a probability in (0, 1), got {text!r}")
    return value


def seed_value(text):
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 0, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 0, got {text!r}")
    return value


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
