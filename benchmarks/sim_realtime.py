"""Real-time factors (simulated s per wall-clock s) of the MuJoCo scenarios on this machine.

    python3 benchmarks/sim_realtime.py            # 2 ms and 1 ms steps
    python3 benchmarks/sim_realtime.py --dt 0.002 # one step size

Each figure includes the controller, the contact bookkeeping and (for the scenarios) writing
the run folder, i.e. what ``pibench generate`` costs. Target: >= 5x for REEM-C standing and
sit-to-stand at 1-2 ms steps. Two figures per case: simulated time over wall-clock time, and
over the CPU time of this process (what an idle core gives; the machine is shared).
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import pinocchio as pin

from simulation.controllers.joint_pd import JointPD, Support
from simulation.scenarios import sit_to_stand
from simulation.scene import Scene, SceneOptions

ROBOT = sit_to_stand.DEFAULT_ROBOT


def standing(dt: float, seconds: float = 3.0) -> float:
    """REEM-C standing still under joint PD + stance gravity compensation (output at 100 Hz)."""
    from simulation.scenarios.push_recovery import standing_configuration

    scene = Scene(ROBOT, options=SceneOptions(timestep=dt))
    q0 = standing_configuration(scene.robot)
    scene.set_state(q0)
    pd = JointPD(scene, supports=tuple(Support(scene.robot.wrench_frames[s]) for s in "lr"))
    every = max(1, round(0.01 / dt))
    for step in range(round(seconds / dt)):
        pd.control(q0[7:])
        scene.step()
        if step % every == 0:
            scene.frame()
    return seconds


def sit_to_stand_trial(dt: float) -> float:
    level = sit_to_stand.ladder("P1", 0.415, 1)[0]
    result = sit_to_stand.simulate_trial(level, 1, seed=0, rate_hz=100.0, timestep=dt)
    with tempfile.TemporaryDirectory() as tmp:
        result.recorder.write(Path(tmp) / "run", result.condition)
    return result.recorder.frames[-1].time + dt


def push_recovery(controller: str, dt: float, seconds: float = 2.0) -> float:
    from simulation.scenarios.push_recovery import Push, run_push

    with tempfile.TemporaryDirectory() as tmp:
        outcome = run_push(controller, Push(20.0, "forward", 1.0, 0.1, "base_link"),
                           Path(tmp) / "run", ROBOT, seconds, dt)
        return outcome.sim_time


def heavy_interaction(task: str, dt: float, seconds: float = 2.0) -> float:
    from simulation.scenarios.heavy_interaction import load_ladder, run_interaction

    with tempfile.TemporaryDirectory() as tmp:
        run_interaction(task, load_ladder(task, True)[0], Path(tmp) / "run", ROBOT, seconds,
                        timestep=dt)
        return seconds


def real_time_factors(case, dt: float) -> tuple[float, float]:
    """(simulated / wall, simulated / CPU) seconds of one case."""
    wall, cpu = time.perf_counter(), time.process_time()
    simulated = case(dt)
    return simulated / (time.perf_counter() - wall), simulated / (time.process_time() - cpu)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dt", type=float, action="append", help="physics step(s) in s")
    args = parser.parse_args()
    cases = {"standing (joint PD)": standing, "sit-to-stand P1 120 %": sit_to_stand_trial}
    for name in ("hyon", "abi-farraj", "series-elastic"):
        cases[f"push-recovery {name}"] = lambda dt, n=name: push_recovery(n, dt)
    for task in ("lift", "push"):
        cases[f"heavy-interaction {task}"] = lambda dt, t=task: heavy_interaction(t, dt)
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores, pin {pin.__version__}")
    steps = args.dt or [0.002, 0.001]
    print(f"{'scenario':28s}" + "".join(f"{f'{dt * 1e3:g} ms wall / CPU':>22s}" for dt in steps))
    for name, case in cases.items():
        cells = [real_time_factors(case, dt) for dt in steps]
        print(f"{name:28s}" + "".join(f"{w:>14.1f}x /{c:>5.1f}x" for w, c in cells), flush=True)


if __name__ == "__main__":
    main()
