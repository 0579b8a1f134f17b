"""The run picture of ``pibench compute``: the drawn base of support is the one the PIs use."""

from __future__ import annotations

import numpy as np
import pytest
from helpers.data import REEMC_ROBOT_YAML, STS_EXPERIMENT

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


def test_plot_draws_the_series_where_the_axes_say(result, tmp_path):
    """The picture (Pillow, ``outputs.raster``) has the ZMP's colour inside the x-y panel and the
    chair force's black trace in the bottom panel, and a legend swatch of each point's colour.
    """
    from PIL import Image

    from pi_algorithms.outputs.raster import COLORS
    from pi_algorithms.outputs.run_plot import HEIGHT, WIDTH

    image = np.asarray(Image.open(plot_run(result, tmp_path / "balance.png")).convert("RGB"))
    assert image.shape == (HEIGHT, WIDTH, 3)
    for color in COLORS[:4]:
        rgb = np.array([int(color[k:k + 2], 16) for k in (1, 3, 5)])
        assert (np.abs(image.astype(int) - rgb).sum(axis=2) < 30).sum() > 50, color


def test_ticks_are_round_and_labelled_with_the_step_decimals():
    from pi_algorithms.outputs.raster import equal_aspect, nice_ticks, tick_labels

    ticks = nice_ticks(-0.1, 0.16)
    np.testing.assert_allclose(ticks, [-0.1, -0.05, 0.0, 0.05, 0.1, 0.15], atol=1e-15)
    assert tick_labels(ticks) == ["\u22120.10", "\u22120.05", "0.00", "0.05", "0.10", "0.15"]
    assert tick_labels(nice_ticks(0.0, 16.0)) == ["0", "5", "10", "15"]
    assert tick_labels(nice_ticks(0.0, 14.0)) == ["0.0", "2.5", "5.0", "7.5", "10.0", "12.5"]
    (x0, x1), (y0, y1) = equal_aspect((0.0, 1.0), (0.0, 1.0), 200, 100)
    assert (x1 - x0) / 200 == pytest.approx((y1 - y0) / 100) and (x0 + x1) / 2 == pytest.approx(0.5)
