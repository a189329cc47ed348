"""Cross-check against an independent solver: OpenSeesPy (a test-only extra).

elasticBeamColumn is the 3D Euler-Bernoulli frame element and ElasticTimoshenkoBeam its
shear-deformable sibling (OpenSees documentation); both are exact for end-loaded prismatic beams.
"""

import numpy as np
import pytest

import pcslab as pl

try:
    import openseespy.opensees as ops
except Exception as exc:  # noqa: BLE001 - the wheel needs the system BLAS (libblas3); say why we skip
    ops = None
    REASON = f"OpenSeesPy cannot be loaded here ({type(exc).__name__}: {exc})"
else:
    REASON = ""


def opensees_solution(model, fixed_nodes, loads):
    p = model.properties
    s, m = model.section, model.material
    ops.wipe()
    ops.model("basic", "-ndm", 3, "-ndf", 6)
    for i, (x, y, z) in enumerate(model.nodes):
        ops.node(i + 1, float(x), float(y), float(z))
    for i in fixed_nodes:
        ops.fix(int(i) + 1, 1, 1, 1, 1, 1, 1)
    for e, (a, b) in enumerate(model.elements):
        # vecxz: the element's local z axis, as pcslab chose it (any choice works for circles)
        ops.geomTransf("Linear", e + 1, *map(float, p.R[e, 2]))
        if model.beam == "euler-bernoulli":
            ops.element(
                "elasticBeamColumn",
                e + 1,
                int(a) + 1,
                int(b) + 1,
                s.area_um2,
                m.E_MPa,
                m.G_MPa,
                s.polar_moment_um4,
                s.second_moment_um4,
                s.second_moment_um4,
                e + 1,
            )
        else:
            As = s.shear_coefficient(m.nu) * s.area_um2
            ops.element(
                "ElasticTimoshenkoBeam",
                e + 1,
                int(a) + 1,
                int(b) + 1,
                m.E_MPa,
                m.G_MPa,
                s.area_um2,
                s.polar_moment_um4,
                s.second_moment_um4,
                s.second_moment_um4,
                As,
                As,
                e + 1,
            )
    ops.timeSeries("Linear", 1)
    ops.pattern("Plain", 1, 1)
    for i, f in enumerate(loads.reshape(-1, 6)):
        if np.any(f):
            ops.load(i + 1, *map(float, f))
    ops.system("UmfPack")
    ops.numberer("RCM")
    ops.constraints("Plain")
    ops.integrator("LoadControl", 1.0)
    ops.algorithm("Linear")
    ops.analysis("Static")
    assert ops.analyze(1) == 0
    u = np.array([ops.nodeDisp(i + 1) for i in range(model.n_nodes)])
    ops.wipe()
    return u


@pytest.mark.skipif(ops is None, reason=REASON)
@pytest.mark.parametrize("beam", ["euler-bernoulli", "timoshenko"])
def test_kelvin_lattice_matches_opensees(rng, beam):
    mesh = pl.mesh_lattice(pl.kelvin_lattice(100.0, (2, 1, 1)), 2)
    model = pl.Model(mesh, pl.CircularSection(4.0), pl.LinearElastic(5.0, 0.3), beam=beam)
    fixed = pl.face(mesh, "y_min")
    f = rng.normal(size=model.n_dofs) * 1e-3
    f.reshape(-1, 6)[fixed] = 0.0
    ours = pl.solve_linear(model, pl.Constraints().fix(fixed), f).u.reshape(-1, 6)
    theirs = opensees_solution(model, fixed, f)
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-8 * np.abs(theirs).max())
