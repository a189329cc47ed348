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


def real_number(name: str, value, unit: str = "") -> float:
    """``value`` as a float if it is a finite real number (a Python or NumPy number, or a 0-d
    array of one); else an :class:`InputError` naming ``name`` and the value (a string, None or
    NaN given in Python would otherwise fail deep inside, or pass)."""
    import numbers

    import numpy as np

    if isinstance(value, np.ndarray) and value.ndim == 0 and np.issubdtype(value.dtype, np.number):
        value = value.item()
    try:
        ok = not isinstance(value, bool) and isinstance(value, numbers.Real) and math.isfinite(value)
    except OverflowError:  # an int beyond any float
        ok = False
    if not ok:
        raise InputError(f"{name} must be a finite number{f' ({unit})' if unit else ''}, got {value!r}")
    return float(value)


def positive_number(name: str, value, unit: str = "") -> float:
    """:func:`real_number`, and positive."""
    v = real_number(name, value, unit)
    if v <= 0:
        raise InputError(f"{name} must be positive, got {value!r}{f' {unit}' if unit else ''}")
    return v


#: ids beyond this are no model's (and would wrap when cast to 64-bit integers)
LARGEST_ID = 2**53


def whole_numbers(name: str, values):
    """``values`` as 64-bit integer ids ``(n,)``, each a whole number in [0, 2^53]: booleans,
    fractions, NaN, negative and huge values refused, the first named (cast to integers, a
    boolean mask had read as the ids 0 and 1, and 2.7 as 2)."""
    import numpy as np

    a = np.asarray(values)
    if a.dtype == bool:
        raise InputError(
            f"{name} must be integer ids, got booleans: for a mask over the nodes give np.flatnonzero(mask)"
        )
    a = a.reshape(-1)
    if not len(a):
        return np.zeros(0, dtype=np.int64)
    if not (np.issubdtype(a.dtype, np.integer) or np.issubdtype(a.dtype, np.floating)):
        raise InputError(f"{name} must be integer ids, got {a.dtype} values {a[:3].tolist()}")
    if np.issubdtype(a.dtype, np.floating):
        bad = ~np.isfinite(a) | (a != np.round(a))
        if bad.any():
            raise InputError(f"{name} must be whole numbers, got {a[bad][0].item()!r}")
    low, high = a.min(), a.max()
    if low < 0:
        raise InputError(f"{name} must be non-negative, got {low.item()!r}")
    if high > LARGEST_ID:
        raise InputError(f"{name} must be at most 2^53, got {high.item()!r}")
    return a.astype(np.int64)
