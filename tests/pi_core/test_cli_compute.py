"""``pibench compute``, ``run_pi`` and ``pibench list-pis`` end to end, and their input errors."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
import yaml
from helpers.data import REEMC_ROBOT_YAML, STS_EXPERIMENT
from helpers.trials import drop_column, edit_cell, rename_column, small_trial

from pi_algorithms.cli import main
from pi_algorithms.errors import InputError
from pi_algorithms.outputs import METRICS_COLUMNS, read_metrics_csv, read_pi
from pi_algorithms.outputs.float_text import ABSOLUTE_ERROR
from pi_algorithms.registry import classify_inputs

TRIAL = STS_EXPERIMENT / "498_125"


def _pibench(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "pi_algorithms.cli", *map(str, args)],
                          capture_output=True, text=True, timeout=120)


def test_compute_subprocess_writes_pis_and_metrics(tmp_path):
    out = tmp_path / "out"
    done = _pibench("compute", "--phase", "seated=0:9", "--robot", REEMC_ROBOT_YAML, TRIAL, out,
                    "--phase", "rising=9:20")
    assert done.returncode == 0, done.stderr
    table = read_metrics_csv(out / "metrics.csv")
    assert list(table.columns[:len(METRICS_COLUMNS)]) == list(METRICS_COLUMNS)
    assert len(table) == 883 and table["com_z"].between(0.6, 1.0).all()
    mean = read_pi(out / "zmp_bos_distance_mean.yaml")
    assert mean["type"] == "scalar" and mean["unit"] == "m" and 0.0 < mean["value"] < 0.15
    # metrics.csv holds each value to 5e-10 m (9 decimals): the mean of the file's values too
    np.testing.assert_allclose(mean["value"], table["d_bos_zmp"].mean(), rtol=0,
                               atol=ABSOLUTE_ERROR * 1.001)
    assert read_pi(out / "zmp_bos_distance_integral_rising.yaml")["unit"] == "m*s"
    inside = read_pi(out / "cp_bos_distance_percent_inside.yaml")
    assert inside["unit"] == "%" and inside["value"] == 100.0
    peak = read_pi(out / "torque_usage_peak.yaml")
    assert peak["type"] == "vector" and len(peak["label"]) == 30
    assert "physical" in read_pi(out / "computation_notes.yaml")["value"]


def test_run_pi_subprocess_with_explicit_inputs(tmp_path):
    out = tmp_path / "out"
    inputs = [TRIAL / f"{n}.csv" for n in ("pos", "vel", "acc", "trq", "ftl", "ftr")]
    inputs += [REEMC_ROBOT_YAML, STS_EXPERIMENT / "reemc_identified.urdf"]
    done = subprocess.run(["run_pi", "zmp", *map(str, inputs), str(out)], capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    names = sorted(p.name for p in out.iterdir())
    assert names and all(n.startswith("zmp_") for n in names) and "metrics.csv" not in names
    assert "zmp_bos_distance_percent_inside.yaml" in names


def test_list_pis(capsys):
    assert main(["list-pis", "--names"]) == 0
    names = capsys.readouterr().out.split()
    assert {"balance", "zmp", "center_of_pressure", "capture_point", "foot_placement_estimator",
            "center_of_mass", "angular_momentum", "torque_usage"} <= set(names)


def test_input_error_exit_code_in_a_subprocess(tmp_path):
    run_dir = small_trial(tmp_path)
    (run_dir / "acc.csv").unlink()
    done = _pibench("compute", "--robot", tmp_path / "robot.yaml", run_dir, tmp_path / "out")
    assert done.returncode == 2 and "acc.csv: file not found" in done.stderr
    assert "Traceback" not in done.stderr


# ------------------------------------------------------------------ one test per error class


def _compute_error(tmp_path, capsys, robot=None) -> str:
    code = main(["compute", "--robot", str(robot or tmp_path / "robot.yaml"), str(tmp_path / "run"),
                 str(tmp_path / "out")])
    assert code == 2
    return capsys.readouterr().err


def test_error_missing_file(tmp_path, capsys):
    (small_trial(tmp_path) / "vel.csv").unlink()
    assert "vel.csv: file not found" in _compute_error(tmp_path, capsys)


def test_error_missing_column(tmp_path, capsys):
    drop_column(small_trial(tmp_path) / "vel.csv", "arm_left_3_joint")
    assert "vel.csv, column 'arm_left_3_joint': missing column" in _compute_error(tmp_path, capsys)


def test_error_unknown_column_is_a_joint_not_in_the_urdf(tmp_path, capsys):
    rename_column(small_trial(tmp_path) / "pos.csv", "head_2_joint", "head_3_joint")
    err = _compute_error(tmp_path, capsys)
    assert "pos.csv, column 'head_3_joint': joint not in the URDF reemc_identified.urdf" in err


def test_error_non_increasing_time(tmp_path, capsys):
    run_dir = small_trial(tmp_path)
    edit_cell(run_dir / "acc.csv", 7, "time", "0.0")
    assert "acc.csv, row 7, column 'time': time not increasing" in _compute_error(tmp_path, capsys)


def test_error_nan(tmp_path, capsys):
    edit_cell(small_trial(tmp_path) / "trq.csv", 12, "leg_right_3_joint", "NaN")
    err = _compute_error(tmp_path, capsys)
    assert "trq.csv, row 12, column 'leg_right_3_joint': not a finite number: 'NaN'" in err


def test_error_degrees(tmp_path, capsys):
    run_dir = small_trial(tmp_path)
    lines = (run_dir / "pos.csv").read_text().splitlines()
    header = lines[0].split(";")
    k = header.index("leg_left_4_joint")
    rows = [line.split(";") for line in lines[1:]]
    for row in rows:
        row[k] = f"{np.degrees(float(row[k])):.17g}"
    (run_dir / "pos.csv").write_text("\n".join([lines[0]] + [";".join(r) for r in rows]) + "\n")
    err = _compute_error(tmp_path, capsys)
    assert "pos.csv, row 2, column 'leg_left_4_joint'" in err and "degrees" in err


def test_error_short_file_then_crop_to_common(tmp_path, capsys):
    """vel.csv cut to 60 of 80 rows: exit 2 naming it and both spans; --crop-to-common computes the
    frames within one step of the common span (the 60 and one whose vel is the held last row:
    metrics.csv has no NaN ZMP) and says so in the notes.
    """
    run_dir = small_trial(tmp_path)
    lines = (run_dir / "vel.csv").read_text().splitlines()
    (run_dir / "vel.csv").write_text("\n".join(lines[:61]) + "\n")
    err = _compute_error(tmp_path, capsys)
    assert "vel.csv, column 'time': shorter than pos.csv: vel.csv 9.600-10.780 s (60 rows)" in err
    assert "pos.csv 9.600-11.180 s (80 rows)" in err
    out = tmp_path / "out"
    assert main(["compute", "--robot", str(tmp_path / "robot.yaml"), str(run_dir), str(out),
                 "--crop-to-common", "--no-plot"]) == 0
    metrics = read_metrics_csv(out / "metrics.csv")
    assert len(metrics) == 61 and metrics["zmp_x"].notna().all()
    assert (
        "61 of 80 pos.csv rows"
        in yaml.safe_load((out / "computation_notes.yaml").read_text())["value"]
    )


def test_error_robot_yaml_key_missing(tmp_path, capsys):
    small_trial(tmp_path)
    doc = yaml.safe_load((tmp_path / "robot.yaml").read_text())
    del doc["sole_pos"]
    (tmp_path / "robot.yaml").write_text(yaml.safe_dump(doc))
    assert "robot.yaml, key 'sole_pos': required key missing" in _compute_error(tmp_path, capsys)


@pytest.mark.parametrize("args, words", [
    (["run_pi", "no_such_pi"], "key 'PI_NAME': unknown PI program 'no_such_pi'"),
    (["run_pi", "zmp", "notes.txt"], "notes.txt: cannot tell the role"),
])
def test_run_pi_errors(tmp_path, capsys, args, words):
    out = tmp_path / "out"
    (tmp_path / "notes.txt").write_text("x")
    argv = [a if a != "notes.txt" else str(tmp_path / a) for a in args]
    assert main([*argv, str(TRIAL / "pos.csv"), str(out)]) == 2
    assert words in capsys.readouterr().err


def test_run_pi_missing_required_input(tmp_path, capsys):
    assert main(["run_pi", "balance", str(TRIAL / "pos.csv"), str(REEMC_ROBOT_YAML),
                 str(tmp_path / "out")]) == 2
    assert "key 'vel': balance needs a 'vel' input file" in capsys.readouterr().err


def test_inputs_are_classified_by_name():
    names = ["pos.csv", "s1_vel.csv", "ACC.csv", "trq.csv", "ftl.csv", "ftr.csv", "chair_z_pre.csv",
             "reference_pos.csv", "condition.yaml", "robot_reemc.yaml", "reemc.urdf"]
    roles = classify_inputs(names)
    assert {role: path.name for role, path in roles.items()} == dict(
        zip(
            [
                "pos",
                "vel",
                "acc",
                "trq",
                "ftl",
                "ftr",
                "chair",
                "reference",
                "condition",
                "robot",
                "urdf",
            ],
            names, strict=True,
        )
    )
    assert classify_inputs(["reference.csv"])["reference"].name == "reference.csv"
    with pytest.raises(InputError) as err:
        classify_inputs(["reference.csv", "reference_pos.csv"])
    assert err.value.file.name == "reference_pos.csv" and "second 'reference'" in err.value.message


def test_help_and_list_pis_import_no_heavy_library():
    """``pibench --help`` and ``pibench list-pis`` stay fast: no Pinocchio, pandas, scipy or
    matplotlib.
    """
    code = (
        "import sys, contextlib, io\n"
        "from pi_algorithms.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    main(['list-pis'])\n"
        "    try:\n"
        "        main(['--help'])\n"
        "    except SystemExit:\n"
        "        pass\n"
        "print(sorted({m.split('.')[0] for m in sys.modules} & {'pinocchio', 'pandas', 'scipy', "
        "'matplotlib'}))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"


def test_program_catalog_is_current():
    """``program_catalog.json`` (what ``list-pis`` prints without importing the programs) lists
    the programs the modules define; after changing a program: ``python -m pi_algorithms.registry``.
    """
    from pi_algorithms.registry import catalog_of_modules, get_program, program_catalog

    assert program_catalog() == catalog_of_modules()
    assert get_program("zmp").outputs == ("zmp_*",)
    with pytest.raises(InputError) as err:
        get_program("no_such_pi")
    assert err.value.key == "PI_NAME" and "known: angular_momentum" in err.value.message


def test_compute_of_a_trial_imports_no_pandas_matplotlib_or_scipy(tmp_path):
    """``pibench compute`` on a trial reads with numpy, keeps the table as arrays and draws with
    Pillow: the libraries whose imports alone took longer than the PIs are not loaded.
    """
    code = (
        "import sys\n"
        "from pi_algorithms.cli import main\n"
        f"assert main(['compute', '--robot', {str(REEMC_ROBOT_YAML)!r}, {str(TRIAL)!r}, "
        f"{str(tmp_path)!r}]) == 0\n"
        "print(sorted({m.split('.')[0] for m in sys.modules} & {'pandas', 'scipy', 'matplotlib', "
        "'tqdm'}))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"
    assert (tmp_path / "balance.png").stat().st_size > 20_000 and (
        tmp_path / "metrics.csv"
    ).is_file()
