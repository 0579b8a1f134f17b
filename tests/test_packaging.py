"""The built wheel: the PI core installed without the extras, run outside the checkout.

How "the core alone" is proven, honestly and fast (downloading Pinocchio into a bare venv would
take minutes): the wheel is built from a copy of the sources and installed with ``--no-deps`` into
a fresh venv that sees the system's packages (numpy, Pinocchio, ...) through
``--system-site-packages``. That venv alone would not be a proof, since the optional packages
are installed on this machine too, so an import hook (a ``.pth`` file in the venv, active in
every process of its interpreter, the entry-point scripts included) makes every module of the
``[parquet]``, ``[sim]``, ``[service]``, ``[celery]`` and ``[docker]`` extras fail to import, as
if they were not installed. Under that hook ``pibench protocol`` on a bundled experiment and
``run_pi`` on the bundled REEM-C trial must succeed with the sample's known results, from a
temporary working folder, with every pibench module loaded from the venv's site-packages (not
from the source tree); ``pibench serve`` and ``pibench generate`` must name the extra to
install. Besides, the wheel's ``Requires-Dist`` without an ``extra`` marker must be exactly the
core's dependencies.
"""

from __future__ import annotations

import email
import importlib.util
import os
import shutil
import subprocess
import sys
import zipfile
from importlib import metadata
from pathlib import Path

import numpy as np
import pytest
import yaml
from packaging.requirements import Requirement

from pi_algorithms.extras import EXTRA_MODULES

REPO = next(p for p in Path(__file__).resolve().parents if (p / "pyproject.toml").is_file())
#: what the wheel is built from: the packages, their bundled data and the project files
SOURCES = (
    "pyproject.toml",
    "README.md",
    "pi_algorithms",
    "simulation",
    "app",
    "protocols",
    "sample_data",
)
CORE_REQUIREMENTS = {
    "numpy",
    "scipy",
    "pandas",
    "pyyaml",
    "pin",
    "matplotlib",
    "pillow",
    "tqdm",
    "pydantic",
}
BLOCKED = sorted({module for modules in EXTRA_MODULES.values() for module in modules})
#: written into the venv's site-packages; imported at start-up by ``block_extras.pth``
BLOCKER = f'''
import sys

class BlockExtras:
    """Any of the extras' modules fails to import, as if it were not installed."""
    blocked = {set(BLOCKED)!r}

    @classmethod
    def find_spec(cls, name, path=None, target=None):
        if name.partition(".")[0] in cls.blocked:
            raise ModuleNotFoundError(f"No module named {{name!r}} (blocked)", name=name)
        return None

sys.meta_path.insert(0, BlockExtras)
'''
#: printed by the venv's interpreter: where every pibench package and a bundled file come from
WHERE = (
    "import json, app, pi_algorithms, simulation; from pi_algorithms.bundled import SAMPLES, "
    "bundled_path; print(json.dumps({'modules': [m.__file__ for m in (app, pi_algorithms, "
    "simulation)], 'samples': str(bundled_path(SAMPLES))}))"
)


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    """The wheel built offline (no build isolation: setuptools and wheel of the [test] extra)
    from a copy of the sources, so that the checkout gets no build/ folder.
    """
    missing = [tool for tool in ("setuptools", "wheel") if importlib.util.find_spec(tool) is None]
    if missing or int(metadata.version("setuptools").split(".")[0]) < 68:
        reason = (f"setuptools>=68 and wheel needed (pip install -e '.[test]'), "
                  f"missing: {missing or 'setuptools>=68'}")
        if os.environ.get("PIBENCH_REQUIRE_SERVICES"):
            pytest.fail(reason)
        pytest.skip(reason)
    root = tmp_path_factory.mktemp("wheel")
    src = root / "src"
    src.mkdir()
    for name in SOURCES:
        source = REPO / name
        if source.is_dir():
            shutil.copytree(
                source,
                src / name,
                symlinks=True,
                ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"),
            )
        else:
            shutil.copy2(source, src / name)
    _run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "--no-build-isolation",
            "--no-index",
            "-q",
            "-w",
            str(root / "dist"),
            str(src),
        ],
        cwd=root,
    )
    (built,) = (root / "dist").glob("pibench-*.whl")
    return built


@pytest.fixture(scope="module")
def venv(wheel, tmp_path_factory) -> dict:
    """A fresh venv with the wheel installed (``--no-deps``) and the extras' modules blocked;
    returns the environment to run its commands in and where its packages come from.
    """
    root = tmp_path_factory.mktemp("venv")
    _run(
        [sys.executable, "-m", "venv", "--system-site-packages", "--without-pip", str(root)],
        cwd=root,
    )
    python = root / "bin" / "python"
    # the system's pip, run by the venv's interpreter, installs into the venv (no byte-compiling
    # of every module: the commands below compile what they import)
    _run(
        [str(python), "-m", "pip", "install", "-q", "--no-deps", "--no-index", "--no-compile",
         str(wheel)],
        cwd=root,
    )
    site = Path(
        _run(
            [str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
            cwd=root,
        ).strip()
    )
    (site / "block_extras.py").write_text(BLOCKER)
    (site / "block_extras.pth").write_text("import block_extras\n")
    env = {
        k: v
        for k, v in os.environ.items()
        if k not in ("PYTHONPATH", "VIRTUAL_ENV", "PIBENCH_PROTOCOLS_DIR")
    }
    env.update(PATH=f"{root / 'bin'}{os.pathsep}{env.get('PATH', '')}", MPLBACKEND="Agg")
    work = tmp_path_factory.mktemp("cwd")  # outside the checkout
    where = yaml.safe_load(_run([str(python), "-c", WHERE], cwd=work, env=env))
    return {"env": env, "site": site, "cwd": work, **where}


def _run(command: list[str], cwd: Path, env: dict | None = None, code: int = 0) -> str:
    done = subprocess.run(command, cwd=cwd, env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == code, f"{command[:3]} exit {done.returncode}:\n{done.stderr[-3000:]}"
    return done.stdout + done.stderr


def test_base_requirements_are_the_core_only(wheel):
    with zipfile.ZipFile(wheel) as archive:
        (name,) = [n for n in archive.namelist() if n.endswith(".dist-info/METADATA")]
        meta = email.message_from_bytes(archive.read(name))
    requirements = [Requirement(r) for r in meta.get_all("Requires-Dist")]
    assert {r.name.lower() for r in requirements if r.marker is None} == CORE_REQUIREMENTS
    extras = set(meta.get_all("Provides-Extra"))
    assert {"parquet", "sim", "service", "celery", "docker", "all", "test"} <= extras
    with zipfile.ZipFile(wheel) as archive:
        names = set(archive.namelist())
    assert "pi_algorithms/data/protocols/sts_chair_height.yaml" in names
    assert "pi_algorithms/data/sample_data/reemc_sts/477_104/pos.csv" in names


def test_installed_from_the_wheel_not_the_checkout(venv):
    for module_file in venv["modules"]:
        assert Path(module_file).is_relative_to(venv["site"]), module_file
    assert Path(venv["samples"]).is_relative_to(venv["site"])
    assert (Path(venv["samples"]) / "reemc_sts" / "robot.yaml").is_file()


def test_core_runs_a_protocol_and_run_pi_without_the_extras(venv, tmp_path):
    samples = Path(venv["samples"])
    # two levels of the bundled simulated P1 ladder: 95 % succeeds, 90 % fails (simulator truth)
    ladder = samples / "generated" / "sit_to_stand_P1"
    experiment = tmp_path / "P1"
    experiment.mkdir()
    for name in ("robot.yaml", "reemc_identified.urdf", "P1_095_rep1", "P1_090_rep1"):
        copy = shutil.copytree if (ladder / name).is_dir() else shutil.copy
        copy(ladder / name, experiment / name)
    _run(
        [
            "pibench",
            "protocol",
            "sts_chair_height",
            str(experiment),
            str(tmp_path / "out"),
            "--no-progress",
        ],
        cwd=venv["cwd"],
        env=venv["env"],
    )
    score = yaml.safe_load((tmp_path / "out" / "aggregates" / "protocol_score.yaml").read_text())
    assert score["value"] == yaml.safe_load((ladder / "summary.yaml").read_text())["score"] == 95

    trial, robot = samples / "reemc_sts" / "477_104", samples / "reemc_sts"
    inputs = [str(trial / f"{name}.csv") for name in ("pos", "vel", "acc", "trq", "ftl", "ftr")]
    _run(
        [
            "run_pi",
            "zmp",
            *inputs,
            str(robot / "robot.yaml"),
            str(robot / "reemc_identified.urdf"),
            str(tmp_path / "zmp"),
        ],
        cwd=venv["cwd"],
        env=venv["env"],
    )
    # the frames with the ZMP inside the usable base of support are the original tool's
    theirs = np.loadtxt(
        REPO / "tests" / "data" / "sts_reference" / "477_104" / "zero_moment_point_dist.csv",
        delimiter=",",
    )[:, 1]
    inside = yaml.safe_load((tmp_path / "zmp" / "zmp_bos_distance_percent_inside.yaml").read_text())
    assert inside["value"] == pytest.approx(100.0 * np.mean(theirs > 0), rel=1e-12)


@pytest.mark.parametrize(
    "command, extra",
    [
        (["serve", "--port", "1"], "service"),
        (["generate", "sit-to-stand", "--out", "sim", "--quick"], "sim"),
    ],
)
def test_a_command_of_a_missing_extra_names_it(venv, command, extra):
    output = _run(["pibench", *command], cwd=venv["cwd"], env=venv["env"], code=2)
    assert f"pip install 'pibench[{extra}]'" in output
    assert "Traceback" not in output
