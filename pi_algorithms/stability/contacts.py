"""The active contacts of every frame for the wrench-cone margin: feet, seat and declared hand
contacts.

All positions in the world frame (m), friction = friction-pyramid coefficient mu. robot.yaml
``contacts`` (``ingest.contacts_config``) declares the geometry and friction per contact; what it
leaves out falls back as below, and the PI's ``cwc_notes`` say what each contact used.

- **feet**: the polygon of robot.yaml ``contacts.foot_l/r`` (foot frame), else the usable sole
  polygons (``RobotModel.bos_polygons``), of the feet in contact (the PI core's ``contact_l/r``);
  friction ``contacts.foot_l/r.friction``, else robot.yaml ``friction``, else ``DEFAULT_FRICTION``.
- **seat**: while the chair carries load (> ``CHAIR_LOADED`` of the weight, up to its last loaded
  sample), the point of robot.yaml ``chair_contact`` in each of its frames: point contacts with a
  vertical normal, friction ``contacts.chair.friction``, else the left foot's. Without
  ``chair_contact`` the seated frames get no contact at all (the unified format does not locate the
  seat: their margin is NaN).
- **hands**: robot.yaml ``hand_contacts`` (points or rectangles fixed to URDF frames, normal and
  friction of their own, else ``contacts.hands.friction``, else the left foot's) while
  condition.yaml says the hands touch the environment: from
  ``hand_contact_start`` to ``hand_contact_end`` (s, kinematic clock; default: to the end), or,
  without these keys, for ``task: table_push`` from ``load_time`` (when the documented hand force
  acts, ``scenarios.programs.hand_force``). A payload held in the hands (``payload_lift``) is
  carried, not a support: no hand contact; its load (``stability.payload``) is added to what the
  contacts hold (``load_force`` at ``load_point``).
- **measured external wrenches** (``ext_wrench.csv``, ``FrameQuantities.external_wrench``): when the
  run gives them, they account for everything but the feet and the seat: the contacts hold the
  gravito-inertial wrench minus them, and neither the hand contacts nor the payload model is added.
- **no contact force** (free fall, flight): a frame whose contact force ``|m (c_dd - g) - f_ext|``
  is below ``NO_CONTACT_FORCE`` of the weight gets no contacts (NaN margin, left out of the PIs,
  counted in the notes): no wrench needs holding there, the cone's apex is not a balance state.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from pi_algorithms.ingest import RunData
from pi_algorithms.ingest.robot_config import HandContact
from pi_algorithms.ingest.run import condition_number
from pi_algorithms.model import SIDES, RobotModel
from pi_algorithms.pipeline import RunResult
from pi_algorithms.stability.payload import carried_payload
from pi_algorithms.stability.wrench_cone import (
    Contact,
    ContactTrack,
    contacts_of_tracks,
    frames_from_normals,
    point_force_wrench,
    polygon_normals,
    rectangle_corners,
)

#: friction-pyramid coefficient when robot.yaml has no ``friction``
DEFAULT_FRICTION = 0.7
#: the chair carries load while its force exceeds this share of the robot's weight
CHAIR_LOADED = 0.05
#: frames whose contact force is below this share of the robot's weight have no contact (free fall)
NO_CONTACT_FORCE = 0.05
#: condition.yaml ``task`` whose hands press on a fixed object from ``load_time``
PUSH_TASK = "table_push"
_UP = np.array([0.0, 0.0, 1.0])
#: the frame of every seat point contact (normal ``_UP``), made once rather than per frame and point
_UP_FRAME = frames_from_normals(_UP)
_UP_FRAME.setflags(write=False)


@dataclass(frozen=True)
class ActiveContacts:
    """``tracks``: every contact (feet, seat points, hands) through the frames, active where it
    touches (``per_frame[k]``: the contacts of frame k, may be empty); ``seated``, ``hands`` (N,)
    bool: the frames with the chair loaded / the hand contacts active; ``load_force`` (N, 3) N, world: the
    force a carried payload applies to the robot at ``load_point`` (N, 3) m (zero without payload);
    ``external`` (N, 6) ``[f; tau_O]``: the external wrench the contacts hold besides the
    gravito-inertial one (measured, else the payload's); ``no_force`` (N,) bool: frames left out for
    want of contact force; ``notes``: what was modelled.
    """

    tracks: list[ContactTrack]
    seated: np.ndarray
    hands: np.ndarray
    load_force: np.ndarray
    load_point: np.ndarray
    external: np.ndarray
    no_force: np.ndarray
    notes: list[str]

    @cached_property
    def per_frame(self) -> list[list[Contact]]:
        """The contacts of every frame (``contacts_of_tracks``)."""
        return contacts_of_tracks(self.tracks, len(self.seated))


def friction(robot: RobotModel, side: str = "l") -> tuple[float, str]:
    """Foot ``side``'s friction coefficient and a note on where it comes from."""
    declared = robot.config.contacts.foot(side) if robot.config.contacts else None
    if declared is not None:
        return (
            declared.friction,
            f"friction {declared.friction:g} (robot.yaml contacts.foot_{side})",
        )
    value = robot.config.friction
    if value is None:
        return (
            DEFAULT_FRICTION,
            f"friction {DEFAULT_FRICTION:g} (default: robot.yaml has no 'friction')",
        )
    return value, f"friction {value:g} (robot.yaml friction)"


def foot_polygon(robot: RobotModel, side: str) -> tuple[np.ndarray, str]:
    """Foot ``side``'s contact polygon (k, 3) m in the foot frame and a note on where it comes
    from.
    """
    declared = robot.config.contacts.foot(side) if robot.config.contacts else None
    if declared is not None and declared.polygon is not None:
        return declared.polygon, f"polygon of robot.yaml contacts.foot_{side}"
    return robot.bos_polygons[side], "usable base of support (robot.yaml has no contacts polygon)"


def declared_friction(robot: RobotModel, entry: str, fallback: float) -> tuple[float, str]:
    """Friction of robot.yaml ``contacts.<entry>`` (``chair``, ``hands``), else ``fallback``; and a
    note.
    """
    declared = getattr(robot.config.contacts, entry, None) if robot.config.contacts else None
    if declared is not None:
        return (
            declared.friction,
            f"{entry} friction {declared.friction:g} (robot.yaml contacts.{entry})",
        )
    return fallback, f"{entry} friction {fallback:g} (the left foot's)"


def foot_tracks(result: RunResult) -> tuple[list[ContactTrack], list[str]]:
    """The contact polygons (world) of the feet as contact tracks (``foot_polygon``,
    ``friction``), active where the PI core has the foot in contact (``contact_l/r``), and a note
    per foot.
    """
    fq, table, robot = result.quantities, result.table, result.robot
    tracks, notes = [], []
    for s in SIDES:
        polygon, where = foot_polygon(robot, s)
        mu, mu_note = friction(robot, s)
        corners = fq.foot_points(s, polygon)
        tracks.append(ContactTrack(corners, frames_from_normals(polygon_normals(corners)), mu,
                                   table[f"contact_{s}"] > 0))
        notes.append(f"foot {s}: {where}, {mu_note}")
    return tracks, notes


def no_contact_force(result: RunResult, external: np.ndarray) -> np.ndarray:
    """Frames (N,) bool whose contact force |m (c_dd - g) - f_ext| is below ``NO_CONTACT_FORCE`` of
    the weight.
    """
    fq, gravity = result.quantities, np.asarray(result.robot.config.gravity, dtype=float)
    force = fq.mass * (fq.com_acc - gravity) - external[:, :3]
    return np.linalg.norm(force, axis=1) < NO_CONTACT_FORCE * fq.mass * float(
        np.linalg.norm(gravity)
    )


def frame_placements(
    robot: RobotModel, q: np.ndarray, frames: list[str]
) -> tuple[np.ndarray, np.ndarray]:
    """World positions (N, K, 3) m and rotations world_R_frame (N, K, 3, 3) of the URDF ``frames``
    at the configurations ``q`` (N, nq): per configuration one ``pin.forwardKinematics`` and the
    placements of these frames only (``pin.updateFramePlacement``, the arithmetic of
    ``framesForwardKinematics``).
    """
    import pinocchio as pin  # here: ``pibench list-pis`` does not load Pinocchio

    model, data = robot.model, robot.model.createData()
    ids = [model.getFrameId(name) for name in frames]
    positions, rotations = np.empty((len(q), len(ids), 3)), np.empty((len(q), len(ids), 3, 3))
    for k, qk in enumerate(q):
        pin.forwardKinematics(model, data, qk)
        for j, frame_id in enumerate(ids):
            placement = pin.updateFramePlacement(model, data, frame_id)
            positions[k, j], rotations[k, j] = placement.translation, placement.rotation
    return positions, rotations


def seated_frames(result: RunResult) -> np.ndarray:
    """Frames (N,) bool from the first one to the chair's last sample above ``CHAIR_LOADED`` of the
    weight.
    """
    run, config = result.run, result.robot.config
    seated = np.zeros(run.n_frames, dtype=bool)
    if run.chair_force is not None:
        weight = config.mass * float(np.linalg.norm(config.gravity))
        loaded = np.flatnonzero(np.nan_to_num(run.chair_force, nan=0.0) > CHAIR_LOADED * weight)
        seated[: int(loaded[-1]) + 1 if len(loaded) else 0] = True
    return seated


def hand_contact_frames(run: RunData) -> tuple[np.ndarray, str]:
    """Frames (N,) bool where the hand contacts are active (module docstring) and a note on why."""
    condition = run.condition
    if "hand_contact_start" in condition:
        start, key = (
            condition_number(run, "hand_contact_start"),
            "condition.yaml hand_contact_start",
        )
    elif condition.get("task") == PUSH_TASK and "load_time" in condition:
        start, key = (
            condition_number(run, "load_time"),
            f"task {PUSH_TASK}: from condition.yaml load_time",
        )
    else:
        return np.zeros(run.n_frames, dtype=bool), (
            "declared hand contacts inactive: condition.yaml gives no "
            f"hand_contact_start and the task is not {PUSH_TASK}"
        )
    end = condition_number(run, "hand_contact_end") if "hand_contact_end" in condition else np.inf
    active = (run.time >= start) & (run.time <= end)
    return active, f"hand contacts ({key}) in {int(active.sum())} frames"


def active_contacts(result: RunResult) -> ActiveContacts:
    """Feet, seat and hand contacts of every frame and a carried payload's load (module docstring);
    the seat, hand and payload frames are placed by one forward-kinematics pass over the frames
    that need them.
    """
    robot, run = result.robot, result.run
    tracks, notes = foot_tracks(result)
    mu_chair, chair_note = declared_friction(robot, "chair", friction(robot, "l")[0])
    mu_hands, hands_note = declared_friction(robot, "hands", friction(robot, "l")[0])
    measured = result.quantities.external_wrench
    seat, hand_specs = robot.config.chair_contact, robot.config.hand_contacts
    if measured is not None:
        notes.append(
            "external wrenches of ext_wrench.csv held by the feet and seat (no hand contact, no "
            "payload model)"
        )
        hand_specs = ()
    seated = seated_frames(result)
    if seated.any():
        notes.append(
            f"{int(seated.sum())} seated frames "
            + (
                f"with the chair contacts of robot.yaml, {chair_note}"
                if seat
                else "(chair loaded) left out: robot.yaml has no chair_contact"
            )
        )
    hands = np.zeros(run.n_frames, dtype=bool)
    if hand_specs:
        hands, hand_note = hand_contact_frames(run)
        notes += [hand_note, hands_note]
    payload = carried_payload(robot, run) if measured is None else None
    carried = payload.carried if payload is not None else np.zeros(run.n_frames, dtype=bool)
    placed = [(name, seat.point) for name in seat.frames] if seat is not None else []
    n_seat = len(placed)
    placed += [(h.frame, h.point) for h in hand_specs]
    n_fixed = len(placed)
    placed += payload.holds if payload is not None else []
    rows = np.flatnonzero((seated & (seat is not None)) | hands | carried)
    positions, rotations = frame_placements(robot, run.q[rows], [name for name, _ in placed])
    points = positions + np.einsum(
        "nkij,kj->nki", rotations, np.array([p for _, p in placed]).reshape(-1, 3)
    )
    load_force, load_point = np.zeros((run.n_frames, 3)), np.zeros((run.n_frames, 3))
    if payload is not None:
        held = carried[rows]
        load_point[carried] = points[held, n_fixed:].mean(axis=1)
        load_force[carried] = payload.force(
            run.time[carried], points[held, n_fixed:], robot.config.gravity
        )
        notes.append(
            f"payload {payload.mass:g} kg at the hands ({', '.join(f for f, _ in payload.holds)}) "
            "in "
            f"{int(carried.sum())} frames, moving with them, weight ramped in from condition.yaml "
            "load_start to load_time"
        )
    n = run.n_frames
    tracks += [
        ContactTrack(placed_points(n, rows, points[:, j, None]), np.broadcast_to(_UP_FRAME, (n, 3, 3)),
                     mu_chair, seated.copy())
        for j in range(n_seat)
    ]
    tracks += [
        hand_track(h, n, rows, points[:, n_seat + j], rotations[:, n_seat + j], mu_hands, hands)
        for j, h in enumerate(hand_specs)
    ]
    external = measured if measured is not None else point_force_wrench(load_force, load_point)
    no_force = no_contact_force(result, external)
    if no_force.any():
        notes.append(
            f"{int(no_force.sum())} frames without contact force (< {NO_CONTACT_FORCE:.0%} of the "
            "weight: "
            "free fall) left out"
        )
    for track in tracks:
        track.active[no_force | (seated & (seat is None))] = False
    return ActiveContacts(tracks=tracks, seated=seated, hands=hands, load_force=load_force,
                          load_point=load_point, external=external, no_force=no_force, notes=notes)


def placed_points(n_frames: int, rows: np.ndarray, values: np.ndarray) -> np.ndarray:
    """(N, ...) array of ``values`` (len(rows), ...) at the frames ``rows``, NaN elsewhere."""
    placed = np.full((n_frames, *values.shape[1:]), np.nan)
    placed[rows] = values
    return placed


def hand_track(spec: HandContact, n_frames: int, rows: np.ndarray, points: np.ndarray,
               frame_rotations: np.ndarray, mu: float, active: np.ndarray) -> ContactTrack:
    """The world contact of ``spec`` through the frames, placed at ``rows``: at ``points``
    (len(rows), 3) m, world (its ``point`` placed with its frame), its frame turned by
    ``frame_rotations`` world_R_frame (len(rows), 3, 3); friction its own or ``mu``; active at
    ``active`` (N,) bool (a subset of ``rows``).
    """
    rotation = frame_rotations @ spec.rotation
    corners = points[:, None] if spec.half_size is None else rectangle_corners(
        points, rotation, spec.half_size[0], spec.half_size[1])
    return ContactTrack(placed_points(n_frames, rows, corners),
                        placed_points(n_frames, rows, rotation),
                        mu if spec.friction is None else spec.friction, active.copy())
