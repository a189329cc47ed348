"""Finite elements: dofs, beam kernels, assembly, supports, linear solution."""

from pcslab.fem.constraints import Constraints, Loads
from pcslab.fem.linear import LinearSystem, solve_linear
from pcslab.fem.solution import Solution

__all__ = ["Constraints", "LinearSystem", "Loads", "Solution", "solve_linear"]
