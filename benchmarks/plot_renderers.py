"""balance.png of one trial drawn by ``outputs.raster`` (Pillow) and by matplotlib, each in a
fresh process (import + draw + save, what ``pibench compute`` pays), best of ``--repeat``.

The matplotlib figure is drawn the fastest way it allows: the Agg canvas without pyplot, imported
when drawing, the same downsampled series (``run_plot.envelope``, ``thin_trajectory``), legends
at fixed places (no "best" search) and a fixed layout (no constrained layout). The line prints
CPU and wall seconds of each and the 1-minute load average.

    python3 benchmarks/plot_renderers.py [--repeat 3]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
TRIAL = REPO / "sample_data" / "reemc_sts" / "477_104"
ROBOT = REPO / "sample_data" / "reemc_sts" / "robot.yaml"

#: the child: computes the trial, then times drawing it with the renderer named by argv[1]
CHILD = r"""
import resource, sys, time
import numpy as np
from pi_algorithms.pipeline import compute_run
from pi_algorithms.outputs.run_plot import POINTS, envelope, support_polygon_at, thin_trajectory

def matplotlib_plot(result, path):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    table, time_ = result.table, result.table["time"]
    fig = Figure(figsize=(12, 6.5), dpi=110)
    FigureCanvasAgg(fig)
    fig.subplots_adjust(left=0.07, right=0.985, top=0.95, bottom=0.09, wspace=0.18, hspace=0.3)
    grid = fig.add_gridspec(3, 2, width_ratios=(1, 1.4))
    over_bos = fig.add_subplot(grid[:, 0])
    hull = support_polygon_at(result, 0)
    over_bos.fill(hull[:, 0], hull[:, 1], color="0.88", edgecolor="0.4", label="base of support")
    for prefix, label in POINTS:
        over_bos.plot(*thin_trajectory(table[prefix + "_x"], table[prefix + "_y"]), lw=1,
                      label=label)
    over_bos.set(xlabel="x [m]", ylabel="y [m]", aspect="equal", title="Trajectories over the BoS")
    over_bos.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.08), ncol=3)
    panels = [("distance to BoS [m]", [("d_bos_" + p, l) for p, l in POINTS]),
              ("[1/s]", [("am_" + a, "L" + a) for a in "xyz"]),
              ("chair force [N]", [("chair_force", "chair")])]
    for k, (ylabel, lines) in enumerate(panels):
        axes = fig.add_subplot(grid[k, 1])
        for column, label in lines:
            axes.plot(*envelope(time_, table[column]), lw=1, label=label)
        axes.set(ylabel=ylabel)
        axes.legend(fontsize=8, ncol=4, loc="upper right")
    fig.savefig(path, dpi=110)

result = compute_run(sys.argv[2], sys.argv[3])
start = time.process_time(), time.perf_counter()
if sys.argv[1] == "raster":
    from pi_algorithms.outputs.run_plot import plot_run
    plot_run(result, sys.argv[4])
else:
    matplotlib_plot(result, sys.argv[4])
print(time.process_time() - start[0], time.perf_counter() - start[1])
"""


def timed(renderer: str, out: Path) -> tuple[float, float]:
    """(CPU s, wall s) of drawing with ``renderer`` in a fresh interpreter."""
    done = subprocess.run(
        [sys.executable, "-c", CHILD, renderer, str(ROBOT), str(TRIAL), str(out)],
        capture_output=True, text=True, check=True, cwd=REPO,
    )
    cpu, wall = map(float, done.stdout.split())
    return cpu, wall


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as work:
        for renderer in ("raster", "matplotlib"):
            runs = [timed(renderer, Path(work) / f"{renderer}.png") for _ in range(args.repeat)]
            cpu, wall = min(r[0] for r in runs), min(r[1] for r in runs)
            print(f"  balance.png by {renderer:10s} {cpu:5.2f} s CPU, {wall:5.2f} s wall "
                  f"(import + draw + save, fresh process, best of {args.repeat}; "
                  f"load {os.getloadavg()[0]:.1f})", flush=True)


if __name__ == "__main__":
    main()
