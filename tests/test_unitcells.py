"""Unit cells against the thesis: Table 2.3, Appendix A.2 equations and the A.3 script."""

import math

import numpy as np
import pytest

import pcslab as pl
from pcslab.geometry.unitcells import KELVIN_MIN_ASPECT_RATIO, kelvin_offsets

# Thesis Table 2.3 (Ps = 150 um), with its typos P7 z = 15 and P8 x = 15 read as 150.
TABLE_2_3 = np.array(
    [
        (75, 0, 37.5),
        (37.5, 0, 75),
        (75, 0, 112.5),
        (112.5, 0, 75),
        (75, 37.5, 0),
        (0, 37.5, 75),
        (75, 37.5, 150),
        (150, 37.5, 75),
        (37.5, 75, 0),
        (0, 75, 37.5),
        (0, 75, 112.5),
        (37.5, 75, 150),
        (112.5, 75, 150),
        (150, 75, 112.5),
        (150, 75, 37.5),
        (112.5, 75, 0),
        (75, 112.5, 0),
        (0, 112.5, 75),
        (75, 112.5, 150),
        (150, 112.5, 75),
        (75, 150, 37.5),
        (37.5, 150, 75),
        (75, 150, 112.5),
        (112.5, 150, 75),
    ],
    dtype=float,
)


def script_vertices(PW, AR):
    """Transcription of the thesis' SpaceClaim script, Appendix A.3 (points P1..P24)."""
    PH = PW / AR
    dy = PH / 4
    a, b, c = 2, -4 * PW, 16 * AR**2 * dy**2 - 2 * dy**2
    dx2 = (-b - math.sqrt(b**2 - 4 * a * c)) / (2 * a)
    dz2 = dx2
    dx1 = PW / 2 - dx2
    dz1 = dx1
    P = {}
    P[1] = (dx2 + dx1, 0, dz1)
    P[2] = (P[1][0] - dx1, 0, P[1][2] + dz1)
    P[3] = (P[2][0] + dx1, 0, P[2][2] + dz1)
    P[4] = (P[3][0] + dx1, 0, P[3][2] - dz1)
    P[5] = (P[1][0], P[1][1] + dy, P[1][2] - dz2)
    P[6] = (P[2][0] - dx2, P[2][1] + dy, P[2][2])
    P[7] = (P[3][0], P[3][1] + dy, P[3][2] + dz2)
    P[8] = (P[4][0] + dx2, P[4][1] + dy, P[4][2])
    P[9] = (P[5][0] - dx2, P[5][1] + dy, P[5][2])
    P[10] = (P[6][0], P[6][1] + dy, P[6][2] - dz2)
    P[11] = (P[6][0], P[6][1] + dy, P[6][2] + dz2)
    P[12] = (P[7][0] - dx2, P[7][1] + dy, P[7][2])
    P[13] = (P[7][0] + dx2, P[7][1] + dy, P[7][2])
    P[14] = (P[8][0], P[8][1] + dy, P[8][2] + dz2)
    P[15] = (P[8][0], P[8][1] + dy, P[8][2] - dz2)
    P[16] = (P[5][0] + dx2, P[5][1] + dy, P[5][2])
    P[17] = (P[9][0] + dx2, P[9][1] + dy, P[9][2])
    P[18] = (P[10][0], P[10][1] + dy, P[10][2] + dz2)
    P[19] = (P[12][0] + dx2, P[12][1] + dy, P[12][2])
    P[20] = (P[14][0], P[14][1] + dy, P[14][2] - dz2)
    P[21] = (P[17][0], P[17][1] + dy, P[17][2] + dz2)
    P[22] = (P[18][0] + dx2, P[18][1] + dy, P[18][2])
    P[23] = (P[19][0], P[17][1] + dy, P[19][2] - dz2)
    P[24] = (P[20][0] - dx2, P[20][1] + dy, P[20][2])
    return np.array([P[i] for i in range(1, 25)], dtype=float), dx1, dx2


def test_kelvin_cell_is_the_truncated_octahedron():
    cell = pl.kelvin_cell(150.0)
    assert cell.vertices.shape == (24, 3) and cell.struts.shape == (36, 2)
    # all 36 struts equal to Ps / (2 sqrt 2) (truncated octahedron of width Ps)
    np.testing.assert_allclose(cell.strut_lengths_um, 150 / (2 * math.sqrt(2)), rtol=1e-12)
    # 3 struts meet at every vertex of a truncated octahedron
    assert np.all(np.bincount(cell.struts.ravel(), minlength=24) == 3)
    np.testing.assert_allclose(cell.pitch, [150, 150, 150], rtol=0)


def test_kelvin_vertices_match_table_2_3():
    np.testing.assert_allclose(pl.kelvin_cell(150.0).vertices, TABLE_2_3, atol=1e-12)


@pytest.mark.parametrize("ar", [0.6, 1.0, 1.25, 2.0, 3.0])
def test_kelvin_aspect_ratio_matches_appendix_a3_script(ar):
    ps = 120.0
    script, dx1, dx2 = script_vertices(ps, ar)
    cell = pl.kelvin_cell(ps, ar)
    # the script's cell sits shifted by dx1 - dx2 along z (zero for AR = 1); otherwise identical
    np.testing.assert_allclose(cell.vertices, script - [0, 0, dx1 - dx2], atol=1e-10)
    np.testing.assert_allclose(cell.pitch, [ps, ps / ar, ps], rtol=1e-14)
    # Eq. A.15 is the equal-strut-length condition 2 a1^2 = gamma^2 + a2^2 (Eq. A.5-A.6)
    np.testing.assert_allclose(cell.strut_lengths_um, math.sqrt(2) * dx1, rtol=1e-12)
    lo, hi = cell.vertices.min(axis=0), cell.vertices.max(axis=0)
    np.testing.assert_allclose(hi - lo, cell.pitch, rtol=1e-12)


def test_kelvin_offsets_closed_form():
    # a2 = D (4 - sqrt(8 + 1/AR^2)) / 4, derived from Eq. A.15 with gamma = D / (4 AR)
    for ar in (0.5, 1.0, 2.0):
        a1, a2, g = kelvin_offsets(100.0, ar)
        np.testing.assert_allclose(a2, 100 * (4 - math.sqrt(8 + 1 / ar**2)) / 4, rtol=1e-12)
        np.testing.assert_allclose(a1 + a2, 50.0, rtol=1e-14)
        np.testing.assert_allclose(g, 100 / ar / 4, rtol=1e-14)


@pytest.mark.parametrize("ar", [0.5, 1.0, 1.7])
def test_kelvin_from_strut_length_appendix_a21(ar):
    cell = pl.kelvin_cell_from_strut_length(40.0, ar)
    np.testing.assert_allclose(cell.strut_lengths_um, 40.0, rtol=1e-12)
    # Eq. A.4: AR = W / H
    np.testing.assert_allclose(cell.pitch[0] / cell.pitch[1], ar, rtol=1e-12)
    if ar == 1.0:
        np.testing.assert_allclose(cell.pore_size_um, 2 * math.sqrt(2) * 40.0, rtol=1e-12)


def test_cubic_cell():
    cell = pl.cubic_cell(96.0)
    assert cell.vertices.shape == (8, 3) and cell.struts.shape == (12, 2)
    np.testing.assert_allclose(cell.strut_lengths_um, 96.0, rtol=1e-14)
    assert np.all(np.bincount(cell.struts.ravel()) == 3)


@pytest.mark.parametrize(
    "bad, match",
    [
        (lambda: pl.kelvin_cell(0.0), "pore_size_um must be positive, got 0.0"),
        (lambda: pl.kelvin_cell(-5.0), "pore_size_um must be positive, got -5.0"),
        (lambda: pl.kelvin_cell(100.0, 0.3), r"aspect_ratio 0.3 is outside the range \(0.3536"),
        (lambda: pl.kelvin_cell(100.0, 9.0), "aspect_ratio 9.0 is outside"),
        (lambda: pl.kelvin_cell(float("nan")), "finite number"),
        (lambda: pl.unit_cell("cubic", 100.0, 2.0), "only defined for the kelvin cell"),
        (lambda: pl.unit_cell("hexagon", 100.0), "unknown cell 'hexagon'"),
        (lambda: pl.kelvin_cell_from_strut_length(-1.0), "strut_length_um must be positive"),
    ],
)
def test_bad_unit_cell_input(bad, match):
    with pytest.raises(pl.InputError, match=match):
        bad()


def test_minimum_aspect_ratio_is_the_geometric_limit():
    # just above 1/(2 sqrt 2) the cell exists; alpha_2 -> 0 at the limit
    _a1, a2, _g = kelvin_offsets(100.0, KELVIN_MIN_ASPECT_RATIO * (1 + 1e-9))
    assert 0 < a2 < 1e-6
