"""Strut graphs from 3-D binary images (a TIFF stack or a ``.npy`` array): skeleton and thickness.

Conventions: the array's axes are ``(z, y, x)``, as a TIFF stack stores its slices; voxels are
cubes of edge ``voxel_size_um``, voxel ``[k, j, i]`` centred at ``((i, j, k) + 0.5) * voxel``
um, so the image fills the box ``[0, shape[::-1] * voxel]``. Foreground is every non-zero voxel
of an image holding two values (0 and one other) or booleans.

1. The foreground is skeletonised (``skimage.morphology.skeletonize``, Lee's 3-D thinning).
2. skan's :class:`~skan.Skeleton` splits the skeleton into branches between its endpoints
   (junction and tip voxels).
3. Junction clusters: the ends of a junction-to-junction branch shorter than ``JUNCTION_MERGE``
   (1.5) times the larger inscribed radius at them lie within one node and become one vertex, at
   the mean of their voxels; spurs, tip branches that short, are dropped. A node where four
   struts meet typically thins to two or three junction voxels one to five voxels apart.
4. Each remaining branch is a straight strut between its end vertices; its diameter is twice the
   mean of the distance transform (``scipy.ndimage.distance_transform_edt``: the inscribed radius)
   over the branch's voxels outside the spheres inscribed at its two ends (all its voxels when none
   lie outside), so that the nodes' larger radii do not thicken the struts. The transform is a
   distance between voxel centres and the skeleton need not lie on a strut's axis, so a diameter
   is known to about one voxel: on voxelised Kelvin lattices (struts 12-20 um, voxels 2-3 um)
   each came within 1.6 voxels of the true one and their mean 0.1-1.1 voxel below it.
5. The graph is cleaned (:func:`~pcslab.geometry.importers.graph.clean_graph`): cycles, duplicate
   branches between two nodes and all but the largest connected part are dropped, counted in
   ``facts["dropped"]``; vertices left joining two struts (a spur's root) are collapsed.
"""

from __future__ import annotations

import logging
import time
from pathlib import Path

import numpy as np

from pcslab.errors import InputError, positive_number

log = logging.getLogger(__name__)

#: ends of a junction-junction branch shorter than this many inscribed radii are one node: 1.5
#: recovers every node of voxelised Kelvin lattices (struts 12-20 um, voxels 2-3 um), 1.0 splits
#: a node in 4 of those 24 images; a real strut shorter than that lies within its nodes anyway
JUNCTION_MERGE = 1.5
#: the largest image read, in voxels (about 2 GB of working arrays per 1e8 voxels)
MAX_VOXELS = 600**3
IMAGE_SUFFIXES = (".tif", ".tiff", ".npy")


def read_image(path: str | Path) -> np.ndarray:
    """The 3-D binary image of a TIFF stack or ``.npy`` file, as booleans ``(z, y, x)``."""
    p = Path(path)
    name = f"image {str(p)!r}"
    if not p.is_file():
        raise InputError(f"{name} does not exist" if not p.exists() else f"{name} is not a file")
    suffix = p.suffix.lower()
    try:
        if suffix == ".npy":
            image = np.load(p, allow_pickle=False)
        elif suffix in (".tif", ".tiff"):
            import tifffile

            image = tifffile.imread(p)
        else:
            raise InputError(f"{name}: unknown image type {suffix!r}; give a TIFF stack (.tif, .tiff) or .npy")
    except InputError:
        raise
    except Exception as e:  # noqa: BLE001 - a corrupt file: numpy and tifffile raise ValueError, OSError, ...
        raise InputError(f"{name} cannot be read: {type(e).__name__}: {e}") from None
    return binary_image(np.asarray(image), name)


def binary_image(image: np.ndarray, name: str = "the image") -> np.ndarray:
    """``image`` as booleans, refusing one that is not 3-D or not binary, or is empty or full."""
    a = np.squeeze(image) if image.ndim > 3 else image
    if a.ndim != 3:
        raise InputError(f"{name} must be 3-D (z, y, x), got shape {list(image.shape)}")
    if a.size == 0:
        raise InputError(f"{name} has no voxels (shape {list(image.shape)})")
    if a.size > MAX_VOXELS:
        raise InputError(f"{name} has {a.size:,} voxels, more than {MAX_VOXELS:,}; crop or downsample it")
    if a.dtype == bool:
        b = a
    else:
        if not (np.issubdtype(a.dtype, np.integer) or np.issubdtype(a.dtype, np.floating)):
            raise InputError(f"{name} holds {a.dtype} values, not real numbers")
        top = a.max()
        if not ((a == 0) | (a == top)).all():
            values = np.unique(a)
            raise InputError(
                f"{name} is not binary: it holds {len(values)} distinct values "
                f"({values[0].item()!r} ... {values[-1].item()!r}); threshold it to 0 and one other value first"
            )
        b = a != 0
    n = int(b.sum())
    if n == 0:
        raise InputError(f"{name} is empty: no voxel is foreground (non-zero)")
    if n == b.size:
        raise InputError(f"{name} is foreground everywhere: there are no pores to find struts between")
    return b


def _path_means(paths, values: np.ndarray, keep: np.ndarray) -> np.ndarray:
    """Mean of ``values`` over each path's voxels where ``keep`` (all its voxels where none)."""
    rows = np.repeat(np.arange(paths.shape[0]), np.diff(paths.indptr))
    n = paths.shape[0]
    total, count = np.bincount(rows, values * keep, n), np.bincount(rows, keep.astype(float), n)
    all_total, all_count = np.bincount(rows, values, n), np.bincount(rows, minlength=n)
    return np.where(count > 0, total / np.maximum(count, 1), all_total / np.maximum(all_count, 1))


def image_graph(image: np.ndarray, voxel_size_um: float, name: str = "the image"):
    """``(vertices, struts, diameters, facts)`` of a binary ``image`` ``(z, y, x)`` (module docstring)."""
    import skan
    from scipy import ndimage
    from skimage.morphology import skeletonize

    from pcslab.geometry.importers.graph import _components

    h = float(voxel_size_um)
    t0 = time.perf_counter()
    skeleton = skeletonize(image)
    t1 = time.perf_counter()
    radius = ndimage.distance_transform_edt(image, sampling=h)
    facts = {
        "image_shape_zyx": list(image.shape),
        "voxel_size_um": h,
        "foreground_voxels": int(image.sum()),
        "skeleton_voxels": int(skeleton.sum()),
    }
    try:
        skel = skan.Skeleton(skeleton, spacing=h)
    except (ValueError, IndexError) as e:  # a skeleton of isolated points has no paths
        raise InputError(
            f"{name} holds no strut network: its skeleton ({facts['skeleton_voxels']} voxels) has no branches"
        ) from e
    t2 = time.perf_counter()
    paths = skel.paths
    if paths.shape[0] == 0:
        raise InputError(
            f"{name} holds no strut network: its skeleton ({facts['skeleton_voxels']} voxels) has no branches"
        )
    index = skel.coordinates.astype(np.int64)
    at = radius[tuple(index.T)]  # the inscribed radius at each skeleton voxel, um
    xyz = (index[:, ::-1] + 0.5) * h
    src, dst = paths.indices[paths.indptr[:-1]], paths.indices[paths.indptr[1:] - 1]
    length = skel.path_lengths()
    degree = skel.degrees
    junction = (degree[src] > 2) & (degree[dst] > 2)
    tip = (degree[src] == 1) ^ (degree[dst] == 1)
    short = length < JUNCTION_MERGE * np.maximum(at[src], at[dst])
    merge, spur = junction & short & (src != dst), tip & short
    # the pixel numbering of the skeleton is the vertex numbering until the clusters merge
    n = len(xyz)
    label = _components(n, np.column_stack([src[merge], dst[merge]]))
    strut = ~merge & ~spur
    ends = np.column_stack([src[strut], dst[strut]])
    used = np.unique(np.concatenate([ends.ravel(), src[merge], dst[merge]]))
    clusters, inverse = np.unique(label[used], return_inverse=True)
    count = np.bincount(inverse)
    centre = np.stack([np.bincount(inverse, xyz[used, k]) for k in range(3)], axis=1) / count[:, None]
    vertex_of = np.full(n, -1)
    vertex_of[clusters] = np.arange(len(clusters))
    struts = vertex_of[label[ends]]
    # the branch's voxels outside the spheres inscribed at its ends
    rows = np.repeat(np.arange(paths.shape[0]), np.diff(paths.indptr))
    pix = paths.indices
    outside = (np.linalg.norm(xyz[pix] - xyz[src[rows]], axis=1) > at[src[rows]]) & (
        np.linalg.norm(xyz[pix] - xyz[dst[rows]], axis=1) > at[dst[rows]]
    )
    diameters = 2.0 * _path_means(paths, at[pix], outside)[strut]
    t3 = time.perf_counter()
    facts.update(
        branches=int(paths.shape[0]),
        junction_voxels_merged=int(len(used) - len(clusters)),
        spurs_dropped=int(spur.sum()),
        tips=int(tip.sum() - spur.sum()),
        seconds={"skeletonise": round(t1 - t0, 3), "skeleton_graph": round(t2 - t1, 3), "struts": round(t3 - t2, 3)},
    )
    log.info("%s: skeleton %.2f s, skan %.2f s, struts %.2f s", name, t1 - t0, t2 - t1, t3 - t2)
    return centre, struts, diameters, facts


def image_lattice(image: np.ndarray, voxel_size_um: float, name: str = "the image", source: str | None = None):
    """The lattice of a binary image (module docstring); its box is the image's."""
    from pcslab.geometry.importers.graph import clean_graph, collapse_chains

    h = float(voxel_size_um)
    if not (np.isfinite(h) and h > 0):
        raise InputError(f"voxel size must be a positive number of um, got {voxel_size_um!r}")
    b = binary_image(np.asarray(image), name)
    vertices, struts, diameters, facts = image_graph(b, h, name)
    loops = struts[:, 0] == struts[:, 1]
    struts, diameters = struts[~loops], diameters[~loops]
    if not len(struts):
        raise InputError(
            f"{name} holds no strut network: its {facts['branches']} skeleton branches close on "
            "themselves or lie within one node"
        )
    degree = np.bincount(struts.ravel(), minlength=len(vertices))
    vertices, struts, diameters, counts = collapse_chains(vertices, struts, degree == 2, diameters)
    box = np.array([np.zeros(3), np.asarray(b.shape[::-1], float) * h])
    lat = clean_graph(
        vertices,
        struts,
        diameters,
        box_um=box,
        what=name,
        facts={"format": "image", **({"source": source} if source else {}), **facts},
        dropped={
            "branches_dropped_cycles": int(loops.sum()),
            "spurs_dropped": facts.pop("spurs_dropped"),
            "vertices_collapsed_degree_2": counts["points_collapsed"],
        },
    )
    if not (np.bincount(lat.struts.ravel()) > 2).any():
        raise InputError(
            f"{name} holds no strut network: its skeleton has no junction (a single tube or blob, "
            f"{lat.n_struts} strut{'s' if lat.n_struts > 1 else ''})"
        )
    return lat


def voxelise(lattice, voxel_size_um: float, diameter_um: float | None = None, margin_um: float | None = None):
    """A binary image ``(z, y, x)`` of ``lattice``'s struts as round cylinders with spherical ends,
    and the position (um) of the image box's lower corner; for tests and benchmarks.

    ``diameter_um``: one for all struts (default: the lattice's own per-strut diameters).
    ``margin_um`` of background round the struts (default: a radius and two voxels). Each strut
    is sampled every half voxel and a voxel is foreground where its centre lies within a radius
    of a sample: the union of spheres departs from the cylinder by ``s^2 / 8r`` (s the spacing),
    a hundredth of a voxel here.
    """
    from scipy.spatial import cKDTree

    h = positive_number("voxel_size_um", voxel_size_um, "um")
    if diameter_um is not None:
        positive_number("diameter_um", diameter_um, "um")
    d = np.full(lattice.n_struts, diameter_um, float) if diameter_um is not None else lattice.strut_diameters_um
    if d is None:
        raise InputError("voxelise needs diameter_um for a lattice with no per-strut diameters")
    r = 0.5 * np.asarray(d, float)
    if margin_um is not None and not (np.isfinite(margin_um) and margin_um >= 0):
        raise InputError(f"margin_um must be finite and >= 0, got {margin_um!r}")
    margin = float(r.max() + 2 * h) if margin_um is None else float(margin_um)
    lo = lattice.vertices.min(axis=0) - margin
    shape = np.ceil((lattice.vertices.max(axis=0) + margin - lo) / h).astype(int)  # x, y, z
    a, b = lattice.vertices[lattice.struts[:, 0]], lattice.vertices[lattice.struts[:, 1]]
    samples = np.ceil(lattice.strut_lengths_um / (0.5 * h)).astype(int) + 1
    which = np.repeat(np.arange(lattice.n_struts), samples)
    along = (np.arange(samples.sum()) - np.repeat(np.cumsum(samples) - samples, samples)) / np.repeat(
        samples - 1, samples
    )
    points = a[which] + along[:, None] * (b - a)[which]
    axes = [lo[k] + (np.arange(shape[k]) + 0.5) * h for k in range(3)]
    z, y, x = np.meshgrid(axes[2], axes[1], axes[0], indexing="ij")
    centres = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
    dist, nearest = cKDTree(points).query(centres, distance_upper_bound=float(r.max()))
    hit = np.isfinite(dist)
    hit[hit] = dist[hit] <= r[which[nearest[hit]]]
    return hit.reshape(shape[2], shape[1], shape[0]), lo
