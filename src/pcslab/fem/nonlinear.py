"""Geometrically nonlinear static analysis of a supported beam model: the parts in one handle.

:class:`CorotationalProblem` joins the parts: the :class:`~pcslab.fem.equations.Equations`
(corotational beams and further contributions under the supports and proportional loads), the
current immutable :class:`~pcslab.fem.state.State`, and the drivers that move it: Newton at one
load level (:func:`~pcslab.fem.newton.newton`), load-factor stepping
(:func:`~pcslab.fem.paths.step_load_factor`) and arc-length
(:func:`~pcslab.fem.arclength.follow_arc_length`), each returning what it did.

Newton *returns*, it does not raise: every step reports success, iterations and residuals, and a
run that cannot continue stops with the converged part kept and the reason said (STYLE: felupe).
"""

from __future__ import annotations

import numpy as np

from pcslab.fem.arclength import follow_arc_length
from pcslab.fem.constraints import Constraints
from pcslab.fem.equations import Equations
from pcslab.fem.newton import TOLERANCE, NewtonResult, newton
from pcslab.fem.paths import History, step_load_factor
from pcslab.fem.state import State

#: the names the drivers' results had before they were split out
StepReport = NewtonResult
NonlinearResult = History


class CorotationalProblem:
    """A supported beam model in large displacements and rotations, at its current state."""

    def __init__(self, model, constraints: Constraints, loads: np.ndarray | None = None, contributions=()):
        """The struts follow ``model.material`` (its axial law, where it has one).

        ``contributions``: further residual terms (:class:`~pcslab.fem.equations.Contribution`,
        e.g. :class:`~pcslab.fem.plate_contact.PlateContact`), added to the internal forces and
        their tangent.
        """
        self.model = model
        self.equations = Equations(model, constraints, loads, contributions)
        self.state = State.initial(model.n_nodes)
        self.dissipated = 0.0  # work of the viscous stabilisation forces so far

    # -- the state and the equations, read through ----------------------------------------------
    @property
    def U(self) -> np.ndarray:
        return self.state.U

    @property
    def Rn(self) -> np.ndarray:
        return self.state.Rn

    @property
    def lam(self) -> float:
        return self.state.lam

    @property
    def X(self) -> np.ndarray:
        """Initial nodal positions ``(n, 3)`` um."""
        return self.model.nodes

    @property
    def F(self) -> np.ndarray:
        return self.equations.F

    @property
    def contributions(self) -> tuple:
        return self.equations.contributions

    @property
    def n_dofs(self) -> int:
        return self.equations.n_dofs

    def displacement_vector(self) -> np.ndarray:
        """``(n_dofs,)`` with translations and the rotation vectors of the nodal rotations."""
        return self.state.displacement_vector()

    def reactions(self) -> np.ndarray:
        """``(n_nodes, 6)`` support reactions at the current state."""
        return self.equations.reactions(self.state)

    def _advance(self, state, report, dissipated):
        self.state, self.dissipated = state, dissipated

    # -- the drivers ------------------------------------------------------------------------------
    def newton(
        self, lam_target: float, max_iterations: int = 25, tolerance: float = TOLERANCE, stabilisation: float = 0.0
    ) -> NewtonResult:
        """Equilibrium at ``lam_target`` from the current state (:func:`~pcslab.fem.newton.newton`);
        the state moves only on success."""
        report = newton(self.equations, self.state, lam_target, max_iterations, tolerance, stabilisation)
        if report.success:
            self._advance(report.state, report, self.dissipated + report.dissipated)
        return report

    def solve(
        self,
        steps: int = 10,
        min_step: float = 1e-6,
        max_step: float | None = None,
        callback=None,
        max_iterations: int = 25,
        tolerance: float = TOLERANCE,
        stabilisation: float = 0.0,
        lam_end: float = 1.0,
        first_step: float | None = None,
        max_stabilisation: float | None = None,
        stabilised_ahead: int = 0,
    ) -> History:
        """To ``lam_end`` in adaptive steps (:func:`~pcslab.fem.paths.step_load_factor`);
        ``callback(problem, report)`` after each converged step. Its viscous work is
        ``result.dissipated_energy``."""

        def on_step(state, report, dissipated):
            self._advance(state, report, dissipated)
            if callback:
                callback(self, report)

        history = step_load_factor(
            self.equations,
            self.state,
            steps,
            min_step,
            max_step,
            on_step,
            max_iterations,
            tolerance,
            stabilisation,
            lam_end,
            first_step,
            self.dissipated,
            max_stabilisation,
            stabilised_ahead,
        )
        return history

    def solve_arc_length(
        self,
        arc_length: float,
        max_steps: int = 200,
        lam_max: float = 1.0,
        max_iterations: int = 20,
        tolerance: float = TOLERANCE,
        min_arc: float | None = None,
        max_arc: float | None = None,
        callback=None,
    ) -> History:
        """Crisfield's arc-length method (:func:`~pcslab.fem.arclength.follow_arc_length`)."""

        def on_step(state, report, dissipated):
            self._advance(state, report, dissipated)
            if callback:
                callback(self, report)

        return follow_arc_length(
            self.equations,
            self.state,
            arc_length,
            max_steps,
            lam_max,
            max_iterations,
            tolerance,
            min_arc,
            max_arc,
            on_step,
            self.dissipated,
        )
