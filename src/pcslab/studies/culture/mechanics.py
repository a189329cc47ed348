"""How a culture's scaffold answers its cells: the linear analysis or large displacements.

Both take the pulling cells of a time step and return the displacements ``(n_dofs,)``; both keep
the rest geometry the matrix remodels to (:mod:`~pcslab.studies.culture.remodelling`) and give it
up as arrays for a checkpoint.

- :class:`LinearMechanics`: one factorisation for the whole culture; the rest deformations act
  as loads; a cell pulls along its A-B line at attachment (a dead load over the step).
- :class:`CorotationalMechanics`: corotational beams (Battini & Pacoste 2002) whose rest geometry
  is their rest local deformations (rest length and rest end rotations relative to the chord), so
  a remodelled strut keeps its length and its bend in any rotation; a cell pulls along the
  current A-B line with a constant force (:mod:`pcslab.fem.cell_tension`), so a free-floating
  scaffold needs no more than its 3-2-1 supports. Each time step is a Newton solve from the last
  one's state, in adaptive sub-steps if it must. With ``contact`` struts that the cells fold onto
  each other touch (:mod:`pcslab.fem.strut_contact`, the cells' penalty), and the contact's state
  is in the checkpoints too.
"""

from __future__ import annotations

import numpy as np

from pcslab.errors import ModelError
from pcslab.studies.culture.remodelling import RestDeformation, fibre_strain, remodelling_rate


class LinearMechanics:
    name = "linear"

    def __init__(self, study, cfg):
        from pcslab.studies.cells.supports import RigidMotionFit

        self.model = study.model
        self.system = study.solver.system  # the cell study's factorisation
        band = cfg.deadband_strain if cfg.remodelling == "deadband" else 0.0
        self.rest = RestDeformation(study.model, cfg.remodelling, cfg.tau_h, band)
        self.rigid = RigidMotionFit(study.mesh.nodes) if study.free_floating else None
        self.u = np.zeros(self.model.n_dofs)
        self.strain = None

    def solve(self, a, b, pull_direction: np.ndarray, force_uN: float) -> np.ndarray:
        from pcslab.fem.cell_tension import pair_forces

        # dead loads along the A-B line at attachment
        f = pair_forces(self.model.n_dofs, a, b, force_uN * pull_direction) + self.rest.loads()
        U, _ = self.system.solve_many(f[:, None])
        if self.rigid is not None:
            U = self.rigid.remove(U)
        self.u = U[:, 0]
        self.strain = self.rest.fibre_strain(self.u)
        return self.u

    def fibre_strain(self) -> np.ndarray:
        if self.strain is None:
            self.strain = self.rest.fibre_strain(self.u)
        return self.strain

    def remodel(self, dt_h: float) -> int:
        return self.rest.remodel(self.u, dt_h, self.fibre_strain())

    def arrays(self) -> dict:
        return {"rest_d": self.rest.d, "u": self.u}

    def reference_arrays(self) -> dict:
        """:meth:`arrays` of the scaffold as built: no displacement, no remodelling."""
        return {k: np.zeros_like(v) for k, v in self.arrays().items()}

    def load(self, arrays: dict) -> None:
        self.rest.d = np.array(arrays["rest_d"])
        self.u = np.array(arrays["u"])
        self.strain = None

    def measure(self) -> dict:
        """What the time series records of the mechanics beside the contraction: nothing more."""
        return {}

    def runs(self) -> dict:
        return {}


#: the smallest fraction of a time step's change of pulls a sub-step may take before the step is
#: given up (a step that needs more is told, not crawled through)
MIN_SUBSTEP = 1e-3

#: a time step whose stabilised sub-steps fall below ``MIN_SUBSTEP`` goes on with up to this
#: stabilisation (100x the default, in two raises; :func:`~pcslab.fem.paths.step_load_factor`; the
#: end of the step is then taken back to static balance). Without it a 3^3
#: culture stopped at day 5.19, where cells folded a vertex onto a strut (docs/validation.md)
MAX_STABILISATION = 0.1

#: the least first sub-step a time step takes over from the last one's step control (of the time
#: step's change of pulls): one that ended on a hard snap does not make the next crawl up from a
#: tiny step; two halvings bring it back to where the last ended
CARRIED_STEP_FLOOR = 0.25


class CorotationalMechanics:
    name = "corotational"

    def __init__(self, study, cfg, steps: int = 1, stabilisation: float | None = None):
        from pcslab.fem.cell_tension import CellTension
        from pcslab.fem.nonlinear import CorotationalProblem
        from pcslab.studies.cells.formulations import CELL_STABILISATION, cell_strut_contact

        if stabilisation is None:  # the config's, else the cells' default
            stabilisation = CELL_STABILISATION if cfg.stabilisation is None else cfg.stabilisation

        self.model = study.model
        self.cfg = cfg
        from pcslab.studies.cells.supports import RigidMotionFit

        self.rigid = RigidMotionFit(study.mesh.nodes) if study.free_floating else None
        self.tension = CellTension(study.model.nodes)
        self.contact = None
        if cfg.contact:  # folded struts touch (pcslab.fem.strut_contact)
            self.contact = cell_strut_contact(study.model, cfg.contact_penalty_factor, cfg.strut_friction)
        contributions = (self.tension,) if self.contact is None else (self.tension, self.contact)
        self.problem = CorotationalProblem(study.model, study.constraints, contributions=contributions)
        self.beams = self.problem.equations.beams
        self.rest = np.zeros((len(study.model.elements), 7))
        self.beams.rest = self.rest
        p = study.model.properties
        self.EA, self.EI, self.c = p.E * p.A, p.E * np.minimum(p.Iy, p.Iz), p.c
        # a pull shorter than the struts' diameter fades as a spring (pcslab.fem.cell_tension): its two
        # struts would touch there
        self.shortest_pull_um = 2.0 * float(np.min(p.c))
        self.steps, self.stabilisation = steps, stabilisation
        self.newton_iterations, self.load_steps, self.stabilised_steps = 0, 0, 0
        self.raised_stabilisation_steps, self.largest_stabilisation = 0, 0.0
        self.step_stabilisation = 0.0  # the largest stabilisation the last time step took
        self.step_unbalanced = False  # its end kept a raised stabilisation's viscous forces
        self.step_out_of_balance = 0.0  # the viscous forces its end holds (History.end_out_of_balance)
        # the step control, carried from one time step's sub-steps to the next's: its first step
        # and the stabilised steps still to take (``History.next_step``, ``stabilised_ahead``).
        # A stabilised time step had begun with a static attempt at the whole change, then a
        # stabilised one, both failing, before the halves converged: 8 of its 22 iterations on the
        # nominal culture's day 3.5
        self.next_step, self.stabilised_ahead = 1.0 / steps, 0
        self.d_l = np.zeros_like(self.rest)
        self._reference = {k: np.array(v, copy=True) for k, v in self.arrays().items()}  # as built

    def solve(self, a, b, pull_direction: np.ndarray, force_uN: float) -> np.ndarray:
        from pcslab.fem.cell_tension import Pulls

        self.tension.step_to(Pulls(a, b, force_uN, self.shortest_pull_um))
        self.problem.state = self.problem.state.at(0.0)
        history = self.problem.solve(
            steps=self.steps,
            stabilisation=self.stabilisation,
            min_step=MIN_SUBSTEP,
            max_stabilisation=MAX_STABILISATION,
            first_step=self.next_step,
            stabilised_ahead=self.stabilised_ahead,
        )
        if not history.success:
            raise ModelError(
                f"the large-displacement time step did not converge: {history.message}; try more "
                "steps_per_cycle, a smaller cell_force_nn, or more divisions per strut"
            )
        self.newton_iterations += history.newton_iterations
        self.load_steps += len(history.steps)
        self.stabilised_steps += history.stabilised_steps
        self.raised_stabilisation_steps += history.raised_stabilisation_steps
        self.largest_stabilisation = max(self.largest_stabilisation, history.largest_stabilisation)
        self.step_stabilisation = history.largest_stabilisation
        self.step_unbalanced = history.unbalanced_end
        self.step_out_of_balance = history.end_out_of_balance
        self.next_step = min(1.0 / self.steps, max(history.next_step, CARRIED_STEP_FLOOR / self.steps))
        self.stabilised_ahead = history.stabilised_ahead
        _, _, self.d_l = self.beams.forces(self.problem.U, self.problem.Rn, tangent=False)
        u = self.problem.displacement_vector()
        # as the linear analysis reports them: less the best-fitting (small) rigid motion that the
        # 3-2-1 supports of a free-floating scaffold leave in them
        return u if self.rigid is None else self.rigid.remove(u[:, None])[:, 0]

    def local_forces(self) -> np.ndarray:
        """``K_l (d_l - rest)`` ``(e, 7)``: N, T, My_i, Mz_i, T_j... in the order of LOCAL_DOFS."""
        return np.einsum("eij,ej->ei", self.beams.ref.K_l, self.d_l - self.rest)

    def fibre_strain(self) -> np.ndarray:
        f = self.local_forces()  # (u2, theta1 x y z, theta2 x y z): N, T1, My1, Mz1, T2, My2, Mz2
        return fibre_strain(f[:, 0], f[:, 2], f[:, 3], f[:, 5], f[:, 6], self.EA, self.EI, self.c)

    def remodel(self, dt_h: float) -> int:
        cfg = self.cfg
        band = cfg.deadband_strain if cfg.remodelling == "deadband" else 0.0
        strain = self.fibre_strain() if cfg.remodelling == "deadband" else None
        rate = remodelling_rate(cfg.remodelling, dt_h, cfg.tau_h, band, strain, len(self.rest))
        self.rest += rate[:, None] * (self.d_l - self.rest)
        return int(np.count_nonzero(rate))

    #: the solves' counts so far, kept in a checkpoint with the state
    RUN_COUNTS = ("newton_iterations", "load_steps", "stabilised_steps", "raised_stabilisation_steps")

    def arrays(self) -> dict:
        s, pulls = self.problem.state, self.tension.after
        return {
            "rest_local": self.rest,
            "U": s.U,
            "Rn": s.Rn,
            "d_l": self.d_l,
            "pulls_a": pulls.a,
            "pulls_b": pulls.b,
            "pulls_force_uN": pulls.force_uN,
            # what the solves took so far: a resumed run's summary counts the whole culture's
            "run_counts": np.array([getattr(self, name) for name in self.RUN_COUNTS], dtype=np.int64),
            "largest_stabilisation": np.array(self.largest_stabilisation),
            "step_control": np.array([self.next_step, self.stabilised_ahead]),
            **({} if self.contact is None else {f"contact_{k}": v for k, v in self.contact.arrays().items()}),
        }

    def reference_arrays(self) -> dict:
        """:meth:`arrays` of the scaffold as built: no displacement, no pulls, no remodelling."""
        return {k: np.array(v, copy=True) for k, v in self._reference.items()}

    def load(self, arrays: dict) -> None:
        from pcslab.fem.cell_tension import Pulls
        from pcslab.fem.state import State

        self.tension.after = Pulls(
            arrays["pulls_a"], arrays["pulls_b"], arrays["pulls_force_uN"], self.shortest_pull_um
        )
        self.rest[:] = arrays["rest_local"]
        self.d_l = np.array(arrays["d_l"])
        self.problem.state = State(np.array(arrays["U"]), np.array(arrays["Rn"]), 0.0)
        counts = arrays.get("run_counts", np.zeros(len(self.RUN_COUNTS), dtype=np.int64))  # older checkpoints
        for name, value in zip(self.RUN_COUNTS, counts, strict=True):
            setattr(self, name, int(value))
        self.largest_stabilisation = float(arrays.get("largest_stabilisation", 0.0))
        control = arrays.get("step_control", np.array([1.0 / self.steps, 0]))  # older checkpoints: a fresh one
        self.next_step, self.stabilised_ahead = float(control[0]), int(control[1])
        if self.contact is not None:
            self.contact.load({k[len("contact_") :]: v for k, v in arrays.items() if k.startswith("contact_")})

    def measure(self) -> dict:
        """Beside the contraction: the largest viscous stabilisation the time step took (0: none),
        whether its end kept a raised one's viscous forces and the out-of-balance they leave
        (``end_out_of_balance``: 0 where it ended static), and with contact the pairs touching and
        the closest two axes."""
        stabilisation = {
            "viscous_stabilisation": self.step_stabilisation,
            "unbalanced_end": self.step_unbalanced,
            "end_out_of_balance": self.step_out_of_balance,
        }
        if self.contact is None:
            return stabilisation
        state = self.contact.state(self.problem.U)
        return {
            **stabilisation,
            "strut_contact_pairs": state["contact_pairs"],
            "closest_strut_axes_over_diameter": state["closest_axes_over_radii"],
        }

    def runs(self) -> dict:
        from pcslab.studies.cells.formulations import strut_contact_summary

        contact = {}
        if self.contact is not None:
            factor = self.cfg.contact_penalty_factor
            contact = strut_contact_summary(self.contact, self.model, self.problem.U, factor)
        return {
            "newton_iterations": self.newton_iterations,
            "load_steps": self.load_steps,
            "stabilised_steps": self.stabilised_steps,
            "raised_stabilisation_steps": self.raised_stabilisation_steps,
            "largest_stabilisation": self.largest_stabilisation,
            **contact,
        }
