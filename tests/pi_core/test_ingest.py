"""Ingestion: CSV reader, robot.yaml, Euler-rate conversion, run reading and time alignment."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pinocchio as pin
import pytest
from helpers.data import REEMC_ROBOT_YAML, STS_EXPERIMENT
from helpers.trials import (
    base_trajectory,
    edit_cell,
    small_trial,
    write_robot,
)

from pi_algorithms.errors import InputError
from pi_algorithms.ingest import csv_reader, load_robot_config, read_run
from pi_algorithms.ingest.base_motion import (
    base_configuration,
    base_rotation,
    base_velocity_acceleration,
)
from pi_algorithms.ingest.chair_alignment import _row_medians
from pi_algorithms.ingest.csv_reader import read_table
from pi_algorithms.ingest.robot_config import REQUIRED_KEYS
from pi_algorithms.model import RobotModel

TRIAL = STS_EXPERIMENT / "477_104"
RUN_FILES = ("pos.csv", "vel.csv", "acc.csv", "trq.csv", "ftl.csv", "ftr.csv")


@pytest.fixture(scope="module")
def robot() -> RobotModel:
    return RobotModel.from_config(REEMC_ROBOT_YAML)


# ------------------------------------------------------------------ CSV reader


def test_reader_detects_separator_and_reads_values(tmp_path):
    semi, comma = tmp_path / "a.csv", tmp_path / "b.csv"
    semi.write_text("time;x\n0;1.5\n0.1;2\n")
    comma.write_text("time, x\n0, 1.5\n0.1, 2\n")
    for path in (semi, comma):
        table = read_table(path, required=("time", "x"))
        assert table.columns == ["time", "x"]
        np.testing.assert_array_equal(table.values, [[0.0, 1.5], [0.1, 2.0]])


def test_reader_fast_path_equals_the_text_path():
    """The C float parser (used when every cell is a number) and the per-cell text path (used to
    locate a bad cell) give the same values, bit for bit, on a real trial.
    """
    path = STS_EXPERIMENT / "477_104" / "vel.csv"
    table = read_table(path)
    text = csv_reader.parse_text(path, ";")
    np.testing.assert_array_equal(
        table.values, csv_reader.cells_to_float(text, table.columns, path)
    )
    assert table.values.shape == (len(text), 37)  # time, 6 base columns, 30 joints


@pytest.mark.parametrize("body, row, column, words", [
    ("time;x\n0;1\n0.1;abc\n", 3, "x", "not a finite number"),
    ("time;x\n0;1\n0.1;nan\n", 3, "x", "not a finite number"),
    ("time;x\n0;inf\n0.1;1\n", 2, "x", "not a finite number"),
    ("time;x\n0;1\n0.1;\n", 3, "x", "empty value"),
    ("time;x\n0;1\n0.2;1\n0.2;1\n", 4, "time", "not increasing"),
    ("time;x\n0;1\n0.2;1\n0.1;1\n", 4, "time", "not increasing"),
])
def test_reader_errors_name_row_and_column(tmp_path, body, row, column, words):
    path = tmp_path / "f.csv"
    path.write_text(body)
    with pytest.raises(InputError) as err:
        read_table(path)
    assert (err.value.row, err.value.column) == (row, column)
    assert words in err.value.message and "f.csv" in str(err.value)


def test_reader_missing_file_and_column(tmp_path):
    with pytest.raises(InputError, match="file not found"):
        read_table(tmp_path / "nope.csv")
    path = tmp_path / "f.csv"
    path.write_text("time;x\n0;1\n")
    with pytest.raises(InputError) as err:
        read_table(path, required=("time", "y"))
    assert err.value.column == "y"


# ------------------------------------------------------------------ robot.yaml


def test_robot_config_values():
    cfg = load_robot_config(REEMC_ROBOT_YAML)
    assert cfg.base_columns[3:] == ("base_link_rz", "base_link_ry", "base_link_rx")
    assert cfg.base_rotation_order == "zyx"
    assert (cfg.mass, cfg.leg_length, cfg.knee_height) == (77.5, 0.85853, 0.415)
    assert cfg.sole_shape_l.shape == (4, 3) and cfg.urdf_path.name == "reemc_identified.urdf"
    assert cfg.bos_scale is None and cfg.friction is None


@pytest.mark.parametrize("key", REQUIRED_KEYS)
def test_robot_config_missing_key(tmp_path, key):
    with pytest.raises(InputError) as err:
        load_robot_config(write_robot(tmp_path, **{key: None}))
    assert err.value.key == key and "robot.yaml" in str(err.value)


@pytest.mark.parametrize("changes, key", [
    ({"bos_scale": 1.5}, "bos_scale"),
    ({"leg_length": -1}, "leg_length"),
    ({"sole_shape_l": [[0, 0, 0], [1, 0, 0]]}, "sole_shape_l"),
    ({"gravity": [0, -9.81]}, "gravity"),
    ({"base_rotation_order": "zzx"}, "base_rotation_order"),
    ({"robotmodel": "missing.urdf"}, "robotmodel"),
])
def test_robot_config_bad_values(tmp_path, changes, key):
    with pytest.raises(InputError) as err:
        load_robot_config(write_robot(tmp_path, **changes))
    assert err.value.key == key


COMPLIANCE = {"joints": ["leg_left_4_joint", "leg_right_4_joint"], "stiffness": [3000, 2500],
              "motor_inertia": 0.5, "kp_motor": [400, 300.0], "ankle_joints": ["leg_left_4_joint"],
              "kd_motor": 2.0, "alpha": 0}


def test_robot_config_optional_keys_parsed(tmp_path):
    cfg = load_robot_config(
        write_robot(
            tmp_path,
            bos_scale=0.75,
            friction=0.5,
            sts_joints=["leg_left_4_joint", "leg_right_4_joint"],
            chair_contact={"frames": ["leg_left_3_link"], "point": [0.11, 0.09, 0]},
            compliance=COMPLIANCE,
            hand_contacts=[
                {
                    "frame": "hand_left_mrl_link",
                    "type": "rectangle",
                    "half_size": [0.05, 0.03],
                    "normal": [2, 0, 0],
                    "point": [0, 0, 0.1],
                },
                {"frame": "hand_right_mrl_link", "friction": 0.4},
            ],
        )
    )
    assert cfg.bos_scale == 0.75 and cfg.friction == 0.5
    assert cfg.sts_joints == ("leg_left_4_joint", "leg_right_4_joint")
    assert cfg.chair_contact.frames == ("leg_left_3_link",)
    np.testing.assert_array_equal(cfg.chair_contact.point, [0.11, 0.09, 0.0])
    c = cfg.compliance
    assert (
        c.joints == ("leg_left_4_joint", "leg_right_4_joint")
        and c.alpha == 0.0
        and c.dofs == ((0,), (1,))
    )
    np.testing.assert_array_equal(c.stiffness, [3000, 2500])
    np.testing.assert_array_equal(c.motor_inertia, [0.5, 0.5])  # one number for every joint
    np.testing.assert_array_equal(c.voltage_to_torque, [1.0, 1.0])
    assert c.ankle.tolist() == [True, False]
    palm, point = cfg.hand_contacts
    # z = normal, x = frame y
    np.testing.assert_array_equal(palm.rotation, [[0, 0, 1], [1, 0, 0], [0, 1, 0]])
    np.testing.assert_array_equal(palm.half_size, [0.05, 0.03])
    np.testing.assert_array_equal(palm.point, [0, 0, 0.1])
    assert palm.friction is None and point.friction == 0.4 and point.half_size is None
    np.testing.assert_array_equal(point.rotation, np.eye(3))
    RobotModel.from_config(cfg)  # every name exists in the URDF


@pytest.mark.parametrize(
    "changes, key",
    [
        ({"friction": 0}, "friction"),
        ({"friction": "high"}, "friction"),
        ({"friction": True}, "friction"),
        ({"sts_joints": "leg_left_4_joint"}, "sts_joints"),
        ({"sts_joints": ["leg_left_4_joint", 3]}, "sts_joints[1]"),
        ({"sts_joints": ["a", "a"]}, "sts_joints[1]"),
        ({"chair_contact": ["leg_left_3_link"]}, "chair_contact"),
        ({"chair_contact": {"frames": ["leg_left_3_link"]}}, "chair_contact.point"),
        ({"chair_contact": {"frames": [], "point": [0, 0, 0]}}, "chair_contact.frames"),
        (
            {"chair_contact": {"frames": ["leg_left_3_link"], "point": [0, 0]}},
            "chair_contact.point",
        ),
        ({"compliance": [1, 2]}, "compliance"),
        ({"compliance": {**COMPLIANCE, "stifness": 1}}, "compliance.stifness"),
        ({"compliance": {**COMPLIANCE, "joints": [1]}}, "compliance.joints[0]"),
        ({"compliance": {**COMPLIANCE, "kd_link": [1, 2, 3]}}, "compliance.kd_link"),
        (
            {"compliance": {k: v for k, v in COMPLIANCE.items() if k != "kp_motor"}},
            "compliance.kp_motor",
        ),
        ({"hand_contacts": {"frame": "hand_left_mrl_link"}}, "hand_contacts"),
        (
            {"hand_contacts": [{"frame": "hand_left_mrl_link"}, {"point": [0, 0, 0]}]},
            "hand_contacts[1].frame",
        ),
        (
            {"hand_contacts": [{"frame": "hand_left_mrl_link", "radius": 0.04}]},
            "hand_contacts[0].radius",
        ),
        (
            {"hand_contacts": [{"frame": "hand_left_mrl_link", "type": "sphere"}]},
            "hand_contacts[0].type",
        ),
        (
            {"hand_contacts": [{"frame": "hand_left_mrl_link", "type": "rectangle"}]},
            "hand_contacts[0].half_size",
        ),
        (
            {"hand_contacts": [{"frame": "hand_left_mrl_link", "half_size": [0.1, 0.1]}]},
            "hand_contacts[0].half_size",
        ),
        (
            {
                "hand_contacts": [
                    {"frame": "hand_left_mrl_link", "type": "rectangle", "half_size": [0.1, -0.1]}
                ]
            },
            "hand_contacts[0].half_size[1]",
        ),
        (
            {"hand_contacts": [{"frame": "hand_left_mrl_link", "normal": [0, 0, 0]}]},
            "hand_contacts[0].normal",
        ),
        (
            {"hand_contacts": [{"frame": "hand_left_mrl_link", "point": [0, 0]}]},
            "hand_contacts[0].point",
        ),
        (
            {"hand_contacts": [{"frame": "hand_left_mrl_link", "friction": 0}]},
            "hand_contacts[0].friction",
        ),
        ({"hand_contacts": [{"frame": ""}]}, "hand_contacts[0].frame"),
        ({"bos_polygon_r": [[0, 0, 0], [1, 0, 0]]}, "bos_polygon_r"),
        ({"modelformat": "sdf"}, "modelformat"),
        ({"robotname": ""}, "robotname"),
    ],
)
def test_robot_config_bad_optional_keys_name_the_key(tmp_path, changes, key):
    with pytest.raises(InputError) as err:
        load_robot_config(write_robot(tmp_path, **changes))
    assert err.value.key == key and err.value.file.name == "robot.yaml"


# ------------------------------------------------------------------ Euler rates -> free-flyer


@pytest.mark.parametrize("order", ["zyx", "xyz", "yxz"])
def test_base_velocity_and_acceleration_match_finite_differences(order):
    """ω from Rᵀ Ṙ, v_lin = Rᵀ ṗ and the spatial acceleration d/dt (Rᵀ ṗ, ω), by central
    differences.
    """
    t = np.linspace(0.0, 2.0, 9)
    h = 1e-5
    pos, vel, acc = base_trajectory(t)
    v, a = base_velocity_acceleration(pos, vel, acc, order)
    rot = base_rotation(pos[:, 3:], order)
    rot_p = base_rotation(base_trajectory(t + h)[0][:, 3:], order)
    rot_m = base_rotation(base_trajectory(t - h)[0][:, 3:], order)
    omega_x = rot.transpose(0, 2, 1) @ (rot_p - rot_m) / (2 * h)
    omega = np.stack([omega_x[:, 2, 1], omega_x[:, 0, 2], omega_x[:, 1, 0]], axis=1)
    np.testing.assert_allclose(v[:, 3:], omega, atol=1e-8)
    np.testing.assert_allclose(v[:, :3], np.einsum("nji,nj->ni", rot, vel[:, :3]), atol=1e-12)
    v_p = base_velocity_acceleration(*base_trajectory(t + h), order)[0]
    v_m = base_velocity_acceleration(*base_trajectory(t - h)[:2], np.zeros((len(t), 6)), order)[0]
    np.testing.assert_allclose(a, (v_p - v_m) / (2 * h), atol=1e-7)


def test_base_configuration_integrates_with_pinocchio():
    """pin.integrate(q(t), v(t) dt) reaches q(t + dt): the free-flyer velocity is in the base
    frame.
    """
    model = pin.Model()
    model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "base")
    t = np.array([0.4, 0.4 + 1e-6])
    pos, vel, acc = base_trajectory(t)
    q = base_configuration(pos, "zyx")
    v, _ = base_velocity_acceleration(pos, vel, acc, "zyx")
    stepped = pin.integrate(model, q[0], v[0] * 1e-6)
    assert np.abs(pin.difference(model, stepped, q[1])).max() < 1e-11


# ------------------------------------------------------------------ run reading


def test_read_sample_run(robot):
    run = read_run(TRIAL, robot)
    assert run.q.shape == (774, robot.nq) and run.v.shape == (774, robot.nv)
    assert run.tau.shape == (774, 30) and run.wrench_l.shape == (774, 6)
    np.testing.assert_allclose(np.linalg.norm(run.q[:, 3:7], axis=1), 1.0, atol=1e-12)
    # a joint lands at its model index: leg_right_4_joint is model joint 11 (q index 7 + 9)
    pos = read_table(TRIAL / "pos.csv")
    k = robot.joint_names.index("leg_right_4_joint")
    np.testing.assert_array_equal(
        run.q[:, robot.joint_q_indices[k]], pos.column("leg_right_4_joint")
    )
    assert run.chair_force is not None and "own signal" in run.chair_alignment


def test_columns_are_mapped_by_name(tmp_path, robot):
    run_dir = small_trial(tmp_path)
    before = read_run(run_dir, robot)
    for name in ("pos.csv", "vel.csv", "acc.csv", "trq.csv"):
        rows = [line.split(";") for line in (run_dir / name).read_text().splitlines()]
        order = [0, *range(len(rows[0]) - 1, 0, -1)]  # time first, the rest reversed
        (run_dir / name).write_text("\n".join(";".join(r[k] for k in order) for r in rows) + "\n")
    after = read_run(run_dir, robot)
    for field in ("q", "v", "a", "tau"):
        np.testing.assert_array_equal(getattr(before, field), getattr(after, field))


def test_force_torque_interpolated_on_the_kinematic_clock(tmp_path, robot):
    run_dir = small_trial(tmp_path)
    ft = read_table(run_dir / "ftl.csv")
    shifted = ft.values.copy()
    shifted[:, 0] += 0.004                       # F/T stamps 4 ms late, one row fewer
    body = "\n".join(";".join(f"{x:.17g}" for x in row) for row in shifted[:-1])
    (run_dir / "ftl.csv").write_text(";".join(ft.columns) + "\n" + body + "\n")
    run = read_run(run_dir, robot)
    expected = np.interp(run.time, shifted[:-1, 0], shifted[:-1, 3])
    np.testing.assert_allclose(run.wrench_l[1:, 2], expected[1:], rtol=0, atol=1e-12)
    # the first kinematic frame is 4 ms before the first F/T row: within one step, edge held
    assert run.wrench_l[0, 2] == shifted[0, 3]


def test_degrees_are_rejected(tmp_path, robot):
    run_dir = small_trial(tmp_path)
    edit_cell(run_dir / "pos.csv", 5, "leg_left_4_joint", "72.5")
    with pytest.raises(InputError) as err:
        read_run(run_dir, robot)
    assert (err.value.row, err.value.column) == (5, "leg_left_4_joint")
    assert "degrees" in err.value.message


def test_chair_start_time_from_condition(tmp_path, robot):
    run_dir = small_trial(tmp_path)
    t0 = read_table(run_dir / "pos.csv").time[0]
    (run_dir / "chair_z_pre.csv").write_text(
        "secs;nsecs;force_z\n1619687774;900000000;500\n1619687775;400000000;0\n")
    (run_dir / "condition.yaml").write_text(f"chair_start_time: {t0 + 0.1}\nchair_height: 0.44\n")
    run = read_run(run_dir, robot)
    expected = np.interp(run.time - t0 - 0.1, [0.0, 0.5], [500.0, 0.0])
    inside = (run.time >= t0 + 0.1) & (run.time <= t0 + 0.6)
    np.testing.assert_allclose(run.chair_force[inside], expected[inside], atol=1e-9)
    assert np.isnan(run.chair_force[run.time < t0 + 0.1 - 0.5]).all()
    assert run.condition["chair_height"] == 0.44 and "condition.yaml" in run.chair_alignment


def test_chair_aligned_by_its_own_signal(tmp_path, robot):
    """A chair force built as weight − foot load, stamped on a wall clock: the offset is
    recovered.
    """
    run_dir = small_trial(tmp_path)
    base = read_run(run_dir, robot)
    feet = base.wrench_l[:, 2] + base.wrench_r[:, 2]
    t_chair = np.arange(base.time[0], base.time[-1], 1 / 80)
    chair = 77.5 * 9.81 - np.interp(t_chair, base.time, feet)
    wall = t_chair + 1619687774.37
    secs = np.floor(wall).astype(int)
    nsecs = np.round((wall - secs) * 1e9).astype(int)
    rows = "\n".join(f"{s};{ns};{f:.17g}" for s, ns, f in zip(secs, nsecs, chair, strict=True))
    (run_dir / "chair_z_pre.csv").write_text("secs;nsecs;force_z\n" + rows + "\n")
    run = read_run(run_dir, robot)
    offset = float(run.chair_alignment.split("offset ")[1].split(" s")[0])
    recovered = t_chair[0] - (wall[0] - secs[0])  # true offset from (stamps - secs[0]) to kinematic
    assert abs(offset - recovered) < 1 / 80
    ok = np.isfinite(run.chair_force)
    assert ok.sum() > 60
    assert np.abs(run.chair_force[ok] - (77.5 * 9.81 - feet[ok])).max() < 0.1 * np.ptp(chair)


# ------------------------------------------------------------------ chair alignment and short files


def _chair_copy(tmp_path: Path, edit) -> Path:
    """477_104 in ``tmp_path/run`` with its chair force (secs;nsecs;force_z) changed by ``edit``
    (force (M,) N, stamps (M,) s from the first secs -> new force).
    """
    run_dir = tmp_path / "run"
    shutil.copytree(TRIAL, run_dir)
    table = read_table(run_dir / "chair_z_pre.csv")
    stamps = table.column("secs") - table.column("secs")[0] + table.column("nsecs") * 1e-9
    force = edit(table.column("force_z").copy(), stamps)
    rows = "\n".join(f"{int(s)};{int(ns)};{f:.17g}" for s, ns, f in
                     zip(table.column("secs"), table.column("nsecs"), force, strict=True))
    (run_dir / "chair_z_pre.csv").write_text("secs;nsecs;force_z\n" + rows + "\n")
    return run_dir


def _offset(run) -> float:
    return float(run.chair_alignment.split("offset ")[1].split(" s")[0])


def test_chair_alignment_ignores_a_dropout_and_a_spike(tmp_path, robot):
    """A 0.1 s dropout to 0 N while seated and a +900 N spike during the unloading move the fitted
    offset by less than 10 ms (measured 6 ms); the note reports the residual and counts the glitch
    samples as outliers.
    """
    clean = read_run(TRIAL, robot)

    def glitch(force, stamps):
        force[(stamps > 0.45) & (stamps < 0.55)] = 0.0
        force[int(np.argmin(np.abs(stamps - 1.05)))] += 900.0
        return force

    run = read_run(_chair_copy(tmp_path, glitch), robot)
    assert abs(_offset(run) - _offset(clean)) < 0.01
    assert (
        "residual" in clean.chair_alignment
        and ", 0 of 105 samples outliers" in clean.chair_alignment
    )
    outliers = int(run.chair_alignment.split(" of 105 samples outliers")[0].split(", ")[-1])
    assert outliers >= 9  # 8 dropout samples + the spike


def test_chair_that_the_feet_do_not_mirror_is_refused(tmp_path, robot):
    """Foot sensors that never take the load (force_z constant, e.g. F/T files of a standing run):
    chair + feet cannot be constant, the fit is refused, naming the file and pointing to
    chair_start_time.
    """
    run_dir = _chair_copy(tmp_path, lambda force, stamps: force)
    for name in ("ftl.csv", "ftr.csv"):
        frame = pd.read_csv(run_dir / name, sep=";")
        frame["force_z"] = 330.0
        frame.to_csv(run_dir / name, sep=";", index=False)
    with pytest.raises(InputError) as err:
        read_run(run_dir, robot)
    assert err.value.file.name == "chair_z_pre.csv" and "chair_start_time" in err.value.message
    assert "residual" in err.value.message


def test_a_short_file_is_an_error_naming_it_and_both_spans(tmp_path, robot):
    run_dir = tmp_path / "run"
    shutil.copytree(TRIAL, run_dir)
    lines = (run_dir / "vel.csv").read_text().splitlines()
    (run_dir / "vel.csv").write_text("\n".join(lines[:300]) + "\n")   # 299 of 774 rows
    with pytest.raises(InputError) as err:
        read_run(run_dir, robot)
    assert err.value.file.name == "vel.csv"
    assert "vel.csv 0.000-5.960 s (299 rows)" in err.value.message
    assert "pos.csv 0.000-15.460 s (774 rows)" in err.value.message
    assert "--crop-to-common" in err.value.message


def test_crop_to_common_keeps_the_span_every_file_covers(tmp_path, robot):
    run_dir = small_trial(tmp_path)
    lines = (run_dir / "ftr.csv").read_text().splitlines()
    (run_dir / "ftr.csv").write_text("\n".join([lines[0], *lines[11:]]) + "\n")   # 10 rows late
    run = read_run(run_dir, robot, crop_to_common=True)
    pos = read_table(run_dir / "pos.csv")
    np.testing.assert_array_equal(run.time, pos.time[10:])
    np.testing.assert_array_equal(
        run.q[:, robot.joint_q_indices[0]], pos.column(robot.joint_names[0])[10:]
    )
    assert np.isfinite(run.wrench_r).all() and "70 of 80 pos.csv rows" in run.clock_note
    (run_dir / "condition.yaml").write_text("crop_to_common: true\n")
    assert read_run(run_dir, robot).n_frames == 70
    (run_dir / "condition.yaml").write_text("crop_to_common: 'yes'\n")
    with pytest.raises(InputError) as err:
        read_run(run_dir, robot)
    assert err.value.key == "crop_to_common"


def test_chair_fit_row_medians_are_numpys_nanmedian():
    """The chair fit's row medians equal ``np.nanmedian`` exactly: odd and even counts of values,
    NaN at either end (offsets past the foot data), a row of NaN only.
    """
    rng = np.random.default_rng(7)
    r = rng.normal(size=(6, 9)) * 100
    r[1, :2] = r[2, -3:] = r[3, :4] = np.nan
    r[4, :] = np.nan
    with pytest.warns(RuntimeWarning, match="All-NaN slice"):
        expected = np.nanmedian(r, axis=1, keepdims=True)
    np.testing.assert_array_equal(_row_medians(r), expected)

