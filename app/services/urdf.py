"""Check an uploaded URDF before the PI core loads it: safe XML, at most ``max_links`` links and
as many joints, a valid yourdfpy model, and every ``<mesh filename=...>`` among the uploaded mesh
files (matched by base name: a mesh name never reaches the server's disk).

The XML is parsed with entities left unresolved, no DTD loading and no network; a document with
a DOCTYPE (the carrier of entity tricks such as external entities or "billion laughs") is refused,
as URDF needs none, and so is any XInclude element (nothing in a URDF may pull in another file).
Errors are ``Invalid`` (HTTP 422) naming the file and the line. Runs in a parse worker
(``app.services.isolation``), the URDF's size capped by ``Settings.max_urdf_bytes`` before.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

from lxml import etree

from app.core.errors import Invalid

XINCLUDE_NS = "http://www.w3.org/2001/XInclude"
#: numeric attributes of URDF elements (space-separated lists for xyz, rpy, size, scale)
NUMERIC_ATTRIBUTES = {
    "mass": ("value",),
    "inertia": ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"),
    "origin": ("xyz", "rpy"),
    "axis": ("xyz",),
    "limit": ("lower", "upper", "effort", "velocity"),
    "dynamics": ("damping", "friction"),
    "box": ("size",),
    "cylinder": ("radius", "length"),
    "sphere": ("radius",),
    "mesh": ("scale",),
}
_PARSER_OPTIONS = dict(
    resolve_entities=False,
    load_dtd=False,
    no_network=True,
    dtd_validation=False,
    huge_tree=False,
    remove_blank_text=True,
    remove_comments=True,
)


def _parse(data: bytes, urdf_name: str) -> etree._Element:
    try:
        root = etree.fromstring(data, etree.XMLParser(**_PARSER_OPTIONS))
    except etree.XMLSyntaxError as exc:
        raise Invalid(f"{urdf_name}: malformed XML: {exc.msg}", file=urdf_name,
                      row=exc.lineno, field="urdf") from None
    docinfo = root.getroottree().docinfo
    if docinfo.doctype or docinfo.internalDTD is not None:
        raise Invalid(
            f"{urdf_name}: a DOCTYPE (DTD or entity declarations) is not allowed in a URDF",
            file=urdf_name,
            row=1,
            field="urdf",
        )
    if root.tag != "robot":
        raise Invalid(f"{urdf_name}: the root element must be <robot>, got <{root.tag}>",
                      file=urdf_name, row=root.sourceline, field="urdf")
    for element in root.iter(f"{{{XINCLUDE_NS}}}*"):
        raise Invalid(
            f"{urdf_name} line {element.sourceline}: XInclude is not allowed in a URDF "
            "(upload one self-contained file)",
            file=urdf_name,
            row=element.sourceline,
            field="urdf",
        )
    return root


def _check_counts(root: etree._Element, urdf_name: str, max_links: int) -> None:
    """At most ``max_links`` ``<link>`` and as many ``<joint>`` elements (a humanoid has ~50)."""
    for tag in ("link", "joint"):
        count = sum(1 for _ in root.iterchildren(tag))
        if count > max_links:
            raise Invalid(
                f"{urdf_name}: {count} <{tag}> elements, more than the limit of {max_links}",
                file=urdf_name,
                field="urdf",
                limit=max_links,
            )


def _check_numbers(root: etree._Element, urdf_name: str) -> None:
    """Every numeric attribute (``NUMERIC_ATTRIBUTES``) holds finite numbers: a NaN mass or an
    ``inf`` inertia would be accepted by the model builders and poison every PI.
    """
    for tag, names in NUMERIC_ATTRIBUTES.items():
        for element in root.iter(tag):
            for name in names:
                text = element.get(name)
                if text is None:
                    continue
                try:
                    finite = bool(text.split()) and all(
                        math.isfinite(float(v)) for v in text.split()
                    )
                except ValueError:
                    finite = False
                if not finite:
                    where = _element_path(element)
                    raise Invalid(
                        f"{urdf_name} line {element.sourceline}: {name}={text[:60]!r} at {where} "
                        "must be "
                        "finite numbers",
                        file=urdf_name,
                        row=element.sourceline,
                        key=where,
                        field="urdf",
                    )


def _element_path(element: etree._Element) -> str:
    """``link[name]/visual/geometry/mesh``: where an element sits, for error messages."""
    parts = []
    while element is not None and element.tag != "robot":
        name = element.get("name")
        parts.append(f"{element.tag}[{name}]" if name else str(element.tag))
        element = element.getparent()
    return "/".join(reversed(parts))


def mesh_base_name(filename: str) -> str:
    """The file name of a URDF mesh reference (``package://pkg/meshes/foot.stl`` ->
    ``foot.stl``).
    """
    return filename.replace("\\", "/").rstrip("/").rsplit("/", 1)[-1]


def check_urdf(data: bytes, urdf_name: str, mesh_names: Iterable[str], max_links: int) -> None:
    """Raise ``Invalid`` unless ``data`` is a safe, valid URDF of at most ``max_links`` links and
    joints whose meshes are all uploaded.
    """
    # yourdfpy (trimesh, networkx, scipy: ~2 s of CPU) only where a URDF is checked, in the parse
    # workers (app.services.isolation): not in every server, worker and command that imports this
    from yourdfpy import URDF

    root = _parse(data, urdf_name)
    _check_counts(root, urdf_name, max_links)
    _check_numbers(root, urdf_name)
    try:
        model = URDF(robot=URDF._parse_robot(xml_element=root), build_scene_graph=False,
                     load_meshes=False)
    except Exception as exc:  # yourdfpy raises plain ValueError/TypeError/KeyError on bad models
        raise Invalid(f"{urdf_name}: not a valid URDF model: {exc}", file=urdf_name,
                      field="urdf") from None
    errors: list = []

    def collect(found: list) -> bool:
        errors.extend(found)
        return not found

    if not model.validate(collect):
        raise Invalid(f"{urdf_name}: not a valid URDF model: " + "; ".join(map(str, errors)),
                      file=urdf_name, field="urdf")
    available = set(mesh_names)
    for mesh in root.iter("mesh"):
        where = _element_path(mesh)
        filename = mesh.get("filename")
        if not filename:
            raise Invalid(
                f"{urdf_name} line {mesh.sourceline}: <mesh> without a filename at {where}",
                file=urdf_name,
                row=mesh.sourceline,
                key=where,
                field="urdf",
            )
        base = mesh_base_name(filename)
        if base not in available:
            raise Invalid(f"{urdf_name} line {mesh.sourceline}: mesh {base!r} ({filename!r} at "
                          f"{where}) is not among the uploaded mesh files; upload it in 'meshes' "
                          "(a file or a zip member of that base name)",
                          file=urdf_name, row=mesh.sourceline, key=where, mesh=base, field="meshes")
