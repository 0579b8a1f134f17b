"""Hostile requests for the adversarial suite (tests/service/test_api_hostile.py), one ``Case``
each.

The classes of issue 13's table plus the ones that already passed: YAML expansion bombs, deep
nesting, non-JSON scalars and tags in robot.yaml and condition.yaml; server paths in
``robotmodel`` and mesh names; XML entity tricks, XInclude and oversized URDFs; conditions of the
wrong type or out of the protocol's range; CSVs that are not UTF-8 or not numbers; zip slips and
bombs; ids and offsets beyond 64 bits. Each case says the 4xx statuses it may get and a piece of
the message (or the error key) that tells the client what to fix.
"""

from __future__ import annotations

import io
import zipfile
from dataclasses import dataclass, field

from helpers.data import STS_EXPERIMENT

TRIAL = STS_EXPERIMENT / "477_104"
TRIAL_FILES = ("pos.csv", "vel.csv", "acc.csv", "trq.csv", "ftl.csv", "ftr.csv", "chair_z_pre.csv")
ROBOT_YAML = (STS_EXPERIMENT / "robot.yaml").read_text()
URDF_NAME = "reemc_identified.urdf"
URDF = (STS_EXPERIMENT / URDF_NAME).read_text()
CONDITION = {"chair_height_pct": "100", "foot_position_pct": "25", "repetition": "1"}
MiB = 1024 * 1024
#: limits of the server under test (tests/service/test_api_hostile.py passes them as PIBENCH_*
#: variables) (the suite writes hundreds of times in a row: no write rate limit,
#: tests/service/test_auth.py tests it)
SERVER_LIMITS = {
    "MAX_FILE_BYTES": 8 * MiB,
    "MAX_REQUEST_BYTES": 32 * MiB,
    "MAX_URDF_BYTES": 4 * MiB,
    "MAX_URDF_LINKS": 1000,
    "WRITE_BURST": 1_000_000,
}


@dataclass
class Case:
    """One request: ``path`` may hold ``{experiment}``, ``{robot}``, ``{run}``, ``{job}``."""

    id: str
    method: str
    path: str
    files: list | None = None
    data: dict | None = None
    json: object = None
    content: bytes | None = None
    headers: dict = field(default_factory=dict)
    status: tuple[int, ...] = (422,)
    expect: str | None = None  # a piece of the message (case-insensitive)
    key: str | None = None  # error.key


# ---------------------------------------------------------------------------------------------
# YAML documents


def alias_bomb(levels: int, key: str = "bomb") -> str:
    """``levels`` nested aliases, each level 9 copies of the previous (9^levels strings)."""
    lines = ['a0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for i in range(1, levels):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]")
    lines.append(f"{key}: *a{levels - 1}")
    return "\n".join(lines) + "\n"


def nested(depth: int, kind: str) -> str:
    return "deep: " + (
        "[" * depth + "]" * depth if kind == "list" else "{a: " * depth + "1" + "}" * depth
    )


#: extra robot.yaml / condition.yaml values JSON has no form for: (id, YAML text, message piece)
NON_JSON = [
    ("date", "2024-01-31", "date"),
    ("timestamp", "2001-12-14t21:59:43.10-05:00", "date"),
    ("binary", "!!binary aGVsbG8gd29ybGQ=", "binary"),
    ("set", "!!set {a, b}", "set"),
    ("omap", "!!omap [a: 1, b: 2]", "ordered map"),
    ("pairs", "!!pairs [a: 1, a: 2]", "pairs"),
    ("python-object", "!!python/object/apply:os.system ['touch /tmp/pwned']", "tag"),
    ("python-name", "!!python/name:os.system", "tag"),
    ("python-module", "!!python/module:os", "tag"),
    ("custom-tag", "!robot {a: 1}", "tag"),
    ("int-30-digits", "9" * 30, "digits"),
    ("int-5001-digits", "9" * 5001, "digits"),
    ("int-100k-digits", "7" * 100_000, "digits"),
    ("int-hex-huge", "0x" + "f" * 40, "digits"),
    ("int-beyond-1e18", "1000000000000000000", "10^18"),
    ("nan", ".nan", "non-finite"),
    ("inf", ".inf", "non-finite"),
    ("minus-inf", "-.Inf", "non-finite"),
    ("float-overflow", "1.0e+400", "non-finite"),
]


def robot_yaml_with(extra: str) -> str:
    return ROBOT_YAML + "\n" + extra + "\n"


def robot_case(
    id_: str,
    robot_yaml: str | bytes,
    urdf: str | bytes = URDF,
    urdf_name: str = URDF_NAME,
    meshes: list | None = None,
    status=(422,),
    expect=None,
    key=None,
) -> Case:
    files = [("robot_yaml", ("robot.yaml", robot_yaml)), ("urdf", (urdf_name, urdf))]
    files += [("meshes", m) for m in meshes or []]
    return Case(
        f"robot-{id_}", "POST", "/api/v1/robots", files=files, status=status, expect=expect, key=key
    )


def robot_yaml_cases() -> list[Case]:
    cases = [robot_case(f"alias-bomb-{n}", robot_yaml_with(alias_bomb(n)), expect="aliases")
             for n in range(2, 10)]
    cases += [
        robot_case(f"nested-{kind}-{depth}", robot_yaml_with(nested(depth, kind)), expect="nested")
        for kind in ("list", "map")
        for depth in (65, 1000, 20_000)
    ]
    cases.append(robot_case("20k-values", robot_yaml_with("many: [" + "0," * 20_000 + "0]"),
                            expect="more than 10000 values"))
    cases.append(
        robot_case("3-MB", robot_yaml_with("# " + "x" * 3 * MiB), expect="larger than the limit")
    )
    cases += [
        robot_case(
            f"extra-{name}", robot_yaml_with(f"extra_key: {text}"), expect=piece, key="extra_key"
        )
        for name, text, piece in NON_JSON
    ]
    cases += [
        robot_case(
            f"nested-{name}",
            robot_yaml_with(f"notes:\n  when: [1, {text}]"),
            expect=piece,
            key="notes.when[1]",
        )
        for name, text, piece in NON_JSON[:4]
    ]
    mass = [
        ("nan-string", "nan"),
        ("inf-string", "inf"),
        ("e400-string", "1e400"),
        ("list", "[1, 2]"),
        ("bool", "true"),
        ("null", "null"),
        ("zero", "0"),
        ("negative", "-5"),
        (".nan", ".nan"),
    ]
    cases += [
        robot_case(f"mass-{name}", ROBOT_YAML.replace("mass: 77.5", f"mass: {text}"), key="mass")
        for name, text in mass
    ]
    cases += [
        robot_case("top-level-list", "- a\n- b\n", expect="mapping"),
        robot_case("top-level-scalar", "hello\n", expect="mapping"),
        robot_case("empty", "", expect="mapping"),
        robot_case("not-utf8", ROBOT_YAML.encode() + b"\nname: \xff\xfe\xfa\n", expect="UTF-8"),
        robot_case("utf16", ROBOT_YAML.encode("utf-16"), expect="UTF-8"),
        robot_case("nul-bytes", ROBOT_YAML.encode() + b"\x00\x00\x00", expect="invalid YAML"),
        robot_case("syntax", ROBOT_YAML + "\n  bad: [\n", expect="invalid YAML"),
        robot_case(
            "gravity-strings",
            ROBOT_YAML.replace("gravity: [0.0, 0.0, -9.81]", "gravity: [a, b, c]"),
            key="gravity[0]",
        ),
        robot_case(
            "sole-nan",
            ROBOT_YAML.replace("sole_pos: [0.12, 0.0, 0.0]", "sole_pos: [.nan, 0, 0]"),
            key="sole_pos[0]",
        ),
    ]
    return cases


def robotmodel_cases() -> list[Case]:
    """Robotmodel naming server files: refused by the rule, never looked up (the same message
    whether the file exists on the server or not).
    """
    existing = str((STS_EXPERIMENT / URDF_NAME).resolve())
    refs = [
        ("absolute-existing", existing),
        ("absolute-missing", "/nonexistent/dir/reemc_identified.urdf"),
        ("absolute-etc", "/etc/passwd.urdf"),
        ("dotdot", "../../sample_data/reemc_sts/reemc_identified.urdf"),
        ("dotdot-deep", "../" * 20 + "etc/reemc_identified.urdf"),
        ("dotdot-middle", "a/../../reemc_identified.urdf"),
        ("backslash", "..\\..\\reemc_identified.urdf"),
        ("drive", "C:\\robots\\reemc_identified.urdf"),
        ("file-url", "file:///etc/reemc_identified.urdf"),
        ("package-url", "package://reemc/../reemc_identified.urdf"),
    ]
    return [
        robot_case(
            f"robotmodel-{name}",
            ROBOT_YAML.replace("'reemc_identified.urdf'", repr(ref)),
            expect="relative path inside robot.yaml's folder",
            key="robotmodel",
        )
        for name, ref in refs
    ]


# ---------------------------------------------------------------------------------------------
# URDFs


def urdf_with(inside: str) -> str:
    """The REEM-C URDF with ``inside`` added before ``</robot>``."""
    return URDF.replace("</robot>", inside + "\n</robot>")


def fixed_links(count: int) -> str:
    return "".join(f'<link name="x{i}"/><joint name="xj{i}" type="fixed"><parent link="base_link"/>'
                   f'<child link="x{i}"/></joint>' for i in range(count))


def mesh_link(filename: str) -> str:
    return (
        f'<link name="m"><visual><geometry><mesh filename="{filename}"/></geometry></visual></link>'
        '<joint name="mj" type="fixed"><parent link="base_link"/><child link="m"/></joint>'
    )


def urdf_cases() -> list[Case]:
    header = '<?xml version="1.0"?>\n'
    body = URDF.split("?>", 1)[1]
    doctype = [
        ("xxe-file", '<!DOCTYPE robot [<!ENTITY x SYSTEM "file:///etc/passwd">]>'),
        ("xxe-http", '<!DOCTYPE robot [<!ENTITY x SYSTEM "http://127.0.0.1:1/x">]>'),
        ("parameter-entity", '<!DOCTYPE robot [<!ENTITY % p SYSTEM "file:///etc/passwd"> %p;]>'),
        (
            "billion-laughs",
            '<!DOCTYPE robot [<!ENTITY a "lol"><!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;">'
            '<!ENTITY c "&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;"><!ENTITY d '
            '"&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;">]>',
        ),
        ("external-dtd", '<!DOCTYPE robot SYSTEM "file:///etc/passwd">'),
    ]
    cases = [
        robot_case(f"urdf-{name}", ROBOT_YAML, header + decl + body, expect="DOCTYPE")
        for name, decl in doctype
    ]
    xi = 'xmlns:xi="http://www.w3.org/2001/XInclude"'
    cases += [
        robot_case(
            "urdf-xinclude-etc",
            ROBOT_YAML,
            URDF.replace("<robot ", f"<robot {xi} ", 1).replace(
                "</robot>", '<xi:include href="/etc/passwd" parse="text"/></robot>'
            ),
            expect="XInclude",
        ),
        robot_case(
            "urdf-xinclude-server-urdf",
            ROBOT_YAML,
            URDF.replace("<robot ", f"<robot {xi} ", 1).replace(
                "</robot>",
                f'<xi:include href="{(STS_EXPERIMENT / "reemc.urdf").resolve()}"/></robot>',
            ),
            expect="XInclude",
        ),
        robot_case(
            "urdf-xinclude-in-link",
            ROBOT_YAML,
            URDF.replace("<robot ", f"<robot {xi} ", 1).replace(
                "<inertial>", '<inertial><xi:include href="../../etc/hosts"/>', 1
            ),
            expect="XInclude",
        ),
        robot_case(
            "urdf-1001-links",
            ROBOT_YAML,
            urdf_with(fixed_links(1001)),
            expect="more than the limit",
        ),
        robot_case(
            "urdf-24000-links",
            ROBOT_YAML,
            urdf_with(fixed_links(24_000)),
            expect="more than the limit",
        ),
        robot_case(
            "urdf-over-size-cap",
            ROBOT_YAML,
            urdf_with("<!--" + "x" * (5 * MiB) + "-->"),
            status=(413,),
            expect="limit",
        ),
        robot_case(
            "urdf-malformed", ROBOT_YAML, "<robot name='x'><link name=", expect="malformed XML"
        ),
        robot_case("urdf-empty", ROBOT_YAML, "", expect="malformed XML"),
        robot_case("urdf-binary", ROBOT_YAML, bytes(range(256)) * 10, expect="malformed XML"),
        robot_case("urdf-html", ROBOT_YAML, "<html><body>hi</body></html>", expect="root element"),
        robot_case(
            "urdf-not-urdf-extension", ROBOT_YAML, URDF, urdf_name="reemc.txt", expect=".urdf"
        ),
        robot_case(
            "urdf-deep-xml", ROBOT_YAML, urdf_with("<a>" * 300 + "</a>" * 300), expect="XML"
        ),
        robot_case(
            "urdf-joint-loop",
            ROBOT_YAML,
            urdf_with(
                '<joint name="loop" type="fixed"><parent link="leg_left_6_link"/>'
                '<child link="base_link"/></joint>'
            ),
            expect="URDF",
        ),
        robot_case(
            "urdf-missing-parent",
            ROBOT_YAML,
            urdf_with(
                '<link name="o"/><joint name="oj" type="fixed">'
                '<parent link="nope"/><child link="o"/></joint>'
            ),
            expect="URDF",
        ),
        robot_case(
            "urdf-nan-mass",
            ROBOT_YAML,
            URDF.replace('<mass value="3.3481388149798503"/>', '<mass value="nan"/>'),
            expect="finite",
        ),
        robot_case(
            "urdf-inf-inertia",
            ROBOT_YAML,
            URDF.replace('ixx="0.003602706964948417"', 'ixx="inf"'),
            expect="finite",
        ),
        robot_case(
            "urdf-bad-number",
            ROBOT_YAML,
            URDF.replace('<mass value="3.3481388149798503"/>', '<mass value="abc"/>'),
            expect="finite",
        ),
        robot_case(
            "urdf-short-origin",
            ROBOT_YAML,
            URDF.replace('xyz="0.3 0.0 0.0"', 'xyz="0.3 nan"', 1),
            expect="finite",
        ),
    ]
    meshes = [
        ("absolute", "/etc/passwd"),
        ("dotdot", "../../../../etc/shadow.stl"),
        ("file-url", "file:///etc/hosts.stl"),
        ("package-dotdot", "package://reemc/../../x.stl"),
        ("server-urdf", str((STS_EXPERIMENT / URDF_NAME).resolve())),
    ]
    cases += [
        robot_case(
            f"mesh-{name}",
            ROBOT_YAML,
            urdf_with(mesh_link(ref)),
            expect="not among the uploaded mesh files",
        )
        for name, ref in meshes
    ]
    cases += [
        robot_case(
            "mesh-name-traversal",
            ROBOT_YAML,
            URDF,
            meshes=[("../foot.stl", b"solid x")],
            expect="not allowed",
        ),
        robot_case(
            "mesh-name-absolute",
            ROBOT_YAML,
            URDF,
            meshes=[("/etc/foot.stl", b"solid x")],
            expect="not allowed",
        ),
    ]
    return cases


# ---------------------------------------------------------------------------------------------
# runs


def trial_files(replace: dict | None = None, drop: tuple = (), extra: list | None = None) -> list:
    replace = replace or {}
    files = [
        ("files", (n, replace.get(n, (TRIAL / n).read_bytes())))
        for n in TRIAL_FILES
        if n not in drop
    ]
    return files + [("files", f) for f in extra or []]


def run_case(
    id_: str, files: list, data: dict | None = None, status=(422,), expect=None, key=None
) -> Case:
    return Case(f"run-{id_}", "POST", "/api/v1/experiments/{experiment}/runs", files=files,
                data=CONDITION if data is None else data, status=status, expect=expect, key=key)


def zip_of(members: dict[str, bytes], compression=zipfile.ZIP_DEFLATED) -> bytes:
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w", compression) as archive:
        for name, data in members.items():
            archive.writestr(name, data)
    return out.getvalue()


def condition_cases() -> list[Case]:
    """chair_height_pct (protocol sts_chair_height: a number in [45, 120]) of the wrong type or
    range.
    """
    values = [
        "abc",
        "nan",
        "NaN",
        "inf",
        "-inf",
        "1e400",
        "-1e400",
        "[1, 2]",
        "{}",
        "-5",
        "999",
        "44.9",
        "120.5",
        "",
        "0x10",
        "1" * 40,
        "true",
    ]
    cases = [
        run_case(
            f"chair-height-{v or 'empty'}",
            trial_files(),
            {**CONDITION, "chair_height_pct": v},
            expect="[45, 120]",
            key="chair_height_pct",
        )
        for v in values
    ]
    cases += [run_case(f"foot-position-{v}", trial_files(), {**CONDITION, "foot_position_pct": v},
                       expect="[25, 25]", key="foot_position_pct") for v in ("30", "abc")]
    cases += [
        run_case(f"repetition-{v}", trial_files(), {**CONDITION, "repetition": v}, key="repetition")
        for v in ("0", "-1", "1.5", "abc")
    ]
    yaml_values = [
        ("list", "[1, 2]", "[45, 120]"),
        ("map", "{a: 1}", "[45, 120]"),
        ("bool", "true", "[45, 120]"),
        ("null", "null", "[45, 120]"),
        ("nan", ".nan", "non-finite"),
        ("date", "2024-01-01", "date"),
        ("int-5001-digits", "9" * 5001, "digits"),
        ("binary", "!!binary aGk=", "binary"),
    ]
    cases += [
        run_case(
            f"condition-yaml-{name}",
            trial_files(extra=[("condition.yaml", f"chair_height_pct: {text}\n")]),
            {},
            expect=piece,
            key="chair_height_pct",
        )
        for name, text, piece in yaml_values
    ]
    docs = [
        ("alias-bomb-8", alias_bomb(8, "chair_height_pct"), "aliases"),
        ("nested", nested(10_000, "list"), "nested"),
        ("top-level-list", "- 1\n", "mapping"),
        ("not-utf8", b"chair_height_pct: \xff\n", "UTF-8"),
        ("python-tag", "x: !!python/object/apply:os.system [id]\n", "tag"),
        ("extra-date", "chair_height_pct: 100\nrecorded: 2024-01-01\n", "date"),
    ]
    cases += [
        run_case(
            f"condition-yaml-{name}",
            trial_files(extra=[("condition.yaml", text)]),
            {},
            expect=piece,
        )
        for name, text, piece in docs
    ]
    return cases


def csv_cases() -> list[Case]:
    pos = (TRIAL / "pos.csv").read_bytes()
    lines = pos.split(b"\n")
    middle = b"\n".join(lines[:10] + [lines[10] + b"\xff\xfe"] + lines[11:])
    variants = [
        ("invalid-utf8-middle", middle, "UTF-8"),
        ("invalid-utf8-header", b"\xc3\x28" + pos, "UTF-8"),
        ("utf16-le", pos.decode().encode("utf-16-le").join([b"\xff\xfe", b""]), "UTF-16"),
        ("utf16-be", pos.decode().encode("utf-16-be").join([b"\xfe\xff", b""]), "UTF-16"),
        ("latin1", pos.replace(b"time", "tíme".encode("latin-1"), 1), "UTF-8"),
        ("nul-bytes", pos[:500] + b"\x00" * 100 + pos[500:], "pos.csv"),
        ("binary", bytes(range(256)) * 100, "pos.csv"),
        ("empty", b"", "empty"),
        ("header-only", lines[0] + b"\n", "no data rows"),
        (
            "nan-cell",
            b"\n".join(lines[:5] + [lines[5].replace(b";", b";nan;", 1)] + lines[6:]),
            "pos.csv",
        ),
        ("inf-cells", pos.replace(b";0", b";inf", 50), "pos.csv"),
        (
            "e400-cell",
            b"\n".join(lines[:5] + [lines[5].replace(b";", b";1e400;", 1)] + lines[6:]),
            "pos.csv",
        ),
        (
            "huge-int-cell",
            b"\n".join(
                lines[:5] + [lines[5].replace(b";", b";" + b"9" * 5001 + b";", 1)] + lines[6:]
            ),
            "pos.csv",
        ),
        ("duplicated-column", lines[0] + b";time\n" + b"\n".join(lines[1:]), "pos.csv"),
    ]
    return [
        run_case(f"csv-{name}", trial_files({"pos.csv": data}), expect=piece)
        for name, data, piece in variants
    ]


def zip_and_name_cases() -> list[Case]:
    member = 6 * MiB  # under the file limit; 18 of them exceed the request limit
    many = zip_of({f"m{i:02d}.csv": b"0" * member for i in range(18)})
    names = [
        ("dotdot", "../pos.csv"),
        ("absolute", "/etc/passwd"),
        ("nul", "pos\x00.csv"),
        ("long", "a" * 300 + ".csv"),
        ("hidden", ".pos.csv"),
        ("unicode", "pös.csv"),
        ("space", "pos .csv"),
    ]
    cases = [
        run_case(f"name-{n}", [("files", (name, b"x"))], expect="not allowed") for n, name in names
    ]
    cases += [
        run_case(
            "zip-slip-dotdot",
            [("files", ("run.zip", zip_of({"../../pos.csv": b"x"})))],
            expect="unsafe path",
        ),
        run_case(
            "zip-slip-absolute",
            [("files", ("run.zip", zip_of({"/etc/pos.csv": b"x"})))],
            expect="unsafe path",
        ),
        run_case(
            "zip-bomb-one-member",
            [("files", ("run.zip", zip_of({"pos.csv": b"0" * (9 * MiB)})))],
            status=(413,),
            expect="limit",
        ),
        run_case(
            "zip-18-members-over-request",
            [("files", ("run.zip", many))],
            status=(413,),
            expect="limit",
        ),
        run_case(
            "zip-too-many-members",
            [("files", ("run.zip", zip_of({f"f{i}.csv": b"1" for i in range(100)})))],
            status=(413,),
            expect="too many files",
        ),
        run_case(
            "zip-nested-zip",
            [("files", ("run.zip", zip_of({"inner.zip": zip_of({"pos.csv": b"x"})})))],
            expect="requires 'pos.csv'",
        ),
        run_case(
            "zip-duplicate-members",
            [("files", ("run.zip", zip_of({"a/pos.csv": b"1", "b/pos.csv": b"2"})))],
            expect="twice",
        ),
        run_case(
            "zip-corrupt", [("files", ("run.zip", b"PK\x03\x04" + b"\x00" * 200))], expect="zip"
        ),
        run_case("zip-empty", [("files", ("run.zip", zip_of({})))], expect="zip"),
        run_case(
            "unknown-file-role", trial_files(extra=[("notes.txt", b"hello")]), expect="notes.txt"
        ),
        run_case("no-files", [], expect="files"),
    ]
    return cases


# ---------------------------------------------------------------------------------------------
# ids, offsets and other fields


HUGE_IDS = [2**63, 2**64 + 1, 10**40, -(2**63) - 1]
ID_ROUTES = [
    ("GET", "/api/v1/robots/{}"),
    ("GET", "/api/v1/experiments/{}"),
    ("GET", "/api/v1/experiments/{}/runs"),
    ("GET", "/api/v1/experiments/{}/summary"),
    ("GET", "/api/v1/experiments/{}/results"),
    ("GET", "/api/v1/runs/{}"),
    ("GET", "/api/v1/runs/{}/results"),
    ("GET", "/api/v1/runs/{}/metrics"),
    ("GET", "/api/v1/runs/{}/results?format=csv"),
    ("GET", "/api/v1/runs/{}/files/pos.csv"),
    ("GET", "/api/v1/jobs/{}"),
    ("POST", "/api/v1/jobs/{}/retry"),
    ("POST", "/api/v1/jobs/{}/cancel"),
    ("GET", "/robots/{}"),
    ("GET", "/experiments/{}"),
    ("GET", "/runs/{}"),
]


def id_cases() -> list[Case]:
    cases = [
        Case(
            f"id-{method}-{route.strip('/').replace('/', '_').replace('{}', 'N')}-{value}",
            method,
            route.format(value),
            status=(404, 422),
            expect="does not exist" if value >= 0 else None,
        )
        for method, route in ID_ROUTES
        for value in HUGE_IDS[:2]
    ]
    cases += [Case(f"id-negative-{route.strip('/').replace('/', '_').replace('{}', 'N')}", method,
                   route.format(HUGE_IDS[3]), status=(404, 422)) for method, route in ID_ROUTES[:6]]
    lists = [
        "/api/v1/robots",
        "/api/v1/experiments",
        "/api/v1/protocols",
        "/api/v1/experiments/{experiment}/runs",
    ]
    cases += [
        Case(
            f"page-{path.strip('/').replace('/', '_')}-{q}",
            "GET",
            f"{path}?{q}",
            status=(422,),
            expect=q.split("=")[0],
        )
        for i, path in enumerate(lists)
        for q in (f"offset={2**63}", f"offset={10**30}", "offset=-1", f"limit={10**20}")
    ]
    cases += [
        Case(
            "filter-robot-id-huge",
            "GET",
            f"/api/v1/experiments?robot_id={2**63}",
            expect="robot_id",
        ),
        Case(
            "experiment-robot-id-huge",
            "POST",
            "/api/v1/experiments",
            json={"protocol_id": "sts_chair_height", "robot_id": 2**70, "name": "x"},
            expect="does not exist",
        ),
        Case(
            "experiment-protocol-traversal",
            "POST",
            "/api/v1/experiments",
            json={"protocol_id": "../../etc/passwd", "robot_id": 1, "name": "x"},
            expect="protocol",
        ),
        Case(
            "experiment-deep-json",
            "POST",
            "/api/v1/experiments",
            content=b"[" * 100_000 + b"]" * 100_000,
            headers={"content-type": "application/json"},
            status=(400, 422),
        ),
        Case(
            "experiment-not-json",
            "POST",
            "/api/v1/experiments",
            content=b"\xff\xfe{",
            headers={"content-type": "application/json"},
            status=(400, 422),
        ),
        Case(
            "protocol-traversal", "GET", "/api/v1/protocols/..%2F..%2Fetc%2Fpasswd", status=(404,)
        ),
        Case("protocol-long", "GET", "/api/v1/protocols/" + "p" * 5000, status=(404,)),
        Case(
            "run-file-traversal",
            "GET",
            "/api/v1/runs/{run}/files/..%2F..%2Frobot.yaml",
            status=(404, 422),
        ),
        Case(
            "run-file-absolute",
            "GET",
            "/api/v1/runs/{run}/files/%2Fetc%2Fpasswd",
            status=(404, 422),
        ),
    ]
    return cases


def all_cases() -> list[Case]:
    return (robot_yaml_cases() + robotmodel_cases() + urdf_cases() + condition_cases() + csv_cases()
            + zip_and_name_cases() + id_cases())
