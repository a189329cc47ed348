"""A culture over days: remodelling laws against closed forms, the static study, population growth,
time-step convergence, order independence, resuming bit for bit, and bad input."""

import numpy as np
import pandas as pd
import pytest

import pcslab as pl
from pcslab.studies.cells import CellsConfig, CellStudy
from pcslab.studies.culture import Culture, CultureConfig, run_culture
from pcslab.studies.culture.population import Population
from pcslab.studies.culture.remodelling import RestDeformation
from tests.fem_helpers import strut_model

#: a 3^3 Kelvin scaffold with 40 cells: a culture step in milliseconds
SMALL = {
    "cells": 3,
    "cell_space_radius_um": 150.0,
    "cell_count": 40,
    "max_separation_um": 60.0,
    "divisions": 2,
    "fine_divisions": 4,
}
STILL = {"hold_h": 1.0, "cycle_h": 1.0, "doubling_time_h": None, "migration_speed_um_per_h": 0.0}


def small(**keys) -> CultureConfig:
    return CultureConfig(**{**SMALL, **keys})


def steps(culture, n):
    state = culture.initial_state()
    us = []
    for _ in range(n):
        culture.step(state)
        us.append(state.u.copy())
    return state, us


# -- the remodelling laws on one strut (statically determinate: the closed forms are exact) --


def axial_strut(law, tau_h=10.0, band=0.0):
    model = strut_model([0, 0, 0], [100.0, 0, 0], divisions=4)
    end = int(np.argmax(model.nodes[:, 0]))
    system = pl.LinearSystem(model, pl.Constraints().fix([0]).fix([end], ["uy", "uz", "rx"]))
    f = pl.Loads().add([end], "ux", [0.05]).vector(model.n_dofs)  # 0.05 uN of tension
    return model, system, f, RestDeformation(model, law, tau_h, band)


def creep(law, n, dt=1.0, tau_h=10.0, band=0.0):
    model, system, f, rest = axial_strut(law, tau_h, band)
    tip, strains = [], []
    for _ in range(n):
        U, _ = system.solve_many((f + rest.loads())[:, None])
        tip.append(U[6 * int(np.argmax(model.nodes[:, 0])), 0])
        strains.append(rest.fibre_strain(U[:, 0]).max())
        rest.remodel(U[:, 0], dt)
    return np.array(tip), np.array(strains)


def test_a_maxwell_strut_under_constant_force_creeps_as_u_el_times_1_plus_t_over_tau():
    tip, _ = creep("maxwell", 30)
    t = np.arange(30) * 1.0
    # correspondence principle of a Maxwell body: u(t) = u_el (1 + t / tau), exact for the explicit
    # update under a constant load; u_el = F L / (E A)
    u_el = 0.05 * 100.0 / (5.0 * np.pi * 4.0**2 / 4)
    np.testing.assert_allclose(tip, u_el * (1 + t / 10.0), rtol=1e-9)


def test_a_deadband_strut_under_constant_force_creeps_only_beyond_the_band():
    eps0 = 0.05 / (5.0 * np.pi * 4.0**2 / 4)  # F / (E A): force control fixes the elastic strain
    u_el = eps0 * 100.0
    t = np.arange(30) * 1.0
    for band in (0.3 * eps0, 2.0 * eps0):
        tip, strain = creep("deadband", 30, band=band)
        # u(t) = u_el (1 + (1 - band / eps) t / tau) beyond the band, u_el within it
        rate = max(0.0, 1 - band / eps0)
        np.testing.assert_allclose(tip, u_el * (1 + rate * t / 10.0), rtol=1e-9)
        np.testing.assert_allclose(strain, eps0, rtol=1e-9)


def test_a_deadband_strut_held_stretched_relaxes_to_the_band_and_stops():
    # displacement control (stress relaxation): only the part beyond the band relaxes, so
    # eps_n = band + (eps0 - band) (1 - dt / tau)^n, and the strut stops at the band
    model = strut_model([0, 0, 0], [100.0, 0, 0], divisions=4)
    end = int(np.argmax(model.nodes[:, 0]))
    bc = pl.Constraints().fix([0]).fix([end], ["uy", "uz", "rx"]).prescribe([end], ["ux"], 0.1)
    system = pl.LinearSystem(model, bc)
    eps0, band = 0.1 / 100.0, 0.0003
    rest = RestDeformation(model, "deadband", 10.0, band)
    strain = []
    for _ in range(200):
        U, _ = system.solve_many(rest.loads()[:, None])
        strain.append(rest.fibre_strain(U[:, 0]).max())
        rest.remodel(U[:, 0], 1.0)
    expected = band + (eps0 - band) * (1 - 0.1) ** np.arange(200)
    np.testing.assert_allclose(strain, expected, rtol=1e-9)


def test_no_remodelling_leaves_the_strut_elastic():
    tip, _ = creep("none", 5)
    np.testing.assert_allclose(tip, tip[0], rtol=1e-12)


def test_rest_loads_of_a_rigid_rest_motion_vanish():
    # a rest deformation that is a rigid motion of the element stores no force
    model, _, _, rest = axial_strut("maxwell")
    rng = np.random.default_rng(0)
    w, c = rng.normal(size=3) * 1e-3, rng.normal(size=3)
    x = model.nodes
    u = np.zeros((model.n_nodes, 6))
    u[:, :3] = c + np.cross(w, x)
    u[:, 3:] = w
    rest.d = rest.elastic(u.ravel()) * 0 + rest.elastic(u.ravel())  # d = T u_e
    np.testing.assert_allclose(rest.loads(), 0.0, atol=1e-12)


# -- the lattice --


def test_one_contraction_with_remodelling_off_is_the_static_study():
    for supports in ("free-floating", "fixed-z-faces"):
        cfg = small(remodelling="none", supports=supports, **STILL)
        culture = Culture(cfg)
        state = culture.initial_state()
        row = culture.step(state)
        static = CellStudy(CellsConfig(**{**SMALL, "supports": supports})).run([cfg.seed])[0].summary
        # the same placement (thesis Appendix A.4.1) on the same factorised scaffold
        assert row["active_cells"] == static["n_cells"]
        np.testing.assert_allclose(row["k_ce_median_N_per_m"], static["k_ce_median_N_per_m"], rtol=1e-10)
        np.testing.assert_allclose(
            row["percent_area_contraction"], static["percent_area_contraction"], rtol=1e-9, atol=1e-13
        )
        np.testing.assert_allclose(row["percent_volume_contraction"], static["percent_volume_contraction"], rtol=1e-9)


def test_without_remodelling_nothing_stays_once_every_cell_has_let_go():
    for law, stays in (("none", False), ("maxwell", True)):
        culture = Culture(small(remodelling=law, steps_per_cycle=2, **({"tau_h": 2.0} if law != "none" else {})))
        state, us = steps(culture, 8)
        state.population.attached[:] = False  # every cell lets go
        state.population.last_active[:] = True  # and does not take hold again this step
        culture.step(state)
        size = np.abs(np.concatenate(us)).max()
        if stays:
            assert np.abs(state.u).max() > 0.1 * size  # remodelled: part of the deformation stays
        else:
            np.testing.assert_allclose(state.u, 0.0, atol=1e-10 * size)  # back at the reference


def test_a_maxwell_lattice_under_cells_that_never_let_go_creeps_linearly():
    culture = Culture(small(remodelling="maxwell", tau_h=5.0, steps_per_cycle=2, **STILL))
    _, us = steps(culture, 12)
    t = np.arange(12) * 0.5
    # correspondence principle: u(t) = u_el (1 + t / tau) for uniform Maxwell remodelling
    np.testing.assert_allclose(np.array(us), np.outer(1 + t / 5.0, us[0]), rtol=1e-8, atol=1e-12 * np.abs(us[0]).max())


def test_the_deadband_culture_converges_as_the_time_step_is_refined():
    final = []
    for per_cycle in (1, 2, 4, 8):
        cfg = small(
            remodelling="deadband",
            deadband_strain=0.002,
            tau_h=8.0,
            steps_per_cycle=per_cycle,
            days=0.5,
            **{**STILL, "cycle_h": 4.0, "hold_h": 4.0},
        )
        culture = Culture(cfg)
        state = culture.initial_state()
        for _ in range(cfg.n_steps):
            culture.step(state)
        final.append(state.u)
    errors = [np.abs(u - final[-1]).max() for u in final[:-1]]
    # explicit in time: first order, e(h) = C (h - h_finest), so against the run at h / 8 the
    # errors of h, h / 2, h / 4 stand as 7 : 3 : 1
    assert errors[0] > errors[1] > errors[2] > 0
    np.testing.assert_allclose(np.array(errors[:-1]) / np.array(errors[1:]), [7 / 3, 3.0], rtol=0.1)


def test_the_order_of_the_cells_does_not_matter():
    culture = Culture(small(remodelling="maxwell", **STILL))
    state = culture.initial_state()
    other = culture.initial_state()
    perm = np.random.default_rng(3).permutation(other.population.n)
    other.population = Population.from_arrays({k: v[perm] for k, v in other.population.arrays().items()})
    for _ in range(3):
        a, b = culture.step(state), culture.step(other)
    np.testing.assert_allclose(state.u, other.u, rtol=1e-10, atol=1e-12 * np.abs(state.u).max())
    np.testing.assert_allclose(a["k_ce_median_N_per_m"], b["k_ce_median_N_per_m"], rtol=1e-9)


def test_the_mean_cell_count_follows_exponential_and_logistic_growth():
    n0, dt, td, n = 200, 1.0, 10.0, 48
    counts = {"free": [], "capped": []}
    for seed in range(20):
        for kind, cap in (("free", np.inf), ("capped", 1000.0)):
            rng = np.random.default_rng(seed)
            pop = Population.seeded(_dummy_pairs(n0), np.eye(2, 3), 1.0, rng)
            for _ in range(n):
                pop.divide(dt, td, cap, 1.0, rng)
            counts[kind].append(pop.n)
    free = np.array(counts["free"])
    expected = n0 * 2 ** (n * dt / td)  # E[N] = N0 2^(t / T_d), exactly, in discrete steps
    # sampling error of the mean of a pure-birth process: sd(N) = sqrt(N0 e^rt (e^rt - 1))
    growth = 2 ** (n * dt / td)
    sem = np.sqrt(n0 * growth * (growth - 1)) / np.sqrt(len(free))
    assert abs(free.mean() - expected) < 4 * sem
    # logistic: K / (1 + (K / N0 - 1) e^(-rt)) with r = ln 2 / T_d (deterministic limit, N >> 1)
    r = np.log(2) / td
    logistic = 1000.0 / (1 + (1000.0 / n0 - 1) * np.exp(-r * n * dt))
    np.testing.assert_allclose(np.mean(counts["capped"]), logistic, rtol=0.03)


def _dummy_pairs(n):
    from pcslab.studies.cells import CellPairs

    return CellPairs(a=np.zeros(n, np.int64), b=np.ones(n, np.int64), force_uN=np.full(n, 0.025))


def test_uniform_seeding_spreads_the_cells_through_the_scaffold():
    spaces = Culture(small(cell_count=400)).initial_state().population
    uniform = Culture(small(cell_count=400, seeding="uniform")).initial_state().population
    centre, r = np.array(Culture(small()).study.spaces[0].center_um), 150.0
    inside = [np.mean(np.linalg.norm(p.body_um - centre, axis=1) < r) for p in (spaces, uniform)]
    assert inside[0] > 0.9 and inside[1] < 0.6  # the cell space holds them all, or about its share


def test_cells_attach_to_where_the_nodes_are_now_even_after_a_large_move_within_a_cycle():
    # The node search is kept through a cycle; once the nodes have moved far (here a rigid shift
    # of 3 separations) it must be renewed, or every cell's B is a node near where the struts were
    # and the attachment fails its distance check. A fresh search attaches every cell here, so the
    # culture's must too.
    from pcslab.studies.culture.run import SEARCH_DRIFT

    culture = Culture(small())
    state = culture.initial_state()
    x0 = culture.mesh.nodes
    sep = culture.cfg.max_separation_um
    assert culture.node_search(1, x0) is culture.node_search(2, x0 + 0.5 * SEARCH_DRIFT * sep)  # kept
    shifted = x0 + np.array([3.0 * sep, 0.0, 0.0])
    tree = culture.node_search(3, shifted)
    np.testing.assert_allclose(tree.data, shifted, rtol=0, atol=1e-12)
    pop = state.population
    pop.body_um += shifted[0] - x0[0]
    pop.attach(np.ones(pop.n, dtype=bool), shifted, sep, np.random.default_rng(0), tree=tree)
    assert pop.attached.all()
    np.testing.assert_allclose(np.linalg.norm(shifted[pop.b] - shifted[pop.a], axis=1), pop.L0_um, rtol=1e-12)
    assert (pop.L0_um <= sep).all() and (pop.a != pop.b).all()


def test_cells_cycle_asynchronously_and_the_default_capacity_slows_growth_at_day_10():
    cfg = small()
    assert cfg.capacity() == pytest.approx(40 * (1 + 2 ** (240 / 41)))
    culture = Culture(small(days=0.5))
    result = run_culture(culture)
    s = result.series
    fraction = (s["active_cells"] / s["cells"]).to_numpy()
    # about hold / cycle = 1/2 of the cells pull at any time (uniform phases)
    assert 0.3 < fraction.mean() < 0.7
    assert s["cells"].iloc[-1] >= 40 and (np.diff(s["cells"]) >= 0).all()


def test_same_seed_same_numbers_and_a_resumed_run_ends_bit_for_bit(tmp_path):
    cfg = small(days=0.25, snapshot_every_h=2.0)
    whole = run_culture(Culture(cfg), out=tmp_path / "a")
    again = run_culture(Culture(cfg))
    pd.testing.assert_frame_equal(whole.series, again.series, check_exact=True)
    part = run_culture(Culture(cfg), out=tmp_path / "b", stop_after_step=9)  # a run cut mid-cycle
    assert not part.summary["finished"]
    resumed = run_culture(Culture(cfg), out=tmp_path / "b")
    assert resumed.summary["resumed_at_step"] == 8  # the checkpoint of the last whole cycle
    pd.testing.assert_frame_equal(whole.series, resumed.series, check_exact=True)
    np.testing.assert_array_equal(whole.state.u, resumed.state.u)
    written = pd.read_csv(tmp_path / "b" / "culture.csv")
    assert len(written) == cfg.n_steps and written["time_h"].is_unique  # no duplicated rows
    other = small(days=0.25, tau_h=12.0)
    with pytest.raises(pl.InputError, match="another config"):
        run_culture(Culture(other), out=tmp_path / "b")


@pytest.mark.parametrize(
    "keys, message",
    [
        ({"hold_h": 2.0, "cycle_h": 1.0}, "hold_h 2.0 h is longer than cycle_h"),
        ({"tau_h": 0.0}, "tau_h"),
        ({"migration_speed_um_per_h": -1.0}, "migration_speed_um_per_h"),
        ({"doubling_time_h": -5.0}, "doubling_time_h"),
        ({"tau_h": 0.1}, "tau_h 0.1 h is shorter than the time step"),
        ({"contact": True}, "contact acts in large displacements only"),
    ],
)
def test_bad_culture_keys_are_refused_naming_the_key(keys, message):
    from pcslab.io.config import build_config

    with pytest.raises(pl.InputError, match=message):
        build_config(CultureConfig, {**SMALL, **keys})


TINY = [
    "--cells",
    "3",
    "--cell-space-radius-um",
    "150",
    "--cell-count",
    "40",
    "--max-separation-um",
    "60",
    "--divisions",
    "2",
    "--fine-divisions",
    "4",
]


@pytest.mark.parametrize(
    "flags, key",
    [
        (["--hold-h", "2", "--cycle-h", "1"], "hold_h"),
        (["--tau-h", "0"], "tau_h"),
        (["--doubling-time-h", "-1"], "doubling_time_h"),
        (["--remodelling", "plastic"], "remodelling"),
        (["--contact"], "contact acts in large displacements only"),
    ],
)
def test_the_command_refuses_bad_keys_in_one_line(tmp_path, capsys, flags, key):
    from pcslab.cli.main import main

    try:
        rc = main(["culture", *TINY, *flags, "--out", str(tmp_path / "x")])
    except SystemExit as stop:  # argparse's own refusal of a choice
        rc = stop.code
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert rc == 2 and "Traceback" not in err and len(lines) == 1 and key in lines[0], err


def test_killed_with_sigkill_and_started_again_it_ends_as_an_uninterrupted_run(tmp_path):
    import os
    import signal
    import subprocess
    import sys
    import time

    command = [sys.executable, "-m", "pcslab.cli.main", "-q", "culture", *TINY, "--days", "3", "--no-plot"]
    out = tmp_path / "killed"
    proc = subprocess.Popen(
        [*command, "--out", str(out)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True
    )
    checkpoint = out / ".culture-checkpoint.npz"
    deadline = time.time() + 120
    while time.time() < deadline and not checkpoint.exists():
        time.sleep(0.005)
    time.sleep(0.3)  # some cycles in
    assert proc.poll() is None  # still running: killed mid-culture
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    cut = pd.read_csv(out / "culture.csv")
    assert 0 < len(cut) < 288
    assert subprocess.run([*command, "--out", str(out)], capture_output=True, check=False).returncode == 0
    clean = tmp_path / "clean"
    assert subprocess.run([*command, "--out", str(clean)], capture_output=True, check=False).returncode == 0
    resumed, whole = pd.read_parquet(out / "culture.parquet"), pd.read_parquet(clean / "culture.parquet")
    assert len(whole) == 288
    pd.testing.assert_frame_equal(resumed, whole, check_exact=True)
    summary = __import__("json").loads((out / "summary.json").read_text())
    assert summary["resumed_at_step"] > 0 and summary["finished"]


def test_the_first_contraction_of_a_free_floating_scaffold_is_bettis():
    from pcslab.studies.periodic import PeriodicCell

    cfg = CultureConfig(
        cells=5, cell_space_radius_um=150.0, cell_count=200, remodelling="none", divisions=2, fine_divisions=4, **STILL
    )
    culture = Culture(cfg)
    state = culture.initial_state()
    row = culture.step(state)
    FL = (cfg.cell_force_nn * 1e-3 * state.population.L0_um).sum()  # sum F L0, uN um
    V = np.prod(culture.mesh.nodes.max(axis=0) - culture.mesh.nodes.min(axis=0))
    unit = pl.Model(
        pl.mesh_lattice(pl.kelvin_lattice(cfg.pore_size_um, 1), cfg.divisions),
        pl.CircularSection(cfg.strut_thickness_um),
        pl.LinearElastic(cfg.strut_modulus_mpa, cfg.poisson_ratio),
    )
    K = PeriodicCell(unit).elastic_constants()["K_Pa"] * 1e-6  # MPa = uN / um^2
    # Betti's theorem with a uniform pressure as the second load: dV / V = sum(F L0) / (3 K* V) for
    # an effective medium of the periodic lattice's bulk modulus; the finite 5^3 lattice (its
    # surface layer, the box's face-displacement volume) is 1.6 % off (7^3: 2.1 %, the other way)
    np.testing.assert_allclose(row["percent_volume_contraction"], FL / (3 * K * V) * 100, rtol=0.03)


# -- large displacements --


def _translations(n_nodes: int) -> np.ndarray:
    """The translation dofs of ``n_nodes`` nodes, in order."""
    return (6 * np.arange(n_nodes)[:, None] + np.arange(3)).ravel()


def _translation_differences(residual, U: np.ndarray, h: float) -> np.ndarray:
    """``d residual / d translations`` of ``residual(U)`` by central differences, one column per
    translation dof in the order of :func:`_translations`."""
    columns = []
    for node, axis in np.ndindex(*U.shape):
        up, down = U.copy(), U.copy()
        up[node, axis] += h
        down[node, axis] -= h
        columns.append((residual(up) - residual(down)) / (2 * h))
    return np.stack(columns, axis=1)


def test_the_cell_tension_tangent_is_the_derivative_of_its_residual():
    from pcslab.fem.cell_tension import CellTension, Pulls

    rng = np.random.default_rng(4)
    X = rng.normal(size=(5, 3)) * 20
    term = CellTension(X)
    term.step_to(Pulls([0, 1, 3], [2, 4, 2], [0.025, 0.01, 0.04]))
    term.step_to(Pulls([0, 3], [4, 1], [0.02, 0.03]))
    U = rng.normal(size=(5, 3))
    for lam in (1.0, 0.3):
        K = term.tangent(U, None, lam).toarray()
        np.testing.assert_allclose(K, K.T, atol=1e-15)  # conservative: the Hessian of sum F l
        fd = _translation_differences(lambda V, lam=lam: term.residual(V, None, lam), U, 1e-6)
        np.testing.assert_allclose(K[:, _translations(5)], fd, atol=1e-9)
    r = term.residual(U, None, 1.0).reshape(5, 6)
    np.testing.assert_allclose(r[:, :3].sum(axis=0), 0.0, atol=1e-15)  # self-equilibrated
    # one sparsity pattern at every load factor of a time step (so one factorisation analysis):
    # at 1 the pulls of before are explicit zeros, and the values are after's alone
    half, whole = term.tangent(U, None, 0.5), term.tangent(U, None, 1.0)
    np.testing.assert_array_equal(half.indptr, whole.indptr)
    np.testing.assert_array_equal(half.indices, whole.indices)
    np.testing.assert_array_equal(whole.toarray(), term.after.tangent(X, U, term.n_dofs).toarray())


@pytest.mark.parametrize("span_um", [2.0, 0.5, 0.0])
def test_a_pull_shorter_than_its_shortest_span_is_a_spring_with_a_consistent_tangent(span_um):
    # below the shortest span (3 um here) the pull is F d / s, a spring to zero length: its tangent
    # (F / s) I is the derivative of the residual, there and at the cable side; the force at the
    # shortest span is F on both sides (the potential is C1), and at zero span it is zero
    from pcslab.fem.cell_tension import Pulls

    F, s = 0.04, 3.0
    X = np.array([[0.0, 0.0, 0.0], [span_um, 0.0, 0.0], [0.0, 5.0, 0.0]])
    pulls = Pulls([0, 0], [1, 2], [F, F], shortest_um=s)
    U = np.zeros((3, 3))
    r = pulls.residual(X, U, 18).reshape(3, 6)
    np.testing.assert_allclose(r[1, :3], [F * span_um / s, 0, 0], atol=1e-15)  # at B: pulled towards A
    K = pulls.tangent(X, U, 18).toarray()
    np.testing.assert_allclose(K, K.T, atol=1e-15)
    fd = _translation_differences(lambda V: pulls.residual(X, V, 18), U, 1e-7)
    np.testing.assert_allclose(K[:, _translations(3)], fd, atol=1e-8)
    at_s = [
        Pulls([0], [1], [F], shortest_um=s).residual(np.array([[0.0, 0, 0], [s + e, 0, 0]]), np.zeros((2, 3)), 12)[6]
        for e in (-1e-9, 1e-9)
    ]
    np.testing.assert_allclose(at_s, [F, F], rtol=1e-8)


@pytest.mark.parametrize("force_uN", [1.0, 5.0])
def test_a_cell_pulling_two_bars_together_rests_where_they_hold_it(force_uN):
    # two collinear bars, L = 100 um, fixed at their far ends, their free ends g0 = 10 um apart and
    # pulled together by one cell (axial only: the corotational bar is exact for N = EA (l - l0) /
    # l0, each a spring k = EA / L). At 1 uN the cable holds: each end moves F / k, the span is
    # g0 - 2 F / k = 4.3 um. At 5 uN a constant force would pull the ends onto each other and
    # through (no equilibrium); below the shortest span s = 3 um it is a spring F l / s, which rests
    # at l = k g0 / (2 F / s + k) = 0.96 um
    from pcslab.fem.cell_tension import CellTension, Pulls
    from pcslab.fem.nonlinear import CorotationalProblem

    L, g0, D, s = 100.0, 10.0, 3.0, 3.0
    pts = np.array([[-g0 / 2 - L, 0, 0], [-g0 / 2, 0, 0], [g0 / 2, 0, 0], [g0 / 2 + L, 0, 0]])
    model = pl.Model(
        pl.mesh_lattice(pl.custom_lattice(pts, [[0, 1], [2, 3]]), 1), pl.CircularSection(D), pl.LinearElastic(5.0, 0.3)
    )
    bc = pl.Constraints().fix([0, 3]).fix([1, 2], ["uy", "uz", "rx", "ry", "rz"])
    tension = CellTension(model.nodes)
    tension.step_to(Pulls([1], [2], [force_uN], shortest_um=s))
    p = CorotationalProblem(model, bc, contributions=(tension,))
    res = p.solve(steps=4)
    assert res.success, res.message
    k = 5.0 * np.pi * D**2 / 4 / L
    span = g0 - 2 * force_uN / k if g0 - 2 * force_uN / k >= s else k * g0 / (2 * force_uN / s + k)
    tips = model.nodes[[1, 2], 0] + p.U[[1, 2], 0]
    np.testing.assert_allclose(tips[1] - tips[0], span, rtol=1e-6)


def test_corotational_cells_at_small_forces_are_the_linear_ones():
    # the first step (the static study's placement) in large displacements tends to the linear
    # one as the force does, with a difference of second order: relative to the answer it scales
    # with the force (the contraction, a cancellation of face displacements, is the most sensitive)
    gap = {}
    for force in (0.01, 0.1):
        keys = {**STILL, "cell_force_nn": force, "remodelling": "none"}
        rows = {}
        for formulation in ("linear", "corotational"):
            culture = Culture(small(formulation=formulation, **keys))
            rows[formulation] = culture.step(culture.initial_state())
        gap[force] = {
            k: rows["corotational"][k] / rows["linear"][k] - 1
            for k in ("k_ce_median_N_per_m", "percent_volume_contraction", "max_displacement_um")
        }
    for key, small_gap in gap[0.01].items():
        assert abs(small_gap) < 3e-3, (key, small_gap)
    for key in ("k_ce_median_N_per_m", "percent_volume_contraction"):
        np.testing.assert_allclose(gap[0.1][key] / gap[0.01][key], 10.0, rtol=0.05)


def test_corotational_maxwell_creep_follows_the_linear_closed_form_at_small_forces():
    keys = {**STILL, "cell_force_nn": 0.1, "remodelling": "maxwell", "tau_h": 5.0, "steps_per_cycle": 2}
    culture = Culture(small(formulation="corotational", **keys))
    _, us = steps(culture, 6)
    t = np.arange(6) * 0.5
    # the rest local deformations creep as the linear rest deformations: u(t) = u_el (1 + t / tau),
    # to second order in the displacements (4e-3 of the largest at 1 nN, 4e-4 at 0.1 nN)
    scale = np.abs(us[-1]).max()
    np.testing.assert_allclose(np.array(us), np.outer(1 + t / 5.0, us[0]), rtol=0, atol=1e-3 * scale)


def test_corotational_free_floating_cells_leave_the_three_two_one_supports_unloaded():
    culture = Culture(small(formulation="corotational", cell_force_nn=50.0, **STILL))
    state = culture.initial_state()
    culture.step(state)
    reactions = culture.mechanics.problem.reactions()
    # the follower pulls are self-equilibrated in the deformed geometry: nothing reaches the supports
    assert np.abs(reactions).max() < 1e-4 * 50e-3  # Newton stops at 1e-8 of the force per dof
    assert state.u.any()


def test_corotational_without_remodelling_nothing_stays_and_resuming_is_bit_for_bit(tmp_path):
    culture = Culture(small(formulation="corotational", remodelling="none", steps_per_cycle=2, days=0.25))
    state, us = steps(culture, 4)
    state.population.attached[:] = False
    state.population.last_active[:] = True
    culture.step(state)
    np.testing.assert_allclose(state.u, 0.0, atol=1e-8 * np.abs(np.concatenate(us)).max())

    cfg = small(formulation="corotational", remodelling="deadband", deadband_strain=0.001, days=0.125)
    whole = run_culture(Culture(cfg), out=tmp_path / "a")
    run_culture(Culture(cfg), out=tmp_path / "b", stop_after_step=6)
    resumed = run_culture(Culture(cfg), out=tmp_path / "b")
    assert resumed.summary["resumed_at_step"] == 4
    pd.testing.assert_frame_equal(whole.series, resumed.series, check_exact=True)
    assert whole.summary["newton_iterations"] > 0
    # the solves' counts are the whole culture's, not the resumed part's (found in review)
    for key in ("newton_iterations", "load_steps", "stabilised_steps", "raised_stabilisation_steps"):
        assert resumed.summary[key] == whole.summary[key], key
    assert resumed.summary["largest_stabilisation"] == whole.summary["largest_stabilisation"]


def test_corotational_cells_that_fold_struts_onto_each_other_touch_and_resume_bit_for_bit(tmp_path):
    # 30 cells of 100 nN through a 2^3 scaffold fold struts onto one another from the first pull:
    # with contact, no two axes come closer than 0.95 of the diameter at any step, and a run
    # stopped and resumed from its checkpoint (its contact state with it) ends as one that ran through
    keys = {"cells": 2, "divisions": 2, "fine_divisions": 4, "cell_count": 30, "cell_force_nn": 100.0}
    keys.update(seeding="uniform", max_separation_um=60.0, formulation="corotational", steps_per_cycle=1)
    cfg = CultureConfig(**keys, days=0.25, contact=True)
    whole = run_culture(Culture(cfg), out=tmp_path / "a")
    assert whole.summary["finished"] and (whole.series["strut_contact_pairs"] > 0).all()
    assert whole.series["closest_strut_axes_over_diameter"].min() > 0.95
    assert whole.summary["max_strut_penetration_over_diameter"] < 0.05
    # each time step's stabilisation is in the series: the default where a sub-step needed it, never
    # raised here, no end left under a raised one; a time step without it ends static
    assert set(whole.series["viscous_stabilisation"]) <= {0.0, 1e-3}
    assert whole.summary["time_steps_with_raised_stabilisation"] == 0 and not whole.series["unbalanced_end"].any()
    static = whole.series["viscous_stabilisation"] == 0.0
    assert static.any() and (whole.series.loc[static, "end_out_of_balance"] == 0.0).all()
    assert whole.summary["largest_end_out_of_balance"] >= 0.0
    run_culture(Culture(cfg), out=tmp_path / "b", stop_after_step=3)
    resumed = run_culture(Culture(cfg), out=tmp_path / "b")
    assert resumed.summary["resumed_at_step"] == 3
    pd.testing.assert_frame_equal(whole.series, resumed.series, check_exact=True)


def test_a_disc_culture_measures_its_rim_and_faces():
    from pcslab.studies.cells.results import disc_contraction

    cfg = small(disc_diameter_mm=0.6, disc_thickness_mm=0.3, days=0.05)
    culture = Culture(cfg)
    nodes = culture.mesh.nodes
    centre = 0.5 * (nodes.min(axis=0) + nodes.max(axis=0))
    assert np.linalg.norm(nodes[:, :2] - centre[:2], axis=1).max() <= 300.0 + 1e-6  # cut to the disc
    # a uniform shrink: radii by alpha, the thickness by beta, is read back exactly
    alpha, beta = 0.01, 0.004
    u = np.zeros((len(nodes), 6))
    u[:, :2] = -alpha * (nodes[:, :2] - centre[:2])
    u[:, 2] = -beta * (nodes[:, 2] - centre[2])
    c = disc_contraction(nodes, u.ravel())
    np.testing.assert_allclose(c["percent_diameter_contraction"], 100 * alpha, rtol=1e-12)
    np.testing.assert_allclose(c["percent_area_contraction"], 100 * (1 - (1 - alpha) ** 2), rtol=1e-12)
    np.testing.assert_allclose(c["percent_volume_contraction"], 100 * (1 - (1 - alpha) ** 2 * (1 - beta)), rtol=1e-12)
    result = run_culture(culture)
    assert result.summary["finished"] and np.isfinite(result.series["percent_diameter_contraction"]).all()
    with pytest.raises(pl.InputError, match="disc_thickness_mm together"):
        from pcslab.io.config import build_config

        build_config(CultureConfig, {**SMALL, "disc_diameter_mm": 1.0})


def test_the_culture_takes_the_cells_stabilisation_key():
    # the corotational culture's load steps take it (else the cells' default); a linear one has none
    from pcslab.studies.cells.formulations import CELL_STABILISATION

    assert Culture(small(formulation="corotational")).mechanics.stabilisation == CELL_STABILISATION
    assert Culture(small(formulation="corotational", stabilisation=0.004)).mechanics.stabilisation == 0.004
    with pytest.raises(ValueError, match="stabilisation 0.004 carries load steps in large displacements"):
        small(stabilisation=0.004)


def test_a_checkpoint_written_before_a_key_existed_resumes(tmp_path):
    # a checkpoint's config without a key added since (here stabilisation, at its default) is the
    # same config; one with a key this version refuses is another
    import io
    import json

    from pcslab.studies.culture.checkpoint import CHECKPOINT_NAME

    cfg = small(days=0.25)
    whole = run_culture(Culture(cfg))
    run_culture(Culture(cfg), out=tmp_path, stop_after_step=4)
    path = tmp_path / CHECKPOINT_NAME

    def rewrite(change):
        with np.load(path) as data:
            arrays = {k: data[k] for k in data.files}
        meta = json.loads(str(arrays["meta"]))
        config = json.loads(meta["config"])
        change(config)
        meta["config"] = json.dumps(config, sort_keys=True)
        arrays["meta"] = np.array(json.dumps(meta))
        buffer = io.BytesIO()
        np.savez(buffer, **arrays)
        path.write_bytes(buffer.getvalue())

    rewrite(lambda c: c.pop("stabilisation"))
    resumed = run_culture(Culture(cfg), out=tmp_path)
    assert resumed.summary["resumed_at_step"] == 4
    pd.testing.assert_frame_equal(whole.series, resumed.series, check_exact=True)
    run_culture(Culture(cfg), out=tmp_path / "again", stop_after_step=4)
    path = tmp_path / "again" / CHECKPOINT_NAME
    rewrite(lambda c: c.update(a_key_of_a_later_version=1))
    with pytest.raises(pl.InputError, match="another config"):
        run_culture(Culture(cfg), out=tmp_path / "again")


def test_a_carried_step_control_resumes_bit_for_bit(tmp_path):
    # the step control goes on from one time step to the next (stabilised_ahead, next_step) and is
    # in the checkpoint: stopped where a stabilised run is under way, a resumed culture ends as one
    # that ran through (30 cells of 100 nN in a 2^3 scaffold, whose pulls buckle struts at once)
    keys = {"cells": 2, "divisions": 2, "cell_count": 30, "cell_force_nn": 100.0, "seeding": "uniform"}
    keys.update(max_separation_um=60.0, formulation="corotational", steps_per_cycle=2)
    cfg = CultureConfig(**keys, days=0.25)
    culture, ahead = Culture(cfg), []
    state = culture.initial_state()
    for _ in range(cfg.n_steps):
        culture.step(state)
        ahead.append(culture.mechanics.stabilised_ahead)
    # a checkpoint is written at each cycle's end (2 time steps): the first one inside a stabilised run
    stop = next(n + 1 for n in range(1, cfg.n_steps - 1, 2) if ahead[n] > 0)
    whole = run_culture(Culture(cfg), out=tmp_path / "a")
    run_culture(Culture(cfg), out=tmp_path / "b", stop_after_step=stop)
    resumed = run_culture(Culture(cfg), out=tmp_path / "b")
    assert resumed.summary["resumed_at_step"] == stop
    pd.testing.assert_frame_equal(whole.series, resumed.series, check_exact=True)
    assert resumed.summary["newton_iterations"] == whole.summary["newton_iterations"]
