"""Pictures: the lattice in 3D, optionally coloured by a nodal value and deformed."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, path: str | Path, ax=None, title: str | None = None) -> Path:
    """Title ``ax``, write ``fig`` to ``path`` (folders made as needed) and close it."""
    plt = _pyplot()
    if title and ax is not None:
        ax.set_title(title)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, bbox_inches="tight")
    plt.close(fig)
    return path


def plot_lattice(path: str | Path, mesh, values: np.ndarray | None = None, displacements: np.ndarray | None = None,
                 scale: float = 1.0, title: str | None = None, label: str | None = None) -> Path:
    """Draw every element of ``mesh`` as a 3D line (coloured by nodal ``values`` if given).

    The thesis' y axis (cell height, loading direction) is drawn vertical.
    """
    plt = _pyplot()
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    xyz = np.asarray(mesh.nodes, dtype=float)
    if displacements is not None:
        xyz = xyz + scale * np.asarray(displacements)
    view = xyz[:, [0, 2, 1]]  # plot (x, z, y): y up
    segments = view[mesh.elements]
    fig = plt.figure(figsize=(7, 6.5), dpi=110)
    ax = fig.add_subplot(projection="3d")
    lines = Line3DCollection(segments, linewidths=0.6)
    if values is not None:
        v = np.asarray(values, dtype=float)
        lines.set_array(v[mesh.elements].mean(axis=1))
        lines.set_cmap("viridis")
        lines.set_clim(float(v.min()), float(np.percentile(v, 99.5)))  # a few hot spots would wash it out
        fig.colorbar(lines, ax=ax, shrink=0.6, pad=0.08, label=label or "", extend="max")
    else:
        lines.set_color("#3b6ea5")
    ax.add_collection3d(lines)
    lo, hi = view.min(axis=0), view.max(axis=0)
    ax.set_xlim(lo[0], hi[0]), ax.set_ylim(lo[1], hi[1]), ax.set_zlim(lo[2], hi[2])
    ax.set_box_aspect(np.maximum(hi - lo, 1e-9))
    ax.set_xlabel("x (um)"), ax.set_ylabel("z (um)"), ax.set_zlabel("y (um)")
    return save_figure(fig, path, ax, title)


def plot_stress_strain(path: str | Path, curves: list[tuple[np.ndarray, np.ndarray, str]],
                       lines: list[tuple[float, float, float, float, str]] | None = None,
                       title: str | None = None) -> Path:
    """Stress (Pa) against strain for one or more curves ``(strain, stress_Pa, label)``.

    ``lines`` are fitted lines ``(slope_Pa, intercept_Pa, strain_from, strain_to, label)``, dashed.
    """
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.6), dpi=110)
    for strain, stress, label in curves:
        ax.plot(strain, stress, marker="o", ms=3, lw=1.5, label=label)
    for slope, intercept, a, b, label in lines or []:
        s = np.linspace(a, b, 20)
        ax.plot(s, intercept + slope * s, "--", lw=1.2, label=label)
    ax.set_xlabel("nominal strain")
    ax.set_ylabel("stress (Pa)")
    ax.grid(alpha=0.3)
    ax.legend(frameon=False)
    return save_figure(fig, path, ax, title)
