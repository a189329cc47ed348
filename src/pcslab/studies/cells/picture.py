"""``deformed.png`` of a cell-matrix simulation: where the cells pull, what holds the scaffold,
and how it moves.

Left, the whole scaffold in 3D: struts in grey, the cell space (thesis Fig. 2.10) as a wire
sphere, each cell as a red line between its two attachments A and B (Fig. 2.9), the supported
nodes in black (Fig. 2.11). Right, a cut: the struts of a slab through the cell-space centre,
displaced and coloured by displacement, the cells in the slab as pairs of arrows pulling A and B
together, the cell space's section as a dashed circle and the supported nodes in black. The
slab is normal to a free axis, so fixed faces show edge-on.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pcslab.fem.dofs import nodal_translations
from pcslab.geometry.select import AXES
from pcslab.io.labels import label as axis_label

#: the slab of the cut holds strut elements whose midpoint lies within this many pore sizes of
#: the cut plane (either side): a quarter pore shows one layer of Kelvin cells without overlap
SLAB_HALF_WIDTH_PORES = 0.25
#: the cut shows displacements magnified when the largest is below this share of a strut length
VISIBLE_SHARE = 0.1


def displacement_scale(max_displacement_um: float, strut_length_um: float) -> float:
    """1 (true scale) when the largest displacement is visible, else the 1-2-5 factor that makes
    it about ``VISIBLE_SHARE`` of a strut length."""
    if not max_displacement_um > 0:
        return 1.0
    wanted = VISIBLE_SHARE * strut_length_um / max_displacement_um
    if wanted <= 1.0:
        return 1.0
    decade = 10.0 ** np.floor(np.log10(wanted))
    return float(max(m * decade for m in (1, 2, 5) if m * decade <= wanted))


def cut_axes(plane: tuple[str, str]) -> tuple[int, int, int]:
    """(normal, horizontal, vertical) axes of the cut: normal to the second free axis of the
    contraction plane, the other two in x, y, z order (x across, z up for fixed z faces)."""
    normal = AXES[plane[1]]
    across, up = (k for k in range(3) if k != normal)
    return normal, across, up


def plot_cells(
    path: str | Path,
    mesh,
    u: np.ndarray,
    pairs,
    spaces,
    supported_nodes: np.ndarray,
    plane: tuple[str, str],
    title: str,
) -> Path:
    """Write the two-panel picture of one simulation (see the module docstring)."""
    from pcslab.io.plots import _pyplot, save_figure

    plt = _pyplot()
    fig = plt.figure(figsize=(13.5, 6.2), dpi=110)
    ax3d = fig.add_subplot(1, 2, 1, projection="3d")
    ax = fig.add_subplot(1, 2, 2)
    _overview(ax3d, mesh, pairs, spaces, supported_nodes)
    _cut(fig, ax, mesh, u, pairs, spaces, supported_nodes, plane)
    fig.suptitle(title)
    fig.tight_layout()
    return save_figure(fig, path)


def _view(xyz: np.ndarray) -> np.ndarray:
    return xyz[..., [0, 2, 1]]  # plot (x, z, y): the thesis' y (cell height) up, as plot_lattice


def _overview(ax, mesh, pairs, spaces, supported: np.ndarray) -> None:
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    lat = mesh.lattice
    struts = _view(lat.vertices[lat.struts])
    ax.add_collection3d(Line3DCollection(struts, colors="0.6", linewidths=0.4, alpha=0.6))
    cells = _view(np.stack([mesh.nodes[pairs.a], mesh.nodes[pairs.b]], axis=1))
    ax.add_collection3d(
        Line3DCollection(cells, colors="C3", linewidths=1.2 if pairs.n < 200 else 0.6, label=f"cells ({pairs.n})")
    )
    for k, space in enumerate(spaces):
        theta, phi = np.meshgrid(np.linspace(0, 2 * np.pi, 25), np.linspace(0, np.pi, 13))
        sphere = np.asarray(space.center_um) + space.radius_um * np.stack(
            [np.cos(theta) * np.sin(phi), np.sin(theta) * np.sin(phi), np.cos(phi)], axis=-1
        )
        s = _view(sphere)
        ax.plot_wireframe(
            s[..., 0],
            s[..., 1],
            s[..., 2],
            color="C1",
            linewidth=0.4,
            alpha=0.5,
            label="cell space" if k == 0 else None,
        )
    held = _view(mesh.nodes[supported])
    ax.scatter(held[:, 0], held[:, 1], held[:, 2], s=3, color="k", alpha=0.5, depthshade=False, label="supported nodes")
    lo, hi = _view(mesh.nodes.min(axis=0)), _view(mesh.nodes.max(axis=0))
    ax.set_xlim(lo[0], hi[0]), ax.set_ylim(lo[1], hi[1]), ax.set_zlim(lo[2], hi[2])
    ax.set_box_aspect(np.maximum(hi - lo, 1e-9))
    ax.set_xlabel(axis_label("x_um")), ax.set_ylabel(axis_label("z_um")), ax.set_zlabel(axis_label("y_um"))
    ax.legend(loc="upper left", fontsize=8, frameon=False)
    ax.set_title("the scaffold, its cells and supports", fontsize=10)


def _cut(fig, ax, mesh, u: np.ndarray, pairs, spaces, supported: np.ndarray, plane) -> None:
    from matplotlib.collections import LineCollection
    from matplotlib.patches import Circle

    normal, across, up = cut_axes(plane)
    nodes = mesh.nodes
    disp = nodal_translations(u)
    magnitude = np.linalg.norm(disp, axis=1)
    centre = np.asarray(spaces[0].center_um, float)
    half = SLAB_HALF_WIDTH_PORES * mesh.lattice.pore_size_um
    in_slab = np.abs(nodes[:, normal] - centre[normal]) <= half
    mid = 0.5 * (nodes[mesh.elements[:, 0], normal] + nodes[mesh.elements[:, 1], normal])
    elements = mesh.elements[np.abs(mid - centre[normal]) <= half]
    scale = displacement_scale(float(magnitude.max()), float(mesh.lattice.strut_lengths_um.mean()))
    moved = nodes + scale * disp
    plane_axes = [across, up]
    ax.add_collection(LineCollection(nodes[elements][..., plane_axes], colors="0.8", linewidths=0.5))
    lines = LineCollection(moved[elements][..., plane_axes], linewidths=1.0, cmap="viridis")
    lines.set_array(magnitude[elements].mean(axis=1))
    lines.set_clim(0.0, float(np.percentile(magnitude, 99.5)) or 1.0)  # a few hot spots would wash it out
    ax.add_collection(lines)
    fig.colorbar(lines, ax=ax, shrink=0.8, label=axis_label("displacement_magnitude_um"), extend="max")

    cell_mid = 0.5 * (nodes[pairs.a, normal] + nodes[pairs.b, normal])
    shown = np.abs(cell_mid - centre[normal]) <= half
    a, b = moved[pairs.a[shown]][:, plane_axes], moved[pairs.b[shown]][:, plane_axes]
    pull = 0.4 * (b - a)  # arrows at A and at B, each pointing at the other attachment
    ax.quiver(
        np.r_[a[:, 0], b[:, 0]],
        np.r_[a[:, 1], b[:, 1]],
        np.r_[pull[:, 0], -pull[:, 0]],
        np.r_[pull[:, 1], -pull[:, 1]],
        angles="xy",
        scale_units="xy",
        scale=1,
        color="C3",
        width=0.003,
        label=f"cell forces F_c ({int(shown.sum())} cells in the slab)",
    )
    for k, space in enumerate(spaces):
        d = abs(centre[normal] - space.center_um[normal])
        if d < space.radius_um:
            c = np.asarray(space.center_um)[plane_axes]
            ax.add_patch(
                Circle(
                    tuple(c),
                    np.sqrt(space.radius_um**2 - d**2),
                    fill=False,
                    ls="--",
                    color="C1",
                    label="cell space" if k == 0 else None,
                )
            )
    held = supported[in_slab[supported]]
    ax.scatter(nodes[held, across], nodes[held, up], s=8, marker="s", color="k", zorder=4, label="supported nodes")
    lo, hi = nodes.min(axis=0), nodes.max(axis=0)
    pad = 0.04 * (hi - lo)
    ax.set_xlim(lo[across] - pad[across], hi[across] + pad[across])
    ax.set_ylim(lo[up] - pad[up], hi[up] + pad[up])
    ax.set_aspect("equal")
    names = "xyz"
    ax.set_xlabel(axis_label(f"{names[across]}_um")), ax.set_ylabel(axis_label(f"{names[up]}_um"))
    shown_as = "true scale" if scale == 1 else f"displacements x {scale:g}"
    ax.set_title(f"cut: |{names[normal]} - {centre[normal]:.4g}| <= {half:.3g} um, {shown_as}", fontsize=10)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=3, fontsize=8, frameon=False)
