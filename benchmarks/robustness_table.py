"""How far the sit-to-stand events and PIs of the two real REEM-C trials move under sensor faults.

For each trial of ``sample_data/reemc_sts`` and each fault of
``pi_algorithms.robustness.PERTURBATIONS``, prints perturbed − clean per event (ms) and PI, or the
error that refused the faulty run, as one Markdown table (the one docs/robustness.md shows), then
the wall time and the load average.

    python3 benchmarks/robustness_table.py [--work DIR]
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

from pi_algorithms.model import RobotModel
from pi_algorithms.robustness import (
    EVENTS,
    PERTURBATIONS,
    PIS,
    Trial,
    compare,
    perturbed_folder,
    run_outcome,
)

EXPERIMENT = Path(__file__).resolve().parents[1] / "sample_data" / "reemc_sts"
TRIALS = ("477_104", "498_125")
#: column title, display scale and decimals per value (events and durations in ms, distances and
#: speeds in mm, mm/s, normalized angular momentum in 1e-3/s)
COLUMNS = {
    "sts_motion_start": ("start ms", 1e3, 1),
    "sts_seat_off_time": ("seat-off ms", 1e3, 1),
    "sts_end": ("end ms", 1e3, 1),
    "sts_phase1_duration": ("T1 ms", 1e3, 1),
    "sts_phase2_duration": ("T2 ms", 1e3, 1),
    "sts_duration": ("total ms", 1e3, 1),
    "chair_max_load": ("chair max N", 1.0, 1),
    "foot_max_impact_force": ("foot impact N", 1.0, 1),
    "zmp_bos_distance_percent_inside_motion": ("ZMP in BoS %", 1.0, 1),
    "zmp_bos_distance_min_phase2": ("ZMP min T2 mm", 1e3, 2),
    "cop_bos_distance_mean_motion": ("CoP mean mm", 1e3, 2),
    "angular_momentum_norm_max_motion": ("L max 1e-3/s", 1e3, 2),
    "com_velocity_norm_max_motion": ("v max mm/s", 1e3, 2),
    "chair_alignment_residual_pct": ("chair fit residual % m·g", 1.0, 1),
}


def _cell(name: str, value: float, sign: str = "+") -> str:
    _, scale, decimals = COLUMNS[name]
    return f"{value * scale:{sign}.{decimals}f}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--work", type=Path, default=None, help="folder for the perturbed copies (temporary)"
    )
    args = parser.parse_args()
    robot = RobotModel.from_config(EXPERIMENT / "robot.yaml")
    columns = [*EVENTS, *PIS]
    start = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        work = args.work or Path(tmp)
        print("| trial | fault | " + " | ".join(COLUMNS[c][0] for c in columns) + " | success |")
        print("|---|---|" + "---|" * (len(columns) + 1))
        for trial_name in TRIALS:
            trial = Trial(EXPERIMENT / trial_name)
            clean = run_outcome(robot, EXPERIMENT / trial_name)
            print(
                f"| {trial_name} | none (values) | "
                + " | ".join(_cell(c, clean[c], "") for c in columns)
                + f" | {clean['sts_success']:.0f} |"
            )
            for p in PERTURBATIONS:
                result = run_outcome(robot, perturbed_folder(trial, p, work / trial_name / p.name))
                if isinstance(result, str):
                    print(f"| {trial_name} | {p.name} | refused: {result} |" + " |" * len(columns))
                    continue
                delta = compare(clean, result)
                print(
                    f"| {trial_name} | {p.name} | "
                    + " | ".join(_cell(c, delta[c]) for c in columns)
                    + f" | {result['sts_success']:.0f} |"
                )
    print(
        f"\n{len(TRIALS) * (len(PERTURBATIONS) + 1)} runs in {time.perf_counter() - start:.1f} s, "
        f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}"
    )


if __name__ == "__main__":
    main()
