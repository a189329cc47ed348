"""Load paths: the converged states a driver passes through, and the load-factor stepping driver.

A driver takes the equations and a start state and returns a :class:`History`: the converged
states in order, each step's :class:`~pcslab.fem.newton.NewtonResult`, and why it stopped. A run
that cannot go on keeps what it reached and says so. ``on_step(state, result)`` runs after each
converged step. The arc-length driver is :mod:`pcslab.fem.arclength`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from pcslab.fem.newton import TOLERANCE, newton
from pcslab.fem.state import State

#: steps that keep the viscous stabilisation once a static step has failed
STABILISED_RUN = 8


def step_tolerance(tolerance: float, beta: float, final: bool) -> float:
    """Newton's tolerance for one step: ``tolerance``, or for a stabilised step short of the end,
    ``beta`` itself. Its viscous forces are of relative size ``beta`` along the path
    (:mod:`pcslab.fem.viscous`), so an out-of-balance of that size moves the path no more than the
    stabilisation does; the next step starts from the total load's residual, so the error does not
    accumulate. Abaqus accepts 5e-3 of the time-averaged force in every increment by default
    (Abaqus Analysis User's Guide, "Convergence criteria for nonlinear problems", R_n^alpha)."""
    return tolerance if final or beta <= 0 else max(tolerance, beta)


@dataclass
class History:
    """Converged ``states`` and their ``steps`` (Newton results), with the run's statistics;
    ``dissipated_energy`` is the viscous work since the problem began (uN um = pJ)."""

    success: bool
    message: str
    load_factors: list = field(default_factory=list)
    steps: list = field(default_factory=list)
    states: list = field(default_factory=list, repr=False)
    newton_iterations: int = 0
    elapsed_s: float = 0.0
    dissipated_energy: float = 0.0
    stabilised_steps: int = 0  # converged steps taken with it (a failed static step starts a run of them)

    @property
    def last(self) -> State | None:
        return self.states[-1] if self.states else None

    def followed_by(self, later: History) -> History:
        """This run and a later one from where it ended, as one."""
        message = f"{later.message} ({len(self.steps) + len(later.steps)} steps in all)"
        return History(
            success=later.success,
            message=message,
            load_factors=self.load_factors + later.load_factors,
            steps=self.steps + later.steps,
            states=self.states + later.states,
            newton_iterations=self.newton_iterations + later.newton_iterations,
            elapsed_s=self.elapsed_s + later.elapsed_s,
            dissipated_energy=later.dissipated_energy,
            stabilised_steps=self.stabilised_steps + later.stabilised_steps,
        )


def step_load_factor(
    eqs,
    state: State,
    steps: int = 10,
    min_step: float = 1e-6,
    max_step: float | None = None,
    on_step=None,
    max_iterations: int = 25,
    tolerance: float = TOLERANCE,
    stabilisation: float = 0.0,
    lam_end: float = 1.0,
    first_step: float | None = None,
    dissipated: float = 0.0,
) -> History:
    """From ``state`` to ``lam_end`` in adaptive load-factor steps (the first ``1 / steps`` or
    ``first_step``; halved on failure, grown by 1.5 after fast convergence, at most ``max_step``).

    ``stabilisation = beta > 0``: a step that fails statically is retried with viscous
    stabilisation (:func:`~pcslab.fem.newton.newton`), and the next ``STABILISED_RUN`` steps keep
    it; so it acts only through local snap-throughs; those steps converge to ``beta`` and the last
    one to ``tolerance`` (:func:`step_tolerance`). ``dissipated``: the viscous work before.
    """
    t0 = time.perf_counter()
    result = History(success=False, message="")
    step = first_step or 1.0 / steps
    max_step = max_step or 4.0 / steps
    damped = 0  # stabilised steps still to take
    while state.lam < lam_end - 1e-12:
        target = min(lam_end, state.lam + step)
        beta = stabilisation if damped else 0.0
        tol = step_tolerance(tolerance, beta, final=target >= lam_end - 1e-12)
        report = newton(eqs, state, target, max_iterations, tol, beta)
        result.newton_iterations += report.iterations
        if report.success:
            state = report.state
            dissipated += report.dissipated
            result.load_factors.append(state.lam)
            result.steps.append(report)
            result.states.append(state)
            if damped:
                result.stabilised_steps += 1
                damped -= 1
            if on_step:
                on_step(state, report, dissipated)
            if report.iterations <= 5:
                step = min(step * 1.5, max_step)
        elif stabilisation > 0 and not damped:
            damped = STABILISED_RUN  # the same step again, stabilised
        else:
            step *= 0.5
        if not report.success:
            eqs.linear_solver.reset()  # a fresh analysis (scaling, matching) for the retry
            if step < min_step:
                result.message = (
                    f"no convergence beyond load factor {state.lam:.6g}: the step fell below "
                    f"{min_step:g} (last residuals {[f'{r:.2e}' for r in report.residuals[-3:]]})"
                )
                result.elapsed_s = time.perf_counter() - t0
                result.dissipated_energy = dissipated
                return result
    result.success = True
    result.message = (
        f"converged to load factor {lam_end:.6g} in {len(result.steps)} steps, {result.newton_iterations} iterations"
    )
    result.elapsed_s = time.perf_counter() - t0
    result.dissipated_energy = dissipated
    return result
