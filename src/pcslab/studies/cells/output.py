"""Files of a cell-matrix simulation: summary.json, cells.csv/.parquet, VTU and a picture."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def write_cell_vectors(path: Path, nodes: np.ndarray, pairs) -> Path:
    """``cells.vtu``: one line per cell from A to B, with the force vectors at both ends (glyphs)."""
    import meshio

    xa, xb = nodes[pairs.a], nodes[pairs.b]
    e = (xb - xa) / np.linalg.norm(xb - xa, axis=1)[:, None]
    f = pairs.force_uN[:, None] * e
    n = pairs.n
    points = np.vstack([xa, xb])
    lines = np.column_stack([np.arange(n), np.arange(n, 2 * n)])
    mesh = meshio.Mesh(points, [("line", lines)], point_data={"force_uN": np.vstack([f, -f])},
                       cell_data={"cell_index": [np.arange(n)]})
    tmp = path.with_name(f".{path.stem}.tmp.vtu")
    mesh.write(tmp, file_format="vtu")
    tmp.replace(path)
    return path


def write_cell_outputs(out: Path, study, result, config: dict, plot: bool = True) -> dict:
    """Everything one simulation writes into ``out``; returns the summary written."""
    from pcslab.fem.solution import Solution
    from pcslab.io.files import write_json
    from pcslab.io.plots import plot_lattice
    from pcslab.io.tables import write_table
    from pcslab.io.vtu import write_vtu

    out = Path(out)
    mesh = study.mesh
    write_table(result.table, out / "cells.csv")
    sol = Solution(model=study.model, u=result.u, f=np.zeros_like(result.u), r=result.reactions)
    disp = sol.displacements
    magnitude = np.linalg.norm(disp, axis=1)
    write_vtu(out / "deformed.vtu", mesh, displacements=disp, point_data={"displacement_magnitude_um": magnitude},
              cell_data={"axial_force_uN": sol.axial_force, "max_fibre_stress_MPa": sol.max_fibre_stress})
    write_cell_vectors(out / "cells.vtu", mesh.nodes, result.pairs)
    if plot:
        plot_lattice(out / "deformed.png", mesh, values=magnitude, label="displacement (um)",
                     title=f"{result.summary['n_cells']} cells, %AC = {result.summary['percent_area_contraction']:.4f}")
    summary = {**result.summary, "config": config}
    write_json(out / "summary.json", summary)
    return summary
