"""Server-side pieces of the web pages, without a browser: the kinematic-tree drawing, the base of
support drawn under the trajectories, and the shaping of PI values for the tables.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from helpers.data import STS_EXPERIMENT

from app.services.overlay import POLYGON_TOLERANCE, same_polygon, support_polygons
from app.web import views
from app.web.kinematic_tree import link_origins, render_kinematic_tree_svg
from pi_algorithms.errors import InputError
from pi_algorithms.metrics.support import signed_distance_to_hull

URDF = STS_EXPERIMENT / "reemc_identified.urdf"


def test_link_origins_match_pinocchio_forward_kinematics_at_zero():
    positions, edges = link_origins(URDF)
    model = pin.buildModelFromUrdf(str(URDF))  # fixed base: the root link is the world frame
    data = model.createData()
    pin.framesForwardKinematics(model, data, np.zeros(model.nq))
    bodies = {f.name: data.oMf[i].translation for i, f in enumerate(model.frames)
              if f.type == pin.FrameType.BODY}
    assert set(bodies) <= set(positions) and len(bodies) > 50
    for name, expected in bodies.items():
        np.testing.assert_allclose(positions[name], expected, atol=1e-12, err_msg=name)
    assert len(edges) == len(positions) - 1  # a tree


def test_tree_svg_labels_feet_by_joint_name_and_rejects_bad_urdf(tmp_path):
    svg = render_kinematic_tree_svg(
        URDF, {"leg_left_6_joint": "left foot", "right_sole_link": "right sole"}
    )
    assert svg.lstrip().startswith("<?xml") and "<svg" in svg
    assert "left foot" in svg and "right sole" in svg
    broken = tmp_path / "broken.urdf"
    broken.write_text("<robot name='x'><link name='a'/><link name='b'/></robot>")  # two roots
    with pytest.raises(InputError, match="exactly one root link") as error:
        link_origins(broken)
    assert error.value.file == broken


def test_support_polygon_is_the_one_the_bos_distances_were_computed_against():
    """The polygon drawn under the trajectories, rebuilt by the web layer, gives the pipeline's own
    signed distances for ZMP, CoP, CP and FPE at the first and last frame.
    """
    from pi_algorithms.pipeline import compute_run

    trial = STS_EXPERIMENT / "477_104"
    table = compute_run(STS_EXPERIMENT / "robot.yaml", trial).metrics
    contact = {s: table[f"contact_{s}"].to_numpy() > 0.5 for s in ("l", "r")}
    drawn = support_polygons(STS_EXPERIMENT / "robot.yaml", trial, contact)
    assert drawn[0]["label"].startswith("base of support at start")
    # the end polygon, or the start one when no vertex moved more than POLYGON_TOLERANCE
    end_tolerance = 2e-6 if len(drawn) == 2 else POLYGON_TOLERANCE
    for frame, polygon, tolerance in ((0, drawn[0]["polygon"], 2e-6),  # 6-digit rounding
                                      (len(table) - 1, drawn[-1]["polygon"], end_tolerance)):
        for name in ("zmp", "cop", "cp", "fpe"):
            point = table[[f"{name}_x", f"{name}_y"]].to_numpy()[frame]
            expected = table[f"d_bos_{name}"].iloc[frame]
            assert math.isfinite(expected), (frame, name)
            got = signed_distance_to_hull(point[None], np.asarray(polygon)[None])[0]
            assert got == pytest.approx(expected, abs=tolerance), (frame, name)


def test_same_polygon_ignores_vertex_order_not_motion():
    square = [[0, 0], [1, 0], [1, 1], [0, 1]]
    assert same_polygon(square, square[2:] + square[:2])
    assert not same_polygon(square, [[x + 0.01, y] for x, y in square])


def test_display_of_every_eurobench_type():
    assert views.display_value({"type": "scalar", "value": 0.0412345}) == "0.04123"
    assert views.display_value({"type": "scalar", "value": float("nan")}) == "—"
    assert (
        views.display_value({"type": "vector", "value": [1.0, 2.5], "label": ["a", "b"]})
        == "a: 1, b: 2.5"
    )
    assert views.display_value({"type": "vector", "value": list(range(10))}) == "10 values, 0 … 9"
    assert (
        views.display_value({"type": "matrix", "value": [[1, 2, 3], [4, 5, 6]]}) == "2 × 3 matrix"
    )
    assert (
        views.display_value({"type": "vector_of_vector", "values": [{"value": [1]}] * 3})
        == "3 vectors"
    )
    assert views.display_value({"type": "vector_of_matrix", "value": [{}, {}]}) == "2 matrices"
    assert views.display_value({"type": "string", "value": "ok"}) == "ok"


def test_pi_rows_follow_the_protocol_then_list_the_rest():
    protocol = [{"name": "sts_success", "unit": "1"}, {"name": "sts_duration", "unit": "s"}]
    results = {"zmp_x_mean": {"type": "scalar", "value": 0.1, "unit": "m"},
               "sts_duration": {"type": "scalar", "value": 2.25}}
    main, others = views.pi_rows(results, protocol)
    assert [(r["name"], r["display"], r["unit"]) for r in main] == [
        ("sts_success", "not computed", "1"), ("sts_duration", "2.25", "s")]
    assert [(r["name"], r["unit"]) for r in others] == [("zmp_x_mean", "m")]


def test_facts_get_captions_with_units():
    scalars, lists = views.split_facts(
        {"mass_model": 77.6, "foot_frames": {"left": "a"}, "joints": ["j1"]}
    )
    assert scalars == [("Mass, URDF [kg]", 77.6), ("Foot frames left", "a")]
    assert lists == [("Joints", ["j1"])]


def test_timestamps_are_time_elements_and_validation_errors_name_the_parameter():
    from datetime import datetime

    assert (
        views.when(datetime(2026, 3, 4, 5, 6, 7))
        == '<time datetime="2026-03-04T05:06:07">2026-03-04 05:06</time>'
    )
    assert views.when(None) == "—"
    errors = [{"loc": ("path", "run_id"), "msg": "Input should be a valid integer", "input": "abc"}]
    assert views.validation_message(errors) == "run_id 'abc': Input should be a valid integer"
