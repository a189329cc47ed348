"""Bad input of every class gets one line naming the key, row or value, exit status 2, no traceback.

The classes are those a hostile tester tried: help, config layout, values that are not numbers,
cell-pair files, models too big to build, output directories, study keys, service addresses.
"""

import json
import os
import stat

import pytest

from pcslab.cli.main import COMMANDS, main

TINY_SCAFFOLD = ["--cells", "2", "--cell-space-radius-um", "100", "--fine-divisions", "2"]
TINY_CELLS = [*TINY_SCAFFOLD, "--cell-count", "10"]


def one_line_error(capsys, argv, status=2):
    rc = main(argv)
    err = capsys.readouterr().err
    assert rc == status, err
    assert "Traceback" not in err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1, err
    return lines[0]


@pytest.mark.parametrize("argv", [["--help"], ["-h"], *[[name, "--help"] for name in COMMANDS]])
def test_help_exits_cleanly_for_every_command(capsys, argv):
    with pytest.raises(SystemExit) as stop:
        main(argv)
    captured = capsys.readouterr()
    assert stop.value.code == 0 and "Traceback" not in captured.err
    assert "usage: pcslab" in captured.out


# --- config layout and values -----------------------------------------------------------------


@pytest.mark.parametrize(
    "text, message",
    [
        ("cells = 3\n[cells]\ncell_count = 5\n", "not valid TOML"),  # a key and a table of one name
        ("seed = 1\n[cells]\ncell_count = 5\n", "'seed' lies outside the [cells] table"),
        ("[scaffold]\ncells = 2\n", "table [scaffold] is not read by this command"),
        ("[cells]\ncell_count = true\n", "cell_count must be a number, got the boolean True"),
        ("[cells]\ncell_force_nn = inf\n", "cell_force_nn: Input should be a finite number"),
        ("[cells]\nstrut_modulus_mpa = nan\n", "strut_modulus_mpa: Input should be a finite number"),
        ("[cells]\ncells = [2, true, 2]\n", "cells[1] must be a number, got the boolean True"),
        ('[cells]\nformulation = "banana"\n', "formulation: Input should be 'linear' or 'corotational'"),
        ('[cells]\nmaterial = "neo-hookean"\n', "material 'neo-hookean' needs formulation 'corotational'"),
        (
            '[cells]\nfine_zone = "box"\nfine_zone_lower_um = [200, 10, 10]\nfine_zone_upper_um = [100, 200, 200]\n',
            "must lie below fine_zone_upper_um [100.0, 200.0, 200.0] on every axis (not on x)",
        ),
    ],
)
def test_cells_config_mistakes(tmp_path, capsys, text, message):
    cfg = tmp_path / "c.toml"
    cfg.write_text(text)
    assert message in one_line_error(capsys, ["cells", str(cfg), "--out", str(tmp_path / "o")])


def test_cells_table_and_cells_key_are_told_apart(tmp_path):
    # thesis Table 2.6 keys inside [cells], including `cells` (per axis) and `formulation`
    cfg = tmp_path / "c.toml"
    cfg.write_text(
        "[cells]\ncells = 2\ncell_count = 10\ncell_space_radius_um = 100.0\nfine_divisions = 2\n"
        'formulation = "linear"\n'
    )
    assert main(["cells", str(cfg), "--out", str(tmp_path / "o"), "--no-plot"]) == 0
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["cells"] == [2, 2, 2] and summary["n_cells"] == 10


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--cell-force-nn", "inf"], "cell_force_nn: Input should be a finite number"),
        (["--cell-force-nn", "nan"], "cell_force_nn: Input should be a finite number"),
        (["--strut-thickness-um=-inf"], "strut_thickness_um: Input should be a finite number"),
    ],
)
def test_non_finite_flags(tmp_path, capsys, argv, message):
    assert message in one_line_error(capsys, ["cells", *TINY_CELLS, *argv, "--out", str(tmp_path / "o")])


def test_binary_and_directory_configs(tmp_path, capsys):
    binary = tmp_path / "b.toml"
    binary.write_bytes(bytes(range(256)))
    assert "is not a text (UTF-8) TOML file" in one_line_error(
        capsys, ["cells", str(binary), "--out", str(tmp_path / "o")]
    )
    assert "is a directory" in one_line_error(capsys, ["cells", str(tmp_path), "--out", str(tmp_path / "o")])


# --- physically invalid results ---------------------------------------------------------------


def test_contraction_over_100_percent_is_marked_invalid(tmp_path, capsys):
    # 50 cells of 1 mN on a 2^3 scaffold crush it past its own size in a linear analysis
    rc = main(
        [
            "cells",
            *TINY_SCAFFOLD,
            "--cell-count",
            "50",
            "--cell-force-nn",
            "1e6",
            "--no-plot",
            "--out",
            str(tmp_path / "o"),
        ]
    )
    out = capsys.readouterr().out
    assert rc == 3 and "INVALID RESULT" in out
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["valid"] is False and summary["percent_area_contraction"] >= 100
    assert "at least 100 %" in summary["invalid_reason"]


def test_nominal_sized_result_is_valid(tmp_path):
    assert main(["cells", *TINY_CELLS, "--no-plot", "--out", str(tmp_path / "o")]) == 0
    assert json.loads((tmp_path / "o" / "summary.json").read_text())["valid"] is True


# --- models too big to build ------------------------------------------------------------------


@pytest.mark.parametrize(
    "argv",
    [
        ["cells", "--cells", "400"],
        ["lattice", "--cells", "400"],
        ["lattice", "--cells", "3", "--divisions", "1000000"],
        ["compress", "--cells", "120"],
    ],
)
def test_models_that_cannot_fit_are_refused_before_building(tmp_path, capsys, argv):
    line = one_line_error(capsys, [*argv, "--out", str(tmp_path / "o")])
    assert "refused before building" in line and "GiB is available" in line and "nodes" in line


def test_sweep_with_an_oversized_case_is_refused_before_it_starts(tmp_path, capsys):
    cfg = tmp_path / "s.toml"
    cfg.write_text(SWEEP.format(sweep="") + "cells = [2, 400]\n")
    line = one_line_error(capsys, ["sweep", str(cfg), "--out", str(tmp_path / "o")])
    assert "sweep case 'cells=400'" in line and "refused before building" in line
    assert not (tmp_path / "o" / "rows").exists()


def test_memory_limit_refuses_what_would_otherwise_run(tmp_path, capsys, monkeypatch):
    # the 7^3 nominal scaffold needs about 0.3 GiB (pcslab.sizing); a 0.1 GiB cap refuses it
    monkeypatch.setenv("PCSLAB_MEMORY_LIMIT_GB", "0.1")
    line = one_line_error(capsys, ["cells", "--out", str(tmp_path / "o")])
    assert "only 102 MiB is available" in line


def test_size_estimate_counts_are_exact():
    # vertex and strut counts against lattices actually built (shapes not used in the fit)
    from pcslab.geometry.lattice import lattice
    from pcslab.sizing import lattice_counts

    for cell, cells, ar in (("kelvin", (5, 3, 7), 1.0), ("cubic", (2, 6, 3), 1.0), ("kelvin", (3, 4, 2), 1.7)):
        lat = lattice(cell, 150.0, cells, ar)
        assert lattice_counts(cell, cells, ar) == (lat.n_vertices, lat.n_struts)


def test_size_estimate_bounds_the_measured_peak():
    # measured peaks (ru_maxrss, PARDISO, docs/benchmarks.md "Memory"): Kelvin 16^3 linear 1.99 GB,
    # cubic 40^3 linear 5.83 GB; the estimate must not be below them, nor more than 1.5x above
    from pcslab.sizing import estimate

    for cell, n, measured in (("kelvin", 16, 1.99e9), ("cubic", 40, 5.83e9)):
        peak = estimate(cell, n, 1, solve="linear").peak_bytes
        assert measured <= peak <= 1.5 * measured, (cell, peak)


# --- cell-pair files --------------------------------------------------------------------------

HEADER = "ax_um,ay_um,az_um,bx_um,by_um,bz_um\n"


@pytest.fixture(scope="module")
def node_row():
    """A valid row: two mesh nodes of the tiny scaffold, the first moved by 1 um."""
    from pcslab.studies.cells import CellsConfig, CellStudy

    nodes = CellStudy(CellsConfig(cells=2, cell_space_radius_um=100, fine_divisions=2, cell_count=10)).mesh.nodes
    return ",".join(f"{v:.6f}" for v in [*(nodes[10] + [1.0, 0, 0]), *nodes[40]])


@pytest.mark.parametrize(
    "body, message",
    [
        (None, "is empty"),
        ("", "has no rows"),
        ("{row}\n1,abc,3,4,5,6\n", "line 3, column ay_um: 'abc' is not a finite number"),
        ("{row}\n1,,3,4,5,6\n", "line 3, column ay_um: '' is not a finite number"),
        ("1,2,inf,4,5,6\n", "line 2, column az_um: 'inf' is not a finite number"),
        ("{row}\n{row},7\n", "line 3: 7 fields where the header has 6"),
        ("{row}\n5000,5000,5000,10,10,10\n", "line 3: point A [5000.0, 5000.0, 5000.0] um is"),
    ],
)
def test_bad_pair_files(tmp_path, capsys, node_row, body, message):
    path = tmp_path / "pairs.csv"
    path.write_text("" if body is None else HEADER + body.format(row=node_row))
    line = one_line_error(capsys, ["cells", *TINY_SCAFFOLD, "--pairs-csv", str(path), "--out", str(tmp_path / "o")])
    assert message in line


def test_good_pair_file_and_snap_tolerance(tmp_path, capsys, node_row):
    path = tmp_path / "pairs.csv"
    path.write_text(HEADER + node_row + "\n")
    assert main(["cells", *TINY_SCAFFOLD, "--pairs-csv", str(path), "--no-plot", "--out", str(tmp_path / "o")]) == 0
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["n_cells"] == 1 and abs(summary["max_snap_distance_um"] - 1.0) < 1e-5  # moved by 1 um
    capsys.readouterr()
    line = one_line_error(
        capsys,
        [
            "cells",
            *TINY_SCAFFOLD,
            "--pairs-csv",
            str(path),
            "--snap-tolerance-um",
            "0.5",
            "--out",
            str(tmp_path / "o2"),
        ],
    )
    assert "beyond the snap tolerance 0.5 um" in line


# --- output directories -----------------------------------------------------------------------


def test_output_directory_mistakes(tmp_path, capsys):
    assert "--out is empty" in one_line_error(capsys, ["lattice", "--cells", "1", "--out", ""])
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert "is a file" in one_line_error(capsys, ["lattice", "--cells", "1", "--out", str(blocker)])
    assert "is not writable" in one_line_error(capsys, ["lattice", "--cells", "1", "--out", str(blocker / "sub")])


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only directories")
def test_read_only_output_is_refused_before_computing(tmp_path, capsys):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    assert "is not writable" in one_line_error(capsys, ["cells", "--out", str(ro / "x")])


def test_a_held_output_directory_is_refused_naming_the_holder(tmp_path, capsys):
    from pcslab.io.outdir import hold, prepare_out

    out = prepare_out(tmp_path / "o")
    with hold(out, "pcslab sweep"):
        line = one_line_error(capsys, ["cells", *TINY_CELLS, "--out", str(out)])
    assert f"is in use by pid {os.getpid()}" in line and "pcslab sweep" in line
    assert main(["cells", *TINY_CELLS, "--no-plot", "--out", str(out)]) == 0  # released


def test_files_respect_the_umask(tmp_path):
    old = os.umask(0o022)
    try:
        assert main(["cells", *TINY_CELLS, "--no-plot", "--out", str(tmp_path / "o")]) == 0
    finally:
        os.umask(old)
    for name in ("summary.json", "cells.csv", "cells.parquet", "deformed.vtu"):
        assert stat.S_IMODE((tmp_path / "o" / name).stat().st_mode) == 0o644, name


# --- study keys and services ------------------------------------------------------------------

SWEEP = (
    "[base]\ncells = 2\ncell_count = 10\ncell_space_radius_um = 100.0\nfine_divisions = 2\n"
    "[sweep]\nreplicates = 1\n{sweep}\n[sweep.variables]\ncell_force_nn = [10.0]\n"
)
OPTIMIZE = (
    "[base]\ncells = 2\ncell_count = 10\ncell_space_radius_um = 100.0\nfine_divisions = 2\n"
    "[optimize]\ntrials = 2\nreplicates = 1\n{optimize}\n"
)
VARIABLES = "[optimize.variables]\nstrut_modulus_mpa = [1.0, 10.0]\n"


@pytest.mark.parametrize(
    "text, message",
    [
        (SWEEP.format(sweep='formulation = "banana"'), "formulation: Input should be 'linear' or 'corotational'"),
        (SWEEP.format(sweep="seed = true"), "seed must be a number, got the boolean True"),
        (SWEEP.format(sweep="") + "porosity_precent = [1.0]\n", "'porosity_precent' is not a cell-matrix key"),
    ],
)
def test_sweep_key_mistakes(tmp_path, capsys, text, message):
    cfg = tmp_path / "s.toml"
    cfg.write_text(text)
    assert message in one_line_error(capsys, ["sweep", str(cfg), "--out", str(tmp_path / "o")])


@pytest.mark.parametrize(
    "text, message",
    [
        (
            OPTIMIZE.format(optimize='minimize = ["percent_area_contractoin"]') + VARIABLES,
            (
                "objective 'percent_area_contractoin' is not a result of a cell-matrix simulation; did you mean "
                "'percent_area_contraction'?"
            ),
        ),
        (
            OPTIMIZE.format(optimize="[optimize.constraints]\nporosity_precent = { min = 98.0 }") + VARIABLES,
            "constraint 'porosity_precent' is not a result of a cell-matrix simulation; did you mean 'porosity_percent'?",
        ),
        (OPTIMIZE.format(optimize='formulation = "banana"') + VARIABLES, "Input should be 'linear' or 'corotational'"),
        (OPTIMIZE.format(optimize=""), "give at least one design variable with bounds"),
    ],
)
def test_optimize_key_mistakes(tmp_path, capsys, text, message):
    cfg = tmp_path / "o.toml"
    cfg.write_text(text)
    assert message in one_line_error(capsys, ["optimize", str(cfg), "--out", str(tmp_path / "o")])


def test_bad_service_addresses(tmp_path, capsys):
    sweep = tmp_path / "s.toml"
    sweep.write_text(SWEEP.format(sweep=""))
    assert "is not an address" in one_line_error(
        capsys, ["sweep", str(sweep), "--scheduler", "notaurl", "--out", str(tmp_path / "a")]
    )
    opt = tmp_path / "o.toml"
    opt.write_text(OPTIMIZE.format(optimize="") + VARIABLES)
    assert "cannot open the optuna storage 'bogus://x'" in one_line_error(
        capsys, ["optimize", str(opt), "--storage", "bogus://x", "--out", str(tmp_path / "b")]
    )


def test_size_effect_names_the_size_that_is_too_small(tmp_path, capsys):
    assert "--sizes 1 is too small" in one_line_error(capsys, ["size-effect", "--sizes", "1", "--out", str(tmp_path)])


# --- second pass: what a hostile tester found after the first -----------------------------------


@pytest.mark.parametrize(
    "argv, message",
    [
        (["cells", "--cell-count", "abc"], "pcslab cells: error: argument --cell-count: invalid int value: 'abc'"),
        (["cells", "--bogus-flag"], "pcslab cells: error: unrecognized arguments: --bogus-flag"),
        (["demo", "--cells", "2"], "pcslab demo: error: unrecognized arguments: --cells 2"),
    ],
)
def test_argparse_mistakes_are_one_line_naming_the_command(tmp_path, capsys, argv, message):
    with pytest.raises(SystemExit) as stop:
        main([*argv, "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert stop.value.code == 2 and err.count("\n") == 1 and message in err and "usage:" not in err


@pytest.mark.parametrize(
    "argv, message",
    [
        (["lattice", "--pore-size-um=1e308"], "pore_size_um: Input should be less than or equal to 1000000"),
        (["lattice", "--pore-size-um=1e-300"], "um is below 1 nm"),
        (
            ["cells", "--cell-count", "99999999999999999999"],
            "cell_count: Input should be less than or equal to 10000000",
        ),
        (["cells", "--pore-size-um", "140", "--strut-length-um", "50"], "give pore_size_um (140.0) or strut_length_um"),
        (["cells", "--fine-zone", "sphere", "--fine-zone-lower-um", "0", "0", "0"], "describe a box fine zone"),
        (["cells", "--fine-zone-center-um", "1", "1", "1"], "but fine_zone is 'auto'"),
        (
            [
                "cells",
                "--cell-spaces",
                '[{"center_um": [150, 150, 150], "radius_um": 100}]',
                "--cell-space-center-um",
                "10",
                "10",
                "10",
            ],
            "give cell_spaces or cell_space_center_um, not both",
        ),
        (["cells", "--snap-tolerance-um", "3"], "there is no pairs_csv"),
        (["cells", "--pairs-csv", ""], "pairs_csv must not be empty"),
        (
            ["lattice", "--section", "pipe", "--inner-diameter-um", "5"],
            "needs 0 < inner_diameter_um < strut_thickness_um",
        ),
        (["compress", "--specimen", "periodic", "--plate", "frictionless"], "has no meaning for the periodic specimen"),
        (["compress", "--imperfection-um", "5"], "imperfection_um 5.0 acts in large displacements only"),
        (["compress", "--contact"], "contact True acts in large displacements only"),
        (["cells", "--contact"], "contact acts in large displacements only (formulation 'linear')"),
        (["compress", "--strut-friction", "0.3"], "strut_friction 0.3 acts in large displacements only"),
        (
            ["compress", "--formulation", "corotational", "--strut-friction", "0.3"],
            "strut_friction 0.3 acts between touching struts: add contact (on by default only past 0.5 strain)",
        ),
        (
            ["cells", "--formulation", "corotational", "--strut-friction", "0.3"],
            "strut_friction 0.3 acts between touching struts",
        ),
        (["cells", "--strut-friction", "-1"], "strut_friction: Input should be greater than or equal to 0 (got -1"),
        (
            ["cells", "--formulation", "corotational", "--contact-penalty-factor", "10"],
            "contact_penalty_factor 10.0 sets the strut contact's penalty: add contact",
        ),
        (["cells", "--contact-penalty-factor", "0"], "contact_penalty_factor: Input should be greater than 0 (got 0"),
        (["compress", "--steps", "100000000"], "steps: Input should be less than or equal to 100000"),
    ],
)
def test_out_of_range_and_contradictory_keys(tmp_path, capsys, argv, message):
    assert message in one_line_error(capsys, [*argv, "--out", str(tmp_path / "o")])
    assert not (tmp_path / "o").exists()  # a refused run leaves no directory behind


@pytest.mark.parametrize(
    "text, message",
    [
        ('[cells]\ncell_count = "10"\n', "cell_count must be a number, got the string '10'"),
        ('[cells]\ncells = "2"\n', "cells must be a number or a list of numbers, got the string '2'"),
        ("[cells]\ncel_count = 5\n", "cel_count: Extra inputs are not permitted (got 5); did you mean 'cell_count'?"),
        ('[cells]\nsupports = "' + "x" * 100_000 + '"\n', "supports 'xxxx"),
    ],
)
def test_loose_types_and_misspelt_keys(tmp_path, capsys, text, message):
    cfg = tmp_path / "c.toml"
    cfg.write_text(text)
    line = one_line_error(capsys, ["cells", str(cfg), "--out", str(tmp_path / "o")])
    assert message in line and len(line) < 1000


def test_switches_take_only_booleans(tmp_path, capsys):
    cfg = tmp_path / "c.toml"
    cfg.write_text("[compression]\narc_length = 1\n")
    assert "arc_length must be true or false, got 1" in one_line_error(
        capsys, ["compress", str(cfg), "--out", str(tmp_path / "o")]
    )


def test_a_directory_holds_one_command_s_results(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["lattice", "--cells", "1", "--no-plot", "--out", str(out)]) == 0
    capsys.readouterr()
    assert "holds the results of pcslab lattice" in one_line_error(capsys, ["cells", *TINY_CELLS, "--out", str(out)])
    assert main(["lattice", "--cells", "2", "--no-plot", "--out", str(out)]) == 0  # the same command again


def test_linear_compression_far_outside_its_range_is_invalid(tmp_path, capsys):
    # the plate moves 0.9 x 2 cells x 150 um = 270 um against struts of 53 um: 5 strut lengths,
    # and the struts' ends move by more than half their length relative to one another
    assert main(["compress", "--cells", "2", "--strain", "0.9", "--no-plot", "--out", str(tmp_path / "o")]) == 3
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["valid"] is False and summary["element_motion_over_length"] > 0.5
    assert summary["displacement_over_strut_length"] > 1


def test_a_large_specimen_spreading_under_its_plates_is_still_linear(tmp_path):
    # a 1/8 disc 5 mm across at 5 % strain: its rim moves by more than a strut length, its struts
    # barely deform (frictionless plates, Poisson's ratio about 0.5)
    args = [
        "compress",
        "--pore-size-um",
        "110",
        "--strut-thickness-um",
        "2.95",
        "--specimen",
        "disc",
        "--diameter-mm",
        "5",
        "--thickness-mm",
        "0.44",
        "--plate",
        "frictionless",
        "--no-plot",
        "--out",
        str(tmp_path / "d"),
    ]
    assert main(args) == 0
    summary = json.loads((tmp_path / "d" / "summary.json").read_text())
    assert summary["valid"] and summary["displacement_over_strut_length"] > 1
    assert summary["element_motion_over_length"] < 0.2


def test_sweep_with_no_usable_result_exits_3(tmp_path, capsys):
    cfg = tmp_path / "s.toml"
    cfg.write_text(
        SWEEP.format(sweep="include_base = false").replace(
            "cell_force_nn = [10.0]", "cell_space_center_um = [[5000.0, 5000.0, 5000.0]]"
        )
    )
    assert main(["sweep", str(cfg), "--workers", "1", "--no-plot", "--out", str(tmp_path / "o")]) == 3
    assert "lies outside the scaffold" in capsys.readouterr().out.replace("\n", "")


@pytest.mark.parametrize(
    "optimize, message",
    [
        (
            'minimize = ["percent_area_contraction"]\n' + VARIABLES.replace("[1.0, 10.0]", "[-10.0, -1.0]"),
            "the bound -10.0 of 'strut_modulus_mpa' is not a valid design",
        ),
        (
            'minimize = ["percent_area_contraction"]\n[optimize.variables]\nseed = [0.0, 100.0]\n',
            "'seed' is not a numeric cell-matrix key that can be a design variable",
        ),
        (
            'minimize = ["percent_area_contraction"]\nmaximize = ["percent_area_contraction"]\n' + VARIABLES,
            "'percent_area_contraction' appear among the objectives more than once",
        ),
        ("minimize = []\n[optimize.targets]\nk_ce_median_N_per_m = 0.0\n" + VARIABLES, "targets must be positive"),
    ],
)
def test_optimisation_bounds_and_objectives(tmp_path, capsys, optimize, message):
    cfg = tmp_path / "o.toml"
    cfg.write_text(OPTIMIZE.format(optimize=optimize))
    assert message in one_line_error(capsys, ["optimize", str(cfg), "--out", str(tmp_path / "o")])


@pytest.mark.parametrize(
    "flags, message",
    [
        (["--scheduler", "tcp://127.0.0.1:99999"], "the port must lie in 1..65535"),
        (["--scheduler", ""], "--scheduler is empty"),
        (["--scheduler", "tcp://127.0.0.1:8786", "--workers", "2"], "give one of the two"),
        (["--workers", "1000000"], "per core on this"),
    ],
)
def test_execution_flags(tmp_path, capsys, flags, message):
    cfg = tmp_path / "s.toml"
    cfg.write_text(SWEEP.format(sweep=""))
    assert message in one_line_error(capsys, ["sweep", str(cfg), *flags, "--out", str(tmp_path / "o")])


@pytest.mark.parametrize("limit", ["0", "-1", "nan", "inf", "lots"])
def test_memory_limit_values(tmp_path, capsys, monkeypatch, limit):
    monkeypatch.setenv("PCSLAB_MEMORY_LIMIT_GB", limit)
    assert "PCSLAB_MEMORY_LIMIT_GB must be a positive number of GiB" in one_line_error(
        capsys, ["lattice", "--cells", "1", "--out", str(tmp_path / "o")]
    )


def test_sweep_values_and_sizes_once(tmp_path, capsys):
    cfg = tmp_path / "s.toml"
    cfg.write_text(SWEEP.format(sweep="").replace("cell_force_nn = [10.0]", "cell_force_nn = [10, 10.0]"))
    assert "lists the value 10.0 twice" in one_line_error(capsys, ["sweep", str(cfg), "--out", str(tmp_path / "a")])
    cfg.write_text(SWEEP.format(sweep="").replace("cell_force_nn = [10.0]", "cells = [2, [2, 2, 2]]"))
    assert "are the same simulation" in one_line_error(capsys, ["sweep", str(cfg), "--out", str(tmp_path / "b")])
    cfg.write_text(SWEEP.format(sweep="").replace("replicates = 1", "replicates = 1000000000"))
    assert "replicates: Input should be less than or equal to 100000" in one_line_error(
        capsys, ["sweep", str(cfg), "--out", str(tmp_path / "c")]
    )
    assert "--sizes lists 2 more than once" in one_line_error(
        capsys, ["size-effect", "--sizes", "2", "2", "--out", str(tmp_path / "d")]
    )


def test_pair_files_from_spreadsheets_and_odd_paths(tmp_path, capsys, node_row):
    bom = tmp_path / "bom.csv"
    bom.write_bytes(b"\xef\xbb\xbf" + (HEADER + node_row + "\n").encode())
    assert main(["cells", *TINY_SCAFFOLD, "--pairs-csv", str(bom), "--no-plot", "--out", str(tmp_path / "o")]) == 0
    capsys.readouterr()
    dup = tmp_path / "dup.csv"
    dup.write_text("ax_um," + HEADER + "1," + node_row + "\n")
    assert "the header names ax_um more than once" in one_line_error(
        capsys, ["cells", *TINY_SCAFFOLD, "--pairs-csv", str(dup), "--out", str(tmp_path / "a")]
    )
    assert "is not a regular file" in one_line_error(
        capsys, ["cells", *TINY_SCAFFOLD, "--pairs-csv", "/dev/null", "--out", str(tmp_path / "b")]
    )
    assert "is a directory" in one_line_error(
        capsys, ["cells", *TINY_SCAFFOLD, "--pairs-csv", str(tmp_path), "--out", str(tmp_path / "c")]
    )
