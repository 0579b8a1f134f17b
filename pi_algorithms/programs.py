"""The balance PI programs of the PI core, all on one code path (``pipeline.compute_run``).

``balance`` writes every aggregate PI and ``metrics.csv``; the smaller programs write the subset
named by their PI-name prefixes (and no table). ``load_result`` (cached) is the PI-core result
every program starts from.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import lru_cache, partial
from pathlib import Path

from pi_algorithms.ingest import load_robot_config, read_run_files
from pi_algorithms.model import RobotModel
from pi_algorithms.outputs import write_pi
from pi_algorithms.pipeline import RunResult, compute_run, write_run_outputs
from pi_algorithms.registry import PIProgram
from pi_algorithms.roles import RUN_ROLES

REQUIRED = ("robot", "pos", "vel", "acc")
OPTIONAL = ("urdf", "trq", "ftl", "ftr", "ext_wrench", "chair", "condition")


def load_result(inputs: dict[str, Path], mode: str = "physical") -> RunResult:
    """The PI core's result (``pipeline.compute_run`` in ``mode``) of the run given by ``inputs``.

    The robot is the ``robot`` input (``urdf`` overriding its model file). The last result is
    kept, keyed by the files, their modification times and the mode, so that the programs of a
    protocol, run one after another on the same run, read and compute it once. Do not modify it.
    """
    key = tuple(
        sorted(
            (role, str(Path(p).resolve()), Path(p).stat().st_mtime_ns) for role, p in inputs.items()
        )
    )
    return _load_result(key, mode)


@lru_cache(maxsize=1)
def _load_result(key: tuple, mode: str) -> RunResult:
    inputs = {role: Path(path) for role, path, _ in key}
    files = {role: (path, mtime) for role, path, mtime in key if role in ("robot", "urdf")}
    robot = _load_robot(files["robot"], files.get("urdf"))
    return compute_run(
        robot, read_run_files({r: p for r, p in inputs.items() if r in RUN_ROLES}, robot), mode=mode
    )


@lru_cache(maxsize=4)
def _load_robot(robot_yaml: tuple[str, int], urdf: tuple[str, int] | None) -> RobotModel:
    """The model of robot.yaml (and the URDF given in its place), each ``(path, mtime_ns)``: kept,
    as the runs of a protocol share one robot (its YAML and URDF parse cost more than a short run).
    """
    config = load_robot_config(robot_yaml[0], urdf_path=urdf[0] if urdf else None)
    return RobotModel.from_config(config)


def write_result_pis(
    pis_of: Callable[[RunResult], dict[str, dict]], inputs: dict[str, Path], out_dir: Path
) -> dict[str, dict]:
    """Write ``pis_of(load_result(inputs))``, one ``<pi>.yaml`` each, into ``out_dir`` and return
    them: the ``PIProgram.run`` of the scenario and stability programs, as
    ``partial(write_result_pis, pis_of)``.
    """
    pis = pis_of(load_result(inputs))
    for name, doc in pis.items():
        write_pi(out_dir, name, doc)
    return pis


def run_balance(
    inputs: dict[str, Path],
    out_dir: Path,
    prefixes: tuple[str, ...] | None = None,
    mode: str = "physical",
) -> dict[str, dict]:
    """Compute the run given by ``inputs``, write the PIs starting with ``prefixes`` (all when
    None, then also metrics.csv) to ``out_dir`` and return them.
    """
    result = load_result(inputs, mode)
    names = list(result.pis) if prefixes is None else [
        n for n in result.pis if n.startswith(prefixes)]
    write_run_outputs(result, out_dir, names=names, metrics_csv=prefixes is None)
    return {name: result.pis[name] for name in names}


def _program(
    name: str, description: str, prefixes: tuple[str, ...] | None, mode: str = "physical"
) -> PIProgram:
    outputs = ("*", "metrics.csv") if prefixes is None else tuple(f"{p}*" for p in prefixes)
    return PIProgram(
        name=name,
        description=description,
        required_inputs=REQUIRED,
        optional_inputs=OPTIONAL,
        outputs=outputs,
        run=partial(run_balance, prefixes=prefixes, mode=mode),
    )


PI_PROGRAMS: list[PIProgram] = [
    _program("balance", "all per-frame balance metrics (metrics.csv) and their aggregates", None),
    _program(
        "balance_reference",
        "as balance, computed as the original EUROBENCH tool does "
        "(ZMP/CoP on z = 0, full soles, accelerations as given)",
        None,
        mode="reference",
    ),
    _program(
        "zmp", "zero moment point: signed distance to the base of support, aggregates", ("zmp_",)
    ),
    _program(
        "center_of_pressure",
        "centre of pressure from the foot F/T sensors: BoS distance",
        ("cop_",),
    ),
    _program("capture_point", "capture point: signed distance to the base of support", ("cp_",)),
    _program("foot_placement_estimator", "foot placement estimator (3-D): BoS distance", ("fpe_",)),
    _program("center_of_mass", "CoM velocity norm aggregates (m/s)", ("com_",)),
    _program(
        "angular_momentum",
        "centroidal angular momentum normalized by m·l² (1/s)",
        ("angular_momentum_",),
    ),
    _program(
        "torque_usage", "joint torque usage |τ|/τ_max vs URDF effort limits", ("torque_usage_",)
    ),
]
