"""Sparse linear algebra: every factorisation behind one registry (:mod:`.registry`)."""

from pcslab.fem.linalg.registry import AUTO_ORDER, BACKENDS, factorize, general_factorizer, register_backend

__all__ = ["AUTO_ORDER", "BACKENDS", "factorize", "general_factorizer", "register_backend"]
