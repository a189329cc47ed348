"""How a cell-matrix scaffold is solved: anything with ``solve_many(loads (n_dofs, k)) -> (U, R,
runs)``, ``runs`` one dict per load case of what the solve took (empty for a linear one).

``linear`` is the thesis' analysis (section 3.2): one factorisation for every placement.
``corotational`` follows large displacements, so struts can buckle.
"""

from __future__ import annotations

import logging

import numpy as np

from pcslab.errors import NotConvergedError
from pcslab.fem.dofs import DOFS_PER_NODE, nodal

log = logging.getLogger(__name__)


class LinearFormulation:
    """The thesis' linear analysis: one factorisation, any number of cell placements."""

    name = "linear"

    def __init__(self, model, constraints, backend="auto"):
        from pcslab.fem.linear import linear_system

        self.system = linear_system(model, constraints, backend=backend)  # petsc: on every MPI rank

    def solve_many(self, loads: np.ndarray):
        U, R = self.system.solve_many(loads)
        return U, R, [self.system.solver_summary() for _ in range(loads.shape[1])]


#: the corotational cell model keeps every REDUCED_EVERY-th node of each strut (and the loaded,
#: supported and middle ones): on the nominal case 1.8x faster than all ten, with k_ce median
#: +0.7 %, geomean +1.3 %, %AC -2.0 % (docs/benchmarks.md); ``reduce=False`` keeps them all
REDUCED_EVERY = 2

#: beta of the viscous stabilisation where a load step fails statically (``stabilisation`` key).
#: Three times it carried F_c = 100 nN in 254 against 379 Newton iterations and C_n = 4,000 in 194
#: against 413, but moved C_n = 4,000's k_ce geomean by 2.3 % and upper quartile by 3.0 %, its
#: ends holding more viscous force; twice it saved little at F_c = 100 nN (357 iterations). So it
#: stays, and larger is the user's choice (docs/benchmarks.md, issue 16)
CELL_STABILISATION = 1e-3

#: strut contact between the cells' struts: the penalty is this times the stiffest element's E A / L
#: (:func:`~pcslab.fem.plate_contact.contact_penalty`), not the plates' 1e3. A 100 nN contact force
#: then overlaps 0.015 um, 0.5 % of a 3 um strut. At the plates' factor a new contact's force was a
#: thousand cell forces and more, and Newton did not converge at F_c = 100 nN (docs/validation.md)
CONTACT_PENALTY_FACTOR = 1.0
#: the cells' frictionless contact takes the smooth law (:func:`~pcslab.fem.strut_contact.smooth_penalty`) with an
#: onset of this share of the radii's sum (+-5 % of a strut's diameter about touching): no set to
#: change near convergence, where the active set's changes crawled. C_n = 4,000 then runs to its
#: end with contact (23 minutes, shared), and the folding case of the tests agrees to 0.2 % at
#: 0.3, 1 and 10 x the penalty (docs/validation.md, "Strut contact")
CONTACT_SMOOTH_BAND = 0.1


def cell_contact_penalty_factor(value: float | None) -> float:
    """The cells' strut contact penalty factor: ``value``, or ``CONTACT_PENALTY_FACTOR``."""
    return CONTACT_PENALTY_FACTOR if value is None else float(value)


def cell_strut_contact(model, penalty_factor: float | None = None, friction: float = 0.0):
    """Strut contact where cells fold ``model``: penalty ``penalty_factor`` (default
    ``CONTACT_PENALTY_FACTOR``) times the stiffest element's E A / L, Coulomb's ``friction``."""
    from pcslab.fem.plate_contact import contact_penalty
    from pcslab.fem.strut_contact import StrutContact

    penalty = contact_penalty(model, cell_contact_penalty_factor(penalty_factor))
    band = CONTACT_SMOOTH_BAND if friction == 0 else None  # friction: the active set, whose points stick or slip
    return StrutContact(model, penalty=penalty, friction=friction, smooth_band=band)


class CorotationalFormulation:
    """Large displacements: the cell forces applied in adaptive load steps, so struts can buckle.

    The solve runs on a reduced mesh (:mod:`pcslab.mesh.reduction`; exact in a linear analysis,
    see ``REDUCED_EVERY``); the displacements are mapped back onto every node of the mesh.
    Cell forces are dead loads along the initial A-B lines, applied in ``steps`` adaptive load
    steps (1: with Newton's full updates the nominal case takes 11 iterations, against 14 in 2
    steps and 19 in 3, for the same k_ce to 1e-12; where the whole load fails, as at F_c = 100 nN,
    the step halves at the cost of 4 iterations); a step that fails statically gets the viscous
    ``stabilisation`` of :meth:`~pcslab.fem.nonlinear.CorotationalProblem.solve`. A placement that does not converge
    raises, with the load fraction reached in the message (a sweep records it as failed). With
    ``contact`` the struts touch one another (:mod:`pcslab.fem.strut_contact`) where the cell
    space folds, with Coulomb's ``strut_friction`` between them (:mod:`pcslab.fem.strut_friction`),
    and each run reports the pairs in contact and the closest approach of two axes.
    """

    name = "corotational"

    def __init__(
        self,
        model,
        constraints,
        steps: int = 1,
        stabilisation: float = CELL_STABILISATION,
        reduce: bool = True,
        contact: bool = False,
        strut_friction: float = 0.0,
        contact_penalty_factor: float | None = None,
    ):
        self.model, self.constraints, self.steps = model, constraints, steps
        self.stabilisation, self.reduce, self.contact = stabilisation, reduce, contact
        self.strut_friction = strut_friction
        self.contact_penalty_factor = cell_contact_penalty_factor(contact_penalty_factor)

    def _what_to_change(self) -> str:
        return _advice(self.stabilisation, self.contact)

    def solve_many(self, loads: np.ndarray):
        from pcslab.fem.nonlinear import CorotationalProblem
        from pcslab.fem.paths import end_warning
        from pcslab.geometry.select import on_box_faces
        from pcslab.mesh.reduction import reduce_mesh

        U, R, runs = np.zeros_like(loads), np.zeros_like(loads), []
        nodes = self.model.nodes
        on_faces = np.any(on_box_faces(nodes, nodes.min(axis=0), nodes.max(axis=0)), axis=1)  # %AC reads them
        fixed = np.unique(self.constraints.dofs // DOFS_PER_NODE)
        for j in range(loads.shape[1]):
            model, constraints, f, reduction = self.model, self.constraints, loads[:, j], None
            if self.reduce:  # loaded, supported, face, middle and every other node (pcslab.mesh.reduction)
                keep = np.zeros(self.model.n_nodes, dtype=bool)
                keep[np.any(nodal(f) != 0, axis=1)] = True
                keep[fixed] = True
                keep[on_faces] = True
                reduction = reduce_mesh(self.model.mesh, keep, every=REDUCED_EVERY)
                model, constraints, f = (
                    reduction.model(self.model),
                    reduction.constraints(self.constraints),
                    reduction.loads(f),
                )
            struts = None
            if self.contact:  # folded struts touch (pcslab.fem.strut_contact)
                struts = cell_strut_contact(model, self.contact_penalty_factor, self.strut_friction)
            p = CorotationalProblem(model, constraints, f, contributions=(struts,) if struts else ())
            res = p.solve(steps=self.steps, stabilisation=self.stabilisation)
            if not res.success:
                raise NotConvergedError(
                    f"the nonlinear cell simulation did not converge: {res.message}. {self._what_to_change()}"
                )
            u, r = p.displacement_vector(), p.reactions().ravel()
            work = 0.5 * float(p.F @ u)  # of the cell forces, F.u/2
            warning = end_warning(res.end_out_of_balance, self.stabilisation)
            if warning:
                log.warning("%s", warning)
            runs.append(
                {
                    **({"stabilisation_warning": warning} if warning else {}),
                    "load_steps": len(res.steps),
                    "newton_iterations": res.newton_iterations,
                    "stabilised_steps": res.stabilised_steps,
                    "stabilisation_energy_ratio": res.dissipated_energy / work if work > 0 else 0.0,
                    "end_out_of_balance": res.end_out_of_balance,
                    **(strut_contact_summary(struts, model, p.U, self.contact_penalty_factor) if struts else {}),
                }
            )
            if reduction is not None:
                u, r = reduction.expand(u), reduction.expand(r, interpolate=False)
            U[:, j], R[:, j] = u, r
        return U, R, runs


def _advice(stabilisation: float, contact: bool) -> str:
    """What may carry a nonlinear cell run that stopped further, most effective first."""
    advice = [
        f"--stabilisation {CELL_STABILISATION:g} (viscous steps through snap-throughs)"
        if stabilisation == 0
        else f"--stabilisation {3 * stabilisation:g} (now {stabilisation:g})",
        "a smaller --cell-force-nn or --cell-count",
    ]
    if not contact:
        advice.append("--contact (struts that the cells fold onto each other touch)")
    return "To go further, try " + ", or ".join(advice)


def strut_contact_summary(struts, model, U, penalty_factor: float | None) -> dict:
    """A cell solve's strut contact at its end: pairs touching, deepest overlap, closest axes; a
    warning where the overlap shows that the penalty is too small."""
    from pcslab.fem.strut_contact import overlap_warning

    penalty_factor = cell_contact_penalty_factor(penalty_factor)
    state = struts.state(U)
    diameter = 2 * model.section.outer_radius_um
    overlap = state["max_strut_penetration_um"] / diameter
    warning = {}
    text = overlap_warning(state["max_strut_penetration_um"], diameter, f"now {penalty_factor:g}")
    if text:
        warning["strut_contact_warning"] = text
        log.warning("%s", text)
    return {
        "strut_contact": True,
        "strut_contact_pairs": state["contact_pairs"],
        "max_strut_penetration_over_diameter": overlap,
        **warning,
        "closest_strut_axes_over_diameter": state["closest_axes_over_radii"],
        "strut_contact_s": struts.elapsed_s,
        "strut_friction": struts.mu,
        **{k: state[k] for k in ("slipping_points", "sticking_points", "strut_friction_force_uN") if k in state},
    }
