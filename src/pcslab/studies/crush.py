"""Compression at large strain: corotational beams between rigid plates, and the curve's landmarks.

The plate moves in adaptive displacement steps (:class:`~pcslab.fem.nonlinear.CorotationalProblem`),
fine near an early first bifurcation (linear buckling), viscously stabilised where single struts
snap, or by the arc-length method; every converged step adds a point to the curve, so a run that
cannot go on keeps what it reached and says why. From the curve (thesis Fig. 1.2B): E* (initial slope), the collapse-plateau modulus
(least squares over 0.2-0.5 strain, with R^2) and the elastic buckling point where the two lines
meet (:mod:`pcslab.studies.curves`).

Nodes do not pass the plates (penalty contact, :func:`~pcslab.studies.specimens.plate_contacts`;
the plate force is the prescribed nodes' reactions plus the contact forces): the struts' chords
are straight between their nodes, so no chord passes a plate either. With ``strut_contact`` the
struts touch one another (:mod:`pcslab.fem.strut_contact`) and the curve stiffens towards
densification, whose onset is where the tangent modulus comes back to E* (reported beside Gibson
& Ashby's ``eps_D = 1 - 1.4 rho``); without it they pass through one another, so the curve beyond
about 0.6 strain is that of the strut network alone.
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from pcslab.fem.paths import STABILISATION_RAISE, end_warning
from pcslab.io.series import write_pvd, write_snapshot
from pcslab.studies.curves import CompressionResult, curve_landmarks

log = logging.getLogger(__name__)

#: nominal strain of the first step of a crush; E* is the slope of the points up to 2.5 times it
INITIAL_STRAIN = 0.002


def crush(
    spec,
    plate: str,
    strain: float,
    steps: int = 100,
    snapshot_every: int = 0,
    snapshot_dir: Path | None = None,
    max_iterations: int = 25,
    stabilisation: float = 0.0,
    arc_length: bool = False,
    plate_contact: bool = True,
    strut_contact: bool = False,
    contact_penalty_factor: float | None = None,
    strut_friction: float = 0.0,
    progress=None,
) -> CompressionResult:
    """Drive the plate of ``spec`` (a :class:`~pcslab.studies.compression.Specimen`) to ``strain``;
    the struts follow ``spec.model.material``.

    ``arc_length``: after the first small step, Crisfield's arc-length method drives the plate
    instead of plain displacement steps, so the curve follows snap-backs (the plate then moves
    back); without it, failing steps are cut and, with ``stabilisation``, carried viscously.
    ``plate_contact``: nodes are kept from passing the plates (penalty contact); without it they
    pass freely (only the nodes on the plate move with it), which is reported all the same.
    ``strut_contact``: the struts touch one another, with the penalty ``contact_penalty_factor``
    times the stiffest element's E A / L (default that of the plates), and Coulomb's
    ``strut_friction`` between them (:mod:`pcslab.fem.strut_friction`).
    ``progress(strain_reached, note=...)`` is told each converged step.
    """
    from pcslab.fem.nonlinear import CorotationalProblem
    from pcslab.studies.specimens import plate_contacts, plate_supports

    delta = strain * spec.height_um
    supports = plate_supports(spec, plate, delta)
    plates = plate_contacts(spec, plate, delta, supports)  # without contact, they still measure
    struts = None
    if strut_contact:
        from pcslab.fem.plate_contact import contact_penalty
        from pcslab.fem.strut_contact import StrutContact

        penalty = contact_penalty(spec.model, contact_penalty_factor)
        struts = StrutContact(spec.model, penalty=penalty, friction=strut_friction)
    terms = (tuple(plates) if plate_contact else ()) + ((struts,) if struts is not None else ())
    problem = CorotationalProblem(spec.model, supports, contributions=terms)
    strains, forces, snapshots, touching, depth = [0.0], [0.0], [], [0], [0.0]
    contacts = (
        [{**struts.state(np.zeros_like(spec.model.nodes)), "contact_depth_um": 0.0}] if struts is not None else []
    )
    a = spec.axis

    def record(prob, report):
        strains.append(prob.lam * strain)
        # the plate force: the reactions of the nodes it moves and the push of those in contact
        contact = plates[0].normal_force(prob.U, prob.lam) if plate_contact else 0.0
        forces.append(-float(prob.reactions()[spec.top, a].sum()) + contact)
        g = np.concatenate([p.penetration(prob.U, prob.lam) for p in plates])
        touching.append(int((g > 0).sum()))
        depth.append(max(0.0, float(g.max(initial=0.0))))
        if struts is not None:
            state = struts.state(prob.U)
            state["contact_depth_um"] = contact_depth(spec, struts.touching_reference_midpoints())
            contacts.append(state)
        if progress is not None:
            progress(max(strains), note=f"strain {strains[-1]:.3g}, {forces[-1] / spec.area_um2 * 1e6:.3g} Pa")
        if snapshot_every and snapshot_dir is not None and len(strains) % snapshot_every == 0:
            snapshots.append(write_snapshot(snapshot_dir, prob, len(snapshots), strains[-1]))

    lam_cr = first_bifurcation(spec, plate, delta)
    # the first point at INITIAL_STRAIN gives E*; the steps then grow
    first = min(1.0 / steps, INITIAL_STRAIN / strain)
    result = _follow_path(
        problem,
        steps,
        first,
        lam_cr,
        arc_length,
        {
            "steps": steps,
            "callback": record,
            "max_iterations": max_iterations,
            "stabilisation": stabilisation,
            # stabilised steps that cannot go on raise it once (pcslab.fem.paths.STABILISATION_RAISE): the
            # 6^3 corner to 0.9 with strut contact stopped at 0.78 strain without, and reaches 0.9 so
            "max_stabilisation": STABILISATION_RAISE * stabilisation if stabilisation > 0 else None,
        },
    )
    if snapshot_dir is not None and snapshot_every:
        if not snapshots or snapshots[-1][1] != strains[-1]:
            snapshots.append(write_snapshot(snapshot_dir, problem, len(snapshots), strains[-1]))
        write_pvd(snapshot_dir / "compression.pvd", snapshots)
    s, f = np.array(strains), np.array(forces)
    stress = f / spec.area_um2 * 1e6
    # E* from the points of small strain, well before the first bifurcation (the first at least)
    initial_upto = 2.5 * INITIAL_STRAIN if lam_cr is None else min(2.5 * INITIAL_STRAIN, 0.5 * lam_cr * strain)
    plate_work = float(np.trapezoid(f, s * spec.height_um))
    ratio = result.dissipated_energy / plate_work if plate_work > 0 else 0.0
    lm = curve_landmarks(s, stress, initial_upto).summary()
    E_star = lm.pop("E_star_Pa")
    # a crush ends held by viscous forces where a strut is still snapping: the 6^3 corner to 0.8 held
    # 18-51 beta, and a third of beta moved its last stress by 1.5-4.7 %, its plateau by under 1 %
    # named by its key, not a flag: calibrate's crushes have none (compress: --stabilisation)
    warning = end_warning(
        result.end_out_of_balance, stabilisation, flag="stabilisation", answers="the stress of its last points depends"
    )
    if warning:
        log.warning("%s", warning)
    return CompressionResult(
        spec.kind,
        plate,
        "xyz"[spec.axis],
        s,
        stress,
        f,
        E_star,
        float("nan"),
        spec.height_um,
        spec.area_um2,
        spec.model,
        None,
        landmarks=lm,
        success=result.success,
        message=result.message,
        steps=len(result.steps),
        newton_iterations=result.newton_iterations,
        elapsed_s=result.elapsed_s,
        snapshots=[str(p) for p, _ in snapshots],
        final_displacements_um=problem.U.copy(),
        plates=tuple(plates),
        stabilisation_energy_ratio=ratio,
        stabilised_steps=result.stabilised_steps,
        raised_stabilisation_steps=result.raised_stabilisation_steps,
        end_out_of_balance=result.end_out_of_balance,
        stabilisation_warning=warning,
        bifurcation_strain=float("nan") if lam_cr is None else lam_cr * strain,
        contact_nodes=np.array(touching),
        plate_contact_nodes=touching[-1],
        max_plate_penetration_um=max(depth),
        first_contact_strain=float(s[np.argmax(np.array(touching) > 0)]) if any(touching) else float("nan"),
        specimen_facts=spec.facts,
        strut_contact=strut_contact_report(s, stress, lm, E_star, contacts, spec, struts, result.elapsed_s)
        if struts
        else {"strut_contact": False},
    )


#: half the strain window of the secant tangent modulus that finds the densification onset: wide
#: enough to step over the reloading after single snap-throughs, whose slope is about E*
ONSET_HALF_WINDOW = 0.025


def densification_onset(strain, stress_Pa, E_star_Pa: float, buckling_strain: float | None) -> float:
    """The first strain past the buckling point (and one window) where the secant tangent modulus
    over ``2 ONSET_HALF_WINDOW`` of strain is back at ``E_star_Pa``; NaN if it never is, or if the
    curve has no buckling point. On the curve's envelope: the points where the strain is the
    largest yet (an arc-length curve's snap-backs left out)."""
    h = ONSET_HALF_WINDOW
    if buckling_strain is None or not np.isfinite(buckling_strain) or not np.isfinite(E_star_Pa):
        return float("nan")
    strain, stress_Pa = np.asarray(strain, float), np.asarray(stress_Pa, float)
    envelope = strain >= np.maximum.accumulate(strain)
    s, t = strain[envelope], stress_Pa[envelope]
    start = max(buckling_strain, 0.0) + h
    grid = np.arange(start, s[-1] - h + 1e-12, 0.005)
    if not len(grid):
        return float("nan")
    tangent = (np.interp(grid + h, s, t) - np.interp(grid - h, s, t)) / (2 * h)
    back = np.flatnonzero(tangent >= E_star_Pa)
    return float(grid[back[0]]) if len(back) else float("nan")


#: a contact is in the interior of a specimen where both its elements lie this many (median)
#: strut lengths or more inside every free face and plate: the surface's dangling struts touch first
INTERIOR_DEPTH_STRUTS = 2.0


def contact_depth(spec, midpoints_um: np.ndarray) -> float:
    """How deep inside the specimen the deepest contact lies (um): for each pair in contact
    (``midpoints_um (p, 2, 3)``, its elements' reference midpoints), the least distance of either
    to a face of the reference box that is not a symmetry plane; 0 without contact."""
    if not len(midpoints_um):
        return 0.0
    x = spec.model.nodes
    planes = {(name, float(value)) for name, value, _ in spec.symmetry}
    depth = np.full(midpoints_um.shape[:2], np.inf)
    for k, name in enumerate("xyz"):
        for value in (x[:, k].min(), x[:, k].max()):
            if not any(n == name and abs(v - value) <= 1e-6 * max(1.0, abs(value)) for n, v in planes):
                depth = np.minimum(depth, np.abs(midpoints_um[..., k] - value))
    return float(depth.min(axis=1).max())


def strut_contact_report(
    strain, stress_Pa, landmarks: dict, E_star_Pa: float, contacts: list, spec, struts, elapsed_s: float
) -> dict:
    """The strut contact of a crush: pairs, deepest penetration and energy at each point and in
    all; the first contact's strain; the densification onset (:func:`densification_onset`), beside
    Gibson & Ashby's ``eps_D = 1 - 1.4 rho`` for open cells (*Cellular Solids*, 2nd ed., eq. 5.3)."""
    pairs = np.array([c["contact_pairs"] for c in contacts])
    depth = np.array([c["max_strut_penetration_um"] for c in contacts])
    energy = np.array([c["contact_energy_uN_um"] for c in contacts])
    inside = np.array([c["contact_depth_um"] for c in contacts])
    interior = inside >= INTERIOR_DEPTH_STRUTS * float(np.median(spec.model.mesh.lattice.strut_lengths_um))
    rho = float(np.sum(spec.model.properties.A * spec.model.properties.L) / (spec.height_um * spec.area_um2))
    onset = densification_onset(strain, stress_Pa, E_star_Pa, landmarks.get("buckling_strain"))
    diameter = 2 * spec.model.section.outer_radius_um
    report = {
        "strut_contact": True,
        "strut_contact_pairs": int(pairs[-1]),
        "max_strut_contact_pairs": int(pairs.max()),
        "first_strut_contact_strain": float(strain[np.argmax(pairs > 0)]) if pairs.any() else float("nan"),
        # the bulk's first contact: both elements 2 strut lengths or more inside the free faces and plates
        "first_interior_strut_contact_strain": float(strain[np.argmax(interior)]) if interior.any() else float("nan"),
        "max_strut_penetration_um": float(depth.max()),
        "max_strut_penetration_over_diameter": float(depth.max() / diameter),
        "strut_contact_energy_uN_um": float(energy[-1]),
        "closest_strut_axes_over_diameter": float(min(c["closest_axes_over_radii"] for c in contacts)),
        "densification_strain": onset,
        "gibson_ashby_densification_strain": 1 - 1.4 * rho,
        "relative_density": rho,
        "strut_contact_s": struts.elapsed_s,
        "strut_contact_share": struts.elapsed_s / elapsed_s if elapsed_s > 0 else float("nan"),
        "strut_friction": struts.mu,
        **{
            k: contacts[-1][k]
            for k in ("slipping_points", "sticking_points", "strut_friction_force_uN")
            if k in contacts[-1]
        },
    }
    from pcslab.fem.strut_contact import overlap_warning

    warning = overlap_warning(float(depth.max()), diameter, "default 1e3")
    if warning:
        report["strut_contact_warning"] = warning
        log.warning("%s", warning)
    report["curve"] = {
        "strut_contact_pairs": pairs,
        "strut_contact_energy_uN_um": energy,
        "max_strut_penetration_um": depth,
        "strut_contact_depth_um": inside,
    }
    return report


def _follow_path(problem, steps: int, first: float, lam_cr: float | None, arc_length: bool, options: dict):
    """The plate from 0 to 1: the first step ``first``; steps finer than an early bifurcation
    until past it; then arc-length or adaptive (stabilised) displacement steps."""
    result = None
    if lam_cr is not None and lam_cr / 2 < 4.0 / steps:  # a grown step could jump the bifurcation
        # a step that jumps a bifurcation lands on the unstable branch near the straight state
        result = problem.solve(
            **options, lam_end=min(1.0, 2 * lam_cr), first_step=min(first, lam_cr / 4), max_step=lam_cr / 2
        )
    if arc_length and (result is None or (result.success and problem.lam < 1.0)):
        if result is None:  # one small static step first (it gives E*)
            result = problem.solve(**options, lam_end=first, first_step=first)
        if result.success:
            # the arc of a 1 / steps load step, from the displacement per load factor so far
            arc = float(np.linalg.norm(problem.displacement_vector())) / (problem.lam * steps)
            rest = problem.solve_arc_length(
                arc,
                max_steps=20 * steps,
                lam_max=1.0,
                max_iterations=options["max_iterations"],
                max_arc=4 * arc,
                callback=options["callback"],
            )
            result = result.followed_by(rest)
            if not rest.success and problem.contributions:  # a contact found or lost at a limit point
                # kinks the path, which the arc cannot always follow: displacement steps from there
                log.info("%s; displacement steps from there", rest.message)
                result.success = True
    if result is None or (result.success and problem.lam < 1.0 - 1e-12):
        rest = problem.solve(**options, first_step=None if result else first)
        result = rest if result is None else result.followed_by(rest)
    return result


def first_bifurcation(spec, plate: str, delta: float) -> float | None:
    """The load factor of the first bifurcation of ``spec`` under plate travel ``delta`` (linear
    buckling, 0.1 % accuracy), or None if it does not buckle in compression."""
    from scipy.sparse.linalg import ArpackError

    from pcslab.errors import ModelError
    from pcslab.fem.buckling import linear_buckling
    from pcslab.studies.specimens import plate_supports

    try:
        lam = linear_buckling(spec.model, plate_supports(spec, plate, delta), modes=1, tol=1e-3).load_factors
    except ModelError:
        return None
    except ArpackError as e:  # no bifurcation estimate: the steps are then the user's
        log.warning("linear buckling did not converge (%s); steps not refined near the first bifurcation", e)
        return None
    return float(lam[0]) if len(lam) else None
