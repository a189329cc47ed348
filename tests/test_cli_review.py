"""Bad input a review found crashing the commands (2026-12-25): each now gets one line, exit 2.

Every case fails before any simulation starts; the messages name the value or the file.
"""

import json

import numpy as np
import pytest

from pcslab.cli.main import main
from tests.test_cli_input import TINY_CELLS, TINY_SCAFFOLD, one_line_error


@pytest.mark.parametrize(
    ("command", "table", "flag"),
    [("sweep", "sweep", ["--replicates", "2"]), ("optimize", "optimize", ["--trials", "5"])],
)
def test_a_study_table_that_is_not_a_table_is_refused_with_a_count_flag(tmp_path, capsys, command, table, flag):
    path = tmp_path / "study.toml"
    path.write_text(f"{table} = 5\n")
    line = one_line_error(capsys, [command, str(path), *flag, "--out", str(tmp_path / "o")])
    assert table in line and "dictionary" in line


@pytest.mark.parametrize("port", ["-1", "70000"])
def test_a_dashboard_port_out_of_range_is_refused(tmp_path, capsys, port):
    path = tmp_path / "opt.toml"
    path.write_text("[optimize]\ntrials = 1\n")
    argv = ["optimize", str(path), "--dashboard", "--dashboard-port", port, "--out", str(tmp_path / "o")]
    assert f"got {port}" in one_line_error(capsys, argv)


def test_a_dashboard_port_without_the_dashboard_is_refused(tmp_path, capsys):
    path = tmp_path / "opt.toml"
    path.write_text("[optimize]\ntrials = 1\n")
    argv = ["optimize", str(path), "--dashboard-port", "9000", "--out", str(tmp_path / "o")]
    assert "give --dashboard" in one_line_error(capsys, argv)


def test_a_pairs_csv_with_a_field_beyond_the_csv_limit_is_refused(tmp_path, capsys):
    path = tmp_path / "big.csv"
    path.write_text("ax_um,ay_um,az_um,bx_um,by_um,bz_um\n" + '"' + "1" * 200_000 + '",0,0,0,0,0\n')
    line = one_line_error(capsys, ["cells", *TINY_SCAFFOLD, "--pairs-csv", str(path), "--out", str(tmp_path / "o")])
    assert "not a CSV table" in line and "field larger" in line


def test_a_pairs_csv_names_the_line_in_the_file_past_blank_lines(tmp_path, capsys):
    # blank lines 2 and 3, then a row whose force is negative: line 4 of the file, with its value
    path = tmp_path / "pairs.csv"
    path.write_text("ax_um,ay_um,az_um,bx_um,by_um,bz_um,force_nN\n\n\n0,0,0,10,10,10,-3\n")
    line = one_line_error(capsys, ["cells", *TINY_SCAFFOLD, "--pairs-csv", str(path), "--out", str(tmp_path / "o")])
    assert "line 4: force_nN must be positive, got -3" in line


def test_a_point_in_a_pore_is_not_called_outside_the_scaffold(tmp_path, capsys):
    # the centre of a 2-cell Kelvin box of 150 um pores lies in a pore, far from every node
    path = tmp_path / "pairs.csv"
    path.write_text("ax_um,ay_um,az_um,bx_um,by_um,bz_um\n150,150,150,0,0,0\n")
    argv = ["cells", *TINY_SCAFFOLD, "--pairs-csv", str(path), "--snap-tolerance-um", "1", "--out", str(tmp_path / "o")]
    line = one_line_error(capsys, argv)
    assert "in a pore" in line and "outside" not in line


def test_a_measurements_csv_with_a_field_beyond_the_csv_limit_is_refused(tmp_path, capsys):
    path = tmp_path / "m.csv"
    path.write_text("pore_size_um,relative_density\n" + '"' + "1" * 200_000 + '",0.05\n')
    line = one_line_error(capsys, ["calibrate", "--measurements", str(path), "--out", str(tmp_path / "o")])
    assert "not a CSV table" in line


@pytest.mark.parametrize(("shape", "dtype"), [((0, 3, 3), bool), ((4, 4, 4), complex)])
def test_an_image_without_voxels_or_of_complex_values_is_refused(tmp_path, capsys, shape, dtype):
    path = tmp_path / "image.npy"
    np.save(path, np.zeros(shape, dtype=dtype))
    line = one_line_error(capsys, ["import", str(path), "--voxel-size-um", "2", "--out", str(tmp_path / "o")])
    assert ("no voxels" in line) if shape[0] == 0 else ("complex" in line)


def test_a_vtk_file_with_a_broken_header_says_why(tmp_path, capsys):
    # meshio prints "Illegal VTK header" and exits on such a file
    path = tmp_path / "bad.vtk"
    path.write_text("this is not a vtk file\n")
    line = one_line_error(capsys, ["import", str(path), "--out", str(tmp_path / "o")])
    assert "cannot be read: Illegal VTK header" in line


def test_a_report_of_a_summary_that_is_not_an_object_is_written(tmp_path, capsys):
    (tmp_path / "summary.json").write_text("[1, 2]")
    (tmp_path / ".pcslab-command").write_text("pcslab cells\n")
    assert main(["report", str(tmp_path)]) == 0
    assert "Traceback" not in capsys.readouterr().err and (tmp_path / "report.html").is_file()


@pytest.mark.parametrize("content", ['{"fingerprint": ', "[1, 2]"])
def test_a_sweep_into_a_directory_whose_sweep_json_is_not_ours_is_refused(tmp_path, capsys, content):
    study = tmp_path / "s.toml"
    study.write_text("[sweep]\nreplicates = 1\n[sweep.variables]\ncell_count = [10]\n")
    out = tmp_path / "o"
    out.mkdir()
    (out / ".pcslab-command").write_text("pcslab sweep\n")
    (out / "sweep.json").write_text(content)
    line = one_line_error(capsys, ["sweep", str(study), "--out", str(out)])
    assert ("cannot be read" in line) if content.startswith("{") else ("different sweep" in line)


def test_a_sweep_row_that_is_not_a_row_is_passed_over(tmp_path):
    from pcslab.studies.sweep.store import ResultStore

    class Plan:  # what the store reads of a sweep's config
        def fingerprint(self):
            return "f"

        def model_dump(self, mode=None):
            return {}

    store = ResultStore(tmp_path, Plan())
    (tmp_path / "rows" / "x.json").write_text(json.dumps({"no": "case"}))
    (tmp_path / "rows" / "y.json").write_text("[1]")
    store.write({"case_id": "c", "replicate": 0, "status": "ok"})
    assert store.done() == {("c", 0)} and len(store.rows()) == 1


def test_a_culture_into_a_directory_with_a_broken_checkpoint_is_refused(tmp_path, capsys):
    from pcslab.studies.culture.checkpoint import CHECKPOINT_NAME

    out = tmp_path / "o"
    out.mkdir()
    (out / ".pcslab-command").write_text("pcslab culture\n")
    (out / CHECKPOINT_NAME).write_bytes(b"PK\x03\x04 truncated")
    argv = ["culture", *TINY_CELLS, "--days", "0.1", "--out", str(out), "--no-plot"]
    line = one_line_error(capsys, argv)
    assert "is not a culture checkpoint" in line and CHECKPOINT_NAME in line


def test_a_directory_of_the_users_own_files_is_not_written_into(tmp_path, capsys):
    # nothing is lost: the run would have overwritten the user's summary.json
    (tmp_path / "summary.json").write_text('{"mine": 1}')
    line = one_line_error(capsys, ["lattice", "--cells", "1", "--out", str(tmp_path)])
    assert "holds files pcslab did not write ('summary.json')" in line
    assert json.loads((tmp_path / "summary.json").read_text()) == {"mine": 1}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["summary.json"]  # nothing written beside it


def test_a_culture_written_by_its_python_function_resumes_from_the_command_line(tmp_path):
    from pcslab.io.outdir import prepare_out
    from pcslab.studies.culture.checkpoint import CHECKPOINT_NAME

    (tmp_path / "culture.csv").write_text("time_h\n0\n")
    (tmp_path / CHECKPOINT_NAME).write_bytes(b"")  # what run_culture(out=...) leaves
    assert prepare_out(tmp_path) == tmp_path


# --- keys that another key makes unread, and messages that lacked the value ----------------------


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["culture", "--remodelling", "none", "--tau-h", "12"], "tau_h 12.0 h is the remodelling's time constant"),
        (["culture", "--remodelling", "maxwell", "--deadband-strain", "0.01"], "deadband_strain 0.01 is the deadband"),
        (
            ["culture", "--seeding", "uniform", "--fine-zone", "none", "--cell-space-radius-um", "100"],
            "cell_space_radius_um 100.0 sizes the cell spaces",
        ),
        (
            ["cells", "--cell-spaces", '[{"center_um": [1, 2, 3], "radius_um": 4}]', "--cell-space-radius-um", "100"],
            "cell_space_radius_um 100.0 sizes the one cell space",
        ),
        (["cells", "--supports", "x_min,x_min"], "names x_min more than once"),
        (["cells", "--cell-spaces", '{"a": 1}'], "Input should be a valid list (got {'a': 1})"),
        (["size-effect", "--cell", "voronoi", "--regularity", "0.5"], "an irregular foam (cell 'voronoi') does not"),
        (["size-effect", "--cells", "3"], "cells [3, 3, 3]: the size effect takes the sizes from --sizes"),
        (
            ["compress", "--diameter-mm", "2"],
            "diameter_mm 2 sizes a disc; add specimen 'disc' or 'disc-full' or leave it",
        ),
        (["report", ""], "the directory is empty"),
    ],
)
def test_keys_left_unread_are_refused_with_their_value(tmp_path, capsys, argv, message):
    out = [] if argv[0] == "report" else ["--out", str(tmp_path / "o")]
    assert message in one_line_error(capsys, [*argv, *out])


def test_a_culture_without_proliferation_can_be_asked_for():
    # the help says "(none: no proliferation)": the word reaches the key, in a flag or a TOML string
    from pcslab.cli.main import build_parser
    from pcslab.io.config import build_config
    from pcslab.studies.culture import CultureConfig

    args = build_parser().parse_args(["culture", "--doubling-time-h", "none", "--out", "x"])
    cfg = build_config(CultureConfig, {}, {"doubling_time_h": args.doubling_time_h})
    assert cfg.doubling_time_h is None and CultureConfig(doubling_time_h="none").doubling_time_h is None
    assert CultureConfig().doubling_time_h == 41.0


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--regularity-grid", "1", "0.5", "0.3"], "regularity_grid [1.0, 0.5, 0.3] is the grid regularity is fitted"),
        (["--specimen", "periodic", "--specimen-cells", "6"], "specimen_cells 6 sizes the 'full' or 'eighth'"),
        (["--no-crush", "--crush-cells", "6"], "crush_cells 6 sizes the crush; there is none"),
    ],
)
def test_calibration_keys_left_unread_are_refused(tmp_path, capsys, extra, message):
    path = tmp_path / "m.csv"
    path.write_text("pore_size_um,relative_density,E_star_Pa,E_star_Pa_sd\n110,0.01,200,20\n")
    argv = ["calibrate", "--measurements", str(path), *extra, "--out", str(tmp_path / "o")]
    assert message in one_line_error(capsys, argv)


def test_keeping_polyline_points_of_a_csv_table_is_refused(tmp_path, capsys):
    from pcslab.geometry.importers import read_lattice

    (tmp_path / "nodes.csv").write_text("node_id,x_um,y_um,z_um\n0,0,0,0\n1,10,0,0\n")
    (tmp_path / "struts.csv").write_text("node_a,node_b\n0,1\n")
    with pytest.raises(Exception, match="keeping polyline points is for VTK files"):
        read_lattice(tmp_path / "nodes.csv", keep_polyline_points=True)


def test_a_linear_compression_takes_no_contact_as_it_is(tmp_path):
    # --no-contact changes nothing in a linear run: accepted; --contact is refused with its value
    from pcslab.studies.compression import CompressionConfig

    assert CompressionConfig(contact=False).contact is False
    with pytest.raises(ValueError, match="contact True acts in large displacements only"):
        CompressionConfig(contact=True)


def test_a_storage_url_password_is_not_echoed():
    from pcslab.studies.optimize.engine import hide_password

    text = hide_password("cannot open the optuna storage 'postgresql://user:s3cret@db:5432/x': OperationalError")
    assert "s3cret" not in text and "postgresql://user:***@db:5432/x" in text


def test_node_ids_beyond_what_a_float_holds_are_refused(tmp_path, capsys):
    (tmp_path / "nodes.csv").write_text("id,x_um,y_um,z_um\n1e30,0,0,0\n2e30,10,0,0\n")
    (tmp_path / "struts.csv").write_text("node_a,node_b\n1e30,2e30\n")
    line = one_line_error(capsys, ["import", str(tmp_path), "--out", str(tmp_path / "o")])
    assert "1e+30 is beyond the ids pcslab reads exactly" in line


def test_a_sweep_over_cell_spaces_from_a_base_with_one_sized_cell_space():
    # each case's cell spaces replace the base's one cell space, radius and centre
    from pcslab.studies.sweep.plan import SweepConfig, build_cases

    spaces = [{"center_um": [100, 100, 100], "radius_um": 80}]
    cfg = SweepConfig(
        base={"cell_space_radius_um": 150.0, "cell_space_center_um": (50, 50, 50)},
        sweep={"variables": {"cell_spaces": [spaces]}},
    )
    base, case = build_cases(cfg.base, cfg.sweep)
    assert base.config.cell_space_radius_um == 150.0
    assert case.config.cell_spaces[0].radius_um == 80 and case.config.cell_space_center_um is None


def test_a_pairs_csv_counts_the_lines_of_a_quoted_field_over_several(tmp_path, capsys):
    # the header, a row whose quoted field spans lines 2-4, then the bad row on line 5
    path = tmp_path / "pairs.csv"
    path.write_text('ax_um,ay_um,az_um,bx_um,by_um,bz_um,note\n0,0,0,10,10,10,"a\nb\nc"\n0,0,0,10,10,x,d\n')
    line = one_line_error(capsys, ["cells", *TINY_SCAFFOLD, "--pairs-csv", str(path), "--out", str(tmp_path / "o")])
    assert "line 5, column bz_um: 'x' is not a finite number" in line


def test_a_sweep_store_written_before_a_key_existed_is_the_same_sweep(tmp_path):
    # an earlier version's sweep.json: its config without a key added since (base.stabilisation),
    # so another fingerprint; read as this version reads it, it is this sweep. An unknown key is not
    from pcslab.studies.sweep.plan import SweepConfig
    from pcslab.studies.sweep.store import ResultStore

    cfg = SweepConfig(sweep={"variables": {"cell_count": [10]}})
    old = cfg.model_dump(mode="json")
    old["base"].pop("stabilisation")
    (tmp_path / "sweep.json").write_text(json.dumps({"fingerprint": "0123456789abcdef", "config": old}))
    ResultStore(tmp_path, cfg)  # accepted
    old["base"]["a_key_of_a_later_version"] = 1
    (tmp_path / "sweep.json").write_text(json.dumps({"fingerprint": "0123456789abcdef", "config": old}))
    with pytest.raises(Exception, match="different sweep"):
        ResultStore(tmp_path, cfg)


def test_an_optimisation_stored_before_a_key_existed_is_the_same_study():
    from pcslab.studies.optimize.config import OptimizeConfig
    from pcslab.studies.optimize.engine import _same_as_now

    cfg = OptimizeConfig(optimize={"trials": 1, "variables": {"strut_modulus_mpa": [1.0, 10.0]}})
    old = cfg.model_dump(mode="json")
    old["base"].pop("stabilisation")
    assert _same_as_now(old, cfg) and not _same_as_now({**old, "unknown": 1}, cfg) and not _same_as_now(None, cfg)


@pytest.mark.parametrize("where", ["flags", "file"])
def test_a_thickness_equal_to_the_default_with_a_density_target_is_refused(tmp_path, capsys, where):
    # the config tells a value from its default only, so an explicit 3 um (the default) beside a
    # density target had been ignored silently; the command line and the file say what was given
    keys = ["--strut-thickness-um", "3", "--relative-density-target", "0.01"]
    if where == "file":
        path = tmp_path / "c.toml"
        path.write_text("strut_thickness_um = 3.0\nrelative_density_target = 0.01\n")
        keys = [str(path)]
    line = one_line_error(capsys, ["compress", *keys, "--specimen", "periodic", "--out", str(tmp_path / "o")])
    assert "give strut_thickness_um (3" in line and "relative_density_target (0.01), not both" in line


def test_a_sweep_base_thickness_with_a_varied_density_target_is_refused(tmp_path, capsys):
    path = tmp_path / "sweep.toml"
    path.write_text(
        "[base]\ncells = 2\nstrut_thickness_um = 3.0\n[sweep]\nreplicates = 1\n"
        "[sweep.variables]\nrelative_density_target = [0.01, 0.02]\n"
    )
    line = one_line_error(capsys, ["sweep", str(path), "--out", str(tmp_path / "o")])
    assert "[base] and [sweep]: give strut_thickness_um (3.0) or relative_density_target, not both" in line
