"""The compiled element kernel against the batched NumPy formulas it is written from
(:func:`pcslab.fem.corotational.transformation`, :func:`~pcslab.fem.corotational.geometric_stiffness`):
the same ``B``, ``B^T f_l`` and ``B^T k_l B + K_sigma`` to round-off, at large rotations and at
rotations below the small-angle series' thresholds."""

import numpy as np
import pytest

import pcslab as pl
from pcslab.fem.corotational import (
    CorotationalElements,
    compiled_element_terms,
    element_state,
    geometric_stiffness,
    kinematics,
    local_response,
    transformation,
)
from pcslab.fem.rotations import exp_so3


def state(spin_scale: float, seed: int = 0):
    m = pl.Model(
        pl.mesh_lattice(pl.lattice("kelvin", 110.0, 2), 2), pl.CircularSection(2.95), pl.LinearElastic(5.28, 0.3)
    )
    ref = CorotationalElements.from_properties(m.elements, m.properties)
    rng = np.random.default_rng(seed)
    U = rng.normal(scale=2.0, size=(m.n_nodes, 3))
    Rn = exp_so3(rng.normal(scale=spin_scale, size=(m.n_nodes, 3)))
    kin = kinematics(*element_state(ref, m.nodes, U, Rn), ref.l0)
    f_l, k_l = local_response(ref, kin["d_l"])
    f_l = f_l + rng.normal(scale=1e-3, size=f_l.shape)  # forces off the linear law, as a material law gives
    return kin, f_l, k_l


def kernel(kin, f_l, k_l, tangent=True):
    return compiled_element_terms(kin, f_l, k_l, tangent)


@pytest.mark.parametrize("spin_scale", [0.5, 1e-2, 1e-5])  # large; below 1e-3 (D's series); below 1e-4 (T's)
def test_kernel_is_the_batched_formulas(spin_scale):
    kin, f_l, k_l = state(spin_scale)
    B = transformation(kin)
    K = np.transpose(B, (0, 2, 1)) @ (k_l @ B) + geometric_stiffness(kin, f_l)
    B2, f_g, K2 = kernel(kin, f_l, k_l)
    np.testing.assert_allclose(B2, B, rtol=0, atol=1e-14 * np.abs(B).max())
    np.testing.assert_allclose(f_g, np.einsum("eki,ek->ei", B, f_l), rtol=0, atol=1e-13 * np.abs(f_l).max())
    np.testing.assert_allclose(K2, K, rtol=0, atol=1e-13 * np.abs(K).max())
    B3, f_g3, _ = kernel(kin, f_l, k_l, tangent=False)
    np.testing.assert_array_equal(B3, B2)
    np.testing.assert_array_equal(f_g3, f_g)


@pytest.mark.parametrize("spin_scale", [1.2, 0.5, 1e-2, 1e-7])  # every branch of the logarithm; tiny angles
def test_kinematics_kernel_is_the_numpy_kinematics(spin_scale):
    # reference: pcslab.fem.corotational.kinematics with pcslab.fem.rotations.log_so3 (NumPy)
    from pcslab.fem.corotational import compiled_kinematics

    m = pl.Model(
        pl.mesh_lattice(pl.lattice("kelvin", 110.0, 2), 2), pl.CircularSection(2.95), pl.LinearElastic(5.28, 0.3)
    )
    ref = CorotationalElements.from_properties(m.elements, m.properties)
    rng = np.random.default_rng(3)
    U = rng.normal(scale=2.0, size=(m.n_nodes, 3))
    Rn = exp_so3(rng.normal(scale=spin_scale, size=(m.n_nodes, 3)))
    expected = kinematics(*element_state(ref, m.nodes, U, Rn), ref.l0)
    got = compiled_kinematics(ref, m.nodes, U, Rn)
    assert set(got) == set(expected)
    for name, value in expected.items():
        np.testing.assert_allclose(
            got[name], value, rtol=0, atol=1e-13 * max(np.abs(value).max(), 1e-300), err_msg=name
        )


def test_kinematics_kernel_near_a_half_turn():
    # end rotations of almost pi relative to the chord (the logarithm's hardest case): the rotation
    # vector is recovered from exp (pcslab.fem.rotations.exp_so3) to round-off
    from pcslab.fem.corotational_kernel import _log_so3

    rng = np.random.default_rng(4)
    axes = rng.normal(size=(50, 3))
    axes /= np.linalg.norm(axes, axis=1)[:, None]
    theta = axes * (np.pi - 10.0 ** rng.uniform(-8, -2, size=(50, 1)))
    out = np.zeros(3)
    for t, R in zip(theta, exp_so3(theta)):
        _log_so3(R, out)
        np.testing.assert_allclose(out, t, rtol=0, atol=1e-7)
