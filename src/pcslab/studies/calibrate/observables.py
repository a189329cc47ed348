"""The model's side of a calibration: E*, the elastic buckling stress and strain of one scaffold.

A scaffold is a lattice of ``cell`` at the measured pore size whose strut thickness gives the
measured relative density by the ``periodic`` definition (the infinite lattice's, the same for any
number of cells: :func:`~pcslab.geometry.density.thickness_for_relative_density`). Two routes:

* ``periodic`` (default): E* of the infinite lattice (:mod:`pcslab.studies.periodic`) and its first
  bifurcation under uniaxial stress, over Bloch waves (:mod:`pcslab.studies.periodic_buckling`):
  about a second per scaffold.
* ``full`` / ``eighth``: a cube of ``specimen_cells`` per side between plates, E* from a linear
  compression and the first bifurcation of its linear buckling analysis (the eighth keeps only
  the modes symmetric about its three mid-planes).

Both are linear: the buckling point is the perfect lattice's first bifurcation, ``sigma_el = E*
eps_el``. In linear elasticity E* and sigma_el are proportional to Es and eps_el does not depend
on it, so :class:`ModelObservables` solves each scaffold once per node-area ratio at Es = 1 MPa
and scales (``tests/test_calibrate.py`` checks the scaling on the model itself).
"""

from __future__ import annotations

import logging
import time

from pcslab.studies.calibrate.config import CalibrationConfig

log = logging.getLogger(__name__)

#: the modulus the scaffolds are solved at; observables in Pa are scaled from it
REFERENCE_MODULUS_MPA = 1.0
#: the strain of the linear compression (any: linear) and the plate travel of the buckling reference
SPECIMEN_STRAIN = 0.01


def scaffold_model(
    cfg: CalibrationConfig,
    pore_size_um: float,
    relative_density: float,
    strut_modulus_mpa: float,
    node_area_ratio: float,
    cells: int = 1,
):
    """The beam model of one scaffold: ``cells`` per side of ``cfg.cell`` at ``pore_size_um``, struts
    as thick as ``relative_density`` (periodic definition) needs, graded by ``node_area_ratio``."""
    from pcslab.geometry.density import thickness_for_relative_density
    from pcslab.geometry.lattice import lattice
    from pcslab.mesh import mesh_lattice
    from pcslab.model.materials import LinearElastic
    from pcslab.model.model import Model
    from pcslab.model.sections import CircularSection

    lat = lattice(cfg.cell, pore_size_um, cells)
    t = thickness_for_relative_density(lat, relative_density, "periodic")
    return Model(
        mesh_lattice(lat, cfg.divisions),
        CircularSection(t),
        LinearElastic(strut_modulus_mpa, cfg.poisson_ratio),
        beam=cfg.beam,
        node_area_ratio=node_area_ratio,
    )


def model_observables(
    cfg: CalibrationConfig,
    pore_size_um: float,
    relative_density: float,
    strut_modulus_mpa: float,
    node_area_ratio: float,
) -> dict:
    """``E_star_Pa``, ``buckling_strain``, ``buckling_stress_Pa`` of one scaffold by ``cfg.specimen``'s
    route, solved at the given Es (no scaling), and the strut thickness; for the periodic route also
    the critical wave vector."""
    if cfg.specimen == "periodic":
        from pcslab.studies.periodic_buckling import periodic_buckling

        model = scaffold_model(cfg, pore_size_um, relative_density, strut_modulus_mpa, node_area_ratio)
        b = periodic_buckling(model, cfg.axis)
        return {
            "E_star_Pa": b.E_star_Pa,
            "buckling_strain": b.strain,
            "buckling_stress_Pa": b.stress_Pa,
            "strut_thickness_um": model.section.diameter_um,
            "critical_wave_vector": list(b.wave_vector),
        }
    return _specimen_observables(
        cfg,
        scaffold_model(
            cfg, pore_size_um, relative_density, strut_modulus_mpa, node_area_ratio, cells=cfg.specimen_cells
        ),
    )


def _specimen_observables(cfg: CalibrationConfig, model) -> dict:
    from pcslab.errors import ModelError
    from pcslab.fem.buckling import linear_buckling
    from pcslab.studies.compression import compression
    from pcslab.studies.specimens import eighth_specimen, full_specimen, plate_supports

    E = compression(model, cfg.specimen, cfg.plate, strain=SPECIMEN_STRAIN, steps=1, axis=cfg.axis).E_star_Pa
    spec = (full_specimen if cfg.specimen == "full" else eighth_specimen)(model, cfg.axis)
    delta = SPECIMEN_STRAIN * spec.height_um
    lam = linear_buckling(spec.model, plate_supports(spec, cfg.plate, delta), modes=1, tol=1e-10).load_factors
    if not len(lam):
        raise ModelError(f"the {cfg.specimen} specimen does not buckle under {cfg.plate} plates")
    strain = float(lam[0]) * SPECIMEN_STRAIN
    return {
        "E_star_Pa": E,
        "buckling_strain": strain,
        "buckling_stress_Pa": E * strain,
        "strut_thickness_um": model.section.diameter_um,
    }


#: the observables that scale with Es (the others do not depend on it)
SCALES_WITH_MODULUS = ("E_star_Pa", "buckling_stress_Pa")


class ModelObservables:
    """The observables of every scaffold of a measured set at ``(Es, r)``; each scaffold solved
    once per node-area ratio (and density factor) at Es = :data:`REFERENCE_MODULUS_MPA` and scaled.

    ``progress(message)`` is told of every solve; ``solves`` counts them, ``solve_s`` their time.
    """

    def __init__(self, cfg: CalibrationConfig, scaffolds, progress=None):
        self.cfg, self.scaffolds, self.progress = cfg, tuple(scaffolds), progress
        self._cache: dict = {}
        self.solves, self.solve_s = 0, 0.0

    def unscaled(self, index: int, node_area_ratio: float, density_factor: float = 1.0) -> dict:
        """Scaffold ``index``'s observables at the reference modulus."""
        key = (index, float(node_area_ratio), float(density_factor))
        if key not in self._cache:
            s = self.scaffolds[index]
            t0 = time.perf_counter()
            self._cache[key] = model_observables(
                self.cfg, s.pore_size_um, s.relative_density * density_factor, REFERENCE_MODULUS_MPA, node_area_ratio
            )
            dt = time.perf_counter() - t0
            self.solves += 1
            self.solve_s += dt
            o = self._cache[key]
            message = (
                f"solve {self.solves}: Ps {s.pore_size_um:g} um, rho {s.relative_density * density_factor:.5g}, "
                f"node-area ratio {node_area_ratio:.6g}: E*/Es {o['E_star_Pa'] / REFERENCE_MODULUS_MPA:.5g} "
                f"Pa/MPa, buckling strain {o['buckling_strain']:.5g} ({dt:.1f} s)"
            )
            (self.progress or log.info)(message)
        return self._cache[key]

    def scaffold(
        self, index: int, strut_modulus_mpa: float, node_area_ratio: float, density_factor: float = 1.0
    ) -> dict:
        """Scaffold ``index``'s observables at ``(Es, r)``."""
        o = dict(self.unscaled(index, node_area_ratio, density_factor))
        for name in SCALES_WITH_MODULUS:
            o[name] = o[name] * strut_modulus_mpa / REFERENCE_MODULUS_MPA
        return o

    def __call__(self, strut_modulus_mpa: float, node_area_ratio: float) -> list[dict]:
        return [self.scaffold(i, strut_modulus_mpa, node_area_ratio) for i in range(len(self.scaffolds))]
