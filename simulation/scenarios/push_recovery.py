"""``pibench generate push-recovery``: pushes of increasing impulse on the pelvis or torso.

Each run: the robot stands in the standing posture under one of the balancing controllers of
``simulation.controllers`` (Hyon 2007, Abi-Farraj 2019, series-elastic gravity compensation), a
rectangular force pulse of ``impulse / duration`` newtons acts at the CoM of the pushed body from
``push_time`` on, and the run goes on until ``duration`` s or a fall. Fall: the CoM drops below
``FALL_HEIGHT_RATIO`` of its initial height or the pelvis tilts more than ``FALL_TILT`` [rad].
Success (recovered) = no fall and the CoM at rest at the end (:func:`at_rest`); ``outcome`` says
``recovered``, ``fell`` or ``moving`` (still swaying or tipping when the run ends). A run folder
(unified format + ground_truth.csv) is written per push with ``condition.yaml``: ``protocol:
push_recovery, controller, push_impulse (N s), push_direction, push_time (s), push_duration (s),
push_body, success, outcome`` and, where the controller defines one, its energy. ``pibench
generate push-recovery --out OUT`` writes one experiment folder per controller.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import mujoco
import numpy as np
import pinocchio as pin
import yaml
from tqdm import tqdm

from pi_algorithms.bundled import SAMPLES, bundled_path
from pi_algorithms.errors import InputError
from pi_algorithms.model import SIDES
from simulation.dataset_writer import RunRecorder, copy_robot_files
from simulation.failures import report_failure
from simulation.parallel import Runner, add_run_arguments
from simulation.scene import BoxObject, Scene, SceneOptions

HELP = "pushes of increasing impulse on a standing robot, per balancing controller"
DEFAULT_ROBOT = bundled_path(SAMPLES, "reemc_sts", "robot.yaml")
#: fall: CoM below this share of its initial height, or pelvis tilt above FALL_TILT (rad)
FALL_HEIGHT_RATIO = 0.8
FALL_TILT = 0.6
COS_FALL_TILT = float(np.cos(FALL_TILT))
#: time simulated and recorded after a fall is detected [s], with the joints braked at their angles
#: of that instant (a safety stop, ``Scene.brake``: joint PD ``BRAKE_GAINS`` [N m/rad, N m s/rad]
#: within the effort limits instead of the controller): the data show the fall, which the PIs' own
#: fall criteria then see
FALL_TAIL = 0.3
BRAKE_GAINS = (1500.0, 30.0)
#: time the standing robot settles into the floor contacts under its controller before the
#: recording (and the data clock) starts [s] (``Scene.settle``)
STANDING_SETTLE = 0.5
#: recovered = no fall and at rest at the end: horizontal CoM speed below REST_SPEED [m/s] over
#: the last REST_WINDOW [s] (the "at rest" of the push_recovery PI)
REST_SPEED = 0.05
REST_WINDOW = 0.2
#: period of the recorded frames [s] (100 Hz)
RECORD_PERIOD = 0.01
DIRECTIONS = {
    "forward": (1.0, 0.0),
    "backward": (-1.0, 0.0),
    "left": (0.0, 1.0),
    "right": (0.0, -1.0),
}
#: standing posture (rad): knees bent, feet flat (hip + knee + ankle pitch = 0), arms down
STANDING_JOINTS = {
    "leg_left_3_joint": -0.32, "leg_left_4_joint": 0.66, "leg_left_5_joint": -0.34,
    "leg_right_3_joint": -0.32, "leg_right_4_joint": 0.66, "leg_right_5_joint": -0.34,
    "arm_left_1_joint": 0.05, "arm_left_2_joint": 0.13, "arm_left_4_joint": 0.88,
    "arm_right_1_joint": 0.05, "arm_right_2_joint": 0.13, "arm_right_4_joint": 0.88,
}


def standing_configuration(robot, joints: dict[str, float] = STANDING_JOINTS) -> np.ndarray:
    """Pinocchio q (nq,) of ``robot`` (RobotModel) in the given joint posture, soles on z = 0 and
    the feet's midpoint at the world origin (unlisted joints at 0).
    """
    model = robot.model
    q = pin.neutral(model)
    for name, value in joints.items():
        if model.existJointName(name):
            q[model.joints[model.getJointId(name)].idx_q] = value
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    soles = np.array([data.oMf[robot.wrench_frames[s]].translation for s in SIDES])
    feet = [data.oMf[robot.foot_frames[s]] for s in SIDES]
    corners = np.vstack([f.translation + robot.sole_polygons[s] @ f.rotation.T
                         for f, s in zip(feet, SIDES, strict=True)])
    q[0] -= soles[:, 0].mean()
    q[1] -= soles[:, 1].mean()
    q[2] -= corners[:, 2].min()
    return q


@dataclass
class Push:
    """A rectangular force pulse: ``impulse`` [N s] over ``duration`` [s] from ``start`` [s], in the
    horizontal ``direction`` (a key of :data:`DIRECTIONS`, world axes), on ``body``.
    """

    impulse: float
    direction: str = "forward"
    start: float = 1.0
    duration: float = 0.1
    body: str = "base_link"

    def __post_init__(self) -> None:
        self._on = np.array([*DIRECTIONS[self.direction], 0.0]) * self.impulse / self.duration
        self._off = np.zeros(3)

    def force(self, t: float) -> np.ndarray:
        """World force [N] at time ``t`` [s]: one of two arrays (do not modify), so that a caller
        can tell a change by identity.
        """
        return self._on if self.start <= t < self.start + self.duration else self._off


@dataclass
class Outcome:
    """Result of one simulated run: success flag, fall flag, simulated time [s], wall time [s],
    energy summary, fall time [s].
    """

    success: bool
    fell: bool
    sim_time: float
    wall_time: float
    energy: dict = field(default_factory=dict)
    #: data-clock time [s] of the control update that detected the fall (None: no fall)
    fall_time: float | None = None

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per wall-clock second (inf for no wall time)."""
        return self.sim_time / self.wall_time if self.wall_time > 0 else float("inf")


def has_fallen(scene: Scene, com_z0: float) -> bool:
    """Fall criterion of this module (CoM height ratio, pelvis tilt: the angle between the pelvis
    z axis and the world's, whose cosine is R[2, 2]).
    """
    d, root = scene.data, scene.root_body
    return bool(d.subtree_com[root, 2] < FALL_HEIGHT_RATIO * com_z0
                or d.xmat[root, 8] < COS_FALL_TILT)


def at_rest(recorder: RunRecorder) -> bool:
    """Horizontal CoM speed (finite differences of the recorded MuJoCo CoM) below REST_SPEED over
    the last REST_WINDOW s of the recorded frames.
    """
    t = np.array([f.time for f in recorder.frames])
    com = np.array([f.com[:2] for f in recorder.frames])
    speed = np.linalg.norm(np.gradient(com, t, axis=0), axis=1)
    return bool(np.all(speed[t >= t[-1] - REST_WINDOW] < REST_SPEED))


def control_steps(scene: Scene, controller) -> int:
    """Physics steps per control update: the controller's ``control_period`` [s] (its attribute;
    default: every physics step) over the scene's time step; 1 when the period is shorter than a
    step. Between updates the torques are held (zero-order hold). Raises ValueError when the
    period is not a whole number of steps.
    """
    dt = scene.model.opt.timestep
    period = max(getattr(controller, "control_period", dt), dt)
    steps = round(period / dt)
    if abs(steps * dt - period) > 1e-9:
        raise ValueError(f"control period {period} s is not a multiple of the physics step {dt} s")
    return steps


def simulate(scene: Scene, controller, duration: float, recorder: RunRecorder | None = None,
             record_every: int | None = None, force: Callable[[float], np.ndarray] | None = None,
             push_body: str = "base_link", probe: Callable[[], dict[str, float]] | None = None,
             on_control: Callable[[float], None] | None = None) -> Outcome:
    """Run the closed loop from the scene's current state for ``duration`` [s] or until a fall.

    Every :func:`control_steps` physics steps, ``controller.torques(q, v)`` gives the actuator
    commands (joint torques, or servo commands for a controller that set servo gains) from the
    Pinocchio state at that step (``Scene.control_step``), held until the next update (one
    ``mj_step`` call with ``nstep`` for the held steps), and the fall criterion is checked after
    the update's step. A controller with a ``logged()`` method (name -> float, e.g. its energy,
    evaluated at every ``record_every``-th physics step, a multiple of the control period) has
    those values written as ground-truth columns (NaN once the controller is off after a fall)
    and their maximum and last finite values in the outcome. ``force(t)``: external force [N] on
    ``push_body``, sampled at the control updates (a pulse must start and end on one:
    :func:`check_push_timing`); ``on_control(t)``: scenario hook called before each control
    update (e.g. to move the hand set-points the controller reads, or to ramp a load);
    ``probe()``: scenario values (name -> float) recorded as further ground-truth columns. Every
    ``record_every``-th physics step is recorded (default: :data:`RECORD_PERIOD`). After a fall
    the joints are braked and the run goes on for ``FALL_TAIL`` s (or to ``duration``), so that
    the recorded data show it.
    """
    com_z0 = scene.mujoco_com()[2]
    logged = getattr(controller, "logged", None)
    history: dict[str, list[float]] = {}
    dt = scene.model.opt.timestep
    steps, every = int(round(duration / dt)), control_steps(scene, controller)
    record_every = record_every or max(1, round(RECORD_PERIOD / dt))
    if record_every % every:
        raise ValueError(f"record_every = {record_every} steps is not a multiple of the "
                         f"{every} steps of a control period")
    start = time.perf_counter()
    fallen, end, braked, applied, fall_time = False, steps, None, None, None

    def update() -> None:
        scene.apply_torques(controller.torques(*scene.robot_state()))

    for k in range(0, steps, every):  # k: index of the physics step of a control update
        if k >= end:
            break
        t = scene.data.time
        if on_control is not None:
            on_control(t)
        if force is not None and (pushed := force(t)) is not applied:
            scene.push(pushed, push_body)
            applied = pushed
        record = k % record_every == 0
        if fallen:  # before the step: a drive's brake may set its state (SeriesElasticScene)
            q, v = scene.robot_state()
            scene.brake(BRAKE_GAINS[0] * (braked - q[7:]) - BRAKE_GAINS[1] * v[6:])
            scene.step(remember=record)
        else:
            scene.control_step(update, remember=record)
        if record:  # a control update too: logged() belongs to its state
            values = logged() if logged is not None else {}
            if fallen:  # the controller is off: its values are undefined
                values = dict.fromkeys(values, float("nan"))
            for key, value in values.items():
                history.setdefault(key, []).append(value)
            if recorder is not None:
                recorder.record(scene.frame(), **values, **(probe() if probe is not None else {}))
        if not fallen and has_fallen(scene, com_z0):
            fallen, braked, fall_time = True, scene.robot_state()[0][7:], t
            end = min(steps, k + 1 + int(round(FALL_TAIL / dt)))
        held = min(every, end - k) - 1  # the period's other steps, commands held
        if held > 0:
            scene.step(held, remember=False)
    wall = time.perf_counter() - start
    summary = {}
    for key, series in history.items():
        finite = np.asarray(series)[np.isfinite(series)]
        summary[f"{key}_max"] = float(finite.max()) if finite.size else float("inf")
        summary[f"{key}_final"] = float(finite[-1]) if finite.size else float("nan")
    return Outcome(success=not fallen, fell=fallen, sim_time=scene.data.time, wall_time=wall,
                   energy=summary, fall_time=fall_time)


def controller_diagnostics(controller) -> dict:
    """condition.yaml keys of a controller's ``diagnostics()`` (none without the method)."""
    diagnostics = getattr(controller, "diagnostics", None)
    return diagnostics() if diagnostics is not None else {}


def check_push_timing(push: "Push", period: float) -> None:
    """Raise ValueError unless the pulse starts and ends on a control update (``period`` [s]),
    where :func:`simulate` samples the force.
    """
    for name, value in (("start", push.start), ("start + duration", push.start + push.duration)):
        if abs(value / period - round(value / period)) > 1e-6:
            raise ValueError(f"push {name} = {value} s is not a multiple of the control period "
                             f"{period} s")


def settle_standing(scene: Scene, controller) -> None:
    """Let the standing robot settle under ``controller`` for STANDING_SETTLE s; the data clock
    starts after it. A controller logging an energy about its equilibrium
    (``reference_energy_to_current_state``) takes the settled state as that equilibrium.
    """
    scene.settle(
        lambda: scene.apply_torques(controller.torques(*scene.robot_state())),
        STANDING_SETTLE,
        control_steps(scene, controller),
    )
    rebase = getattr(controller, "reference_energy_to_current_state", None)
    if rebase is not None:
        rebase()


# -- controllers ------------------------------------------------------------------------------
def make_hyon(robot_yaml: Path, options: SceneOptions, objects: tuple[BoxObject, ...] = ()):
    """Scene + Hyon 2007 controller standing in :data:`STANDING_JOINTS`."""
    from simulation.controllers.hyon import HyonController
    from simulation.controllers.support import SupportKinematics

    scene = Scene(robot_yaml, objects=objects, options=options)
    q0 = standing_configuration(scene.robot)
    scene.set_state(q0)
    return scene, HyonController(SupportKinematics.from_robot(scene.robot, pin.WORLD), q0)


def make_abi_farraj(robot_yaml: Path, options: SceneOptions, objects: tuple[BoxObject, ...] = (),
                    hand_frames: tuple[str, ...] = (), scene_class: type[Scene] = Scene):
    """Scene (of ``scene_class``) + Abi-Farraj 2019 controller standing in :data:`STANDING_JOINTS`,
    the ``hand_frames`` under Cartesian compliance.
    """
    from simulation.controllers.abi_farraj import AbiFarrajController
    from simulation.controllers.support import SupportKinematics

    scene = scene_class(robot_yaml, objects=objects, options=options)
    q0 = standing_configuration(scene.robot)
    scene.set_state(q0)
    kin = SupportKinematics.from_robot(scene.robot)
    return scene, AbiFarrajController(kin, q0, hand_frames=hand_frames)


def make_series_elastic(
    robot_yaml: Path, options: SceneOptions, objects: tuple[BoxObject, ...] = ()
):
    """Series-elastic scene + gravity-compensation controller, motors at their equilibrium; the
    robot.yaml the scene writes gets the controller's ``compliance:`` section.
    """
    from simulation.controllers.series_elastic import SeriesElasticController, SeriesElasticScene

    scene = SeriesElasticScene(robot_yaml, objects=objects, options=options)
    controller = SeriesElasticController(scene, standing_configuration(scene.robot))
    controller.initialize()
    scene.robot_yaml_extra = controller.compliance_section()
    return scene, controller


#: controller name -> factory(robot_yaml, scene options, objects) -> (scene, controller)
CONTROLLERS: dict[str, Callable] = {"hyon": make_hyon, "abi-farraj": make_abi_farraj,
                                    "series-elastic": make_series_elastic}


def push_ladder(quick: bool) -> list[float]:
    """Push impulses [N s]: 10..40 by 10 with --quick, else 5..60 by 5."""
    return [10.0, 20.0, 30.0, 40.0] if quick else [float(i) for i in range(5, 65, 5)]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``pibench generate push-recovery``: output folder, controllers, push levels,
    robot, jobs.
    """
    parser.add_argument("--out", type=Path, required=True,
                        help="folder receiving one experiment folder per controller")
    parser.add_argument(
        "--robot", type=Path, default=DEFAULT_ROBOT, help="robot.yaml (URDF beside it)"
    )
    parser.add_argument("--controller", action="append", choices=sorted(CONTROLLERS),
                        help="controller(s) to run (repeatable; default: all)")
    parser.add_argument("--direction", choices=sorted(DIRECTIONS), default="forward")
    parser.add_argument(
        "--body", default="base_link", help="pushed link (base_link or torso_2_link)"
    )
    parser.add_argument("--impulse", type=float, action="append", help="push impulse(s) [N s]")
    parser.add_argument("--push-time", type=float, default=1.0, help="push start [s]")
    parser.add_argument("--push-duration", type=float, default=0.1, help="push length [s]")
    parser.add_argument(
        "--duration", type=float, default=None, help="run length [s] (3, quick 2.5)"
    )
    parser.add_argument("--quick", action="store_true", help="small ladder, short runs")
    add_run_arguments(parser)


def run(args: argparse.Namespace) -> int:
    """One experiment folder per controller (robot files, a run folder per push, summary.yaml)."""
    with Runner(args.jobs) as runner:
        start(runner, args)()
    return 0


def start(runner: Runner, args: argparse.Namespace) -> Callable[[], None]:
    """Submit the push series of ``args`` (the options of :func:`add_arguments`) to ``runner``;
    returns the function that collects them and writes each controller's ``summary.yaml``.
    """
    controllers = args.controller or sorted(CONTROLLERS)
    impulses = sorted(args.impulse or push_ladder(args.quick))
    duration = args.duration or (2.5 if args.quick else 3.0)
    tasks = {(name, impulse): (name, Push(impulse, args.direction, args.push_time,
                                          args.push_duration, args.body),
                               args.out / name / f"{args.direction}_{impulse:g}Ns", args.robot,
                               duration, args.timestep, args.out / name)
             for name in controllers for impulse in impulses}
    outcomes = runner.map(run_push, tasks.values())

    def finish() -> None:
        runs: dict[str, list[dict]] = {name: [] for name in controllers}
        for (name, impulse), task, outcome in tqdm(
            zip(tasks, tasks.values(), outcomes, strict=True),
            total=len(tasks),
            desc="push-recovery",
            unit="run",
        ):
            runs[name].append({"run": task[2].name, "push_impulse": impulse,
                               "success": outcome.success})
            if not outcome.success:
                report_failure(f"push-recovery {name}", task[2])
        for name in controllers:
            write_summary(args.out / name, {"controller": name, "push_direction": args.direction,
                                            "push_body": args.body}, runs[name], "push_impulse")

    return finish


def write_summary(experiment: Path, header: dict, runs: list[dict], *load_keys: str) -> dict:
    """``summary.yaml`` of an experiment: the runs and, per load key, ``max_<key>_survived``: the
    load of the last success before the first failure, walking the runs by the first key (None
    when the first fails).
    """
    survived = None
    for entry in sorted(runs, key=lambda r: r[load_keys[0]]):
        if not entry["success"]:
            break
        survived = entry
    summary = {**header, **{f"max_{key}_survived": None if survived is None else survived[key]
                            for key in load_keys}, "runs": runs}
    (experiment / "summary.yaml").write_text(yaml.safe_dump(summary, sort_keys=False))
    return summary


def run_push(controller: str, push: Push, run_dir: Path, robot_yaml: Path = DEFAULT_ROBOT,
             duration: float = 3.0, timestep: float = 0.002, experiment: Path | None = None,
             foot_friction: float = SceneOptions.foot_friction) -> Outcome:
    """Simulate one push with ``controller`` and write its run folder; returns the outcome.

    The robot files go into the run folder, or into ``experiment`` (its parent) when given;
    ``foot_friction``: the soles' friction on the floor (robot.yaml ``contacts`` says it too).
    """
    options = SceneOptions(timestep=timestep, foot_friction=foot_friction)
    scene, ctrl = CONTROLLERS[controller](Path(robot_yaml), options)
    if mujoco.mj_name2id(scene.model, mujoco.mjtObj.mjOBJ_BODY, push.body) < 0:
        raise InputError(f"no link '{push.body}' to push in the robot model", file=scene.urdf,
                         key="--body")
    check_push_timing(push, control_steps(scene, ctrl) * timestep)
    settle_standing(scene, ctrl)
    recorder = RunRecorder(scene)
    outcome = simulate(scene, ctrl, duration, recorder, force=push.force, push_body=push.body)
    outcome.success = outcome.success and at_rest(recorder)
    condition = {
        "protocol": "push_recovery",
        "controller": controller,
        "push_impulse": push.impulse,
        "push_direction": push.direction,
        "push_time": push.start,
        "push_duration": push.duration,
        "push_body": push.body,
        "disturbance_windows": [[push.start, push.start + push.duration]],
        "success": outcome.success,
        "outcome": "recovered" if outcome.success else "fell" if outcome.fell else "moving",
        "fall_time": None if outcome.fall_time is None else round(outcome.fall_time, 4),
        **outcome.energy,
        **controller_diagnostics(ctrl),
        **(ctrl.support_trigger_energies() if hasattr(ctrl, "support_trigger_energies") else {}),
    }
    recorder.write(run_dir, condition, copy_robot=experiment is None)
    if experiment is not None:
        copy_robot_files(scene, experiment)
    return outcome
