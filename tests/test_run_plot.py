"""The run picture of ``pibench compute``: the drawn base of support is the one the PIs use."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import REEMC_ROBOT_YAML, STS_EXPERIMENT

from pi_algorithms.metrics.support import signed_distance_to_hull
from pi_algorithms.outputs.run_plot import plot_run, support_polygon_at
from pi_algorithms.pipeline import compute_run


@pytest.fixture(scope="module")
def result():
    return compute_run(REEMC_ROBOT_YAML, STS_EXPERIMENT / "477_104")


@pytest.mark.parametrize("frame", [0, 400, -1])
def test_drawn_support_polygon_gives_the_pipeline_distances(result, frame):
    frame = frame % len(result.metrics)
    hull = support_polygon_at(result, frame)
    row = result.metrics.iloc[frame]
    for prefix in ("zmp", "cp", "fpe"):
        point = np.array([[row[f"{prefix}_x"], row[f"{prefix}_y"]]])
        assert signed_distance_to_hull(point, hull)[0] == pytest.approx(
            row[f"d_bos_{prefix}"], abs=1e-9
        )


def test_plot_is_a_png(result, tmp_path):
    path = plot_run(result, tmp_path / "balance.png")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 20_000
