"""Load paths: the converged states a driver passes through, and the load-factor stepping driver.

A driver takes the equations and a start state and returns a :class:`History`: the converged
states in order, each step's :class:`~pcslab.fem.newton.NewtonResult`, and why it stopped. A run
that cannot go on keeps what it reached and says so. ``on_step(state, result)`` runs after each
converged step. The arc-length driver is :mod:`pcslab.fem.arclength`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from pcslab.fem.linalg.registry import before_retry
from pcslab.fem.newton import TOLERANCE, newton
from pcslab.fem.state import State

#: steps that keep the viscous stabilisation once a static step has failed
STABILISED_RUN = 8

#: a stabilised run whose step fell below the smallest starts again with this many times the
#: stabilisation, up to the driver's ``max_stabilisation`` (:func:`step_load_factor`)
STABILISATION_RAISE = 10.0


#: an end that holds viscous forces above this many times beta is told (:func:`end_warning`): at
#: F_c = 100 nN the cells' end held 0.155 of a cell force at beta = 1e-3, a strut caught in the
#: middle of its snap (docs/benchmarks.md, issue 16, eighth round)
END_WARNING_OVER_BETA = 10.0


def end_warning(
    end_out_of_balance: float, stabilisation: float, flag: str = "--stabilisation", answers: str = "the answers depend"
) -> str | None:
    """The warning of a path whose end holds viscous forces (``History.end_out_of_balance``) above
    ``END_WARNING_OVER_BETA`` times its ``stabilisation``; None below. ``answers``: what depends on
    the stabilisation there (a crush: its last points' stress)."""
    if stabilisation <= 0 or end_out_of_balance <= END_WARNING_OVER_BETA * stabilisation:
        return None
    return (
        f"the end holds viscous forces of {end_out_of_balance:.3g} of the largest load at its worst dof: "
        f"struts are still snapping there, and {answers} on the stabilisation; compare a run "
        f"with {flag} {stabilisation / 3:g} (now {stabilisation:g})"
    )


def step_tolerance(tolerance: float, beta: float, final: bool) -> float:
    """Newton's tolerance for one step: ``tolerance``, or for a stabilised step short of the end,
    ``beta`` itself. Its viscous forces are of relative size ``beta`` along a smooth path
    (:mod:`pcslab.fem.viscous`; larger where a strut snaps: ``History.end_out_of_balance``), so an
    out-of-balance of that size moves the path no more than the stabilisation does; the next step
    starts from the total load's residual, so the error does not accumulate. Abaqus accepts 5e-3 of the time-averaged force in every increment by default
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
    raised_stabilisation_steps: int = 0  # of those, the ones taken with a raised stabilisation
    largest_stabilisation: float = 0.0  # the largest a converged step took
    #: the end reached under a raised stabilisation, whose static balance (:func:`step_load_factor`)
    #: Newton could not restore: its viscous forces are in it
    unbalanced_end: bool = False
    #: where the last step was stabilised, the end's static out-of-balance force relative to the
    #: loads (:meth:`~pcslab.fem.equations.Equations.out_of_balance`): its viscous forces; 0 where
    #: the last step was static
    end_out_of_balance: float = 0.0
    #: where the step control stood at the end: the step it would take next, and the stabilised
    #: steps of its run still to take (a later run from this end may go on from there)
    next_step: float = 0.0
    stabilised_ahead: int = 0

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
            raised_stabilisation_steps=self.raised_stabilisation_steps + later.raised_stabilisation_steps,
            largest_stabilisation=max(self.largest_stabilisation, later.largest_stabilisation),
            unbalanced_end=later.unbalanced_end,
            end_out_of_balance=later.end_out_of_balance if later.steps else self.end_out_of_balance,
            next_step=later.next_step,
            stabilised_ahead=later.stabilised_ahead,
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
    max_stabilisation: float | None = None,
    stabilised_ahead: int = 0,
) -> History:
    """From ``state`` to ``lam_end`` in adaptive load-factor steps (the first ``1 / steps`` or
    ``first_step``; halved on failure, grown by 1.5 after fast convergence, at most ``max_step``).

    ``stabilisation = beta > 0``: a step that fails statically is retried with viscous
    stabilisation (:func:`~pcslab.fem.newton.newton`), and the next ``STABILISED_RUN`` steps keep
    it; so it acts only through local snap-throughs; those steps converge to ``beta`` and the last
    one to ``tolerance`` (:func:`step_tolerance`). ``dissipated``: the viscous work before.

    ``max_stabilisation``: a stabilised run whose step falls below ``min_step`` is not the end: it
    starts again from its last converged state, at the step it started with, with
    ``STABILISATION_RAISE`` times its stabilisation while that stays within ``max_stabilisation``;
    the next run starts from ``stabilisation`` again. Newton could not follow the path there even
    damped (a 3^3 culture folded a vertex onto a strut in the smooth contact law's onset, issue
    18); a stronger damping carries it over. Its steps converge to the raised ``beta``, and their
    viscous forces are of that size along the path: the history counts them. A path that ends
    under a raised stabilisation ends with a static Newton at ``lam_end`` from there, so that its
    end is in balance without them; where that does not converge the end keeps them, and the
    history says so (``unbalanced_end``).

    ``stabilised_ahead``: the first steps still to take stabilised, from an earlier run's end
    (``History.stabilised_ahead``, with ``first_step`` its ``next_step``): a sequence of paths,
    as a culture's time steps, then keeps one step control, not a fresh static attempt at the
    whole load each time.
    """
    t0 = time.perf_counter()
    result = History(success=False, message="")
    step = first_step or 1.0 / steps
    max_step = max_step or 4.0 / steps
    damped = max(0, int(stabilised_ahead)) if stabilisation > 0 else 0  # stabilised steps still to take
    last_beta = 0.0  # the stabilisation of the last converged step
    beta_run = stabilisation  # this stabilised run's (raised after it failed at the smallest step)
    run_step = step  # the step this stabilised run started with

    def keep(report, dissipated):  # a converged step: on the path, and told
        result.load_factors.append(report.state.lam)
        result.steps.append(report)
        result.states.append(report.state)
        if on_step:
            on_step(report.state, report, dissipated)

    while state.lam < lam_end - 1e-12:
        target = min(lam_end, state.lam + step)
        beta = beta_run if damped else 0.0
        tol = step_tolerance(tolerance, beta, final=target >= lam_end - 1e-12)
        report = newton(eqs, state, target, max_iterations, tol, beta)
        result.newton_iterations += report.iterations
        if report.success:
            state, last_beta = report.state, beta
            dissipated += report.dissipated
            keep(report, dissipated)
            if damped:
                result.stabilised_steps += 1
                result.raised_stabilisation_steps += int(beta_run > stabilisation)
                result.largest_stabilisation = max(result.largest_stabilisation, beta_run)
                damped -= 1
                if not damped:
                    beta_run = stabilisation
            if report.iterations <= 5:
                step = min(step * 1.5, max_step)
        elif stabilisation > 0 and not damped:
            damped, run_step = STABILISED_RUN, step  # the same step again, stabilised
        else:
            step *= 0.5
        if not report.success:
            before_retry(eqs.linear_solver)  # LU's scaling and matching from the retry's values
            raised = beta_run * STABILISATION_RAISE
            if step < min_step and damped and max_stabilisation and raised <= max_stabilisation * (1 + 1e-9):
                beta_run, damped, step = raised, STABILISED_RUN, run_step
                continue
            if step < min_step:
                result.message = (
                    f"no convergence beyond load factor {state.lam:.6g}: the step fell below "
                    f"{min_step:g} (last residuals {[f'{r:.2e}' for r in report.residuals[-3:]]})"
                )
                if beta_run > stabilisation:
                    result.message += f", with the stabilisation raised to {beta_run:g}"
                if last_beta > 0:  # the converged part's end holds its last step's viscous forces
                    result.end_out_of_balance = eqs.out_of_balance(state)
                result.elapsed_s = time.perf_counter() - t0
                result.dissipated_energy = dissipated
                result.next_step, result.stabilised_ahead = step, damped
                return result
    if last_beta > stabilisation:  # its viscous forces, of relative size last_beta, taken out
        report = newton(eqs, state, lam_end, max_iterations, tolerance, 0.0)
        result.newton_iterations += report.iterations
        result.unbalanced_end = not report.success
        if report.success:
            state, last_beta = report.state, 0.0
            keep(report, dissipated)
    if last_beta > 0:  # the end holds its last step's viscous forces
        result.end_out_of_balance = eqs.out_of_balance(state)
    result.success = True
    result.message = (
        f"converged to load factor {lam_end:.6g} in {len(result.steps)} steps, {result.newton_iterations} iterations"
    )
    result.elapsed_s = time.perf_counter() - t0
    result.dissipated_energy = dissipated
    result.next_step, result.stabilised_ahead = step, damped
    return result
