"""Beam meshes as VTU files (meshio): line cells, for ParaView."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def write_vtu(
    path: str | Path,
    mesh,
    point_data: dict | None = None,
    cell_data: dict | None = None,
    displacements: np.ndarray | None = None,
) -> Path:
    """Write ``mesh`` (a BeamMesh) as VTU; ``displacements (n, 3)`` are added as point data.

    Always written: point data ``is_vertex``; cell data ``strut`` (the strut of each element).
    ParaView's *Warp By Vector* on ``displacement_um`` shows the deformed lattice.
    """
    import meshio

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    pdata = {"is_vertex": mesh.node_is_vertex.astype(np.uint8)}
    if displacements is not None:
        pdata["displacement_um"] = np.asarray(displacements, dtype=float)
    pdata.update(point_data or {})
    cdata = {"strut": [np.asarray(mesh.element_strut, dtype=np.int64)]}
    cdata.update({k: [np.asarray(v)] for k, v in (cell_data or {}).items()})
    m = meshio.Mesh(
        points=np.asarray(mesh.nodes, dtype=float),
        cells=[("line", np.asarray(mesh.elements))],
        point_data=pdata,
        cell_data=cdata,
    )
    tmp = path.with_name(f".{path.stem}.tmp.vtu")
    m.write(tmp, file_format="vtu")
    tmp.replace(path)
    return path


def read_vtu(path: str | Path):
    """Read a VTU file back as a meshio Mesh."""
    import meshio

    return meshio.read(path)
