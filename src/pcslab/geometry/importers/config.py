"""Cell ``"imported"`` in every scaffold config: the key ``lattice_file``.

``lattice_file`` names a lattice written by ``pcslab import`` (its directory, or its nodes CSV,
the struts CSV found by name beside it) or a VTU/VTK of lines and polylines; images are imported
first (their voxel size is no scaffold key). Given without ``cell``, it makes the cell
``"imported"``. The lattice is the file's: the keys that size a generated lattice (``cells``,
``pore_size_um``, ``strut_length_um``, ``aspect_ratio``) are refused when not at their defaults,
and so are the specimens cut from a tiling (``eighth``, ``periodic``, discs): an imported lattice
is compressed whole (``full``).

Per-strut diameters: where the file has them and neither ``strut_thickness_um`` nor
``relative_density_target`` is given, the thickness is set to their mean (and a message says so);
where one is given, a message says the file's diameters are reported but every strut gets the
section given.
"""

from __future__ import annotations

import functools
import logging
import os
from pathlib import Path

from pcslab.errors import InputError
from pcslab.geometry.lattice import LatticeGenerator, register_lattice

log = logging.getLogger(__name__)

#: what each generated-lattice key is when left at its default
GENERATED_DEFAULTS = {"cells": (7, 7, 7), "pore_size_um": 150.0, "strut_length_um": None, "aspect_ratio": 1.0}
#: specimens an imported lattice can be compressed as
SPECIMENS = ("full",)
_told: set = set()


def _paths(path: str | Path) -> tuple[str, list[Path]]:
    from pcslab.geometry.importers import csv_paths, format_of

    p = Path(path)
    if not p.exists():
        raise InputError(f"lattice_file {str(p)!r} does not exist")
    fmt = format_of(p)
    if fmt == "image":
        raise InputError(
            f"lattice_file {str(p)!r} is an image: import it first (pcslab import {p.name} "
            "--voxel-size-um V --out DIR), then give --lattice-file DIR"
        )
    return fmt, list(csv_paths(p)) if fmt == "csv" else [p]


def load(path: str | Path):
    """The lattice of ``lattice_file`` ``path``, read once while its files are unchanged."""
    fmt, files = _paths(path)
    stamp = []
    for f in files:
        try:
            info = os.stat(f)
        except OSError:
            raise InputError(f"lattice_file {str(path)!r}: {str(f)!r} does not exist") from None
        stamp.append((str(f.resolve()), info.st_mtime_ns, info.st_size))
    return _load(str(path), fmt, tuple(stamp))


@functools.lru_cache(maxsize=8)
def _load(path: str, fmt: str, stamp: tuple):
    from pcslab.geometry.importers import read_lattice

    return read_lattice(path, fmt)


def config_defaults(data):
    """A scaffold config's raw keys with ``cell = "imported"`` and ``strut_thickness_um`` (the
    mean of the file's diameters) filled in where a ``lattice_file`` is given without them."""
    if not isinstance(data, dict) or not isinstance(data.get("lattice_file"), str) or not data["lattice_file"].strip():
        return data
    data = dict(data)
    data.setdefault("cell", "imported")
    if data["cell"] != "imported":
        return data  # refused by the config: lattice_file is for cell "imported"
    path = data["lattice_file"]
    lat = load(path)
    d = lat.strut_diameters_um
    if d is None:
        return data
    if data.get("relative_density_target") is not None:  # it sets the thickness (pcslab.thickness)
        message = (
            f"lattice_file {path!r}: its struts' diameters (mean {float(d.mean()):.4g} um) are reported; the "
            f"model gives every strut the diameter of relative_density_target {data['relative_density_target']}"
        )
        if message not in _told:
            _told.add(message)
            log.warning(message)
        return data
    given = data.get("strut_thickness_um")
    if given is None:
        data["strut_thickness_um"] = round(float(d.mean()), 6)
        message = (
            f"lattice_file {path!r}: its struts' diameters ({float(d.min()):.4g}-{float(d.max()):.4g} um) "
            f"are reported; the model gives every strut their mean, strut_thickness_um "
            f"{data['strut_thickness_um']:.4g} um"
        )
    else:
        message = (
            f"lattice_file {path!r}: its struts' diameters (mean {float(d.mean()):.4g} um) are reported; the "
            f"model gives every strut strut_thickness_um {given} um"
        )
    if message not in _told:
        _told.add(message)
        log.warning(message)
    return data


def _check(cfg) -> None:
    shown = {k: getattr(cfg, k) for k in GENERATED_DEFAULTS}
    stray = [f"{k} ({list(v) if isinstance(v, tuple) else v})" for k, v in shown.items() if v != GENERATED_DEFAULTS[k]]
    if stray:
        raise ValueError(
            f"{', '.join(stray)} {'sizes' if len(stray) == 1 else 'size'} a generated lattice; an "
            f"imported lattice is its file's ({cfg.lattice_file!r}): leave "
            f"{'it' if len(stray) == 1 else 'them'} out"
        )
    specimen = getattr(cfg, "specimen", "full")
    if specimen == "periodic":
        raise ValueError(
            "specimen 'periodic' needs a lattice with a period; an imported lattice has none: use specimen 'full'"
        )
    if specimen not in SPECIMENS:
        raise ValueError(
            f"specimen {specimen!r} is cut from a tiling of unit cells; an imported lattice is compressed "
            "whole: use specimen 'full'"
        )


def _build(cfg):
    return load(cfg.lattice_file)


def _file_counts(cfg) -> tuple[int, int]:
    lat = load(cfg.lattice_file)
    return lat.n_vertices, lat.n_struts


def _no_pitch(pore_size_um, aspect_ratio=1.0):
    raise InputError(
        "an imported lattice has no cell pitch (nothing sizes it but its file); give cells per axis "
        "for generated cells only"
    )


def _no_counts(cells):
    raise InputError("an imported lattice's counts are its file's (sizing.require_config_fits reads them)")


register_lattice(
    "imported",
    LatticeGenerator(
        build=_build,
        pitch=_no_pitch,
        counts=_no_counts,
        keys=("lattice_file",),
        required=("lattice_file",),
        check=_check,
        file_counts=_file_counts,
    ),
)
