"""Errors that describe a user's mistake (bad input, an unsolvable model).

The CLI prints these as one clear message, without a traceback.
"""


class InputError(ValueError):
    """Invalid input: the message names the offending value and the limit it breaks."""


class ModelError(ValueError):
    """A model that cannot be solved as given (singular, disconnected, under-constrained)."""
