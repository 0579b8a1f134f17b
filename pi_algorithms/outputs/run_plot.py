"""One picture of a run's balance: what ``pibench compute`` draws beside the PI files.

Left: the ZMP, CoP, capture point and FPE trajectories (world x-y, m) over the base of support at
the first frame. Right, over time (s): the four signed distances to the base of support (m, > 0
inside), the normalized centroidal angular momentum (1/s) and, when recorded, the chair force (N).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pi_algorithms.metrics.support import convex_hull_vertices
from pi_algorithms.model import SIDES

#: (metrics column prefix, legend label) of the points drawn over the base of support
POINTS = (("zmp", "ZMP"), ("cop", "CoP"), ("cp", "capture point"), ("fpe", "FPE"))


def support_polygon_at(result, frame: int) -> np.ndarray:
    """Convex hull (M, 2), m, world x-y, of the usable soles in contact at ``frame`` (both feet
    when the contact columns say neither), from the feet placements of the Pinocchio pass."""
    fq, robot, table = result.quantities, result.robot, result.metrics
    sides = [s for s in SIDES if bool(table[f"contact_{s}"].iloc[frame])] or list(SIDES)
    corners = [fq.foot_points(s, robot.bos_polygons[s])[frame] for s in sides]
    return convex_hull_vertices(np.vstack(corners)[:, :2])


def plot_run(result, path: str | Path) -> Path:
    """Write the PNG at ``path`` (matplotlib, Agg backend) and return its path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    table, time = result.metrics, result.metrics["time"].to_numpy()
    fig = plt.figure(figsize=(12, 6.5), layout="constrained")
    grid = fig.add_gridspec(3, 2, width_ratios=(1, 1.4))
    over_bos = fig.add_subplot(grid[:, 0])
    hull = support_polygon_at(result, 0)
    over_bos.fill(hull[:, 0], hull[:, 1], color="0.88", edgecolor="0.4",
                  label=f"base of support at t = {time[0]:.2f} s")
    for prefix, label in POINTS:
        over_bos.plot(table[f"{prefix}_x"], table[f"{prefix}_y"], lw=1, label=label)
    over_bos.set(xlabel="x [m]", ylabel="y [m]", aspect="equal", title="Trajectories over the BoS")
    over_bos.legend(fontsize=8, loc="best")

    distances = fig.add_subplot(grid[0, 1])
    for prefix, label in POINTS:
        distances.plot(time, table[f"d_bos_{prefix}"], lw=1, label=label)
    distances.axhline(0.0, color="k", lw=0.8)
    distances.set(ylabel="distance to BoS [m]", title="> 0 inside the base of support")
    distances.legend(fontsize=8, ncol=4)

    momentum = fig.add_subplot(grid[1, 1], sharex=distances)
    for axis in "xyz":
        momentum.plot(time, table[f"am_{axis}"], lw=1, label=f"L{axis} / (m l²)")
    momentum.set(ylabel="[1/s]")
    momentum.legend(fontsize=8, ncol=3)

    chair = fig.add_subplot(grid[2, 1], sharex=distances)
    if "chair_force" in table and np.isfinite(table["chair_force"]).any():
        chair.plot(time, table["chair_force"], color="k", lw=1)
    else:
        chair.text(0.5, 0.5, "no chair force recorded", ha="center", va="center",
                   transform=chair.transAxes)
    chair.set(xlabel="time [s]", ylabel="chair force [N]")
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
