"""Benchmark: where the struts of a Kelvin foam first touch in compression, loaded along [100] and
along [111], at the relative density of Mills (2007), 0.028.

Mills (2007, "The high strain mechanical response of the wet Kelvin model for open-cell foams",
Int. J. Solids Struct. 44, 51-65) found the first strut-strut contact near 66 % strain for
[111] loading. Here a cube ``--cube-cells`` pore sizes wide is cut from a Kelvin lattice turned so
that the loading direction is y; struts crossing the cube's faces are cut at them (stubs shorter
than ``MIN_STUB`` of a strut are dropped). Rough plates crush it to ``--strain`` with strut
contact, neo-Hookean struts, ``--divisions`` elements per strut. What was chosen, before any
comparison: the thesis' pore size (150 um) and strut modulus; circular struts of the thickness
that gives rho = 0.028 in the infinite lattice (Mills' struts have Plateau-border sections); no
imperfection (a turned cut breaks the lattice's symmetry by itself). The finite cube has free
sides, where Mills' unit cell is periodic: the struts cut at the sides dangle and touch first,
so the bulk's first contact, both elements two strut lengths or more inside the sides and the
plates (``first_interior_strut_contact_strain`` of the crush), is the one to compare.

    python benchmarks/first_contact.py [--cube-cells 3] [--strain 0.75] [--directions 100 111]
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
import argparse
import time

import numpy as np
from _report import report

#: Mills (2007): first strut-strut contact of the [111]-loaded Kelvin foam, rho = 0.028
MILLS_FIRST_CONTACT_STRAIN = 0.66
RELATIVE_DENSITY = 0.028
#: cut struts shorter than this fraction of a strut are dropped (no sliver elements)
MIN_STUB = 0.15


def rotation_onto_y(direction) -> np.ndarray:
    """The rotation taking the unit vector along ``direction`` onto y (Rodrigues)."""
    d = np.asarray(direction, float) / np.linalg.norm(direction)
    y = np.array([0.0, 1.0, 0.0])
    v, c = np.cross(d, y), float(d @ y)
    if np.linalg.norm(v) < 1e-12:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    vx = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + vx + vx @ vx / (1 + c)


def turned_cube(pore_size_um: float, cube_cells: float, direction):
    """The struts of a Kelvin lattice turned so that ``direction`` is y, cut to a cube of side
    ``cube_cells`` pore sizes about its centre; the largest connected part."""
    import pcslab as pl
    from pcslab.geometry.lattice import largest_part

    side = cube_cells * pore_size_um
    n = int(np.ceil(cube_cells * np.sqrt(3))) + 2  # the lattice covers the cube in any turn
    lat = pl.kelvin_lattice(pore_size_um, n)
    centre = lat.box_um.mean(axis=0)
    v = (lat.vertices - centre) @ rotation_onto_y(direction).T
    half = side / 2
    inside = np.all(np.abs(v) <= half * (1 + 1e-12), axis=1)
    s = lat.struts
    both, one = inside[s].all(axis=1), inside[s].sum(axis=1) == 1
    p = np.where(inside[s[one, 0]][:, None], v[s[one, 0]], v[s[one, 1]])  # the end inside
    q = np.where(inside[s[one, 0]][:, None], v[s[one, 1]], v[s[one, 0]])
    step = q - p
    with np.errstate(divide="ignore", invalid="ignore"):
        leave = np.where(step > 0, (half - p) / step, np.where(step < 0, (-half - p) / step, np.inf))
    cut = p + leave.min(axis=1)[:, None] * step  # where the strut leaves the cube
    long_enough = np.linalg.norm(cut - p, axis=1) >= MIN_STUB * np.median(lat.strut_lengths_um)
    inner = np.flatnonzero(inside)
    index = -np.ones(len(v), dtype=np.int64)
    index[inner] = np.arange(len(inner))
    ends_inside = np.where(inside[s[one, 0]], s[one, 0], s[one, 1])[long_enough]
    new = len(inner) + np.arange(int(long_enough.sum()))
    vertices = np.vstack([v[inner], cut[long_enough]])
    struts = np.vstack([index[s[both]], np.column_stack([index[ends_inside], new])])
    part, _ = largest_part(pl.custom_lattice(vertices, struts))
    return part


def first_contact(direction, args) -> dict:
    import pcslab as pl
    from pcslab.geometry.density import thickness_for_relative_density
    from pcslab.model.hyperelastic import NeoHookean
    from pcslab.studies.compression import DEFAULT_STABILISATION
    from pcslab.studies.crush import crush
    from pcslab.studies.specimens import full_specimen

    period = pl.kelvin_lattice(args.pore_size_um, 2)
    t = thickness_for_relative_density(period, RELATIVE_DENSITY, "periodic")
    lat = turned_cube(args.pore_size_um, args.cube_cells, direction)
    model = pl.Model(
        pl.mesh_lattice(lat, args.divisions), pl.CircularSection(t), NeoHookean(args.strut_modulus_mpa, 0.3)
    )
    spec = full_specimen(model, "y")
    t0 = time.perf_counter()
    r = crush(spec, "rough", args.strain, steps=args.steps, stabilisation=DEFAULT_STABILISATION, strut_contact=True)
    s = r.summary()
    name = "".join(str(k) for k in direction)
    return {
        f"first_contact_strain_{name}": s.get("first_strut_contact_strain", float("nan")),
        f"first_interior_contact_strain_{name}": s.get("first_interior_strut_contact_strain", float("nan")),
        f"strain_reached_{name}": s["max_strain_reached"],
        **({} if s["success"] else {f"stopped_{name}": s["message"]}),
        f"buckling_strain_{name}": s.get("buckling_strain", float("nan")),
        f"elements_{name}": len(model.elements),
        f"closest_axes_over_diameter_{name}": s.get("closest_strut_axes_over_diameter", float("nan")),
        f"crush_{name}_s": time.perf_counter() - t0,
        "strut_thickness_um": t,
    }


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cube-cells", type=float, default=3.0)
    parser.add_argument("--strain", type=float, default=0.75)
    parser.add_argument("--divisions", type=int, default=2)
    parser.add_argument("--steps", type=int, default=80)
    parser.add_argument("--pore-size-um", type=float, default=150.0)
    parser.add_argument("--strut-modulus-mpa", type=float, default=5.0)
    parser.add_argument("--directions", nargs="+", default=["100", "111"], choices=["100", "110", "111"])
    args = parser.parse_args(argv)
    figures = {"relative_density": RELATIVE_DENSITY, "mills_first_contact_strain_111": MILLS_FIRST_CONTACT_STRAIN}
    for d in args.directions:
        figures.update(first_contact([int(c) for c in d], args))
    return report(figures)


if __name__ == "__main__":
    main()
