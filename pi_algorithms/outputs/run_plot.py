"""One picture of a run's balance: what ``pibench compute`` draws beside the PI files.

Left: the ZMP, CoP, capture point and FPE trajectories (world x-y, m) over the base of support at
the first frame. Right, over time (s): the four signed distances to the base of support (m, > 0
inside), the normalized centroidal angular momentum (1/s) and, when recorded, the chair force (N).

Long runs are reduced to what the figure can show before drawing: each time series to its minimum
and maximum per column of ``TIME_BINS`` (the envelope a line of every sample would paint), each
trajectory to its steps between the cells of a ``TRAJECTORY_GRID`` x ``TRAJECTORY_GRID`` grid over
its range, each step once (a repeated motion is drawn once). Legends sit at fixed places (no
search over the data). The picture is drawn with ``outputs.raster`` (Pillow), not matplotlib:
0.18 s against 1.85 s CPU for this figure (``benchmarks/plot_renderers.py``), longer than
computing a trial's PIs.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pi_algorithms.metrics.support import convex_hull_vertices
from pi_algorithms.model import SIDES

#: (metrics column prefix, legend label) of the points drawn over the base of support
POINTS = (("zmp", "ZMP"), ("cop", "CoP"), ("cp", "capture point"), ("fpe", "FPE"))
#: time bins of the series (> the ~800 pixel columns of a time axis at 110 dpi)
TIME_BINS = 2000
#: cells per axis of the grid a trajectory is thinned on (> the ~650 pixels of the x-y axes)
TRAJECTORY_GRID = 2000
#: gaps of at most this many steps already drawn between two new ones are drawn again (one
#: polyline instead of two)
BRIDGE_STEPS = 16
#: picture size (pixels) and the layout of the three time panels on the right
WIDTH, HEIGHT = 1320, 715
RIGHT_LEFT, RIGHT_WIDTH, PANEL_HEIGHT, PANEL_STEP = 650, 655, 180, 228


def envelope(
    time: np.ndarray, values: np.ndarray, bins: int = TIME_BINS
) -> tuple[np.ndarray, np.ndarray]:
    """``(time, values)`` reduced to 2 points per bin of equal sample count: the bin's minimum at
    its first time and its maximum at its last time (NaN where the bin is all NaN). Series of at
    most ``2 * bins`` samples are returned as they are.
    """
    n = len(time)
    if n <= 2 * bins:
        return time, values
    starts = np.linspace(0, n, bins + 1).astype(np.intp)[:-1]
    ends = np.r_[starts[1:], n] - 1
    low, high = np.fmin.reduceat(values, starts), np.fmax.reduceat(values, starts)
    return (np.column_stack([time[starts], time[ends]]).ravel(),
            np.column_stack([low, high]).ravel())


def thin_trajectory(
    x: np.ndarray, y: np.ndarray, grid: int = TRAJECTORY_GRID
) -> tuple[np.ndarray, np.ndarray]:
    """The path ``(x, y)`` as the figure can show it: every point snapped to the centre of its cell
    of a ``grid`` x ``grid`` grid over the finite range, and every step between two cells kept
    once (a path that passes over the same cells again, e.g. a repeated motion, adds nothing to
    the picture; a short run of such steps between two new ones is drawn again, ``_bridged``).
    Returns the kept steps in path order as polylines with NaN between them (a NaN of the path
    breaks it as before), then once each cell the path only rests in (no step leaves or enters
    it), alone between NaN. Paths of at most ``2 * grid`` finite points are returned as they are.
    """
    finite = np.isfinite(x) & np.isfinite(y)
    if finite.sum() <= 2 * grid:
        return x, y
    index, centres = [], []
    for axis in (x, y):
        low, high = np.min(axis[finite]), np.max(axis[finite])
        size = max(high - low, 1e-12) / (grid - 1)
        cell = np.floor((np.where(finite, axis, low) - low) / size)
        index.append(cell.astype(np.int64))
        centres.append(low + (cell + 0.5) * size)
    key = np.where(finite, index[0] * grid + index[1], -1)
    moved = np.r_[True, key[1:] != key[:-1]]  # the path without the points that stay in a cell
    key, centres = key[moved], [centre[moved] for centre in centres]
    step = np.flatnonzero((key[:-1] >= 0) & (key[1:] >= 0)) + 1  # the step from point step - 1
    pair = np.minimum(key[step - 1], key[step]) * grid**2 + np.maximum(key[step - 1], key[step])
    kept = np.sort(step[np.unique(pair, return_index=True)[1]])
    kept = _bridged(kept, key)
    starts = np.ones(len(kept), dtype=bool)  # a step not continuing the previous one
    starts[1:] = kept[1:] != kept[:-1] + 1
    order = np.repeat(kept, np.where(starts, 3, 1))  # start: NaN, its first point, its end
    ends = np.cumsum(np.where(starts, 3, 1)) - 1
    order[ends[starts] - 1] = kept[starts] - 1
    order[ends[starts] - 2] = -1
    visited = np.concatenate([key[kept - 1], key[kept]])
    resting = np.flatnonzero((key >= 0) & ~np.isin(key, visited, kind="table"))
    resting = resting[np.unique(key[resting], return_index=True)[1]]
    order = np.concatenate([order, np.column_stack([np.full(len(resting), -1),
                                                     resting]).ravel()])[1:]  # no leading NaN
    drawn = order >= 0
    return (np.where(drawn, centres[0][order], np.nan),
            np.where(drawn, centres[1][order], np.nan))


def _bridged(kept: np.ndarray, key: np.ndarray) -> np.ndarray:
    """The steps ``kept`` (sorted) of the path of cells ``key`` (-1: NaN) with the steps of every
    gap of at most ``BRIDGE_STEPS`` steps without a NaN between two of them: drawing a step again
    paints the same pixels, and one polyline is much cheaper to draw than many short ones.
    """
    if len(kept) < 2:
        return kept
    nan_before = np.cumsum(key < 0)
    start, stop = kept[:-1], kept[1:]  # the points start .. stop - 1 join them
    bridge = (stop - start - 1 <= BRIDGE_STEPS) & (nan_before[stop - 1] == nan_before[start])
    counts = np.where(bridge, stop - start - 1, 0)
    filled = np.repeat(start + 1 - np.cumsum(counts) + counts, counts) + np.arange(counts.sum())
    return np.union1d(kept, filled)


def support_polygon_at(result, frame: int) -> np.ndarray:
    """Convex hull (M, 2), m, world x-y, of the usable soles in contact at ``frame`` (both feet
    when the contact columns say neither), from the feet placements of the Pinocchio pass.
    """
    fq, robot, table = result.quantities, result.robot, result.table
    sides = [s for s in SIDES if bool(table[f"contact_{s}"][frame])] or list(SIDES)
    corners = [fq.foot_points(s, robot.bos_polygons[s], frame) for s in sides]
    return convex_hull_vertices(np.vstack(corners)[:, :2])


def plot_run(result, path: str | Path) -> Path:
    """Write the PNG (``WIDTH`` x ``HEIGHT`` pixels, ``outputs.raster``) at ``path``; return its
    path.
    """
    from pi_algorithms.outputs.raster import COLORS, Canvas, Panel, equal_aspect, limits

    table, time = result.table, result.table["time"]
    canvas = Canvas(WIDTH, HEIGHT)
    hull = support_polygon_at(result, 0)
    paths = [thin_trajectory(table[f"{p}_x"], table[f"{p}_y"]) for p, _ in POINTS]
    box = (90, 45, 440, 560)
    xlim, ylim = equal_aspect(limits(hull[:, 0], *(x for x, _ in paths)),
                              limits(hull[:, 1], *(y for _, y in paths)), box[2], box[3])
    over_bos = Panel(canvas, box, xlim, ylim)
    over_bos.fill(hull[:, 0], hull[:, 1], "#e0e0e0", "#666666")
    for (x, y), color in zip(paths, COLORS, strict=False):
        over_bos.line(x, y, color)
    over_bos.finish("x [m]", "y [m]", "Trajectories over the BoS")
    canvas.legend(
        (box[0] + box[2] / 2, box[1] + box[3] + 45),
        [
            (f"base of support at t = {time[0]:.2f} s", "#e0e0e0", "patch"),
            *((label, color, "line") for (_, label), color in zip(POINTS, COLORS, strict=False)),
        ],
        columns=3,
        anchor="mt",
    )

    series = [
        ("distance to BoS [m]", "> 0 inside the base of support",
         [(label, table[f"d_bos_{p}"]) for p, label in POINTS], 4),
        ("[1/s]", "", [(f"L{a} / (m l²)", table[f"am_{a}"]) for a in "xyz"], 3),
    ]
    chair = table["chair_force"] if "chair_force" in table else np.full(len(time), np.nan)
    time_range = limits(time, margin=0.04)
    for k, (ylabel, title, lines, columns) in enumerate(series):
        reduced = [(label, *envelope(time, values)) for label, values in lines]
        panel = Panel(
            canvas,
            (RIGHT_LEFT, 30 + k * PANEL_STEP, RIGHT_WIDTH, PANEL_HEIGHT),
            time_range,
            limits(*(v for _, _, v in reduced)),
        )
        if k == 0:
            panel.hline(0.0)
        for (_, t, v), color in zip(reduced, COLORS, strict=False):
            panel.line(t, v, color)
        panel.finish(ylabel=ylabel, title=title)
        canvas.legend(
            (RIGHT_LEFT + RIGHT_WIDTH - 4, 34 + k * PANEL_STEP),
            [(label, color, "line") for (label, _, _), color in zip(reduced, COLORS, strict=False)],
            columns,
        )
    box = (RIGHT_LEFT, 30 + 2 * PANEL_STEP, RIGHT_WIDTH, PANEL_HEIGHT)
    recorded = np.isfinite(chair).any()
    t, force = envelope(time, chair)
    panel = Panel(canvas, box, time_range, limits(force) if recorded else (0.0, 1.0))
    panel.line(t, force, "black")
    panel.finish("time [s]", "chair force [N]")
    if not recorded:
        canvas.text((box[0] + box[2] / 2, box[1] + box[3] / 2), "no chair force recorded")
    return canvas.save(path)
