"""Pictures: the lattice in 3D (optionally coloured and deformed) and stress-strain curves.

Axis labels come from :mod:`pcslab.io.labels`. Fitted and reference lines are clipped to the
window of the data (:func:`clip_line`), so a steep E* tangent cannot stretch the stress axis
beyond the curve it describes.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pcslab.io.labels import label as axis_label


def _pyplot():
    """pyplot, on the file-only Agg backend unless the user has chosen one (``MPLBACKEND``, or
    pyplot already imported, as in a notebook whose inline figures must keep showing)."""
    import os
    import sys

    import matplotlib

    if "matplotlib.pyplot" not in sys.modules and not os.environ.get("MPLBACKEND"):
        matplotlib.use("Agg")  # the CLI and worker processes: no window, no GUI toolkit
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


def plot_lattice(
    path: str | Path,
    mesh,
    values: np.ndarray | None = None,
    displacements: np.ndarray | None = None,
    scale: float = 1.0,
    title: str | None = None,
    label: str | None = None,
) -> Path:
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
    ax.set_xlabel(axis_label("x_um")), ax.set_ylabel(axis_label("z_um")), ax.set_zlabel(axis_label("y_um"))
    return save_figure(fig, path, ax, title)


@dataclass(frozen=True)
class Line:
    """A straight line ``stress = intercept + slope * strain`` over ``strain_from .. strain_to``."""

    slope_Pa: float
    intercept_Pa: float
    strain_from: float
    strain_to: float
    label: str
    color: str | None = None
    style: str = "--"


@dataclass(frozen=True)
class Point:
    """A marked point of a curve (a buckling point), with optional error bars (one sd)."""

    strain: float
    stress_Pa: float
    label: str
    strain_err: float | None = None
    stress_err_Pa: float | None = None
    color: str | None = None
    marker: str = "o"


def clip_line(
    slope: float, intercept: float, x_range: tuple[float, float], y_range: tuple[float, float]
) -> tuple[float, float] | None:
    """The part ``(x0, x1)`` of ``x_range`` over which ``y = intercept + slope x`` stays within
    ``y_range``; None if the line misses the window."""
    x0, x1 = map(float, x_range)
    y0, y1 = map(float, y_range)
    if slope != 0:
        a, b = sorted(((y0 - intercept) / slope, (y1 - intercept) / slope))
        x0, x1 = max(x0, a), min(x1, b)
    elif not y0 <= intercept <= y1:
        return None
    return (x0, x1) if x1 > x0 else None


def stress_strain_figure(
    curves: list[tuple[np.ndarray, np.ndarray, str]],
    lines: list[Line] = (),
    points: list[Point] = (),
    zoom_strain: float | None = None,
    title: str | None = None,
):
    """Stress (Pa) against strain for curves ``(strain, stress_Pa, label)``, with ``lines`` and
    ``points`` drawn over them; returns the figure.

    The axes span the curves (and the points); every line is clipped to that window. With
    ``zoom_strain`` an inset shows strains up to it (the initial slope and an early buckling
    point, lost at the scale of a crush).
    """
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7.2, 5.0), dpi=110)
    strain = np.concatenate([np.asarray(c[0], float) for c in curves])
    stress = np.concatenate([np.asarray(c[1], float) for c in curves])
    x_window = (min(0.0, strain.min()), strain.max())
    y_window = (min(0.0, stress.min()), stress.max())
    _draw(ax, curves, lines, points, x_window, y_window)
    tops = [p.stress_Pa + (p.stress_err_Pa or 0.0) for p in points if x_window[0] <= p.strain <= x_window[1]]
    y_top = max([y_window[1], *tops])
    pad = 0.05 * (y_top - y_window[0]) or 1.0
    ax.set_xlim(x_window[0], x_window[1] * 1.02)
    ax.set_ylim(y_window[0] - pad, y_top + pad)
    ax.set_xlabel(axis_label("strain"))
    ax.set_ylabel(axis_label("stress_Pa"))
    ax.grid(alpha=0.3)
    ax.legend(frameon=False, fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2)
    if zoom_strain:
        inset = ax.inset_axes([0.58, 0.07, 0.39, 0.36])
        early = strain <= zoom_strain
        zoom_y = (
            y_window[0],
            max(stress[early].max(), *[p.stress_Pa for p in points if p.strain <= zoom_strain], 0.0) * 1.15 or 1.0,
        )
        _draw(inset, curves, lines, points, (x_window[0], zoom_strain), zoom_y, legend=False)
        inset.set_xlim(x_window[0], zoom_strain)
        inset.set_ylim(*zoom_y)
        inset.tick_params(labelsize=7)
        inset.set_title(f"strain up to {zoom_strain:.2g}", fontsize=7)
        inset.grid(alpha=0.3)
    if title:
        ax.set_title(title)
    return fig


def _draw(ax, curves, lines, points, x_window, y_window, legend: bool = True) -> None:
    """Curves, then the lines clipped to the window, then the points, on ``ax``."""
    for strain, stress, name in curves:
        ax.plot(strain, stress, marker="o", ms=2.5, lw=1.5, color="C0", label=name if legend else None)
    for line in lines:
        span = clip_line(
            line.slope_Pa,
            line.intercept_Pa,
            (max(x_window[0], line.strain_from), min(x_window[1], line.strain_to)),
            y_window,
        )
        if span is None:
            continue
        s = np.linspace(*span, 2)
        ax.plot(
            s,
            line.intercept_Pa + line.slope_Pa * s,
            line.style,
            lw=1.2,
            color=line.color,
            label=line.label if legend else None,
        )
    for p in points:
        if not x_window[0] <= p.strain <= x_window[1]:  # beyond the curve: neither drawn nor listed
            continue
        ax.errorbar(
            [p.strain],
            [p.stress_Pa],
            xerr=None if p.strain_err is None else [p.strain_err],
            yerr=None if p.stress_err_Pa is None else [p.stress_err_Pa],
            fmt=p.marker,
            ms=6,
            color=p.color,
            capsize=3,
            zorder=5,
            label=p.label if legend else None,
        )


def plot_stress_strain(
    path: str | Path,
    curves: list[tuple[np.ndarray, np.ndarray, str]],
    lines: list[Line] = (),
    points: list[Point] = (),
    zoom_strain: float | None = None,
    title: str | None = None,
) -> Path:
    """Write :func:`stress_strain_figure` to ``path``."""
    return save_figure(stress_strain_figure(curves, lines, points, zoom_strain, title), path)


def pore_size_figure(facts: dict, title: str | None = None):
    """The histogram of a Laguerre foam's equivalent pore diameters (bars) against the counts its
    target distribution expects in each bin (steps), from its lattice's ``facts``
    (``pore_diameter_histogram`` and the target and achieved moments); returns the figure."""
    plt = _pyplot()
    h = facts["pore_diameter_histogram"]
    edges, counts, expected = (np.asarray(h[k], float) for k in ("edges_um", "counts", "target_counts"))
    fig, ax = plt.subplots(figsize=(6.4, 4.4), dpi=110)
    ax.bar(
        edges[:-1],
        counts,
        width=np.diff(edges),
        align="edge",
        color="C0",
        alpha=0.6,
        edgecolor="C0",
        label=f"achieved: mean {facts['pore_diameter_mean_um']:.4g} um, SD {facts['pore_diameter_sd_um']:.3g} um, "
        f"skewness {facts['pore_diameter_skewness']:.2f}",
    )
    ax.step(
        edges,
        np.append(expected, expected[-1]),
        where="post",
        color="C3",
        lw=1.5,
        label=f"target ({facts['pore_size_distribution']}): mean {facts['pore_size_mean_um']:.4g} um, "
        f"SD {facts['pore_size_sd_um']:.3g} um, skewness {facts['pore_size_skewness']:.2f}",
    )
    ax.set_xlabel(axis_label("pore_diameter_um"))
    ax.set_ylabel(axis_label("pores"))
    ax.grid(alpha=0.3)
    ax.legend(frameon=False, fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.14))
    if title:
        ax.set_title(title)
    return fig


def plot_pore_sizes(path: str | Path, facts: dict, title: str | None = None) -> Path:
    """Write :func:`pore_size_figure` to ``path``."""
    return save_figure(pore_size_figure(facts, title), path)
