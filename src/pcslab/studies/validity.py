"""When a linear answer stops being one: the limit every study flags (cells, compression)."""

from __future__ import annotations

#: a linear answer is flagged when a node moves by more than this many strut lengths: a clear
#: breakdown (the thesis' collapsed cases move 12 and 21). The nominal case moves its most
#: displaced node 0.26 strut lengths, already enough for the corotational answer to differ
#: (docs/validation.md), so the flag marks the hopeless cases, not the doubtful ones.
LINEAR_VALIDITY_LIMIT = 1.0


def linear_validity(max_displacement_um: float, strut_length_um: float) -> dict:
    """``displacement_over_strut_length`` and ``linear_valid`` of a linear run."""
    ratio = float(max_displacement_um) / float(strut_length_um)
    return {"displacement_over_strut_length": ratio, "linear_valid": bool(ratio <= LINEAR_VALIDITY_LIMIT)}


#: a linear compression is flagged where a strut element's ends move apart (or round one another)
#: by more than this fraction of its length: rotations of about 30 degrees or strains of 50 %,
#: far past small displacements. It is a relative motion: a large specimen that spreads under the
#: plates moves its rim by many strut lengths (Harley's disc: 6 at 5 % strain) with every strut
#: barely deformed, which the absolute measure above would flag.
ELEMENT_MOTION_LIMIT = 0.5


def element_motion_validity(translations_um, elements, lengths_um) -> dict:
    """``element_motion_over_length`` (the largest relative motion of an element's two ends over
    its length) and ``linear_valid`` of a linear run."""
    import numpy as np

    u = np.asarray(translations_um, float)
    rel = np.linalg.norm(u[elements[:, 1]] - u[elements[:, 0]], axis=1) / np.asarray(lengths_um, float)
    ratio = float(rel.max(initial=0.0))
    return {"element_motion_over_length": ratio, "linear_valid": bool(ratio <= ELEMENT_MOTION_LIMIT)}
