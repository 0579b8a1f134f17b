"""Contact bookkeeping of a :class:`~simulation.scene.Scene`: the simulator's contact forces summed
per robot group and object, for one instant or for every recorded frame of a run at once.

A recorded frame keeps only :class:`RawContacts` (what MuJoCo computed at that step: each
contact's geom pair, point and world force, and the few body poses and velocities the sums refer
to); :func:`contact_arrays` turns the raw contacts of many frames into the
:class:`~simulation.scene.Contacts` fields, stacked along a first frame axis, in a fixed number
of vectorised numpy calls (the per-frame work is a copy, the sums are done once per run).

Tables (:class:`PairTables`), indexed by the geom pair ``geom1 * ngeom + geom2``: the sign that
turns MuJoCo's force on geom2 into the force on the robot (+1: the robot geom is geom2, −1: geom1,
0: no robot geom, or both: self-contact is not an external force) and the sums the contact
enters. Sums (K rows): 0/1 left/right sole on the floor, 2 any robot geom on the floor, 3 on the
chair, 4/5 left/right hand on anything, 6 + j on object j, 6 + J + k hand k on any object
(J objects). Each contact adds [force, moment about the world origin, point, 1] to its sums,
which gives forces, moments, contact counts and mean points with one product.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

#: ε_ijk: ``einsum("ijk,...j,...k->...i", LEVI_CIVITA, a, b)`` is the cross product a × b
LEVI_CIVITA = np.zeros((3, 3, 3))
LEVI_CIVITA[0, 1, 2] = LEVI_CIVITA[1, 2, 0] = LEVI_CIVITA[2, 0, 1] = 1.0
LEVI_CIVITA[0, 2, 1] = LEVI_CIVITA[2, 1, 0] = LEVI_CIVITA[1, 0, 2] = -1.0
_LEVI_CIVITA_FLAT = LEVI_CIVITA.reshape(3, 9)
#: fields of :class:`~simulation.scene.Contacts` that :func:`contact_arrays` stacks
FIELDS = ("foot_wrench", "floor_force", "floor_moment", "cop", "sensor_wrench", "chair_force",
          "hand_force", "hand_object", "foot_points", "foot_slip")


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product a × b over the last axis of broadcastable (..., 3) arrays (one call)."""
    return np.einsum("ijk,...j,...k->...i", LEVI_CIVITA, a, b)


def moment_sum(arms: np.ndarray, forces: np.ndarray) -> np.ndarray:
    """Σ_n arms_n × forces_n (3,) of (n, 3) arrays, in two products: (Σ a × f)_i = ε_ijk (Aᵀ F)_jk
    (``np.cross(...).sum(axis=0)`` costs ~10x more on a few vectors: a control update's hands).
    """
    return _LEVI_CIVITA_FLAT @ (arms.T @ forces).ravel()


@dataclass(frozen=True)
class PairTables:
    """Per geom pair: ``sign`` (ngeom²,) and ``sums`` (ngeom², K) (module docstring);
    ``hand_rows``: the rows of K of the hands on objects (empty without objects); ``objects``:
    the object geoms, in :attr:`Scene.object_geom` order.
    """

    ngeom: int
    sign: np.ndarray
    sums: np.ndarray
    hand_rows: list[int]
    objects: list[int]

    @classmethod
    def build(cls, geom_group: np.ndarray, floor: int, chair: int,
              objects: list[int]) -> "PairTables":
        """From the geom -> robot group map (-1: environment) and the floor, chair (-1: none)
        and object geoms.
        """
        ngeom, n_obj = len(geom_group), len(objects)
        sign = np.zeros(ngeom * ngeom)
        sums = np.zeros((ngeom * ngeom, 6 + n_obj + (2 if n_obj else 0)))
        for g1 in range(ngeom):
            for g2 in range(ngeom):
                if (geom_group[g1] >= 0) == (geom_group[g2] >= 0):
                    continue
                robot, other = (g2, g1) if geom_group[g2] >= 0 else (g1, g2)
                group, row = geom_group[robot], sums[g1 * ngeom + g2]
                sign[g1 * ngeom + g2] = 1.0 if robot == g2 else -1.0
                if other == floor:
                    row[2] = 1.0
                    if group < 2:
                        row[group] = 1.0
                if other == chair:
                    row[3] = 1.0
                if group >= 3:
                    row[4 + group - 3] = 1.0
                if other in objects:
                    row[6 + objects.index(other)] = 1.0
                    if group >= 3:
                        row[6 + n_obj + group - 3] = 1.0
        hand_rows = [6 + n_obj, 7 + n_obj] if n_obj else []
        return cls(ngeom, sign, sums, hand_rows, list(objects))


@dataclass(frozen=True)
class RawContacts:
    """One instant's contacts as MuJoCo computed them (world axes, SI units): per contact the
    ``pair`` index of :class:`PairTables`, the point ``pos`` (n, 3) and the ``force`` (n, 3) on
    the robot side; the sensor sites' positions ``site_pos`` (2, 3) and rotations ``site_rot``
    (2, 3, 3); the sole boxes' centres ``sole_pos`` (2, 3) and twists ``sole_twist`` (2, 6:
    angular, linear velocity); the hand spheres' centres ``hand_pos`` (2, 3).
    """

    pair: np.ndarray
    pos: np.ndarray
    force: np.ndarray
    site_pos: np.ndarray
    site_rot: np.ndarray
    sole_pos: np.ndarray
    sole_twist: np.ndarray
    hand_pos: np.ndarray

    @classmethod
    def capture(cls, model: mujoco.MjModel, data: mujoco.MjData, tables: PairTables,
                sites: np.ndarray, soles: list[int], hands: list[int]) -> "RawContacts":
        """Copy what the sums need from ``data`` after a step (``sites``: the sensor sites,
        ``soles``/``hands``: the sole and hand geoms, left then right; no hands: zeros).
        """
        n = data.ncon
        con = data.contact
        local = np.zeros((n, 6))
        for i in range(n):
            mujoco.mj_contactForce(model, data, i, local[i])
        pair = con.geom[:n] @ np.array([tables.ngeom, 1])
        # world force on geom2 (contact frame rows: normal, tangents), then on the robot
        force = np.einsum("ni,nij->nj", local[:, :3], con.frame[:n].reshape(n, 3, 3))
        force *= tables.sign[pair, None]
        twist = np.empty((2, 6))
        for k, geom in enumerate(soles):
            mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_GEOM, geom, twist[k], 0)
        return cls(pair=pair, pos=con.pos[:n].copy(), force=force,
                   site_pos=data.site_xpos[sites], site_rot=data.site_xmat[sites].reshape(2, 3, 3),
                   sole_pos=data.geom_xpos[soles], sole_twist=twist,
                   hand_pos=data.geom_xpos[hands] if hands else np.zeros((2, 3)))


def contact_arrays(raws: list[RawContacts], tables: PairTables) -> dict[str, np.ndarray]:
    """The :class:`~simulation.scene.Contacts` fields of every frame (:data:`FIELDS`, each
    stacked along a first axis of ``len(raws)``), plus ``object_force`` (N, J, 3, the robot's
    force on each object); see :class:`~simulation.scene.Contacts` for their meaning.
    """
    n_frames = len(raws)
    frame = np.repeat(np.arange(n_frames), [len(r.pair) for r in raws])
    pair = np.concatenate([r.pair for r in raws])
    pos = np.concatenate([r.pos for r in raws]).reshape(-1, 3)
    force = np.concatenate([r.force for r in raws]).reshape(-1, 3)
    site_pos, site_rot, sole_pos, sole_twist, hand_pos = (
        np.array([getattr(r, name) for r in raws])
        for name in ("site_pos", "site_rot", "sole_pos", "sole_twist", "hand_pos"))
    terms = np.hstack([force, cross(pos, force), pos, np.ones((len(pos), 1))])
    membership = tables.sums[pair]  # (C, K)
    sums = np.zeros((n_frames, membership.shape[1], 10))
    np.add.at(sums, frame, membership[:, :, None] * terms[:, None, :])
    foot_force = sums[:, :2, :3]
    foot_wrench = np.concatenate([foot_force, sums[:, :2, 3:6] - cross(site_pos, foot_force)],
                                 axis=2)
    floor_force, floor_moment = sums[:, 2, :3], sums[:, 2, 3:6]
    loaded = floor_force[:, 2] > 1e-6
    with np.errstate(invalid="ignore", divide="ignore"):
        cop = np.where(loaded[:, None],
                       np.stack([-floor_moment[:, 1], floor_moment[:, 0]], axis=1)
                       / floor_force[:, 2:3], np.nan)
        hands = sums[:, tables.hand_rows]  # (N, 2, 10) with objects, else (N, 0, 10)
        point = hands[..., 6:9] / hands[..., 9:]
    touched = hands[..., 9:] > 0
    hand_object = np.full((n_frames, 2, 9), np.nan)
    hand_object[..., :6] = 0.0
    if tables.hand_rows:
        hand_object[..., :3] = hands[..., :3]
        hand_object[..., 3:6] = np.where(touched, hands[..., 3:6] - cross(point, hands[..., :3]),
                                         0.0)
        hand_object[..., 6:] = point
    on_sole = membership[:, :2] > 0
    contact, sole = np.nonzero(on_sole)
    twist = sole_twist[frame[contact], sole]
    arm = pos[contact] - sole_pos[frame[contact], sole]
    vx = twist[:, 3] + twist[:, 1] * arm[:, 2] - twist[:, 2] * arm[:, 1]
    vy = twist[:, 4] + twist[:, 2] * arm[:, 0] - twist[:, 0] * arm[:, 2]
    foot_slip = np.zeros((n_frames, 2))
    np.maximum.at(foot_slip, (frame[contact], sole), np.sqrt(vx * vx + vy * vy))
    return {
        "foot_wrench": foot_wrench,
        "floor_force": floor_force,
        "floor_moment": floor_moment,
        "cop": cop,
        # F/T readings in the sensor frames: rows Rᵀ f, Rᵀ τ
        "sensor_wrench": (foot_wrench.reshape(n_frames, 2, 2, 3) @ site_rot).reshape(-1, 2, 6),
        "chair_force": sums[:, 3, :3],
        "hand_force": sums[:, 4:6, :3],
        "hand_object": hand_object,
        "hand_pos": hand_pos,
        "foot_points": sums[:, :2, 9].astype(int),
        "foot_slip": foot_slip,
        "object_force": -sums[:, 6:6 + len(tables.objects), :3],
    }
