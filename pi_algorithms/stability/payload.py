"""The load a payload carried in the hands (condition.yaml ``payload_mass``) puts on the robot.

Model (the generator's handover, ``simulation/scenarios/heavy_interaction.py``): a payload of
``payload_mass`` m_p [kg] is grasped by both hands at ``load_start`` [s, kinematic clock]; before,
it is held by someone else (no load on the robot). From then a helper's upward support of its
weight fades linearly to zero at ``load_time`` [s]: the robot carries the share
``s = clip((t - load_start) / (load_time - load_start), 0, 1)`` of the weight (without
``load_start``: all of it from ``load_time``; without both: from the first frame). The payload
moves with the hands (rigid grasp): its CoM is the centroid p of the hand points, its acceleration
p_dd central finite differences of p over time (the hands' measured motion, not assumed static);
its rotational inertia is neglected, so the load is a force through p. Newton on the payload,
``m_p p_dd = m_p g + (1 - s) m_p |g| z + F_hands``, gives the force it applies to the robot:

    F = -F_hands = m_p (s g - p_dd)      [N, world]   for t >= load_start, 0 before.

Hand points: the ``hand_contacts`` of robot.yaml (frame and point) when declared, else the origins
of ``DEFAULT_HAND_FRAMES`` (REEM-C's hand links, where the generator's grasps hold the payload).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pi_algorithms.errors import InputError
from pi_algorithms.ingest import RunData
from pi_algorithms.ingest.run import condition_number
from pi_algorithms.model import RobotModel

#: hand frames holding the payload when robot.yaml declares no ``hand_contacts``
DEFAULT_HAND_FRAMES = ("hand_left_mrl_link", "hand_right_mrl_link")


@dataclass(frozen=True)
class Payload:
    """A carried payload: ``mass`` kg, ``share`` (N,) of its weight the robot carries, ``carried``
    (N,) bool: grasped (t >= load_start), ``holds``: (frame, point (3,) m in it) of each hand.
    """

    mass: float
    share: np.ndarray
    carried: np.ndarray
    holds: list[tuple[str, np.ndarray]]

    def force(self, time: np.ndarray, hand_points: np.ndarray, gravity: np.ndarray) -> np.ndarray:
        """Force (M, 3) N the payload applies to the robot in the ``carried`` frames, whose times
        (M,) s and hand points (M, H, 3) m (world) are given: ``m_p (s g - p_dd)``, p the centroid.
        """
        centroid = hand_points.mean(axis=1)
        acc = (np.gradient(np.gradient(centroid, time, axis=0), time, axis=0) if len(time) > 2
               else np.zeros_like(centroid))
        return self.mass * (
            self.share[self.carried][:, None] * np.asarray(gravity, dtype=float) - acc
        )


def load_share(time: np.ndarray, start: float | None, full: float | None) -> np.ndarray:
    """Share (N,) of the payload's weight on the robot: a linear ramp from ``start`` to ``full`` s;
    a step at ``full`` without ``start``, at ``start`` without ``full`` or when ``full <= start``;
    1 without both.
    """
    if start is None:
        return (time >= (full if full is not None else -np.inf)).astype(float)
    if full is None or full <= start:
        return (time >= start).astype(float)
    return np.clip((time - start) / (full - start), 0.0, 1.0)


def carried_payload(robot: RobotModel, run: RunData) -> Payload | None:
    """The payload of condition.yaml ``payload_mass`` (module docstring), None without that key.
    Its hands: robot.yaml ``hand_contacts`` or ``DEFAULT_HAND_FRAMES``; neither in the model is an
    ``InputError`` naming robot.yaml ``hand_contacts``.
    """
    if "payload_mass" not in run.condition:
        return None
    mass = condition_number(run, "payload_mass")
    start = condition_number(run, "load_start") if "load_start" in run.condition else None
    full = condition_number(run, "load_time") if "load_time" in run.condition else None
    if robot.config.hand_contacts:
        holds = [(h.frame, h.point) for h in robot.config.hand_contacts]
    elif all(robot.model.existFrame(name) for name in DEFAULT_HAND_FRAMES):
        holds = [(name, np.zeros(3)) for name in DEFAULT_HAND_FRAMES]
    else:
        raise InputError(
            "condition.yaml gives a payload_mass: declare the hands holding it (hand_contacts), "
            f"the model has no frames {', '.join(DEFAULT_HAND_FRAMES)}",
            file=robot.config.path,
            key="hand_contacts",
        )
    grasp = start if start is not None else (full if full is not None else -np.inf)
    return Payload(
        mass=mass, share=load_share(run.time, start, full), carried=run.time >= grasp, holds=holds
    )
