"""``pibench generate heavy-interaction``: lifting a payload, pushing a table (Abi-Farraj
controller).

The hands are under Cartesian compliance (Abi-Farraj et al. 2019, F_int of eq. 9): the controller
does not know the payload or the table, it sees only the compliance forces its hands command.
Loading starts at ``load_start`` and reaches its full value ``LOAD_RAMP`` s later:

- ``lift``: a free box of ``payload_mass`` [kg] between both hands is held still until
  ``load_start`` (an upward support force equal to its weight at its CoM, MuJoCo's gravity
  compensation of the body, and nothing else acting on it), when each hand grasps it (a MuJoCo
  ``connect`` equality between the hand link origin and the box, :class:`GraspScene`) and handed
  over: the support fades from the weight to zero over ``LOAD_RAMP`` s, set at the control
  updates (as a person passing a box, paper Exp. 1).
  The hands hold their set-points compliantly and the CoM shifts back (eq. 15).
- ``push``: a table (a box welded to the world) stands just in front of the hands; from
  ``load_start`` the hand set-points move into it over ``LOAD_RAMP`` s so that each hand presses
  with ``hand_force`` [N] (set-point offset = force / hand stiffness). The robot.yaml written
  declares the contacts the scene has (:func:`hand_contacts_section`: a point at the front of each
  hand sphere, normal -x world, MuJoCo's friction of the pair), and condition.yaml the window in
  which the table really touches the hands (:func:`contact_window`).

Success = no fall (:func:`simulation.scenarios.push_recovery.has_fallen`) and, for ``lift``, the
payload still on the hands at the end. condition.yaml (the keys of protocols/heavy_interaction.yaml
and ``pi_algorithms.scenarios.programs.hand_force``): ``protocol: heavy_interaction``, ``task``
(``payload_lift`` or ``table_push``), ``hand_force`` [N per hand: the commanded push, or half the
payload's weight], ``payload_mass`` [kg, lift], ``load_start`` [s], ``load_time`` [s, from when the
full hand force acts = load_start + LOAD_RAMP], for ``push`` ``hand_contact_start`` /
``hand_contact_end`` [s, kinematic clock: the first / last recorded frame where the table's force on
the hands exceeds ``TOUCH_FORCE``; absent when they never touch], ``success``, the controller and
the GIWC potential summary. ``pibench generate heavy-interaction --out OUT`` writes one experiment
folder per task (robot files, run folders, ``summary.yaml``).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Callable

import mujoco
import numpy as np
import pinocchio as pin
from tqdm import tqdm

from pi_algorithms.model import SIDE_NAMES
from simulation.dataset_writer import RunRecorder, copy_robot_files
from simulation.failures import report_failure
from simulation.parallel import Runner, add_run_arguments
from simulation.scenarios.push_recovery import (
    DEFAULT_ROBOT,
    controller_diagnostics,
    make_abi_farraj,
    settle_standing,
    simulate,
    write_summary,
)
from simulation.scene import BoxObject, Scene, SceneOptions

HELP = "lifting a payload / pushing a table of increasing load, Abi-Farraj controller"
HAND_FRAMES = ("hand_left_mrl_link", "hand_right_mrl_link")
#: hand sphere radius of the scene (SceneOptions.hand_radius) [m] and gap to the table [m]
HAND_RADIUS = SceneOptions().hand_radius
TABLE_GAP = 0.01
#: when the loading starts [s]
LOAD_START = 0.5
#: time over which the load reaches its full value (payload handover, table push set-points) [s]
LOAD_RAMP = 1.0
#: condition.yaml ``task`` of each CLI task (the protocol's names)
TASK_NAMES = {"lift": "payload_lift", "push": "table_push"}
#: hand positions at the standing posture (world, m), from the standing configuration
HANDS_X, HANDS_Y, HANDS_Z = 0.267, 0.29, 0.816
#: the table touches the hands while its force on them exceeds this [N] (MuJoCo: 0 when apart)
TOUCH_FORCE = 1.0
#: direction (world) of the force the table's near face applies to a hand
TABLE_NORMAL = np.array([-1.0, 0.0, 0.0])


class GraspScene(Scene):
    """:class:`Scene` with an inactive ``connect`` equality ``grasp_<side>`` from each hand link to
    the ``payload`` box; :meth:`grasp` anchors them where the hands are and activates them.

    The box's CoM lies on the line through both grasp points (no gravity moment about it) and the
    box does not collide (it is carried by the two grasps only). :meth:`support` sets the share
    of its weight a helper carries (1 at first: the box floats at rest). ``payload_body``: the
    box's MuJoCo body id.
    """

    def _build_spec(self) -> mujoco.MjSpec:
        spec = super()._build_spec()
        box = spec.geom("payload")
        box.contype, box.conaffinity = 2, 2  # no common bit with the robot and the floor (1)
        spec.body("payload").gravcomp = 1.0
        for side, link in zip(SIDE_NAMES.values(), self.options.hand_links, strict=True):
            spec.add_equality(name=f"grasp_{side}", type=mujoco.mjtEq.mjEQ_CONNECT, name1=link,
                              name2="payload", objtype=mujoco.mjtObj.mjOBJ_BODY, active=False)
        return spec

    def _index(self) -> None:
        super()._index()
        m = self.model  # name lookups cost ~20 us each: once, not per recorded frame
        self.payload_body = m.body("payload").id
        #: per side (left, right): the grasp equality and the hand link's body
        self._grasps = [(m.equality(f"grasp_{side}").id, m.body(link).id)
                        for side, link in zip(SIDE_NAMES.values(), self.options.hand_links,
                                              strict=True)]

    def grasp(self) -> None:
        """Weld the payload box to both hands where they touch it (MuJoCo equality constraints)."""
        m, d = self.model, self.data
        box = self.payload_body
        R, p = d.xmat[box].reshape(3, 3), d.xpos[box]
        for eq, hand in self._grasps:
            m.eq_data[eq, :3] = 0.0  # the hand link origin ...
            # ... stays where it is on the box
            m.eq_data[eq, 3:6] = R.T @ (d.xpos[hand] - p)
            d.eq_active[eq] = 1

    def support(self, share: float) -> None:
        """An upward force of ``share`` times the payload's weight at its CoM (MuJoCo's
        ``gravcomp`` of the box body), until changed.
        """
        self.model.body_gravcomp[self.payload_body] = share

    def grasp_forces(self) -> dict[str, float]:
        """Force (N, world) the payload applies to each hand through the grasp, as ground-truth
        columns ``{l,r}grasp_f{x,y,z}`` (MuJoCo's constraint force on the hand body).
        """
        d = self.data
        equality = np.flatnonzero(d.efc_type[:d.nefc] == mujoco.mjtConstraint.mjCNSTR_EQUALITY)
        owner = d.efc_id[equality]
        out = {}
        for side, (eq, _) in zip(SIDE_NAMES.values(), self._grasps, strict=True):
            rows = equality[owner == eq]
            force = d.efc_force[rows].tolist() if len(rows) == 3 else [0.0] * 3
            out.update({f"{side[0]}grasp_f{a}": f for a, f in zip("xyz", force, strict=True)})
        return out

    def external_sources(self) -> dict[str, np.ndarray]:
        """:meth:`Scene.external_sources` plus ``payload_left``/``payload_right``: the grasp force
        (:meth:`grasp_forces`) at the hand link origin, where the ``connect`` anchor holds the
        box (a point: no torque).
        """
        out = super().external_sources()
        forces = self.grasp_forces()
        for side, (_, hand) in zip(SIDE_NAMES.values(), self._grasps, strict=True):
            force = [forces[f"{side[0]}grasp_f{a}"] for a in "xyz"]
            out[f"payload_{side}"] = np.concatenate([force, np.zeros(3), self.data.xpos[hand]])
        return out


def payload(mass: float) -> BoxObject:
    """A bar-like box between both hands, centred at the hands' midpoint."""
    return BoxObject("payload", pos=(HANDS_X, 0.0, HANDS_Z),
                     half_size=(0.08, HANDS_Y + 0.07, 0.02), mass=float(mass))


def table() -> BoxObject:
    """A table top welded to the world, its near face TABLE_GAP in front of the hand spheres."""
    depth = 0.3
    return BoxObject("table", pos=(HANDS_X + HAND_RADIUS + TABLE_GAP + depth, 0.0, HANDS_Z),
                     half_size=(depth, 0.6, 0.05), mass=None)


def hand_contacts_section(scene: Scene) -> str:
    """robot.yaml ``hand_contacts:`` (schema: ``pi_algorithms.ingest.robot_config.HandContact``) of
    the table push, as YAML text: per hand link, a point contact at the front of its collision
    sphere (its radius [m] along world +x from the link origin, where the sphere meets the
    table's near face) with the normal ``TABLE_NORMAL``, both in the link frame at the scene's
    current (standing) configuration; friction = MuJoCo's for the pair (the larger of the two
    geoms' sliding friction, MuJoCo's default combination).
    """
    m = scene.model
    q, _ = scene.robot_state()
    data = scene.pin_model.createData()
    pin.framesForwardKinematics(scene.pin_model, data, q)
    mu = max(m.geom_friction[m.geom("table").id, 0],
             *(m.geom_friction[m.geom(f"{side}_hand").id, 0] for side in SIDE_NAMES.values()))
    lines = [
        "",
        "# Hand contacts of the simulated table push (simulation/scenarios/heavy_interaction.py):",
        "# the front of each hand sphere, normal: the table pushes back along world -x (link axes "
        "at",
        "# the standing posture); active from condition.yaml hand_contact_start to "
        "hand_contact_end.",
        "hand_contacts:",
    ]
    for link in scene.options.hand_links:
        world_R_link = data.oMf[scene.pin_model.getFrameId(link)].rotation
        point = world_R_link.T @ (-scene.options.hand_radius * TABLE_NORMAL)
        normal = world_R_link.T @ TABLE_NORMAL
        lines += [
            f"  - frame: {link}",
            "    type: point",
            f"    point: [{', '.join(f'{x:.6f}' for x in point)}]  # m, link frame",
            f"    normal: [{', '.join(f'{x:.6f}' for x in normal)}]  # force on the hand, link "
            "frame",
            f"    friction: {float(mu)}",
        ]
    return "\n".join(lines) + "\n"


def contact_window(recorder: RunRecorder) -> dict[str, float]:
    """``hand_contact_start`` / ``hand_contact_end`` [s, from the first recorded frame]: first and
    last recorded frame where the objects' force on both hands together exceeds ``TOUCH_FORCE``
    (the simulator's contact forces); empty when they never touch.
    """
    arrays = recorder.arrays()
    time = arrays["time"]
    force = np.linalg.norm(arrays["hand_force"], axis=2).sum(axis=1)
    touching = np.flatnonzero(force > TOUCH_FORCE)
    if not len(touching):
        return {}
    return {"hand_contact_start": round(float(time[touching[0]] - time[0]), 6),
            "hand_contact_end": round(float(time[touching[-1]] - time[0]), 6)}


def run_interaction(task: str, load: float, run_dir: Path, robot_yaml: Path = DEFAULT_ROBOT,
                    duration: float = 3.0, load_start: float = LOAD_START, timestep: float = 0.002,
                    experiment: Path | None = None) -> dict:
    """Simulate one ``lift`` (load = payload mass, kg) or ``push`` (load = force per hand, N) run,
    write its folder (robot files in it, or in ``experiment`` when given) and return its
    condition.yaml content (``success`` among it).
    """
    lift = task == "lift"
    scene, ctrl = make_abi_farraj(Path(robot_yaml), SceneOptions(timestep=timestep),
                                  (payload(load),) if lift else (table(),), HAND_FRAMES,
                                  GraspScene if lift else Scene)
    settle_standing(scene, ctrl)
    start = ctrl.hand_targets.copy()
    gravity = -scene.model.opt.gravity[2]
    if lift:
        grasped = {"done": False}

        def on_control(t: float) -> None:
            if t < load_start:
                return
            if not grasped["done"]:
                scene.grasp()
                grasped["done"] = True
            # handed over: a helper's upward support fades out over LOAD_RAMP s
            scene.support(max(0.0, 1.0 - (t - load_start) / LOAD_RAMP))
    else:
        scene.robot_yaml_extra = hand_contacts_section(scene)
        push = np.array([TABLE_GAP + load / ctrl.gains.hand_stiffness, 0.0, 0.0])
        ramped = {"share": None}

        def on_control(t: float) -> None:  # the set-points are read at the control updates
            share = min(max((t - load_start) / LOAD_RAMP, 0.0), 1.0)
            if share != ramped["share"]:  # set-points move only during the ramp
                ctrl.set_hand_targets(start + share * push)
                ramped["share"] = share
    recorder = RunRecorder(scene)
    outcome = simulate(scene, ctrl, duration, recorder, on_control=on_control,
                       probe=scene.grasp_forces if lift else None)
    success = outcome.success
    if lift and success:
        box_z = scene.data.xpos[scene.payload_body][2]
        success = bool(box_z > HANDS_Z - 0.2)
    condition = {"protocol": "heavy_interaction", "task": TASK_NAMES[task],
                 "hand_force": hand_force(task, load, gravity),
                 **({"payload_mass": float(load)} if lift else {}),
                 "load_start": load_start, "load_time": load_start + LOAD_RAMP,
                 **({} if lift else contact_window(recorder)), "controller": "abi-farraj",
                 "success": success,
                 "outcome": ("standing" if success else "fell" if outcome.fell
                             else "dropped the payload"),
                 "fall_time": None if outcome.fall_time is None else round(outcome.fall_time, 4),
                 **outcome.energy, **controller_diagnostics(ctrl)}
    recorder.write(run_dir, condition, copy_robot=experiment is None)
    if experiment is not None:
        copy_robot_files(scene, experiment)
    return condition


def hand_force(task: str, load: float, gravity: float) -> float:
    """Sustained force per hand [N]: the commanded push (``push``: ``load`` N), or half the weight
    of the payload (``lift``: ``load`` kg, ``gravity`` m/s^2; both hands carry it).
    """
    return round(float(load * gravity / 2.0 if task == "lift" else load), 6)


def load_ladder(task: str, quick: bool) -> list[float]:
    """Payload masses [kg] (lift) or forces per hand [N] (push)."""
    if task == "lift":
        return [10.0, 40.0] if quick else [10.0, 20.0, 30.0, 40.0, 50.0]
    return [20.0, 80.0] if quick else [10.0, 20.0, 40.0, 60.0, 80.0, 100.0]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``pibench generate heavy-interaction``: output, tasks, levels, robot, jobs."""
    parser.add_argument("--out", type=Path, required=True,
                        help="folder receiving one experiment folder per task (lift/, push/)")
    parser.add_argument(
        "--robot", type=Path, default=DEFAULT_ROBOT, help="robot.yaml (URDF beside it)"
    )
    parser.add_argument("--task", action="append", choices=("lift", "push"), help="default: both")
    parser.add_argument("--duration", type=float, default=3.0, help="run length [s]")
    parser.add_argument("--quick", action="store_true", help="two loads per task")
    add_run_arguments(parser)


def run(args: argparse.Namespace) -> int:
    """One experiment folder ``OUT/<task>/`` per task (robot files, run folders, summary.yaml)."""
    with Runner(args.jobs) as runner:
        start(runner, args)()
    return 0


def start(runner: Runner, args: argparse.Namespace) -> Callable[[], None]:
    """Submit the load ladders of ``args`` (the options of :func:`add_arguments`) to ``runner``;
    returns the function that collects them and writes each task's ``summary.yaml``.
    """
    tasks = {}
    for task in args.task or ["lift", "push"]:
        unit = "kg" if task == "lift" else "N"
        for load in load_ladder(task, args.quick):
            experiment = args.out / task
            tasks[task, load] = (task, load, experiment / f"{task}_{load:g}{unit}", args.robot,
                                 args.duration, LOAD_START, args.timestep, experiment)
    conditions = runner.map(run_interaction, tasks.values())

    def finish() -> None:
        runs: dict[str, list[dict]] = {task: [] for task, _ in tasks}
        for (task, _), arguments, condition in tqdm(
            zip(tasks, tasks.values(), conditions, strict=True),
            total=len(tasks),
            desc="heavy-interaction",
            unit="run",
        ):
            runs[task].append({"run": arguments[2].name,
                               **{k: condition[k] for k in ("hand_force", "payload_mass")
                                  if k in condition}, "success": condition["success"]})
            if not condition["success"]:
                report_failure(f"heavy-interaction {task}", arguments[2])
        for task, entries in runs.items():
            keys = ("hand_force", "payload_mass") if task == "lift" else ("hand_force",)
            write_summary(args.out / task, {"task": TASK_NAMES[task], "controller": "abi-farraj"},
                          entries, *keys)

    return finish
