"""The ``solver`` key: the iterative solver by name, and by ``auto`` where a factorisation would
not fit; its answers against the factorisation's."""

import json

import numpy as np
import pytest

from pcslab.cli.main import main

TINY = ["--cells", "2", "--cell-count", "20", "--cell-space-radius-um", "100", "--fine-divisions", "2", "--no-plot"]


def summary(out):
    return json.loads((out / "summary.json").read_text())


def test_cells_with_the_iterative_solver_agree_with_the_factorisation(tmp_path):
    assert main(["cells", *TINY, "--out", str(tmp_path / "d")]) == 0
    assert main(["cells", *TINY, "--solver", "amg", "--out", str(tmp_path / "a")]) == 0
    d, a = summary(tmp_path / "d"), summary(tmp_path / "a")
    assert a["solver_used"] == "amg" and d["solver_used"] != "amg" and a["solver_iterations"] > 0
    # CG to a 1e-10 relative residual: k_ce and %AC as the factorisation's to ~1e-7
    for key in ("k_ce_median_N_per_m", "k_ce_geomean_N_per_m", "percent_area_contraction"):
        np.testing.assert_allclose(a[key], d[key], rtol=1e-6)


def test_compression_with_the_iterative_solver(tmp_path):
    assert main(["compress", "--cells", "2", "--no-plot", "--out", str(tmp_path / "d")]) == 0
    assert main(["compress", "--cells", "2", "--solver", "amg", "--no-plot", "--out", str(tmp_path / "a")]) == 0
    d, a = summary(tmp_path / "d"), summary(tmp_path / "a")
    assert a["solver_used"] == "amg"
    np.testing.assert_allclose(a["E_star_Pa"], d["E_star_Pa"], rtol=1e-8)


def test_auto_takes_the_iterative_solver_where_a_factorisation_would_not_fit(tmp_path, monkeypatch):
    # a memory cap between the two estimates of pcslab.sizing for this specimen
    from pcslab.sizing import estimate

    direct = estimate("kelvin", 6, 1, solve="linear").peak_bytes
    iterative = estimate("kelvin", 6, 1, solve="linear", solver="amg").peak_bytes
    assert iterative < direct
    monkeypatch.setenv("PCSLAB_MEMORY_LIMIT_GB", str(0.5 * (direct + iterative) / 2**30))
    assert main(["compress", "--cells", "6", "--steps", "1", "--no-plot", "--out", str(tmp_path / "o")]) == 0
    assert summary(tmp_path / "o")["solver_used"] == "amg"
    monkeypatch.setenv("PCSLAB_MEMORY_LIMIT_GB", str(0.5 * (direct + iterative) / 2**30))
    assert (
        main(
            [
                "compress",
                "--cells",
                "6",
                "--steps",
                "1",
                "--solver",
                "direct",
                "--no-plot",
                "--out",
                str(tmp_path / "p"),
            ]
        )
        == 2
    )


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--solver", "bogus"], "unknown solver 'bogus'"),
        (["--solver", "amg", "--formulation", "corotational"], "solver 'amg' solves the symmetric systems"),
    ],
)
def test_solver_mistakes(tmp_path, capsys, argv, message):
    assert main(["cells", *TINY, *argv, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_size_effect_takes_the_solver_key(tmp_path):
    import pandas as pd

    args = ["size-effect", "--sizes", "2", "3"]
    assert main([*args, "--out", str(tmp_path / "d")]) == 0
    assert main([*args, "--solver", "amg", "--out", str(tmp_path / "a")]) == 0
    d = pd.read_csv(tmp_path / "d" / "size_effect.csv")
    a = pd.read_csv(tmp_path / "a" / "size_effect.csv")
    assert set(a["solver_used"]) == {"amg"} and "amg" not in set(d["solver_used"])
    np.testing.assert_allclose(a["E_star_Pa"], d["E_star_Pa"], rtol=1e-6)


def test_auto_takes_the_iterative_solver_where_it_is_predicted_faster(tmp_path, monkeypatch):
    from pcslab import sizing

    monkeypatch.setattr(sizing, "DIRECT_FACTOR_S", 1e6)  # a factorisation predicted to take days
    assert main(["compress", "--cells", "2", "--steps", "2", "--no-plot", "--out", str(tmp_path / "o")]) == 0
    s = summary(tmp_path / "o")
    assert s["solver_used"] == "amg" and "predicted faster" in s["solver_reason"]
    monkeypatch.undo()
    assert main(["compress", "--cells", "2", "--steps", "2", "--no-plot", "--out", str(tmp_path / "q")]) == 0
    assert summary(tmp_path / "q")["solver_reason"].startswith("auto: direct")


def _system(backend, cells=3):
    import pcslab as pl
    from pcslab.studies.specimens import full_specimen, plate_supports

    model = pl.Model(
        pl.mesh_lattice(pl.kelvin_lattice(pore_size_um=110.0, cells=cells), divisions=2),
        pl.CircularSection(2.95),
        pl.LinearElastic(E_MPa=5.28, nu=0.3),
    )
    spec = full_specimen(model, "y")
    return spec, pl.LinearSystem(spec.model, plate_supports(spec, "frictionless", 1.0), backend=backend)


def test_iterative_solver_many_load_cases_one_hierarchy():
    # strain levels (one prescribed field scaled) are one CG solve; independent loads one each
    spec, amg = _system("amg")
    _, direct = _system("auto")
    n = spec.model.n_dofs
    rng = np.random.default_rng(0)
    F = np.zeros((n, 3))
    F[rng.choice(n, 40, replace=False), 1] = rng.normal(size=40) * 1e-3
    F[rng.choice(n, 40, replace=False), 2] = rng.normal(size=40) * 1e-6  # a much smaller case, kept as exactly
    scales = np.array([0.5, 1.0, 0.0])
    Ua, _Ra = amg.solve_many(F, prescribed_scale=scales)
    Ud, _Rd = direct.solve_many(F, prescribed_scale=scales)
    for j in range(3):
        np.testing.assert_allclose(Ua[:, j], Ud[:, j], rtol=0, atol=1e-6 * np.abs(Ud[:, j]).max())
    ten = amg.factor
    before = len(ten.iterations)
    amg.solve_many(np.zeros((n, 10)), prescribed_scale=np.linspace(0.1, 1.0, 10))
    assert len(ten.iterations) == before + 1


def test_independent_columns_recombine_exactly():
    from pcslab.fem.linalg.krylov import independent_columns

    rng = np.random.default_rng(1)
    a, b = rng.normal(size=(50, 1)), rng.normal(size=(50, 1))
    B = np.hstack([a, 2 * a, a - 1e-7 * b, np.zeros((50, 1)), 1e-9 * b])
    basis, coefficients = independent_columns(B)
    assert basis.shape[1] == 2
    np.testing.assert_allclose(basis @ coefficients, B, rtol=0, atol=1e-13 * np.abs(B).max())
    np.testing.assert_allclose((basis @ coefficients)[:, 4], B[:, 4], rtol=1e-10)


def test_nodal_and_per_dof_aggregation_agree():
    # the block-6 hierarchy (constrained dofs as identity rows) and the per-dof one solve alike
    from pcslab.fem.linalg.amg import AMGSolver

    _, system = _system("amg")
    near = system._near_null("amg")
    b = -(system.K_fp @ system.fixed_values)
    x_nodal = system.factor.solve(b)
    x_dof = AMGSolver(system.K_ff, near.modes).solve(b)
    np.testing.assert_allclose(x_dof, x_nodal, rtol=0, atol=1e-7 * np.abs(x_nodal).max())


def test_cg_from_a_start_needs_no_iteration_at_the_answer_and_converges_from_elsewhere():
    import scipy.sparse as sp

    from pcslab.fem.linalg.krylov import pcg

    n = 50  # the 1-D Laplacian, SPD; its solution by a factorisation is the reference
    A = sp.diags([-np.ones(n - 1), 2 * np.ones(n), -np.ones(n - 1)], [-1, 0, 1]).tocsr()
    b = np.linspace(1.0, 2.0, n)
    x = np.linalg.solve(A.toarray(), b)
    assert pcg(A, b, lambda r: r, 1e-10, 500, x0=x).iterations == 0
    result = pcg(A, b, lambda r: r / 2.0, 1e-10, 500, x0=x + 0.1)
    assert 0 < result.iterations <= n
    np.testing.assert_allclose(result.x, x, rtol=1e-8)
