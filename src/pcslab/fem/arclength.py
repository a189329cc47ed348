"""Crisfield's cylindrical arc-length method as a load-path driver (Crisfield 1991, ch. 9).

The load factor is an unknown, so limit points, snap-throughs and snap-backs are followed (plain
load or displacement control stops at them). It drives the nodal loads ``lam F`` and the
prescribed displacements ``lam u_p`` alike: each step keeps the length of the displacement
increment, prescribed dofs included, at the arc length.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass

import numpy as np

from pcslab.fem.linalg.registry import before_retry
from pcslab.fem.newton import SETTLE_LIMIT, TOLERANCE, NewtonResult, newton
from pcslab.fem.paths import History
from pcslab.fem.state import State, move

log = logging.getLogger(__name__)


@dataclass
class ArcStep:
    """One arc-length step: converged or not, the state reached (the start on failure), the
    iterations, the residuals and the step's increment (full dof vector, or None)."""

    converged: bool
    state: State
    iterations: int
    residuals: list
    increment: np.ndarray | None


def follow_arc_length(
    eqs,
    state: State,
    arc_length: float,
    max_steps: int = 200,
    lam_max: float = 1.0,
    max_iterations: int = 20,
    tolerance: float = TOLERANCE,
    min_arc: float | None = None,
    max_arc: float | None = None,
    on_step=None,
    dissipated: float = 0.0,
) -> History:
    """Arc-length steps from ``state`` of length ``arc_length`` (halved on failure, grown after
    fast convergence, within ``min_arc`` and ``max_arc``). Stops after the step that passes
    ``lam_max`` (the state is then brought back onto ``lam_max`` by a Newton step if it
    converges) or after ``max_steps``."""
    t0 = time.perf_counter()
    result = History(success=False, message="")
    min_arc = min_arc or arc_length * 1e-4
    max_arc = max_arc or arc_length * 2
    direction = None
    arc = arc_length
    for _ in range(max_steps):
        try:
            step = arc_step(eqs, state, arc, direction, max_iterations, tolerance)
        except Exception as e:  # noqa: BLE001 - a singular tangent: a shorter arc
            log.debug("arc-length step failed: %s", e)
            step = ArcStep(False, state, 0, [], None)
            eqs.linear_solver.reset()
        result.newton_iterations += step.iterations
        if not step.converged:
            before_retry(eqs.linear_solver)
            arc *= 0.5
            if arc < min_arc:
                result.message = f"arc-length stalled at load factor {state.lam:.6g}: the arc fell below {min_arc:g}"
                break
            continue
        state = step.state
        eqs.commit(state)
        direction = step.increment
        report = NewtonResult(state.lam, step.iterations, step.residuals, True, state)
        if state.lam > lam_max + 1e-12:  # overshot: back onto lam_max if that converges
            back = newton(eqs, state, lam_max, max_iterations, tolerance)
            result.newton_iterations += back.iterations
            if back.success:
                report, state = back, back.state
                dissipated += back.dissipated
        result.steps.append(report)
        result.load_factors.append(state.lam)
        result.states.append(state)
        if on_step:
            on_step(state, report, dissipated)
        if step.iterations <= 4:
            arc = min(arc * 1.5, max_arc)
        if state.lam >= lam_max - 1e-12:
            result.success = True
            result.message = f"reached load factor {state.lam:.6g} in {len(result.steps)} arc-length steps"
            break
    else:
        result.success = True
        result.message = f"{max_steps} arc-length steps, load factor {state.lam:.6g}"
    result.elapsed_s = time.perf_counter() - t0
    result.dissipated_energy = dissipated
    return result


def arc_step(eqs, state: State, arc: float, direction, max_iterations: int, tolerance: float) -> ArcStep:
    """One arc-length step from ``state``; ``direction`` the last step's increment."""
    free, fixed = eqs.free, eqs.fixed
    U, Rn, lam = state.U, state.Rn, state.lam
    eqs.revert()
    F_f, u_p = eqs.F[free], eqs.fixed_values
    load_scale = max(float(np.abs(eqs.F).max()), 1e-300)

    def lam_direction(K, U, Rn, lam):
        """The free dofs' out-of-balance per unit load factor (loads less the prescribed motion's
        and the contributions' own dependence on lam)."""
        d = F_f - (K[free][:, fixed] @ u_p if len(fixed) else 0.0)
        for term in eqs.contributions:
            if hasattr(term, "load_rate"):
                d = d - term.load_rate(U, Rn, lam)[free]
        return d

    def full(d_free, d_lam):
        d = np.zeros(eqs.n_dofs)
        d[free] = d_free
        d[fixed] = d_lam * u_p
        return d

    def failed(it, residuals):
        return ArcStep(False, state, it, residuals, None)

    f_int, K, _ = eqs.internal(U, Rn, lam)
    solve = eqs.linear_solver.factor(eqs.free_block(K))
    dut = full(solve(lam_direction(K, U, Rn, lam)), 1.0)
    dlam = arc / max(np.linalg.norm(dut), 1e-300)
    if direction is not None and float(dut @ direction) < 0:
        dlam = -dlam
    total = dlam * dut
    U1, R1 = move(U, Rn, total)
    lam1 = lam + dlam
    residuals = []
    scale = None
    changes = 0
    for it in range(1, max_iterations + 1):
        f_int, K, _ = eqs.internal(U1, R1, lam1)
        r = f_int[free] - lam1 * F_f
        if scale is None:  # the load scale, or the reactions and stiffness forces of the prescribed motion
            scale = max(
                load_scale if np.any(F_f) else 0.0,
                float(np.abs(f_int[fixed]).max()) if len(fixed) else 0.0,
                float(np.abs(K[free][:, fixed] @ (dlam * u_p)).max()) if len(fixed) else 0.0,
                1e-300,
            )
        res = float(np.abs(r).max() / scale)
        residuals.append(res)
        if not np.isfinite(res):
            return failed(it, residuals)
        if res < tolerance or float(np.abs(r).max()) < eqs.force_floor:
            if not eqs.settle(U1, R1, lam1):
                return ArcStep(True, State(U1, R1, lam1), it, residuals, total)
            changes += 1  # contact found or lost: equilibrium with the new set, on the same arc
            if changes > SETTLE_LIMIT:
                return failed(it, residuals)
            f_int, K, _ = eqs.internal(U1, R1, lam1)
            r = f_int[free] - lam1 * F_f
        solve = eqs.linear_solver.factor(eqs.free_block(K))
        dur, dut = full(solve(-r), 0.0), full(solve(lam_direction(K, U1, R1, lam1)), 1.0)
        # |total + dur + c dut| = arc: a quadratic in c; take the root that keeps going forward
        a = dut @ dut
        b = 2 * dut @ (total + dur)
        c = (total + dur) @ (total + dur) - arc**2
        disc = b * b - 4 * a * c
        if disc < 0:
            return failed(it, residuals)
        roots = ((-b + np.sqrt(disc)) / (2 * a), (-b - np.sqrt(disc)) / (2 * a))
        best = int(np.argmax([float((total + dur + cc * dut) @ total) for cc in roots]))
        step = dur + roots[best] * dut
        total = total + step
        U1, R1 = move(U1, R1, step)
        lam1 = lam1 + roots[best]
    return failed(max_iterations, residuals)
