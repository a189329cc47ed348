"""Time series of deformed lattices: one VTU per snapshot and a ParaView PVD collection."""

from __future__ import annotations

from pathlib import Path


def write_snapshot(directory: Path, problem, index: int, strain: float):
    from pcslab.io.vtu import write_vtu

    path = Path(directory) / f"compressed_{index:04d}.vtu"
    write_vtu(path, problem.model.mesh, displacements=problem.U)
    return path, strain


def write_pvd(path: Path, snapshots) -> None:
    """A ParaView collection: the snapshots as a time series, time = nominal strain."""
    from pcslab.io.files import atomic_write_bytes

    rows = "\n".join(f'    <DataSet timestep="{s:.6g}" file="{p.name}"/>' for p, s in snapshots)
    text = (
        '<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n  <Collection>\n'
        f"{rows}\n  </Collection>\n</VTKFile>\n"
    )
    atomic_write_bytes(path, text.encode())
