"""Coulomb friction on large plates: an active-set Newton method on the displacements.

For plates whose flexibility matrix is too large to build (:mod:`pcslab.fem.friction`; Harley's
disc has about 26,000 free in-plane plate dofs). The unknowns are the model's free displacements
``u``, among them the plate nodes' in-plane displacements ``w``; the plates' in-plane forces are
``q = (K u - b)`` on those dofs, ``b`` the right-hand side of the plates' normal motion. Each
iteration classes every plate node by ``z_i = q_i - c_i w_i`` (``c_i`` its in-plane stiffness, the
diagonal of ``K``), the complementarity function of Alart & Curnier (1991) and Hueber, Stadler &
Wohlmuth (SIAM J. Sci. Comput. 30, 2008):

* stick, ``|z_i| <= g_i``: the constraint ``w_i = 0``;
* slip: ``q_i = -g_i d_i`` with the slip direction ``d_i = -z_i / |z_i|``, linearised about the
  iterate as ``q_i = -g_i d_i - H_i w_i``, ``H_i = g_i / rho_i (I - d_i d_i^T)``, the tangent of
  ``-g w / |w|`` with ``|w|`` replaced by ``rho_i = |z_i| / c_i = |w_i| + g_i / c_i`` (at most
  ``c_i``: the Newton matrix stays within the model's own stiffness scale).

Its fixed point is Coulomb's law exactly (slip nodes then have ``w_i`` along ``d_i`` and
``H_i w_i = 0``). For fixed radii ``g`` (Tresca's law) each iteration is one conjugate-gradient
solve of the symmetric ``K + H`` on the non-sticking unknowns, preconditioned by the model's own
multigrid cycle (or factorisation) and started from the last iterate, and the step is cut to the
minimum of Tresca's convex energy along it. The radii ``g = mu N+`` then follow the normal
reactions (the fixed point of Panagiotopoulos 1975, converging at a rate of about mu), Anderson-
accelerated, with Tresca's problem solved only as far as the radii are known.

Measured (docs/benchmarks.md, "Coulomb friction"): on plates beyond the flexibility matrix's
size it takes a few to ten times fewer solves than projected gradients, and converges at mu 0.5
where they do not; but its CG iterations grow with the plate (14,000 on a 5 mm disc at mu 0.3
with AMG), which keeps Harley's whole plate out of reach on one machine.
"""

from __future__ import annotations

import logging

import numpy as np

from pcslab.fem.linalg.krylov import pcg

log = logging.getLogger(__name__)

MAX_NEWTON = 200
MAX_RADIUS_UPDATES = 50
#: relative residual of each CG solve (the friction tolerance, 1e-6 of the plate displacement,
#: needs the displacements to ~1e-8; as the AMG backend's own solves)
CG_TOLERANCE = 1e-10
CG_MAX_ITERATIONS = 3000


class _NewtonMatrix:
    """``x -> (K + H) x`` on the free unknowns, zero on the sticking ones (``x`` is zero there)."""

    def __init__(self, K, positions, H, stuck):
        self.K, self.positions, self.H, self.stuck = K, positions, H, stuck
        self.shape = K.shape
        self.on = positions >= 0
        self.rows = positions[self.on]  # distinct: each free in-plane dof belongs to one node

    def __matmul__(self, x):
        y = self.K @ x
        y[self.rows] += np.einsum("mij,mj->mi", self.H, _gather(x, self.positions))[self.on]
        y[self.stuck] = 0.0
        return y


def _gather(x, positions):
    """``x`` at the plate nodes' in-plane positions ``(m, 2)``, zero where a support holds one."""
    return np.where(positions >= 0, x[np.maximum(positions, 0)], 0.0)


def coulomb_primal(
    system,
    tdofs,
    ndofs,
    sign,
    mu: float,
    U0,
    scale: float,
    tolerance: float,
    max_newton: int | None = None,
    max_radius_updates: int = MAX_RADIUS_UPDATES,
):
    """Coulomb's law on plate nodes by active-set Newton on ``system``'s free unknowns (module doc).

    ``tdofs (m, 2)`` the nodes' in-plane dofs, ``ndofs (m,)`` their prescribed normal dofs,
    ``sign`` the compressive sign of those reactions, ``U0`` the frictionless solution, ``scale``
    the plate displacement (um). Returns ``(u_f, q, g, newton_iterations, radius_updates,
    cg_iterations, error)`` of the best iterate; ``error`` is the stick/slip violation over
    ``scale`` (:func:`~pcslab.fem.friction.complementarity`) or the radii's last relative change,
    whichever is larger: converged where it is below ``tolerance``.

    It starts from the frictionless plates, and where that does not converge (the radii swing
    when a large mu makes the normal forces depend strongly on the friction) from the bonded
    ones, whose normal forces are then the first radii. (Measured on a 2.5 mm disc, the bonded
    start took 2-7x the CG iterations at mu 0.3 and 0.5.)
    """
    max_newton = MAX_NEWTON if max_newton is None else max_newton
    best, spent = None, [0, 0, 0]
    for bonded in (False, True):
        tresca = _Tresca(system, tdofs, ndofs, sign, U0, scale)
        result = _coulomb_from(tresca, mu, tolerance, max_newton, max_radius_updates, bonded)
        spent = [a + b for a, b in zip(spent, (result[3], result[4], result[5]))]
        if best is None or result[-1] < best[-1]:
            best = result
        if best[-1] <= tolerance:
            break
    return (*best[:3], *spent, best[-1])


#: Newton steps (for one set of radii) or radii updates without progress after which a start is
#: given up (a step is progress when it halves the error)
STAGNATION = 8


def _coulomb_from(tresca, mu, tolerance, max_newton, max_radius_updates, bonded):
    cg = newton = 0
    if bonded:  # every node the plates press held: the bonded solution
        _, cg = tresca.step(np.where(tresca.normal() > 0, np.inf, 0.0), hold=True)
        newton = 1
    g = mu * np.maximum(tresca.normal(), 0.0)
    best, radii, mixing = None, 1.0, _Anderson()
    for update in range(1, max_radius_updates + 1):
        # Tresca's problem solved only as far as the radii are known: a tenth of their last change
        inner, error = max(tolerance, 0.1 * radii), np.inf
        lowest, stalled = np.inf, 0
        while error > inner and newton < max_newton and stalled < STAGNATION:
            error, its = tresca.step(g)
            newton, cg = newton + 1, cg + its
            lowest, stalled = (error, 0) if error < 0.5 * lowest else (lowest, stalled + 1)
        g_next = mu * np.maximum(tresca.normal(), 0.0)
        radii = float(np.max(np.abs(g_next - g), initial=0.0)) / max(float(g_next.max(initial=0.0)), 1e-300)
        worst = max(error, radii)
        log.info(
            "friction radii update %d (from the %s plates): %d Newton iterations so far (%d CG), "
            "stick/slip %.2e, radii %.2e",
            update,
            "bonded" if bonded else "frictionless",
            newton,
            cg,
            error,
            radii,
        )
        if best is None or worst < best[-1]:
            best, best_update = (tresca.u.copy(), tresca.q.copy(), g.copy(), newton, update, cg, worst), update
        if worst <= tolerance or newton >= max_newton or update - best_update >= STAGNATION:
            break
        g = mixing(g, g_next)
    return (*best[:3], newton, update, cg, best[-1])


class _Anderson:
    """Anderson acceleration of the fixed point ``g -> T(g)`` (Walker & Ni, SIAM J. Numer. Anal.
    49, 2011): the next radii from the last ``depth`` steps' residuals, clipped at zero. The
    plain iteration converges at a rate of about mu; this takes a few updates where it took tens."""

    def __init__(self, depth: int = 3):
        self.depth, self.g, self.f = depth, [], []

    def __call__(self, g: np.ndarray, g_next: np.ndarray) -> np.ndarray:
        self.g.append(g.copy())
        self.f.append(g_next - g)
        self.g, self.f = self.g[-self.depth - 1 :], self.f[-self.depth - 1 :]
        if len(self.f) == 1:
            return g_next
        dF = np.column_stack([b - a for a, b in zip(self.f[:-1], self.f[1:])])
        dG = np.column_stack([b - a for a, b in zip(self.g[:-1], self.g[1:])])
        gamma = np.linalg.lstsq(dF, self.f[-1], rcond=None)[0]
        return np.maximum(g_next - (dG + dF) @ gamma, 0.0)


class _Tresca:
    """Newton iterations for fixed radii ``g`` (Tresca's law) from the frictionless solution."""

    def __init__(self, system, tdofs, ndofs, sign, U0, scale):
        self.K, self.scale, self.sign = system.K_ff, scale, sign
        self.positions = system.free_positions(tdofs.ravel()).reshape(-1, 2)
        self.held = self.positions < 0
        self.b = system.prescribed_rhs(1.0)
        self.u = system.free_part(U0)
        self.K_n, self.offset = system.reaction_map(ndofs)
        # each node's in-plane stiffness: the mean diagonal of its free in-plane dofs (1 where a
        # support holds both, which then never enter)
        diagonal = np.where(self.held, 0.0, self.K.diagonal()[np.maximum(self.positions, 0)])
        free = (~self.held).sum(axis=1)
        self.c = np.where(free > 0, diagonal.sum(axis=1) / np.maximum(free, 1), 1.0)[:, None]
        self.precondition = system.preconditioner()
        self.q = np.zeros(self.positions.shape)

    def normal(self) -> np.ndarray:
        """The compressive normal reactions of the current iterate."""
        return self.sign * (self.K_n @ self.u + self.offset)

    def step(self, g, hold: bool = False) -> tuple[float, int]:
        """One Newton iteration: the stick/slip error over the plate displacement after it, and
        its CG iterations; ``hold``: every loaded node sticks (the bonded plates)."""
        from pcslab.fem.friction import complementarity

        positions, on = self.positions, self.positions >= 0
        w = _gather(self.u, positions)
        z = self.q - self.c * w
        z[self.held] = 0.0
        zn = np.linalg.norm(z, axis=1)
        live = g > 0
        stick = live & ((zn <= g) | hold)
        slip = live & ~stick
        d = np.zeros_like(z)
        d[slip] = -z[slip] / zn[slip, None]
        H = np.zeros((len(g), 2, 2))
        # |w| + g / c: the exact tangent g / |w| where a node slips far, bounded by c where it
        # has only begun to (the exact tangent, tried on a 2.5 mm disc at mu 0.5, took 4x the CG
        # iterations and did not converge)
        rho = zn[slip] / self.c[slip, 0]
        H[slip] = (g[slip] / rho)[:, None, None] * (np.eye(2) - np.einsum("mi,mj->mij", d[slip], d[slip]))
        H[self.held[:, :, None] | self.held[:, None, :]] = 0.0
        stuck = np.zeros(len(self.u), dtype=bool)
        stuck[positions[stick][on[stick]]] = True
        load = np.zeros_like(z)
        load[slip] = -g[slip, None] * d[slip]
        rhs = self.b.copy()
        np.add.at(rhs, positions[on], load[on])
        rhs[stuck] = 0.0
        precondition = self.precondition

        def masked(r):
            zr = precondition(r)
            zr[stuck] = 0.0
            return zr

        result = pcg(
            _NewtonMatrix(self.K, positions, H, stuck),
            rhs,
            masked,
            CG_TOLERANCE,
            CG_MAX_ITERATIONS,
            np.where(stuck, 0.0, self.u),
        )
        w = _gather(result.x, positions)
        # the forces: a sticking node's is its constraint's reaction, a slipping one's the law's
        # own (the residual carries CG's error, ~1e-10 of the plates' whole load, which is a
        # large part of a small friction force)
        q = _gather(self.K @ result.x - self.b, positions)
        q[slip] = load[slip] - np.einsum("mij,mj->mi", H[slip], w[slip])
        alpha = 1.0 if hold else self._step_length(result.x - self.u, g)
        self.u += alpha * (result.x - self.u)
        self.q += alpha * (q - self.q)
        w = _gather(self.u, positions)
        error, _ = complementarity(self.q, w, g, self.scale)
        if result.relative_residual > 10 * CG_TOLERANCE:  # an unsolved step proves nothing
            error = np.inf
        # the slip forces' excess over their disc (H w, zero at the fixed point), over the radii
        excess = float(np.max(np.linalg.norm(self.q, axis=1) - g, initial=0.0)) / max(float(g.max(initial=0)), 1e-300)
        log.debug(
            "friction Newton: %d stick, %d slip, %d CG iterations, step %.3g, stick/slip %.2e, excess %.2e",
            int(stick.sum()),
            int(slip.sum()),
            result.iterations,
            alpha,
            error,
            excess,
        )
        return max(error, excess), result.iterations

    def _step_length(self, step, g) -> float:
        """The step in (0, 1] that minimises Tresca's energy ``1/2 u.K u - b.u + sum g |w|``
        (convex) along ``step``: bisection on its derivative, which rises with the step."""
        w, dw = _gather(self.u, self.positions), _gather(step, self.positions)
        Ks = self.K @ step
        linear, curvature = float(step @ (self.K @ self.u) - step @ self.b), float(step @ Ks)

        def slope(a):
            wa = w + a * dw
            n = np.linalg.norm(wa, axis=1)
            friction = np.where(n > 0, (wa * dw).sum(axis=1) / np.maximum(n, 1e-300), np.linalg.norm(dw, axis=1))
            return linear + a * curvature + float(g @ friction)

        if slope(1.0) <= 0.0:
            return 1.0
        lo, hi = 0.0, 1.0
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if slope(mid) < 0 else (lo, mid)
        return max(hi, 1e-3)
