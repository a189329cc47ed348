"""Evaluate one design: the same physical cell placements on the design's own scaffold.

Common random numbers: the placements are drawn once (on the base design) and given as physical
coordinates; each design snaps them to its own mesh, so designs differ by their scaffold, not by
the luck of their cells.
"""

from __future__ import annotations

import multiprocessing
import os
import traceback

import numpy as np

from pcslab.studies.optimize.config import GEOMETRIC_KEYS


def design_config(base: dict, params: dict, scaffold_size_um: float | None, derived: dict | None = None) -> dict:
    """The cell-matrix config of a design: its variables (latent ones dropped) and the keys derived
    from them (:mod:`.derived`); cells per axis scaled to ``scaffold_size_um`` if given."""
    from pcslab.studies.optimize.derived import derive, is_latent

    cfg = {**base, **{k: v for k, v in params.items() if not is_latent(k)}}
    cfg.update(derive(derived or {}, params, cfg))
    if scaffold_size_um:
        from pcslab.geometry.lattice import LATTICE_GENERATORS, cell_pitch

        generator = LATTICE_GENERATORS.get(cfg["cell"])
        size = cfg[generator.size_key] if generator is not None else cfg["pore_size_um"]
        pitch = cell_pitch(cfg["cell"], size, cfg["aspect_ratio"])
        cfg["cells"] = tuple(max(1, round(scaffold_size_um / p)) for p in pitch)
    return cfg


def common_placements(base_config, replicates: int, seed: int) -> list[dict]:
    """``replicates`` placements on the base design, as coordinates (um) and forces (uN)."""
    from pcslab.studies.cells import CellStudy

    study = CellStudy(base_config)
    seeds = np.random.SeedSequence(seed).generate_state(replicates, dtype=np.uint32)
    out = []
    for s in seeds:
        p = study.place(int(s))
        out.append(
            {
                "xa": study.mesh.nodes[p.a].tolist(),
                "xb": study.mesh.nodes[p.b].tolist(),
                "force_uN": p.force_uN.tolist(),
            }
        )
    return out


def evaluate_design(task: dict) -> dict:
    """Mean (and sd) over the placements of every scalar summary key; or the error."""
    os.environ.setdefault("MKL_NUM_THREADS", "1")
    if multiprocessing.parent_process() is not None:  # a worker process: one element-kernel thread
        os.environ.setdefault("NUMBA_NUM_THREADS", "1")  # (in-process, numba's threads may be running)
    from pcslab.studies.cells import CellsConfig, CellStudy
    from pcslab.studies.cells.placement import snap_pairs

    try:
        cfg = CellsConfig(**task["config"])
        study = CellStudy(cfg)
        summaries, dropped = [], 0
        for p in task["placements"]:
            pairs, lost = snap_pairs(
                study.mesh.nodes, np.asarray(p["xa"]), np.asarray(p["xb"]), np.asarray(p["force_uN"])
            )
            dropped += lost
            summaries.append(study.run_one(pairs=pairs).summary)
        keys = [k for k, v in summaries[0].items() if isinstance(v, (int, float)) and not isinstance(v, bool)]
        mean = {k: float(np.mean([s[k] for s in summaries])) for k in keys}
        sd = {k: float(np.std([s[k] for s in summaries], ddof=1)) if len(summaries) > 1 else 0.0 for k in keys}
        return {"ok": True, "mean": mean, "sd": sd, "dropped_cells": dropped}
    except Exception as e:  # noqa: BLE001 - recorded on the trial, the study goes on
        geometric = {}
        try:
            from pcslab.geometry.density import density_summary
            from pcslab.scaffold import build_lattice
            from pcslab.thickness import strut_thickness

            c = CellsConfig(**task["config"])
            lat = build_lattice(c)
            geometric = {k: v for k, v in density_summary(lat, strut_thickness(c, lat)).items() if k in GEOMETRIC_KEYS}
        except Exception:  # noqa: BLE001, S110 - only the failure's message matters here
            pass
        return {
            "ok": False,
            "error": f"{type(e).__name__}: {e}",
            "traceback": traceback.format_exc(limit=3),
            "mean": geometric,
        }
