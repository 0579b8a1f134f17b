"""Server-side picture of a robot's kinematic tree, drawn from its URDF.

The URDF is parsed with yourdfpy (no meshes loaded); link origins at the zero configuration are
found by composing the joints' fixed ``origin`` transforms from the root link down, then drawn
with matplotlib as two orthographic views (front: y-z, side: x-z) in the root link's frame, metres.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from pi_algorithms.errors import InputError

#: marker colour per URDF joint type (colour-blind-safe Okabe-Ito palette)
JOINT_COLOURS = {
    "revolute": "#0072B2",
    "continuous": "#009E73",
    "prismatic": "#D55E00",
    "fixed": "#999999",
}


def link_origins(
    urdf_path: str | Path,
) -> tuple[dict[str, np.ndarray], list[tuple[str, str, str, str]]]:
    """Positions of all link frames at q = 0, in the root link's frame (m).

    Returns ``(positions, edges)``: ``positions[link] = (x, y, z)`` and one edge
    ``(joint, parent_link, child_link, joint_type)`` per joint. Raises ``InputError`` naming the
    file when the URDF cannot be parsed or has no single root.
    """
    import yourdfpy

    try:
        urdf = yourdfpy.URDF.load(
            str(urdf_path), load_meshes=False, build_scene_graph=False,
            build_collision_scene_graph=False, load_collision_meshes=False,
        )
    except Exception as exc:  # yourdfpy raises many types on malformed XML
        raise InputError(f"cannot parse URDF: {exc}", file=urdf_path) from exc
    joints = urdf.robot.joints
    children = {j.child for j in joints}
    roots = [link.name for link in urdf.robot.links if link.name not in children]
    if len(roots) != 1:
        raise InputError(f"URDF must have exactly one root link, found {roots}", file=urdf_path)
    by_parent: dict[str, list] = {}
    for joint in joints:
        by_parent.setdefault(joint.parent, []).append(joint)
    transforms = {roots[0]: np.eye(4)}
    stack = [roots[0]]
    while stack:
        parent = stack.pop()
        for joint in by_parent.get(parent, []):
            origin = np.eye(4) if joint.origin is None else np.asarray(joint.origin, dtype=float)
            transforms[joint.child] = transforms[parent] @ origin
            stack.append(joint.child)
    positions = {name: t[:3, 3] for name, t in transforms.items()}
    edges = [(j.name, j.parent, j.child, j.type) for j in joints]
    return positions, edges


def render_kinematic_tree_svg(urdf_path: str | Path, labels: dict[str, str] | None = None) -> str:
    """SVG drawing of the kinematic tree (front and side views, metres).

    ``labels`` maps link names, or joint names meaning their child link (robot.yaml's ``foot_l``
    usage), to short captions drawn beside them in the front view.
    Links are dots, joints are segments parent -> child coloured by joint type.
    """
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    positions, edges = link_origins(urdf_path)
    child_of = {joint: child for joint, _, child, _ in edges}
    labels = {child_of.get(name, name): caption for name, caption in (labels or {}).items()}
    fig = Figure(figsize=(8, 5.2), dpi=100)
    views = (("front view (y-z)", 1, "y [m]"), ("side view (x-z)", 0, "x [m]"))
    for index, (title, horizontal, xlabel) in enumerate(views):
        ax = fig.add_subplot(1, 2, index + 1)
        for _, parent, child, kind in edges:
            a, b = positions[parent], positions[child]
            ax.plot([a[horizontal], b[horizontal]], [a[2], b[2]],
                    color=JOINT_COLOURS.get(kind, "#CC79A7"), lw=1.6 if kind != "fixed" else 0.8)
        points = np.array(list(positions.values()))
        ax.scatter(points[:, horizontal], points[:, 2], s=6, color="#222222", zorder=3)
        for link, caption in labels.items():
            if link in positions and index == 0:
                p = positions[link]
                ax.annotate(caption, (p[1], p[2]), xytext=(6 if p[1] >= 0 else -6, -12),
                            ha="left" if p[1] >= 0 else "right",
                            textcoords="offset points", fontsize=8, color="#000000")
        ax.set_title(title, fontsize=10)
        ax.set_xlabel(xlabel)
        ax.set_ylabel("z [m]")
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(True, lw=0.3)
    handles = [Line2D([], [], color=c, lw=2, label=k) for k, c in JOINT_COLOURS.items()]
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    buffer = io.StringIO()
    fig.savefig(buffer, format="svg", metadata={"Date": None})
    return buffer.getvalue()
