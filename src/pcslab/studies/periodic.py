"""Periodic homogenisation: the effective moduli of the infinite lattice from one representative volume.

The representative volume (RVE) is ``cells`` periods of the lattice (one unit cell of a tiling). Nodes on opposite faces are the same
periodic node: with the macroscopic strain ``E`` (symmetric 3 x 3),

    u(x + s) = u(x) + E s,        theta(x + s) = theta(x)

for every lattice shift ``s`` (a multiple of the RVE size). Struts on the RVE's faces or edges
are shared with the neighbouring volumes, so each carries ``1 / (number of its periodic copies
in the RVE)`` of its section. The unknowns are the independent nodes' dofs and the six strain
components; the reaction conjugate to ``E_ij`` is ``V sigma_ij`` (``2 V sigma_ij`` for shears).
Uniaxial stress along an axis: that strain prescribed, the other five free (zero stress).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from pcslab.fem.assembly import stiffness_matrix
from pcslab.fem.dofs import DOFS_PER_NODE, node_dofs
from pcslab.fem.linalg import factorize
from pcslab.geometry.lattice import one_period, repeat
from pcslab.geometry.periodicity import periodic_classes
from pcslab.geometry.select import axis_index
from pcslab.mesh import mesh_lattice
from pcslab.model.model import Model

#: Strain components, tensor order: normals then shears (yz, xz, xy).
STRAIN_COMPONENTS = ((0, 0), (1, 1), (2, 2), (1, 2), (0, 2), (0, 1))


@dataclass(frozen=True)
class PeriodicProperties:
    """Effective moduli of the infinite lattice (Pa) along ``axis``."""

    axis: str
    E_star_Pa: float
    poisson_ratios: dict
    shear_moduli_Pa: dict
    relative_density: float

    @property
    def poisson_ratio(self) -> float:
        return float(np.mean(list(self.poisson_ratios.values())))

    def summary(self) -> dict:
        return {
            "axis": self.axis,
            "E_star_Pa": self.E_star_Pa,
            "poisson_ratio": self.poisson_ratio,
            "poisson_ratios": self.poisson_ratios,
            "shear_moduli_Pa": self.shear_moduli_Pa,
            "relative_density_periodic": self.relative_density,
        }


class PeriodicCell:
    """A representative volume of ``cells`` periods of ``model``'s (periodic) lattice, with
    periodic boundary conditions."""

    def __init__(self, model: Model, cells=1):
        lattice = repeat(one_period(model.mesh.lattice), cells)
        divisions = int(model.mesh.strut_divisions.max())
        mesh = mesh_lattice(lattice, divisions)
        self.size = lattice.size_um
        period = np.asarray(lattice.cells)[:, None] * lattice.period_um  # the RVE's own period
        tol = 1e-7 * lattice.pore_size_um
        mid = 0.5 * (mesh.nodes[mesh.elements[:, 0]] + mesh.nodes[mesh.elements[:, 1]])
        elem_class, _ = periodic_classes(mid, period, lattice.box_um[0], tol)
        copies = np.bincount(elem_class)[elem_class]
        self.model = model.with_(mesh=mesh, section_factor=1.0 / copies)
        self.volume = float(np.prod(self.size))

        node_class, shift = periodic_classes(mesh.nodes, period, lattice.box_um[0], tol)
        self.node_class, self.shift = node_class, shift  # each node's periodic master and its shift from it (um)
        n_nodes, n_masters = mesh.n_nodes, int(node_class.max()) + 1
        rows, cols, vals = [], [], []
        rows.append(node_dofs(np.arange(n_nodes)))
        cols.append(node_dofs(node_class))
        vals.append(np.ones(DOFS_PER_NODE * n_nodes))
        base = DOFS_PER_NODE * n_masters
        for c, (i, j) in enumerate(STRAIN_COMPONENTS):
            # u_i gets E_ij s_j, and for shears also u_j gets E_ij s_i (E symmetric)
            for a, b in ((i, j), (j, i)) if i != j else ((i, j),):
                nz = np.flatnonzero(shift[:, b] != 0.0)
                rows.append(DOFS_PER_NODE * nz + a)
                cols.append(np.full(len(nz), base + c))
                vals.append(shift[nz, b])
        self.T = sp.csr_matrix(
            (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
            shape=(DOFS_PER_NODE * n_nodes, base + len(STRAIN_COMPONENTS)),
        )
        self.K = (self.T.T @ stiffness_matrix(self.model) @ self.T).tocsr()
        self.strain_dofs = base + np.arange(len(STRAIN_COMPONENTS))
        self.anchor = node_dofs(node_class[:1], "translations")  # one node's translations: no rigid motion

    def held_dofs(self, component: int) -> np.ndarray:
        """The reduced unknowns held under uniaxial stress along strain ``component``: the anchor's
        translations and that strain."""
        return np.concatenate([self.anchor, [self.strain_dofs[component]]])

    def solve_state(self, component: int, value: float = 1e-3) -> np.ndarray:
        """The reduced unknowns ``q`` (the independent nodes' dofs, then the six strains) with strain
        ``component`` held at ``value`` and the other five free (zero stress); ``T @ q`` is every
        node's displacement."""
        n = self.K.shape[0]
        fixed = self.held_dofs(component)
        free = np.setdiff1d(np.arange(n), fixed)
        q = np.zeros(n)
        q[self.strain_dofs[component]] = value
        rhs = -self.K[free][:, fixed] @ q[fixed]
        q[free] = factorize(self.K[free][:, free]).solve(rhs)
        return q

    def solve_strain(self, component: int, value: float = 1e-3) -> tuple[np.ndarray, np.ndarray]:
        """Macro strain (6,) and macro stress (6, MPa) with strain ``component`` held at ``value``."""
        q = self.solve_state(component, value)
        reaction = self.K @ q
        strain = q[self.strain_dofs]
        conjugate = reaction[self.strain_dofs]
        stress = conjugate / self.volume
        stress[3:] /= 2.0  # the conjugate of a tensor shear strain is 2 V sigma_ij
        return strain, stress

    def stiffness_matrix(self, value: float = 1e-3) -> np.ndarray:
        """The effective stiffness ``C (6, 6)`` MPa in Voigt notation (normals, then yz, xz, xy
        with engineering shear strains): column ``j`` the stresses of unit strain ``j`` with the
        other five held at zero."""
        n = self.K.shape[0]
        fixed = np.concatenate([self.anchor, self.strain_dofs])
        free = np.setdiff1d(np.arange(n), fixed)
        q = np.zeros((n, 6))
        q[self.strain_dofs, np.arange(6)] = value
        solver = factorize(self.K[free][:, free])
        q[free] = solver.solve(-self.K[free][:, fixed] @ q[fixed]).reshape(len(free), 6)
        conjugate = (self.K @ q)[self.strain_dofs]  # V sigma_ij, 2 V sigma_ij for shears
        stress = conjugate / self.volume
        stress[3:] /= 2.0
        engineering = np.where(np.arange(6) >= 3, 2.0 * value, value)  # gamma = 2 E_ij
        return stress / engineering[None, :]

    def elastic_constants(self) -> dict:
        """Young's moduli ``E_x, E_y, E_z``, Poisson's ratios ``nu_ij`` (strain j over strain i
        under stress along i), shear moduli ``G_yz, G_xz, G_xy`` and the bulk modulus ``K`` (Pa)
        from the compliance ``S = C^-1``: ``E_i = 1 / S_ii``, ``nu_ij = -S_ji / S_ii``,
        ``G = 1 / S_kk``, ``K = 1 / sum_ij S_ij`` over the normal components."""
        S = np.linalg.inv(self.stiffness_matrix())
        out = {f"E_{a}_Pa": float(1e6 / S[i, i]) for i, a in enumerate("xyz")}
        out.update(
            {
                f"nu_{a}{b}": float(-S[j, i] / S[i, i])
                for i, a in enumerate("xyz")
                for j, b in enumerate("xyz")
                if i != j
            }
        )
        out.update({f"G_{c}_Pa": float(1e6 / S[k, k]) for k, c in zip((3, 4, 5), ("yz", "xz", "xy"))})
        # under hydrostatic stress p the volume strain is p sum_ij S_ij (i, j normal): the bulk
        # modulus of any anisotropic solid (Reuss); for cubic symmetry it is (C11 + 2 C12) / 3
        out["K_Pa"] = float(1e6 / S[:3, :3].sum())
        return out

    def properties(self, axis: str = "y") -> PeriodicProperties:
        """E* along ``axis`` under uniaxial stress, its Poisson's ratios and the shear moduli, from
        the compliance (one factorisation for all six strain states)."""
        from pcslab.geometry.density import periodic_relative_density

        axis_index(axis)  # an unknown axis refused, named
        c = self.elastic_constants()
        nu = {f"{axis}{b}": c[f"nu_{axis}{b}"] for b in "xyz" if b != axis}
        shear = {k: c[f"G_{k}_Pa"] for k in ("yz", "xz", "xy")}
        rho = periodic_relative_density(self.model.mesh.lattice, self.model.section.diameter_um)
        return PeriodicProperties(
            axis=axis, E_star_Pa=c[f"E_{axis}_Pa"], poisson_ratios=nu, shear_moduli_Pa=shear, relative_density=rho
        )


def periodic_properties(model: Model, axis: str = "y", cells=1) -> PeriodicProperties:
    """Effective E* (along ``axis``), Poisson's ratios and shear moduli of the infinite lattice."""
    return PeriodicCell(model, cells).properties(axis)
