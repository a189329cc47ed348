"""Errors that describe a user's mistake (bad input, an unsolvable model).

The CLI prints these as one clear message, without a traceback, and exits with ``EXIT_INPUT``.
"""

import math

#: exit status of a user's mistake (bad input, an unsolvable model), as argparse uses
EXIT_INPUT = 2
#: exit status of a run that finished but whose answer is not physical (%AC of 100 % or more, a
#: linear run far outside its range), that stopped short (did not converge; the summary says so),
#: or that has no usable result at all (every simulation failed)
EXIT_INVALID = 3


class InputError(ValueError):
    """Invalid input: the message names the offending value and the limit it breaks."""


class ModelError(ValueError):
    """A model that cannot be solved as given (singular, disconnected, under-constrained)."""


class NotConvergedError(ModelError):
    """A solve that stopped short of its load: the message says how far it got and what to change.
    A sweep records it as a failed simulation; ``pcslab cells`` writes its summary (``success``
    false) and exits with ``EXIT_INVALID``."""


def positive_number(name: str, value, unit: str = "") -> float:
    """``value`` as a float if it is a finite positive real number; else an :class:`InputError`
    naming ``name`` and the value (a string, None or NaN given in Python would otherwise fail deep
    inside, or pass)."""
    import numbers

    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
        raise InputError(f"{name} must be a finite number{f' ({unit})' if unit else ''}, got {value!r}")
    if value <= 0:
        raise InputError(f"{name} must be positive, got {value!r}{f' {unit}' if unit else ''}")
    return float(value)
