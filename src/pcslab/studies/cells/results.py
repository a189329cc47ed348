"""What cells sense and what the scaffold does: k_ce per cell (Eq. 2.11) and %AC (Eq. 2.12-2.13)."""

from __future__ import annotations

import numpy as np

from pcslab.fem.dofs import nodal_translations
from pcslab.geometry.select import AXES, bounding_box, face


def cell_table(nodes: np.ndarray, pairs, u: np.ndarray):
    """One row per cell: A, B (um), L0, L1 (um), force (nN), k_ce (N/m, signed), shortened.

    ``k_ce = F_c / (L0 - L1)``: positive when the pair shortened (the cell contracted the matrix),
    negative when it lengthened (neighbouring cells pulled it apart). ``L1`` is the exact distance
    between the displaced nodes, as the thesis' script measures it after ``UPCOORD``; so even a
    linear solution gives k_ce a weak dependence on the force, through the transverse part of the
    relative displacement. ``k_ce_linear_N_per_m`` uses the linearised shortening
    ``e . (u_A - u_B)`` instead, which a linear model makes independent of F_c exactly.
    """
    import pandas as pd

    disp = nodal_translations(u)
    xa, xb = nodes[pairs.a], nodes[pairs.b]
    L0 = np.linalg.norm(xb - xa, axis=1)
    L1 = np.linalg.norm(xb + disp[pairs.b] - xa - disp[pairs.a], axis=1)
    shortening = L0 - L1
    e = (xb - xa) / L0[:, None]
    shortening_linear = np.einsum("ij,ij->i", e, disp[pairs.a] - disp[pairs.b])
    with np.errstate(divide="ignore"):
        k = pairs.force_uN / shortening  # uN / um = N/m
        k_linear = pairs.force_uN / shortening_linear
    frame = pd.DataFrame(
        {
            "ax_um": xa[:, 0],
            "ay_um": xa[:, 1],
            "az_um": xa[:, 2],
            "bx_um": xb[:, 0],
            "by_um": xb[:, 1],
            "bz_um": xb[:, 2],
            "L0_um": L0,
            "L1_um": L1,
            "force_nN": pairs.force_uN * 1e3,
            "k_ce_N_per_m": k,
            "shortened": shortening > 0,
            "k_ce_linear_N_per_m": k_linear,
        }
    )
    if pairs.snap_a_um is not None:
        frame["snap_a_um"], frame["snap_b_um"] = pairs.snap_a_um, pairs.snap_b_um
    return frame


def stiffness_statistics(k: np.ndarray, k_linear: np.ndarray | None = None) -> dict:
    """Location and spread of a heavy-tailed, signed k_ce sample (N/m).

    A cell whose two nodes do not move relative to each other (both supported) has no finite
    k_ce: it is left out of the statistics and counted (``n_pinned``); with no finite k_ce at
    all the statistics are NaN (null in the JSON summary)."""
    k = np.asarray(k, dtype=float)
    extra = {}
    if k_linear is not None:
        kl = np.asarray(k_linear, dtype=float)
        kl = kl[np.isfinite(kl)]
        extra = {
            "k_ce_linear_median_N_per_m": float(np.median(kl)) if len(kl) else float("nan"),
            "k_ce_linear_geomean_N_per_m": float(np.exp(np.log(np.abs(kl)).mean())) if len(kl) else float("nan"),
        }
    finite = k[np.isfinite(k)]
    counts = {
        "n_cells": len(k),
        "n_shortened": int((finite > 0).sum()),
        "n_lengthened": int((finite < 0).sum()),
        "n_pinned": len(k) - len(finite),
    }
    if not len(finite):
        names = ("mean", "median", "geomean", "abs_mean", "q25", "q75", "shortened_median", "lengthened_median")
        return {**{f"k_ce_{n}_N_per_m": float("nan") for n in names}, "k_ce_log10_sd": float("nan"), **counts, **extra}
    mag = np.abs(finite)
    q25, q75 = np.percentile(finite, [25, 75])
    short, longer = finite[finite > 0], finite[finite < 0]
    return {
        "k_ce_mean_N_per_m": float(finite.mean()),
        "k_ce_median_N_per_m": float(np.median(finite)),
        "k_ce_geomean_N_per_m": float(np.exp(np.log(mag).mean())),
        "k_ce_abs_mean_N_per_m": float(mag.mean()),
        "k_ce_q25_N_per_m": float(q25),
        "k_ce_q75_N_per_m": float(q75),
        "k_ce_log10_sd": float(np.log10(mag).std()),
        "k_ce_shortened_median_N_per_m": float(np.median(short)) if len(short) else float("nan"),
        "k_ce_lengthened_median_N_per_m": float(np.median(longer)) if len(longer) else float("nan"),
        **counts,
        **extra,
    }


def face_stretch(mesh, u: np.ndarray, faces: dict | None = None) -> np.ndarray:
    """Change of the scaffold's size along x, y, z (um): mean displacement of the max face minus
    that of the min face (thesis Appendix A.4.3)."""
    disp = nodal_translations(u)
    faces = faces or {}
    nodes = {
        n: faces[n] if n in faces else face(mesh, n) for n in ("x_min", "x_max", "y_min", "y_max", "z_min", "z_max")
    }
    out = np.zeros(3)
    for name, k in AXES.items():
        out[k] = disp[nodes[f"{name}_max"], k].mean() - disp[nodes[f"{name}_min"], k].mean()
    return out


def contraction(mesh, u: np.ndarray, plane_axes=("x", "y"), faces: dict | None = None) -> dict:
    """%AC (Eq. 2.12-2.13) over the cross-section spanned by ``plane_axes``, and the volume change.

    Both are positive when the scaffold shrinks.
    """
    lo, hi = bounding_box(mesh.nodes)
    size = hi - lo
    d = face_stretch(mesh, u, faces)
    i, j = (AXES[a] for a in plane_axes)
    area0, area1 = size[i] * size[j], (size[i] + d[i]) * (size[j] + d[j])
    vol0, vol1 = np.prod(size), np.prod(size + d)
    return {
        "percent_area_contraction": float((area0 - area1) / area0 * 100),
        "percent_volume_contraction": float((vol0 - vol1) / vol0 * 100),
        "contraction_plane": "".join(plane_axes),
        "size_change_um": d.tolist(),
    }


#: the rim of a disc: the nodes at least this fraction of the largest radius from its axis
RIM_FRACTION = 0.9


def disc_contraction(nodes: np.ndarray, u: np.ndarray, axis: int = 2) -> dict:
    """%AC, the diameter's and the volume's contraction of a disc whose flat faces are normal to
    ``axis``: the diameter from the mean radial displacement of its rim (the nodes beyond
    ``RIM_FRACTION`` of its radius), the thickness from its flat faces' mean displacements. All
    positive when the disc shrinks."""
    disp = nodal_translations(u)
    lateral = [k for k in range(3) if k != axis]
    centre = 0.5 * (nodes.min(axis=0) + nodes.max(axis=0))
    radial = nodes[:, lateral] - centre[lateral]
    r = np.linalg.norm(radial, axis=1)
    rim = r >= RIM_FRACTION * r.max()
    u_r = np.einsum("ij,ij->i", disp[rim][:, lateral], radial[rim] / r[rim, None])
    shrink = -float(u_r.mean() / r[rim].mean())  # dD / D
    z = nodes[:, axis]
    tol = 1e-6 * max(float(np.ptp(z)), 1.0)
    top, bottom = z >= z.max() - tol, z <= z.min() + tol
    stretch = float((disp[top, axis].mean() - disp[bottom, axis].mean()) / np.ptp(z))
    area = 1.0 - (1.0 - shrink) ** 2
    return {
        "percent_diameter_contraction": 100.0 * shrink,
        "percent_area_contraction": 100.0 * area,
        "percent_volume_contraction": 100.0 * (1.0 - (1.0 - area) * (1.0 + stretch)),
    }


#: the numeric keys of a cell-matrix summary (``CellStudy.evaluate``): what a sweep tabulates and
#: what an optimisation can minimise, maximise, target or constrain. The linear ones are always
#: there; the corotational ones in large displacements; ``max_snap_distance_um`` with ``pairs_csv``
#: (tests/test_cli_input.py checks the list against a run's summary)
SUMMARY_NUMBERS = (
    "k_ce_mean_N_per_m",
    "k_ce_median_N_per_m",
    "k_ce_geomean_N_per_m",
    "k_ce_abs_mean_N_per_m",
    "k_ce_q25_N_per_m",
    "k_ce_q75_N_per_m",
    "k_ce_log10_sd",
    "k_ce_shortened_median_N_per_m",
    "k_ce_lengthened_median_N_per_m",
    "k_ce_linear_median_N_per_m",
    "k_ce_linear_geomean_N_per_m",
    "n_cells",
    "n_shortened",
    "n_lengthened",
    "host_nodes",
    "percent_area_contraction",
    "percent_volume_contraction",
    "max_displacement_um",
    "max_reaction_uN",
    "displacement_over_strut_length",
    "porosity_percent",
    "porosity_percent_eq13",
    "relative_density",
    "relative_density_eq13",
    "relative_density_periodic",
    "pore_size_um",
    "strut_length_um",
    "strut_thickness_um",
    "aspect_ratio",
    "vertices",
    "struts",
    "nodes",
    "elements",
    "fine_struts",
    "seed",
)
COROTATIONAL_NUMBERS = (
    "buckled_struts",
    "load_steps",
    "newton_iterations",
    "stabilised_steps",
    "stabilisation_energy_ratio",
    "end_out_of_balance",
)
CSV_NUMBERS = ("max_snap_distance_um",)
#: with solver 'amg'
ITERATIVE_NUMBERS = ("solver_tolerance", "solver_iterations", "solver_relative_residual", "amg_levels")


def unknown_output_message(key: str, what: str) -> str | None:
    """None if ``key`` is a numeric summary key, else the error, with a "did you mean"."""
    import difflib

    known = SUMMARY_NUMBERS + COROTATIONAL_NUMBERS + CSV_NUMBERS + ITERATIVE_NUMBERS
    if key in known:
        return None
    close = difflib.get_close_matches(key, known, n=1, cutoff=0.6)
    hint = f"; did you mean {close[0]!r}?" if close else f"; choose one of: {', '.join(known)}"
    return f"{what} {key!r} is not a result of a cell-matrix simulation{hint}"


from pcslab.studies.validity import LINEAR_VALIDITY_LIMIT  # noqa: F401  (re-exported)


def physical_validity(summary: dict) -> dict:
    """``valid`` and, where not, ``invalid_reason``: a scaffold cannot lose all its area or volume,
    and a linear answer is not one when nodes move by more than ``LINEAR_VALIDITY_LIMIT`` struts."""
    reasons = []
    for key, what in (("percent_area_contraction", "area"), ("percent_volume_contraction", "volume")):
        if not summary[key] < 100.0:
            reasons.append(f"the {what} contraction is {summary[key]:.4g} %, at least 100 %")
    if not summary["linear_valid"]:
        reasons.append(
            f"nodes move by {summary['displacement_over_strut_length']:.3g} strut lengths in a linear analysis"
        )
    return {"valid": not reasons, **({"invalid_reason": "; ".join(reasons)} if reasons else {})}


def buckled_struts(mesh, u: np.ndarray, limit: float = 0.05) -> np.ndarray:
    """Struts bowed sideways by more than ``limit`` of their length between their ends (and
    shortened): buckled or strongly bent. Only struts divided into several elements can tell."""
    x = mesh.nodes + nodal_translations(u)
    lat = mesh.lattice
    a, b = x[lat.struts[:, 0]], x[lat.struts[:, 1]]
    chord = b - a
    length = np.linalg.norm(chord, axis=1)
    inner = np.flatnonzero(~mesh.node_is_vertex)
    s = mesh.node_strut[inner]
    e = chord[s] / length[s, None]
    rel = x[inner] - a[s]
    off = np.linalg.norm(rel - np.einsum("ij,ij->i", rel, e)[:, None] * e, axis=1)
    bow = np.zeros(lat.n_struts)
    np.maximum.at(bow, s, off)
    shortened = length < lat.strut_lengths_um
    return np.flatnonzero(shortened & (bow > limit * lat.strut_lengths_um))
