"""Contact wrench cone (CWC) in face form and the gravito-inertial wrench margin.

Conventions (all arrays in the world frame, SI units):

- A wrench is ``w = [f; tau]`` (6,): force [N] first, then the moment [N m] about a stated point.
- A cone in face form is a matrix ``A`` (F, 6) with unit rows: ``w`` is inside iff ``A @ w <= 0``.
- The contact wrench that holds the robot is ``w_c = -w_gi`` where the gravito-inertial wrench at P
is
  ``w_gi = [m (g - c_dd); (c - P) x m (g - c_dd) - L_dot]`` (``L_dot``: rate of angular momentum
  about the CoM). Balance is possible iff ``w_c`` lies in the cone of the active contacts.
- Face distances (Abi-Farraj et al. 2019, eq. 9 with b = 0 for a cone): ``d_i = -A_i w_c / |A_i|``
  [N or N m, mixed]: positive inside, the margin is ``min_i d_i`` and ``H = sum_i 1 / d_i``.

A rectangular contact has a closed-form 16-row face matrix (Caron, Pham, Nakamura, ICRA 2015:
4 friction rows, 4 CoP rows, 8 yaw-torque rows; ``friction`` is the pyramid coefficient). The cone
of several contacts is spanned by all their generators moved to one point; its face form comes from
a 5-D convex hull of the rays cut by a hyperplane ``e . x = 1`` (``e`` the mean ray direction;
``face_matrix_from_generators``), or, when that section does not exist, the 6-D hull of the origin
plus the normalized rays, keeping the facets through the origin.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from pi_algorithms.geometry import (
    polygon_normal,
    rotation_from_normal,
    skew,
    tangent_hint,
)

#: two face normals closer than this (after normalisation) are the same face
_FACE_TOL = 1e-9
#: a hull facet is a cone face when its plane passes this close to the origin
_ORIGIN_TOL = 1e-9
#: Qhull options tried in turn: exact merging, then allowing wide merges of nearly coplanar facets
#: (Q12), then joggled input (QJ, faces exact to ~1e-11)
_QHULL_OPTIONS = ("Qx Qt", "Qx Qt Q12", "QJ")
#: the 5-D section is used when every normalized ray is at least this far along the mean ray
#: (smaller: the section points are far out and the hull ill-conditioned)
_SECTION_MIN_HEIGHT = 1e-3
#: a frame's cone is that of its contact corners, in the frame of its first contact, rounded to this
#: (m) (``canonical_keys``); frames with the same rounded geometry share one hull
GEOMETRY_RESOLUTION = 1e-3
#: ... and of its contacts' rotations (friction pyramids, normals) there, rotation vectors rounded
#: to this (rad); together they change an inside margin by at most ``rounding_bound`` (~0.55 % of
#: the normal force)
ORIENTATION_RESOLUTION = 3e-3
#: a frame is inside the (closed) cone when its margin exceeds -F_n times this (m): half the
#: corners' rounding, which the canonical geometry cannot resolve (a CoP on a sole edge, the foot
#: tipping)
BOUNDARY_TOLERANCE = 0.5 * GEOMETRY_RESOLUTION


def rectangle_face_matrix(half_length: float, half_width: float, friction: float) -> np.ndarray:
    """Closed-form CWC face matrix (16, 6) of a rectangle in its own frame (Caron et al. 2015).

    The contact frame has z along the contact normal (pointing into the robot), x along the
    length; the wrench ``[f; tau]`` is taken at the rectangle centre, in that frame.
    ``half_length`` X and ``half_width`` Y in m; ``friction`` mu is the friction-pyramid
    coefficient (|f_x|, |f_y| <= mu f_z). Rows are NOT normalised (see :func:`normalize_rows`).
    """
    X, Y, mu = float(half_length), float(half_width), float(friction)
    if X <= 0 or Y <= 0 or mu <= 0:
        raise ValueError("rectangle half sizes and friction must be positive")
    rows = [
        # fx  fy   fz             tau_x tau_y tau_z
        [-1, 0, -mu, 0, 0, 0],
        [+1, 0, -mu, 0, 0, 0],
        [0, -1, -mu, 0, 0, 0],
        [0, +1, -mu, 0, 0, 0],
        [0, 0, -Y, -1, 0, 0],
        [0, 0, -Y, +1, 0, 0],
        [0, 0, -X, 0, -1, 0],
        [0, 0, -X, 0, +1, 0],
        [-Y, -X, -(X + Y) * mu, +mu, +mu, -1],
        [-Y, +X, -(X + Y) * mu, +mu, -mu, -1],
        [+Y, -X, -(X + Y) * mu, -mu, +mu, -1],
        [+Y, +X, -(X + Y) * mu, -mu, -mu, -1],
        [+Y, +X, -(X + Y) * mu, +mu, +mu, +1],
        [+Y, -X, -(X + Y) * mu, +mu, -mu, +1],
        [-Y, +X, -(X + Y) * mu, -mu, +mu, +1],
        [-Y, -X, -(X + Y) * mu, -mu, -mu, +1],
    ]
    return np.array(rows, dtype=float)


def wrench_transform(rotation: np.ndarray, origin: np.ndarray, point: np.ndarray) -> np.ndarray:
    """Matrix (6, 6) mapping a world wrench at ``point`` to the contact-frame wrench at ``origin``.

    ``rotation`` is world_R_contact; ``tau_origin = tau_point - (origin - point) x f``.
    """
    R = np.asarray(rotation, dtype=float)
    shift = np.eye(6)
    shift[3:, :3] = -skew(np.asarray(origin, dtype=float) - np.asarray(point, dtype=float))
    rot = np.zeros((6, 6))
    rot[:3, :3] = R.T
    rot[3:, 3:] = R.T
    return rot @ shift


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``np.cross`` of (..., 3) arrays, the same arithmetic (bit for bit) without its axis handling,
    which costs ~10 µs a call: this runs once per frame and contact.
    """
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def frames_from_normals(normals: np.ndarray) -> np.ndarray:
    """Rotations (..., 3, 3) whose z column is the unit ``normals`` (..., 3); x = z x (world x,
    or world y near x): a tangent basis fixed by the normal alone.
    """
    n = np.asarray(normals, dtype=float)
    n = n / np.linalg.norm(n, axis=-1, keepdims=True)
    t1 = cross(n, tangent_hint(n))
    t1 /= np.linalg.norm(t1, axis=-1, keepdims=True)
    return np.stack([t1, cross(n, t1), n], axis=-1)


def polygon_normals(corners: np.ndarray) -> np.ndarray:
    """Upward unit normals (..., 3) of flat polygons (..., k, 3) (``geometry.polygon_normal``)."""
    n = polygon_normal(corners)
    return np.where(n[..., 2:] < 0, -n, n)


def normalize_rows(A: np.ndarray) -> np.ndarray:
    """Rows scaled to unit Euclidean norm (zero rows dropped)."""
    norms = np.linalg.norm(A, axis=1)
    keep = norms > 0
    return A[keep] / norms[keep, None]


def rectangle_corners(centre, rotation, half_length, half_width) -> np.ndarray:
    """Corners (..., 4, 3) m, in turn around it, of rectangles centred at ``centre`` (..., 3) m with
    half sizes (m) along the x and y axes of their frames world_R_contact ``rotation`` (..., 3, 3).
    """
    R = np.asarray(rotation, dtype=float)
    local = np.array([[1, 1], [1, -1], [-1, -1], [-1, 1]], dtype=float) * [half_length, half_width]
    return np.asarray(centre, dtype=float)[..., None, :] + local @ np.swapaxes(R[..., :, :2], -1, -2)


@dataclass(frozen=True)
class Contact:
    """A flat contact: corner points (k, 3) in the world, normal = world_R_contact[:, 2], friction
    mu.

    A point contact has one corner; a rectangle has four (any order around the rectangle).
    """

    corners: np.ndarray
    rotation: np.ndarray
    friction: float

    @classmethod
    def rectangle(cls, centre, rotation, half_length, half_width, friction) -> "Contact":
        """Rectangle of half sizes (m) along the contact frame's x and y, centred at ``centre``."""
        R = np.asarray(rotation, dtype=float)
        corners = rectangle_corners(centre, R, half_length, half_width)
        return cls(corners=corners, rotation=R, friction=float(friction))

    @classmethod
    def point(cls, position, normal, friction, rotation: np.ndarray | None = None) -> "Contact":
        """Point contact with friction at ``position`` (m), unit ``normal`` into the robot;
        ``rotation``: its frame ``frames_from_normals(normal)``, when the caller made it already
        (many contacts of one normal).
        """
        return cls(
            corners=np.asarray(position, dtype=float).reshape(1, 3),
            rotation=frames_from_normals(normal) if rotation is None else rotation,
            friction=float(friction),
        )

    @classmethod
    def polygon(cls, corners, friction) -> "Contact":
        """Flat polygon of corners (k >= 3, 3) in the world, in order around it; normal points
        up.
        """
        corners = np.asarray(corners, dtype=float)
        return cls(
            corners=corners,
            rotation=frames_from_normals(polygon_normals(corners)),
            friction=float(friction),
        )

    def force_rays(self) -> np.ndarray:
        """Edges (4, 3) of the friction pyramid in the world frame."""
        mu = self.friction
        local = np.array([[mu, mu, 1], [mu, -mu, 1], [-mu, -mu, 1], [-mu, mu, 1]], dtype=float)
        return local @ self.rotation.T

    def generators(self, point: np.ndarray) -> np.ndarray:
        """Cone generators (4k, 6): each pyramid edge at each corner, as a wrench at ``point``."""
        rays = self.force_rays()
        forces = np.tile(rays, (len(self.corners), 1))
        arms = np.repeat(self.corners - np.asarray(point, dtype=float), len(rays), axis=0)
        return np.hstack([forces, np.cross(arms, forces)])


def face_matrix_from_generators(generators: np.ndarray) -> np.ndarray:
    """Face form (F, 6), unit rows, of the cone spanned by ``generators`` (k, 6).

    The cone must be pointed and 6-dimensional (e.g. two feet, or a foot plus other contacts).
    When every ray has a positive component along the mean ray direction ``e`` (the usual case:
    every contact carries weight), the faces come from the 5-D hull of the section
    (``_faces_of_section``, ~3x faster); otherwise from the convex hull of the origin and the
    normalized rays, whose facets through the origin are the cone's faces. Qhull triangulates,
    so coplanar pieces are merged afterwards.
    """
    rays = normalize_rows(np.asarray(generators, dtype=float))
    faces = _faces_of_section(rays)
    if faces is None:
        faces = _faces_through_origin(rays)
    return _unique_rows(normalize_rows(faces))


def _faces_of_section(rays: np.ndarray) -> np.ndarray | None:
    """Cone faces (F, 6) from the hull of the rays' section by the hyperplane ``e . x = 1``.

    With ``B`` (6, 5) an orthonormal basis of e's complement, ray r meets the hyperplane at
    ``e + B y``, ``y = B^T r / (e . r)``. A hull facet ``n . y + c <= 0`` holds for ``x = s (e + B
    y)``, s > 0, iff ``(B n + c e) . x <= 0``: that is the cone face. None when some ``e . r`` is
    not positive or the section is degenerate.
    """
    from scipy.spatial import (  # here: ``pibench list-pis`` does not load scipy
        ConvexHull,
        QhullError,
    )

    e = rays.mean(axis=0)
    norm = np.linalg.norm(e)
    if norm == 0:
        return None
    e /= norm
    height = rays @ e
    if np.any(height <= _SECTION_MIN_HEIGHT):
        return None
    basis = np.linalg.qr(np.column_stack([e, np.eye(6)]))[0][:, 1:6]
    try:
        hull = ConvexHull((rays @ basis) / height[:, None], qhull_options="Qt")
    except QhullError:
        return None
    return hull.equations[:, :5] @ basis.T + hull.equations[:, 5:] * e


def _faces_through_origin(rays: np.ndarray) -> np.ndarray:
    from scipy.spatial import ConvexHull, QhullError

    points = np.vstack([np.zeros(6), rays])
    hull = None
    for options in _QHULL_OPTIONS:
        try:
            hull = ConvexHull(points, qhull_options=options)
            break
        except QhullError as exc:
            error = exc
    if hull is None:
        raise ValueError(
            f"wrench cone is degenerate (not 6-dimensional): {str(error).splitlines()[0]}"
        )
    eq = hull.equations
    return eq[np.abs(eq[:, -1]) < _ORIGIN_TOL, :-1]


def _unique_rows(A: np.ndarray) -> np.ndarray:
    keys = np.round(A / _FACE_TOL**0.5, 0)
    _, index = np.unique(keys, axis=0, return_index=True)
    return A[np.sort(index)]


def contact_wrench_cone(contacts: list[Contact], point: np.ndarray) -> np.ndarray:
    """Face matrix (F, 6) of the total contact wrench, taken at ``point`` (world), of all
    contacts.
    """
    if not contacts:
        raise ValueError("no active contact")
    gens = np.vstack([c.generators(point) for c in contacts])
    return face_matrix_from_generators(gens)


def gravito_inertial_wrench(mass, com, com_acc, dL, point, gravity=(0.0, 0.0, -9.81)) -> np.ndarray:
    """Gravito-inertial wrench (N, 6) at ``point``: ``[m (g - c_dd); (c - P) x m (g - c_dd) -
    L_dot]``.

    ``com`` (N, 3) m, ``com_acc`` (N, 3) m/s^2, ``dL`` (N, 3) N m (rate of angular momentum about
    the CoM, world axes), ``point`` (3,) or (N, 3) m, ``gravity`` (3,) m/s^2.
    """
    f = float(mass) * (np.asarray(gravity, dtype=float) - np.asarray(com_acc, dtype=float))
    arm = np.asarray(com, dtype=float) - np.asarray(point, dtype=float)
    return np.hstack([f, np.cross(arm, f) - np.asarray(dL, dtype=float)])


def face_distances(faces: np.ndarray, contact_wrench: np.ndarray) -> np.ndarray:
    """Distances (N, F) ``d_i = -A_i w / |A_i|`` of contact wrenches (N, 6) to the faces (F, 6).

    ``faces`` may also be (N, F, 6): one face matrix per frame (same F). Positive = inside.
    """
    A = np.asarray(faces, dtype=float)
    w = np.atleast_2d(np.asarray(contact_wrench, dtype=float))
    norms = np.linalg.norm(A, axis=-1)
    if A.ndim == 2:
        return -(w @ A.T) / norms
    return -np.einsum("nfk,nk->nf", A, w) / norms


@dataclass(frozen=True)
class ConeMargin:
    """Per-frame margin ``min_i d_i`` (N,), potential ``H = sum 1/d_i`` (N,; inf outside) and inside
    flags.
    """

    margin: np.ndarray
    potential: np.ndarray
    inside: np.ndarray

    @property
    def percent_inside(self) -> float:
        """Share of frames whose contact wrench lies inside the cone (``margin_over_frames``: to the
        boundary tolerance), in %.
        """
        return float(100.0 * np.mean(self.inside)) if self.inside.size else float("nan")


def cone_margin(distances: np.ndarray) -> ConeMargin:
    """Margin, H and inside flags from face distances (N, F); NaN rows (no contact) stay NaN/False.

    A cone without faces (F = 0: the contacts can hold any wrench, e.g. hands pressing on opposite
    sides) has margin +inf and H = 0.
    """
    d = np.atleast_2d(np.asarray(distances, dtype=float))
    margin = np.min(d, axis=1, initial=np.inf)
    inside = margin > 0
    with np.errstate(divide="ignore", invalid="ignore"):
        potential = np.where(inside, np.sum(1.0 / d, axis=1), np.inf)
    potential[np.isnan(margin)] = np.nan
    return ConeMargin(margin=margin, potential=potential, inside=inside)


def contact_frames(corners: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """Rotations (m, 3, 3) fixed to contacts of corners (m, k, 3) and rotations (m, 3, 3): z = the
    normal, x along the first edge (a point contact, k = 1: its own rotation).
    """
    if corners.shape[1] < 2:
        return rotation
    return rotation_from_normal(rotation[:, :, 2], corners[:, 1] - corners[:, 0])


def rotation_vectors(rotation: np.ndarray) -> np.ndarray:
    """Rotation vectors (..., 3) rad (axis times angle) of rotation matrices (..., 3, 3)."""
    R = np.asarray(rotation, dtype=float)
    cos = np.clip((R[..., 0, 0] + R[..., 1, 1] + R[..., 2, 2] - 1.0) / 2.0, -1.0, 1.0)
    angle = np.arccos(cos)
    skew_part = np.stack(
        [R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]],
        axis=-1,
    )
    with np.errstate(divide="ignore", invalid="ignore"):
        scale = np.where(angle < 1e-8, 0.5, angle / (2.0 * np.sin(angle)))
    vectors = skew_part * scale[..., None]
    half_turn = angle > np.pi - 1e-3  # the axis formula above loses precision near a half turn
    if half_turn.any():
        from scipy.spatial.transform import Rotation

        vectors[half_turn] = Rotation.from_matrix(R[half_turn]).as_rotvec()
    return vectors


@dataclass(frozen=True)
class ContactTrack:
    """One contact through the frames of a run: corners (N, k, 3) m and rotations world_R_contact
    (N, 3, 3) in the world, friction mu, and the frames (N,) bool where it is active (the corners
    and rotation of the others are not read).
    """

    corners: np.ndarray
    rotation: np.ndarray
    friction: float
    active: np.ndarray

    def contact(self, k: int) -> Contact:
        """The contact at frame ``k``."""
        return Contact(corners=self.corners[k], rotation=self.rotation[k], friction=self.friction)


@dataclass(frozen=True)
class ContactLayout:
    """Frames ``members`` (m,) (ascending) whose contacts have the same corner counts and
    frictions, ``layout`` ``((k, mu), ...)`` one per contact: all their corners (m, K, 3), contact
    after contact, and rotations (m, C, 3, 3).
    """

    members: np.ndarray
    layout: tuple[tuple[int, float], ...]
    corners: np.ndarray
    rotations: np.ndarray


def layouts_of_frames(contacts_per_frame: list[list[Contact]]) -> list[ContactLayout]:
    """The ``ContactLayout`` s of per-frame contact lists (frames without contact in none)."""
    members: dict[tuple, list[int]] = {}
    for k, contacts in enumerate(contacts_per_frame):
        if contacts:
            members.setdefault(tuple((len(c.corners), c.friction) for c in contacts), []).append(k)
    return [
        ContactLayout(
            members=np.asarray(frames),
            layout=layout,
            corners=np.stack([np.vstack([c.corners for c in contacts_per_frame[k]]) for k in frames]),
            rotations=np.stack(
                [np.stack([c.rotation for c in contacts_per_frame[k]]) for k in frames]
            ),
        )
        for layout, frames in members.items()
    ]


def layouts_of_tracks(tracks: list[ContactTrack]) -> list[ContactLayout]:
    """The ``ContactLayout`` s of contact tracks, one per set of active tracks (frames without an
    active track in none); a frame's contacts are its active tracks in their order, as
    ``contacts_of_tracks`` lists them. Array slicing only: no per-frame work.
    """
    if not tracks:
        return []
    active = np.stack([t.active for t in tracks], axis=1)
    codes = active @ (1 << np.arange(len(tracks)))  # the set of active tracks, one bit each
    layouts = []
    for code in np.unique(codes[codes > 0]):
        frames = np.flatnonzero(codes == code)
        on = [t for t, a in zip(tracks, active[frames[0]], strict=True) if a]
        layouts.append(
            ContactLayout(
                members=frames,
                layout=tuple((t.corners.shape[1], t.friction) for t in on),
                corners=np.concatenate([t.corners[frames] for t in on], axis=1),
                rotations=np.stack([t.rotation[frames] for t in on], axis=1),
            )
        )
    return layouts


def contacts_of_tracks(tracks: list[ContactTrack], n_frames: int) -> list[list[Contact]]:
    """Per frame, its active tracks' contacts, in the tracks' order."""
    return [[t.contact(k) for t in tracks if t.active[k]] for k in range(n_frames)]


def canonical_keys(
    layouts: list[ContactLayout], n_frames: int
) -> tuple[np.ndarray, np.ndarray, dict[tuple, np.ndarray]]:
    """Per frame: the centroid (3,) of all contact corners (NaN without contact) and the rotation
    ``contact_frames`` of its first contact (identity without); and the frames (ascending) of each
    key of contact geometry in that frame: per contact its corners there in units of
    GEOMETRY_RESOLUTION and its rotation vector in units of ORIENTATION_RESOLUTION (rounded
    integers), its friction. Vectorized over the frames of each layout.
    """
    centres = np.full((n_frames, 3), np.nan)
    frames = np.tile(np.eye(3), (n_frames, 1, 1))
    groups: dict[tuple, list[np.ndarray]] = {}
    for block in layouts:
        m, layout = len(block.members), block.layout
        centre = block.corners.mean(axis=1)
        frame = contact_frames(block.corners[:, : layout[0][0]], block.rotations[:, 0])
        local = np.round(
            np.einsum("mkj,mji->mki", block.corners - centre[:, None], frame) / GEOMETRY_RESOLUTION
        )
        turn = np.round(
            rotation_vectors(np.einsum("mji,mcjk->mcik", frame, block.rotations))
            / ORIENTATION_RESOLUTION
        )
        rows = np.hstack([local.reshape(m, -1), turn.reshape(m, -1)]).astype(np.int64)
        order = np.lexsort(rows.T)  # stable: the frames of one key stay ascending
        rows = rows[order]
        starts = np.flatnonzero(np.r_[True, np.any(rows[1:] != rows[:-1], axis=1)])
        bounds = np.cumsum([0, *(count for count, _ in layout)])
        for start, stop in zip(starts, [*starts[1:], m], strict=True):
            corners = rows[start, : 3 * bounds[-1]].reshape(-1, 3)
            turns = rows[start, 3 * bounds[-1] :].reshape(-1, 3)
            key = tuple(
                (corners[bounds[j] : bounds[j + 1]].tobytes(), turns[j].tobytes(), friction)
                for j, (_, friction) in enumerate(layout)
            )
            groups.setdefault(key, []).append(block.members[order[start:stop]])
        centres[block.members] = centre
        frames[block.members] = frame
    return centres, frames, {key: np.sort(np.concatenate(parts)) for key, parts in groups.items()}


def canonical_contacts(key: tuple) -> list[Contact]:
    """The contacts a ``canonical_keys`` stands for: the rounded corners and rotation vectors; a
    function of the key alone, so a frame's cone does not depend on which other frames share it.
    """
    from scipy.spatial.transform import Rotation

    return [
        Contact(
            corners=np.frombuffer(corners, dtype=np.int64).reshape(-1, 3) * GEOMETRY_RESOLUTION,
            rotation=Rotation.from_rotvec(
                np.frombuffer(rotation, dtype=np.int64) * ORIENTATION_RESOLUTION
            ).as_matrix(),
            friction=friction,
        )
        for corners, rotation, friction in key
    ]


#: canonical cones kept (``canonical_cone``): a few MB at about 100 faces each
CONE_CACHE_SIZE = 4096


@lru_cache(maxsize=CONE_CACHE_SIZE)
def canonical_cone(key: tuple) -> np.ndarray:
    """Face matrix (F, 6), read-only, of the contacts ``key`` stands for (``canonical_contacts``),
    wrenches taken at the key's origin. A function of the key alone, so it is kept: the frames of
    one run, and the runs of one protocol, repeat most contact geometries (standing, seated).
    """
    faces = contact_wrench_cone(canonical_contacts(key), np.zeros(3))
    faces.setflags(write=False)
    return faces


def rounding_bound(normal_force, margin, friction, reach):
    """Bound (N) on the change of an inside margin (``margin`` >= 0, N) by the canonical geometry,
    for contacts whose normals are parallel (feet on level ground, a seat): ``c (F_n + margin)``
    with ``c = sqrt(1 + 2 mu^2) (delta + theta (1 + reach))``, ``delta = sqrt(3)/2``
    GEOMETRY_RESOLUTION (corner shift, m), ``theta = sqrt(3)/2`` ORIENTATION_RESOLUTION (rotation
    error of a rotation vector rounded by half a unit per axis, rad), ``reach`` (m): the largest
    corner distance from the centroid, ``normal_force`` F_n (N): the contact force along the
    normals, ``friction`` the largest mu. Proof in docs/protocols.md §5.
    """
    delta = np.sqrt(3.0) / 2.0 * GEOMETRY_RESOLUTION
    theta = np.sqrt(3.0) / 2.0 * ORIENTATION_RESOLUTION
    c = np.sqrt(1.0 + 2.0 * friction**2) * (delta + theta * (1.0 + reach))
    return c * (np.asarray(normal_force, dtype=float) + np.asarray(margin, dtype=float))


def point_force_wrench(force, point) -> np.ndarray:
    """Wrench (N, 6) ``[f; p x f]`` of forces (N, 3) N applied at points (N, 3) m: moment about the
    origin.
    """
    f = np.asarray(force, dtype=float)
    return np.hstack([f, np.cross(np.asarray(point, dtype=float), f)])


def margin_over_frames(
    mass, com, com_acc, dL, contacts, gravity=(0.0, 0.0, -9.81), external_wrench=None
) -> ConeMargin:
    """Cone margin of every frame; ``contacts[k]`` lists frame k's active contacts (may be empty),
    or ``contacts`` is a list of ``ContactTrack`` (each frame's contacts: its active tracks).

    The contacts hold the robot's gravito-inertial wrench minus the external wrench on the robot:
    ``external_wrench`` (N, 6) ``[f; tau_O]`` (N, N m, world axes, moment about the world origin),
    e.g. a push or a payload at the hands (``point_force_wrench``); None: no external wrench. The
    wrench of frame k is taken at the centroid of
    its contact corners. Cones are computed in the frame of the first contact placed at that
    centroid, from the canonical geometry of ``canonical_keys`` (corners to GEOMETRY_RESOLUTION,
    rotations to ORIENTATION_RESOLUTION): frames with the same key share one convex hull, and a
    frame's margin depends on its own geometry only (``rounding_bound`` bounds the change). A frame
    is ``inside`` when its margin exceeds ``-BOUNDARY_TOLERANCE`` F_n (F_n: the contact force along
    the first contact's normal): on the boundary to the geometry's resolution counts as inside the
    closed cone. Frames without contact get NaN margin and ``inside=False``; a cone without faces
    (the contacts hold any wrench) margin +inf.
    """
    com = np.asarray(com, dtype=float)
    n = len(com)
    tracks = bool(contacts) and isinstance(contacts[0], ContactTrack)
    layouts = layouts_of_tracks(contacts) if tracks else layouts_of_frames(contacts)
    centres, frames, groups = canonical_keys(layouts, n)
    w = -gravito_inertial_wrench(mass, com, com_acc, dL, centres, gravity)
    if external_wrench is not None:
        f = np.asarray(external_wrench, dtype=float)[:, :3]
        w -= np.hstack([f, np.asarray(external_wrench, dtype=float)[:, 3:] - np.cross(centres, f)])
    w_local = np.hstack(
        [np.einsum("nji,nj->ni", frames, w[:, :3]), np.einsum("nji,nj->ni", frames, w[:, 3:])]
    )
    margin = np.full(n, np.nan)
    potential = np.full(n, np.nan)
    for key, idx in groups.items():
        m = cone_margin(face_distances(canonical_cone(key), w_local[idx]))
        margin[idx] = m.margin
        potential[idx] = m.potential
    normal_force = np.maximum(w_local[:, 2], 0.0)  # along the first contact's normal, N
    inside = np.nan_to_num(margin, nan=-np.inf) > -BOUNDARY_TOLERANCE * normal_force
    return ConeMargin(margin=margin, potential=potential, inside=inside)
