"""Real-time factors (simulated s per wall-clock s and per CPU s) of the MuJoCo scenarios, this tree
against a baseline revision measured in the same run.

    python3 benchmarks/sim_realtime.py                # 2 ms and 1 ms steps, baseline BASELINE_REV
    python3 benchmarks/sim_realtime.py --dt 0.001     # one step size
    python3 benchmarks/sim_realtime.py --baseline-rev main~3 | --baseline /path/to/checkout \
        | --no-baseline
    python3 benchmarks/sim_realtime.py --dt 0.001 --breakdown   # + where this tree's CPU goes

Each figure includes the controller, the contact bookkeeping and (for the scenarios) writing the
run folder, i.e. what ``pibench generate`` costs. Target: >= 10x at the 1 ms step on one core.
Every case runs in its own process, this tree's and the baseline's alternately (the baseline
from a ``git worktree`` of the revision, imported through PYTHONPATH), so both see the same load;
the load average is printed on every row. Wall time is what the shared machine gave; CPU time
(of the process) is what an idle core would give, and ``CPU ms/s`` is CPU ms per simulated s.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
#: the last commit of main before the speed work of issue 16 (joint-rate QP controllers, quadprog)
BASELINE_REV = "2cf09e8"


def standing(dt: float, seconds: float = 3.0) -> float:
    """REEM-C standing still under joint PD + stance gravity compensation, output at 100 Hz.
    This tree: the PD servo in the actuators at every physics step, set-points and feed-forward
    at the controller's period (``Scene.control_step``); a tree without servos (the baseline):
    the PD computed by Python at every step.
    """
    from simulation.controllers.joint_pd import JointPD, Support
    from simulation.scenarios.push_recovery import DEFAULT_ROBOT, standing_configuration
    from simulation.scene import Scene, SceneOptions

    scene = Scene(DEFAULT_ROBOT, options=SceneOptions(timestep=dt))
    q0 = standing_configuration(scene.robot)
    scene.set_state(q0)
    pd = JointPD(scene, supports=tuple(Support(scene.robot.wrench_frames[s]) for s in "lr"))
    every = max(1, round(0.01 / dt))
    period = max(1, round(getattr(pd, "control_period", dt) / dt))
    servo = hasattr(scene, "control_step")
    targets = pd.servo_targets(q0[7:]) if servo else None
    for step in range(0, round(seconds / dt), period):
        record = step % every == 0
        if servo:
            scene.control_step(lambda: pd.apply(targets), remember=record)
        else:  # Scene.step of the baseline remembers every step
            pd.control(q0[7:])
            scene.step()
        if record:
            scene.frame()
        if period > 1:
            scene.step(period - 1, remember=False)
    return seconds


def sit_to_stand_trial(dt: float) -> float:
    from simulation.scenarios import sit_to_stand

    level = sit_to_stand.ladder("P1", 0.415, 1)[0]
    result = sit_to_stand.simulate_trial(level, 1, seed=0, rate_hz=100.0, timestep=dt)
    with tempfile.TemporaryDirectory() as tmp:
        result.recorder.write(Path(tmp) / "run", result.condition)
    return result.recorder.frames[-1].time + dt


def push_recovery(controller: str, dt: float, seconds: float = 2.0) -> float:
    from simulation.scenarios.push_recovery import DEFAULT_ROBOT, Push, run_push

    with tempfile.TemporaryDirectory() as tmp:
        outcome = run_push(controller, Push(20.0, "forward", 1.0, 0.1, "base_link"),
                           Path(tmp) / "run", DEFAULT_ROBOT, seconds, dt)
        return outcome.sim_time


def heavy_interaction(task: str, dt: float, seconds: float = 2.0) -> float:
    from simulation.scenarios.heavy_interaction import load_ladder, run_interaction
    from simulation.scenarios.push_recovery import DEFAULT_ROBOT

    with tempfile.TemporaryDirectory() as tmp:
        run_interaction(task, load_ladder(task, True)[0], Path(tmp) / "run", DEFAULT_ROBOT,
                        seconds, timestep=dt)
        return seconds


CASES = {"standing (joint PD)": standing, "sit-to-stand P1 120 %": sit_to_stand_trial,
         **{f"push-recovery {name}": (lambda dt, n=name: push_recovery(n, dt))
            for name in ("hyon", "abi-farraj", "series-elastic")},
         **{f"heavy-interaction {task}": (lambda dt, t=task: heavy_interaction(t, dt))
            for task in ("lift", "push")}}


def measure(case: str, dt: float) -> dict:
    """Run one case in this process: simulated, wall and CPU seconds. The modules are imported,
    and the robot files parsed where the tree caches them (``simulation.scene.load_robot``),
    before the clocks start (a generator's worker process does both once for all its runs);
    building the scene, simulating and writing the run folder are timed.
    """
    import simulation.scenarios.heavy_interaction  # noqa: F401  (imports MuJoCo, Pinocchio, numpy)
    import simulation.scenarios.sit_to_stand  # noqa: F401
    from simulation import scene
    from simulation.scenarios.push_recovery import DEFAULT_ROBOT

    if hasattr(scene, "load_robot"):  # a tree that parses the robot files once per process
        scene.load_robot(DEFAULT_ROBOT)

    wall, cpu = time.perf_counter(), time.process_time()
    simulated = CASES[case](dt)
    return {"simulated": simulated, "wall": time.perf_counter() - wall,
            "cpu": time.process_time() - cpu}


#: the parts of a run's CPU time that ``--breakdown`` separates (the rest: the scenario's loop,
#: logged energies, building the scene and the controller)
PARTS = ("physics", "control", "frames", "write")


def measure_parts(case: str, dt: float) -> dict:
    """:func:`measure` with the CPU time (s) of its parts (:data:`PARTS`): MuJoCo's ``mj_step``,
    ``mj_step1`` and ``mj_step2`` (physics); the controller updates inside
    ``Scene.control_step`` (its time less the physics in it: settling included); the recorded
    frames (``Scene.frame``: state copies, raw contacts); writing the run folder
    (``RunRecorder.write``: contact sums, CSV files). Each timed call costs ~1 us more (the
    timers), so the total is a little above :func:`measure`'s.
    """
    import mujoco

    from simulation.dataset_writer import RunRecorder
    from simulation.scene import Scene

    spent = dict.fromkeys(PARTS, 0.0)

    def timed(function, part):
        def call(*args, **kwargs):
            start = time.process_time()
            try:
                return function(*args, **kwargs)
            finally:
                spent[part] += time.process_time() - start
        return call

    for name in ("mj_step", "mj_step1", "mj_step2"):  # the modules call mujoco.<name>
        setattr(mujoco, name, timed(getattr(mujoco, name), "physics"))
    control_step = Scene.control_step

    def control(self, update, remember=True):
        physics, start = spent["physics"], time.process_time()
        control_step(self, update, remember)
        spent["control"] += time.process_time() - start - (spent["physics"] - physics)

    Scene.control_step = control
    Scene.frame = timed(Scene.frame, "frames")
    RunRecorder.write = timed(RunRecorder.write, "write")
    return {**measure(case, dt), **spent}


def run_case(case: str, dt: float, root: Path, breakdown: bool = False) -> dict | str:
    """One case in a fresh process importing the code of ``root``; the measurement (with its
    parts: :func:`measure_parts`), or the error's last line.
    """
    env = {**os.environ, "PYTHONPATH": str(root), "OMP_NUM_THREADS": "1"}
    worker = ["--breakdown-worker" if breakdown else "--worker", case, str(dt)]
    proc = subprocess.run([sys.executable, __file__, *worker], env=env,
                          cwd=tempfile.gettempdir(), capture_output=True, text=True)
    if proc.returncode:
        return (proc.stderr.strip().splitlines() or ["failed"])[-1]
    return json.loads(proc.stdout.strip().splitlines()[-1])


@contextmanager
def baseline_tree(args: argparse.Namespace):
    """The baseline checkout: ``--baseline`` as given, or a temporary git worktree of the
    revision.
    """
    if args.no_baseline:
        yield None
    elif args.baseline:
        yield Path(args.baseline).resolve()
    else:
        tmp = Path(tempfile.mkdtemp(prefix="pibench_baseline_")) / "tree"
        subprocess.run(["git", "-C", str(REPO), "worktree", "add", "--detach", "-q", str(tmp),
                        args.baseline_rev], check=True)
        try:
            yield tmp
        finally:
            subprocess.run(["git", "-C", str(REPO), "worktree", "remove", "--force", str(tmp)],
                           check=False)
            shutil.rmtree(tmp.parent, ignore_errors=True)  # the temporary folder around it


def rates() -> str:
    """This tree's control and output rates, from its constants (the baseline ran every
    controller at every physics step).
    """
    from simulation.controllers import abi_farraj, hyon, joint_pd, series_elastic
    from simulation.scenarios import push_recovery

    def hz(period: float) -> str:
        return f"{1 / period:g} Hz"

    return (f"rates (this tree): physics at the step; joint PD and series-elastic motor PD in the "
            f"actuators at every step, set-points {hz(joint_pd.CONTROL_PERIOD)} (joint PD) / "
            f"{hz(series_elastic.CONTROL_PERIOD)} (series-elastic); Hyon "
            f"{hz(hyon.CONTROL_PERIOD)}, Abi-Farraj {hz(abi_farraj.CONTROL_PERIOD)}; frames "
            f"{hz(push_recovery.RECORD_PERIOD)}")


def _cell(m: dict | str | None) -> str:
    if m is None:
        return f"{'-':>26s}"
    if isinstance(m, str):
        return f"{'error: ' + m[:19]:>26s}"
    return (f"{m['simulated'] / m['wall']:>6.1f}x {m['simulated'] / m['cpu']:>6.1f}x "
            f"{1e3 * m['cpu'] / m['simulated']:>8.0f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dt", type=float, action="append", help="physics step(s) in s")
    parser.add_argument("--case", action="append", choices=sorted(CASES), help="default: all")
    parser.add_argument("--baseline-rev", default=BASELINE_REV, help="git revision of the baseline")
    parser.add_argument("--baseline", type=Path, help="a checkout to use as the baseline instead")
    parser.add_argument("--no-baseline", action="store_true")
    parser.add_argument("--breakdown", action="store_true",
                        help="also where this tree's CPU time goes (one more run per case)")
    parser.add_argument("--worker", nargs=2, metavar=("CASE", "DT"), help=argparse.SUPPRESS)
    parser.add_argument("--breakdown-worker", nargs=2, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker or args.breakdown_worker:
        case, dt = args.worker or args.breakdown_worker
        print(json.dumps((measure if args.worker else measure_parts)(case, float(dt))))
        return
    steps, cases = args.dt or [0.002, 0.001], args.case or list(CASES)
    with baseline_tree(args) as base:
        label = "none" if base is None else args.baseline or args.baseline_rev
        print(f"{os.cpu_count()} cores; baseline: {label}; real-time factor wall / CPU, "
              "CPU ms per simulated s")
        print(rates())
        head = f"{'wall':>7s} {'CPU':>7s} {'CPU ms/s':>8s}"
        print(f"{'scenario':26s} {'step':>5s}  {'this tree':^26s}  {'baseline':^26s} "
              f"{'CPU speed-up':>12s}  load (1 min)")
        print(f"{'':26s} {'':5s}  {head}  {head}")
        for case in cases:
            for dt in steps:
                new = run_case(case, dt, REPO)
                old = run_case(case, dt, base) if base is not None else None
                gain = (f"{old['cpu'] / old['simulated'] / (new['cpu'] / new['simulated']):>11.1f}x"
                        if isinstance(new, dict) and isinstance(old, dict) else f"{'-':>12s}")
                print(f"{case:26s} {dt * 1e3:>3g} ms  {_cell(new)}  {_cell(old)} {gain}  "
                      f"{os.getloadavg()[0]:.1f}", flush=True)
        if args.breakdown:
            print_breakdown(cases, steps)


def print_breakdown(cases: list[str], steps: list[float]) -> None:
    """This tree's CPU ms per simulated s by part (:func:`measure_parts`), one run per case."""
    print(f"\nwhere this tree's CPU goes (CPU ms per simulated s; {', '.join(PARTS)}: "
          "measure_parts)")
    print(f"{'scenario':26s} {'step':>5s} {'total':>6s} "
          + " ".join(f"{part:>8s}" for part in PARTS) + f" {'rest':>6s}  load (1 min)")
    for case in cases:
        for dt in steps:
            m = run_case(case, dt, REPO, breakdown=True)
            if isinstance(m, str):
                print(f"{case:26s} {dt * 1e3:>3g} ms  error: {m}")
                continue
            per_s = {k: 1e3 * m[k] / m["simulated"] for k in ("cpu", *PARTS)}
            rest = per_s["cpu"] - sum(per_s[part] for part in PARTS)
            print(f"{case:26s} {dt * 1e3:>3g} ms {per_s['cpu']:>6.0f} "
                  + " ".join(f"{per_s[part]:>8.0f}" for part in PARTS)
                  + f" {rest:>6.0f}  {os.getloadavg()[0]:.1f}", flush=True)


if __name__ == "__main__":
    main()
