"""The distributed solver: PETSc's CG + GAMG, serial and on two MPI ranks, against the direct one.

Tests that need petsc4py or mpiexec skip with a reason where they are missing, unless
``PCSLAB_REQUIRE_MPI=1`` (CI, after ``make mpi``): then they fail.
"""

import importlib.util
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import scipy.sparse as sp

import pcslab
from pcslab.cli.main import main
from pcslab.errors import InputError

REQUIRED = os.environ.get("PCSLAB_REQUIRE_MPI") == "1"
#: a Kelvin block (Ps 110, t 2.95, Es 5.28) whose faces carry struts with held interior nodes
BLOCK = [
    "--cell",
    "kelvin",
    "--pore-size-um",
    "110",
    "--strut-thickness-um",
    "2.95",
    "--strut-modulus-mpa",
    "5.28",
    "--cells",
    "4",
    "--divisions",
    "3",
    "--strain",
    "0.02",
    "--steps",
    "4",
]


def need(found: bool, what: str) -> None:
    if not found:
        if REQUIRED:
            pytest.fail(f"{what} is missing, and PCSLAB_REQUIRE_MPI=1 requires it (make mpi)")
        pytest.skip(f"{what} is not installed (make mpi)")


@pytest.fixture
def petsc4py():
    need(importlib.util.find_spec("petsc4py") is not None, "petsc4py")


def block_model(cells=4, divisions=3):
    import pcslab as pl

    lattice = pl.kelvin_lattice(pore_size_um=110, cells=cells)
    return pl.Model(
        pl.mesh_lattice(lattice, divisions=divisions), pl.CircularSection(2.95), pl.LinearElastic(E_MPa=5.28, nu=0.3)
    )


def test_span_is_an_orthonormal_basis_of_the_columns(rng):
    from pcslab.fem.linalg.petsc import span

    a = rng.standard_normal((50, 2))
    B = np.column_stack([a[:, 0], 3 * a[:, 0], a[:, 1], a[:, 0] - 2 * a[:, 1]])  # rank 2
    Q, R = span(B, lambda X, Y: X.T @ Y)
    assert Q.shape == (50, 2) and R.shape == (2, 4)
    np.testing.assert_allclose(Q.T @ Q, np.eye(2), atol=1e-14)
    np.testing.assert_allclose(Q @ R, B, rtol=0, atol=1e-13)


def test_slabs_split_the_vertices_evenly(rng):
    from pcslab.fem.partition import ownership_order, slab_owners

    points = rng.uniform(0, [100, 400, 50], (1000, 3))
    owner = slab_owners(points, np.ones(1000, bool), 4)
    assert np.bincount(owner).tolist() == [250] * 4
    y = points[:, 1]  # the longest axis: slabs across it
    assert all(y[owner == r].max() <= y[owner == r + 1].min() for r in range(3))
    order, starts = ownership_order(owner, 4)
    assert starts.tolist() == [0, 250, 500, 750, 1000] and np.all(np.diff(owner[order]) >= 0)


def test_missing_petsc4py_is_one_line_saying_how_to_install(monkeypatch, tmp_path, capsys):
    monkeypatch.setitem(sys.modules, "petsc4py", None)  # import petsc4py now raises ImportError
    from pcslab.fem.linalg.petsc import petsc

    with pytest.raises(InputError, match=r"needs petsc4py.*make mpi.*pip install -e \"\.\[mpi\]\""):
        petsc()
    assert main(["compress", "--cells", "2", "--solver", "petsc", "--no-plot", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "solver 'petsc' needs petsc4py" in err and "make mpi" in err and err.count("\n") == 1


def test_rigid_body_modes_are_the_null_space_of_the_unconstrained_matrix():
    from pcslab.fem.checks import rigid_body_modes
    from pcslab.fem.condense import reduction
    from pcslab.fem.distributed import rank_rows
    from pcslab.studies.specimens import full_specimen, plate_supports

    model = block_model(3)
    red = reduction(model, np.zeros(0, dtype=np.int64))
    nodes = model.nodes[red.retained]
    B = rigid_body_modes(nodes, nodes.mean(axis=0))
    scale = abs(red.K).max() * np.abs(B).max()
    assert np.abs(red.K @ B).max() < 1e-12 * scale
    # the rows two ranks assemble, each only its slab's elements and struts: together the whole
    # matrix of the supported specimen (whose plate struts keep their interior nodes), renumbered
    spec = full_specimen(model, "y")
    fixed, _ = plate_supports(spec, "rough", 1.0).resolved(spec.model.n_dofs)
    whole = reduction(spec.model, fixed)
    shares = [rank_rows(spec.model, fixed, True, 2, r) for r in (0, 1)]
    assert np.array_equal(shares[0].dof_of, shares[1].dof_of) and 0 < shares[0].rows.shape[0] < whole.K.shape[0]
    K = sp.vstack([s.rows for s in shares]).tocsr()
    dof_of = shares[0].dof_of
    assert abs(K - whole.K[dof_of][:, dof_of]).max() <= 1e-14 * abs(whole.K).max()
    nodes = spec.model.nodes[whole.retained]
    B = rigid_body_modes(nodes, nodes.mean(axis=0))[dof_of]
    assert len(B) > len(red.K.indptr) - 1 and np.abs(K @ B).max() < 1e-12 * scale


def test_petsc_equals_the_direct_solver(petsc4py):
    from pcslab.studies.compression import compression

    model = block_model()
    for specimen, plate in (("full", "rough"), ("eighth", "frictionless")):
        direct = compression(model, specimen, plate, 0.02, steps=4, solver="direct")
        it = compression(model, specimen, plate, 0.02, steps=4, solver="petsc")
        s = it.summary()
        assert s["solver_used"] == "petsc" and s["solver_iterations"] > 0
        assert s["solver_relative_residual"] <= 10 * s["solver_tolerance"]
        assert s["solver_near_null_space"] == "coordinates" and s["mpi_ranks"] == 1
        np.testing.assert_allclose(it.E_star_Pa, direct.E_star_Pa, rtol=1e-6)
        np.testing.assert_allclose(it.stress_Pa, direct.stress_Pa, rtol=1e-6, atol=1e-9 * direct.stress_Pa.max())
        u, u0 = it.solution.u, direct.solution.u
        np.testing.assert_allclose(u, u0, rtol=0, atol=1e-6 * np.abs(u0).max())


def test_the_registry_backend_with_explicit_modes(petsc4py):
    from pcslab.fem.linear import LinearSystem
    from pcslab.studies.specimens import full_specimen, plate_supports

    spec = full_specimen(block_model(3), "y")
    bc = plate_supports(spec, "rough", 1.0)
    u0 = LinearSystem(spec.model, bc, backend="direct").solve().u
    system = LinearSystem(spec.model, bc, backend="petsc")
    u = system.solve().u
    assert system.solver_summary()["solver_near_null_space"] == "modes"
    np.testing.assert_allclose(u, u0, rtol=0, atol=1e-6 * np.abs(u0).max())


def test_two_ranks_give_the_serial_answer(petsc4py, tmp_path):
    mpiexec = shutil.which("mpiexec")
    need(mpiexec is not None, "mpiexec")
    serial, parallel = tmp_path / "serial", tmp_path / "two"
    assert main(["compress", *BLOCK, "--solver", "petsc", "--out", str(serial)]) == 0
    env = {**os.environ, "PYTHONPATH": str(Path(pcslab.__file__).parents[1])}
    run = subprocess.run(
        [
            mpiexec,
            "-n",
            "2",
            sys.executable,
            "-m",
            "pcslab.cli.main",
            "compress",
            *BLOCK,
            "--solver",
            "petsc",
            "--out",
            str(parallel),
        ],
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert run.returncode == 0, run.stderr
    assert run.stdout.count("E* = ") == 1 and not run.stderr  # rank 0 speaks, the other is silent
    s, p = (json.loads((d / "summary.json").read_text()) for d in (serial, parallel))
    assert p["mpi_ranks"] == 2 and s["mpi_ranks"] == 1
    for key in ("E_star_Pa", "poisson_ratio"):
        np.testing.assert_allclose(p[key], s[key], rtol=1e-6)
    import meshio

    u, u0 = (meshio.read(d / "deformed.vtu").point_data["displacement_um"] for d in (parallel, serial))
    np.testing.assert_allclose(u, u0, rtol=0, atol=1e-6 * np.abs(u0).max())
    assert sorted(x.name for x in parallel.iterdir()) == sorted(x.name for x in serial.iterdir())


def test_two_ranks_refused_output_directory_stops_both(petsc4py, tmp_path):
    mpiexec = shutil.which("mpiexec")
    need(mpiexec is not None, "mpiexec")
    out = tmp_path / "file"
    out.write_text("")
    env = {**os.environ, "PYTHONPATH": str(Path(pcslab.__file__).parents[1])}
    run = subprocess.run(
        [
            mpiexec,
            "-n",
            "2",
            sys.executable,
            "-m",
            "pcslab.cli.main",
            "compress",
            "--cells",
            "2",
            "--solver",
            "petsc",
            "--out",
            str(out),
        ],
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert run.returncode == 2 and run.stderr.count("is a file, not a directory") == 1


def test_cells_on_two_ranks(petsc4py, tmp_path):
    mpiexec = shutil.which("mpiexec")
    need(mpiexec is not None, "mpiexec")
    tiny = [
        "--cells",
        "2",
        "--cell-count",
        "20",
        "--cell-space-radius-um",
        "100",
        "--fine-divisions",
        "2",
        "--no-plot",
        "--solver",
        "petsc",
    ]
    assert main(["cells", *tiny, "--out", str(tmp_path / "one")]) == 0
    env = {**os.environ, "PYTHONPATH": str(Path(pcslab.__file__).parents[1])}
    run = subprocess.run(
        [mpiexec, "-n", "2", sys.executable, "-m", "pcslab.cli.main", "cells", *tiny, "--out", str(tmp_path / "two")],
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert run.returncode == 0, run.stderr
    one, two = (json.loads((tmp_path / d / "summary.json").read_text()) for d in ("one", "two"))
    assert (one["mpi_ranks"], two["mpi_ranks"], two["solver_used"]) == (1, 2, "petsc")
    for key in ("k_ce_median_N_per_m", "k_ce_geomean_N_per_m", "percent_area_contraction"):
        np.testing.assert_allclose(two[key], one[key], rtol=1e-6)
