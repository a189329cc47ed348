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
    mesh = meshio.Mesh(
        points, [("line", lines)], point_data={"force_uN": np.vstack([f, -f])}, cell_data={"cell_index": [np.arange(n)]}
    )
    tmp = path.with_name(f".{path.stem}.tmp.vtu")
    mesh.write(tmp, file_format="vtu")
    tmp.replace(path)
    return path


def write_cell_outputs(out: Path, study, result, config: dict, plot: bool = True) -> dict:
    """Everything one simulation writes into ``out``; returns the summary written, with the
    ``files`` written (not in summary.json)."""
    from pcslab.fem.solution import Solution
    from pcslab.io.files import write_json
    from pcslab.io.tables import table_paths, write_table
    from pcslab.io.vtu import write_vtu

    out = Path(out)
    mesh = study.mesh
    write_table(result.table, out / "cells.csv")
    files = table_paths(out / "cells.csv")
    sol = Solution(model=study.model, u=result.u, f=np.zeros_like(result.u), r=result.reactions)
    disp = sol.displacements
    magnitude = np.linalg.norm(disp, axis=1)
    files.append(
        write_vtu(
            out / "deformed.vtu",
            mesh,
            displacements=disp,
            point_data={"displacement_magnitude_um": magnitude},
            cell_data={"axial_force_uN": sol.axial_force, "max_fibre_stress_MPa": sol.max_fibre_stress},
        )
    )
    files.append(write_cell_vectors(out / "cells.vtu", mesh.nodes, result.pairs))
    if plot:
        files.append(plot_deformed(out / "deformed.png", study, result))
    summary = {**result.summary, "config": config}
    files.append(write_json(out / "summary.json", summary))
    return {**summary, "files": files}


def plot_deformed(path: Path, study, result) -> Path:
    """``deformed.png``: the cells, the cell space, the supports and a cut through the scaffold."""
    from pcslab.studies.cells.picture import plot_cells

    s = result.summary
    forces = np.unique(np.round(result.pairs.force_uN * 1e3, 9))
    force = f"of {forces[0]:g} nN" if len(forces) == 1 else f"of {forces.min():g}-{forces.max():g} nN"
    spaces = " + ".join(f"r = {sp.radius_um:.4g} um" for sp in study.spaces)
    title = (
        f"{s['n_cells']} cells {force} in a cell space of {spaces}; supports {study.cfg.supports}; "
        f"area contraction %AC = {s['percent_area_contraction']:.4g} %"
    )
    supported = np.unique(study.constraints.dofs // 6)
    return plot_cells(path, study.mesh, result.u, result.pairs, study.spaces, supported, study.plane, title)
