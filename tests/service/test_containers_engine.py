"""The images on a real container engine (podman or Docker, through the Docker Engine API of
``DOCKER_HOST``): the README's hardened single-PI command, a per-PI image, the service with the
docker runner, the runner's limits, the service image serving, a worker container on PostgreSQL.

The images are built once before the tests (``docker/build_images.sh zmp``, done by ``.ci/run``).
Without an engine or the images the tests skip with the reason; in CI they fail.
"""

from __future__ import annotations

import os
import re
import shutil
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import httpx
import pytest
import tomllib
import yaml
from helpers.api import (
    create_experiment,
    make_settings,
    postgres_schema,
    upload_robot,
    upload_run,
    wait_run,
)
from helpers.auth import api_client
from helpers.data import REPO, STS_EXPERIMENT, service_url
from helpers.devserver import free_port

from app.jobs.outputs import json_safe
from app.jobs.runners import RunSpec
from app.jobs.runners.base import out_dir
from app.jobs.runners.docker import IMAGE_ZYGOTE, DockerRunner
from app.jobs.runners.warm_container import LABEL as WARM_LABEL

VERSION = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["version"]
IMAGE = f"pibench:{VERSION}"
PI_IMAGE = f"pibench-pi-zmp:{VERSION}"
HOSTILE_IMAGE = "localhost/pibench-hostile-test:latest"
TRIAL = STS_EXPERIMENT / "477_104"
ZMP_INPUTS = [
    *(TRIAL / n for n in ("pos.csv", "vel.csv", "acc.csv", "trq.csv", "ftl.csv", "ftr.csv")),
    STS_EXPERIMENT / "robot.yaml",
    STS_EXPERIMENT / "reemc_identified.urdf",
]


def _unavailable(reason: str):
    if os.environ.get("PIBENCH_REQUIRE_SERVICES"):
        pytest.fail(f"{reason} but PIBENCH_REQUIRE_SERVICES is set")
    pytest.skip(reason)


@pytest.fixture(scope="module")
def engine():
    """A Docker Engine API client (``DOCKER_HOST``) that has the images built."""
    try:
        import docker

        client = docker.from_env()
        client.ping()
    except Exception as exc:  # no socket, no daemon, no SDK
        _unavailable(f"no container engine at DOCKER_HOST ({exc.__class__.__name__}: {exc})")
    for image in (IMAGE, PI_IMAGE):
        if not client.images.list(name=image):
            _unavailable(f"image {image} missing: run docker/build_images.sh zmp")
    yield client
    client.close()


def engine_cli(engine) -> str:
    """``podman`` when the engine is podman, else ``docker``: the CLI the README names."""
    components = {c["Name"].lower() for c in engine.version().get("Components", [])}
    cli = "podman" if any("podman" in c for c in components) else "docker"
    if shutil.which(cli) is None:
        _unavailable(f"{cli} CLI not installed")
    return cli


def assert_no_container_left(engine) -> None:
    """``ps -a`` is empty: nothing a test started outlives it."""
    assert engine.containers.list(all=True) == []


def pi_values(out: Path) -> dict[str, dict]:
    """The PI files of an output folder: name -> YAML content (NaN as None)."""
    return {p.stem: json_safe(yaml.safe_load(p.read_text())) for p in sorted(out.glob("*.yaml"))}


@pytest.fixture(scope="module")
def local_zmp(tmp_path_factory) -> dict[str, dict]:
    """``run_pi zmp`` on the README's trial outside any container."""
    out = tmp_path_factory.mktemp("local") / "out"
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pi_algorithms.cli",
            "run_pi",
            "zmp",
            *map(str, ZMP_INPUTS),
            str(out),
        ],
        check=True,
        capture_output=True,
        timeout=300,
    )
    values = pi_values(out)
    assert "zmp_bos_distance_mean" in values and len(values) > 5
    return values


def assert_same_values(got: dict[str, dict], expected: dict[str, dict]) -> None:
    assert set(got) == set(expected)
    for name, value in expected.items():
        if value.get("type") == "scalar" and value["value"] is not None:
            assert got[name]["value"] == pytest.approx(value["value"], rel=1e-9, abs=1e-12), name
        else:
            assert got[name] == value, name


def readme_single_pi_command() -> str:
    """The README's single-PI block without its build line (the images are built already)."""
    readme = (REPO / "README.md").read_text()
    block = next(
        b for b in re.findall(r"```bash\n(.*?)```", readme, re.S) if "docker run --rm" in b
    )
    lines = block.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("mkdir"))
    return "\n".join(lines[start:]) + "\n"


def run_readme_command(
    cli: str, tmp_path: Path, image: str = IMAGE, pi_arg: str = "run_pi zmp"
) -> Path:
    """Run the README block with ``cli`` for ``docker`` in a folder holding ``sample_data``."""
    command = readme_single_pi_command()
    hardening = ("--network none", "--user 10001:10001", "--read-only", "--cap-drop ALL",
                 "--security-opt no-new-privileges", "--memory 2g", "--cpus 1", "--pids-limit 256")
    assert all(flag in command for flag in hardening), command
    command = command.replace(f"{IMAGE} run_pi zmp", f"{image} {pi_arg}")
    command = re.sub(r"^docker ", f"{cli} ", command, flags=re.M)
    shutil.copytree(STS_EXPERIMENT, tmp_path / "sample_data" / "reemc_sts")
    proc = subprocess.run(["bash", "-euo", "pipefail", "-c", command], cwd=tmp_path,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    out = tmp_path / "out"
    assert {p.stat().st_uid for p in out.iterdir()} == {10001}, "written by the image's user"
    return out


def test_readme_single_pi_command_equals_local_run_pi(engine, tmp_path, local_zmp):
    out = run_readme_command(engine_cli(engine), tmp_path)
    assert_same_values(pi_values(out), local_zmp)
    assert_no_container_left(engine)


def test_readme_single_pi_command_with_the_docker_cli(engine, tmp_path, local_zmp):
    """The README verbatim with the ``docker`` CLI (against podman's Docker API here)."""
    if shutil.which("docker") is None:
        _unavailable("docker CLI not installed")
    out = run_readme_command("docker", tmp_path)
    assert_same_values(pi_values(out), local_zmp)
    assert_no_container_left(engine)


def test_per_pi_image_runs_its_pi(engine, tmp_path, local_zmp):
    image = engine.images.get(PI_IMAGE)
    assert image.labels["org.eurobench.pi"] == "zmp"
    out = run_readme_command(engine_cli(engine), tmp_path, PI_IMAGE, "run_pi")
    assert_same_values(pi_values(out), local_zmp)
    assert_no_container_left(engine)


# ----------------------------------------------------------------------------- docker runner


def assert_run_served(client, run_id: int, computed: dict) -> list[dict]:
    """The run's jobs all succeeded and its balance values are ``pibench compute``'s (the
    ``computed`` fixture of conftest.py); the jobs.
    """
    run = wait_run(client, run_id, timeout=600)
    jobs = [client.get(f"/api/v1/jobs/{j['id']}").json() for j in run["jobs"]]
    assert all(job["status"] == "succeeded" for job in jobs), jobs
    results = client.get(f"/api/v1/runs/{run_id}/results").json()
    assert len(computed["pis"]) > 50
    assert_same_values(results["by_program"]["balance"], computed["pis"])
    return jobs


def test_service_with_the_docker_runner(engine, tmp_path, computed):
    """One container per run (``PIBENCH_PI_WARM=false``)."""
    image = engine.images.get(IMAGE)
    settings = make_settings(tmp_path, f"sqlite:///{tmp_path / 'pibench.db'}", runner="docker",
                             pi_image=IMAGE, job_work_dir=tmp_path / "jobs", pi_warm=False)
    with api_client(settings) as client:
        assert client.get("/api/v1/health").json()["runner"] == "docker"
        robot = upload_robot(client)
        experiment = create_experiment(client, robot.json()["id"])
        since = time.time()
        response = upload_run(client, experiment["id"], TRIAL)
        assert response.status_code == 201, response.text
        jobs = assert_run_served(client, response.json()["id"], computed)
    programs = ",".join(job["pi_program"] for job in sorted(jobs, key=lambda job: job["id"]))
    assert len(jobs) == 3
    assert containers_created(engine, since, programs) == 1, "one container per run"
    for job in jobs:
        assert job["runner"] == "docker" and job["program"] == IMAGE and job["exit_code"] == 0
        assert job["program_version"] in [*image.attrs.get("RepoDigests", []), image.id]
    assert_no_container_left(engine)


@pytest.fixture(scope="module")
def warm_image(engine) -> str:
    """The image, if its entry point has the warm container mode (built from this checkout)."""
    probe = engine.containers.run(IMAGE, ["grep", "-q", "--", "--fifos", IMAGE_ZYGOTE],
                                  network_mode="none", detach=True)
    try:
        has_it = probe.wait(timeout=120)["StatusCode"] == 0
    finally:
        probe.remove(force=True)
    if not has_it:
        _unavailable(f"{IMAGE} was built from a checkout without warm containers: "
                     "run docker/build_images.sh zmp")
    return IMAGE


def warm_containers_created(engine, since: float) -> int:
    """Warm PI containers the engine created since ``since`` (epoch s)."""
    events = engine.events(since=int(since) - 1, until=int(time.time()) + 1, decode=True,
                           filters={"type": "container", "event": "create"})
    return sum(WARM_LABEL in e.get("Actor", {}).get("Attributes", {}) for e in events)


def test_service_with_a_warm_pi_container(engine, warm_image, tmp_path, computed):
    """The docker runner's default: one long-lived container serves run after run, with the same
    results as ``pibench compute``; it ends with the service.
    """
    settings = make_settings(tmp_path, f"sqlite:///{tmp_path / 'pibench.db'}", runner="docker",
                             pi_image=warm_image, job_work_dir=tmp_path / "jobs", workers=1)
    since = time.time()
    with api_client(settings) as client:
        robot = upload_robot(client)
        experiment = create_experiment(client, robot.json()["id"])
        for _ in range(2):
            response = upload_run(client, experiment["id"], TRIAL)
            assert response.status_code == 201, response.text
            jobs = assert_run_served(client, response.json()["id"], computed)
            assert all(job["runner"] == "docker" and job["exit_code"] == 0 for job in jobs)
    assert warm_containers_created(engine, since) == 1, "one container for both runs"
    assert_no_container_left(engine)


HOSTILE_RUN_PI = '''\
#!/opt/venv/bin/python
"""run_pi stand-in that does what its PI name says; it writes a PI only if the sandbox let it."""
import pathlib, socket, sys, time

program, out = sys.argv[1], pathlib.Path(sys.argv[-1])
if program == "memory":
    hog = [b"x" * (64 << 20) for _ in range(64)]  # 4 GiB, touched
elif program == "timeout":
    time.sleep(3600)
elif program == "network":
    print("connecting", flush=True)
    socket.create_connection(("1.1.1.1", 443), timeout=10)
elif program == "host_port":  # a port the test listens on, on the host's loopback
    socket.create_connection(("127.0.0.1", int(pathlib.Path(sys.argv[2]).read_text())), timeout=10)
elif program == "output":
    with open(out / "big.bin", "wb") as f:
        for _ in range(512):  # 512 MiB at most
            f.write(b"0" * (1 << 20))
elif program == "code":
    import pi_algorithms  # the installed package (site-packages of the image's venv)
    pathlib.Path(pi_algorithms.__file__).with_name("injected.py").write_text("x = 1\\n")
elif program == "inputs":
    pathlib.Path(sys.argv[2]).write_text("0\\n")
elif program == "stray":  # something left behind for the next run of a warm container
    import subprocess
    subprocess.Popen(["sleep", "600"], start_new_session=True)
    pathlib.Path("/tmp/left.txt").write_text("secret")
    print("left behind", flush=True)
    sys.exit(0)
elif program == "look":  # what this run can see of the ones before it
    import os
    mine = {os.getpid(), os.getppid(), 1}
    others = [pathlib.Path(f"/proc/{p}/cmdline").read_bytes().replace(b"\\0", b" ").decode()
              for p in os.listdir("/proc") if p.isdigit() and int(p) not in mine]
    (out / "seen.txt").write_text(repr((others, sorted(os.listdir("/tmp")))))
    sys.exit(0)
elif program == "link_out":  # its output folder replaced by a link to the container's /etc
    import os
    os.rename(out, out.with_name("moved"))
    os.symlink("/etc", out)
    sys.exit(0)
(out / "escaped.yaml").write_text("type: scalar\\nvalue: 1\\n")
'''


@pytest.fixture(scope="module")
def hostile_image(engine, tmp_path_factory):
    """The PI image with a misbehaving ``run_pi`` (one small layer on top of it)."""
    context = tmp_path_factory.mktemp("hostile")
    (context / "run_pi").write_text(HOSTILE_RUN_PI)
    (context / "Dockerfile").write_text(
        f"FROM {IMAGE}\nCOPY --chmod=0755 run_pi /opt/pi/bin/run_pi\nENV PATH=/opt/pi/bin:$PATH\n"
    )
    engine.images.build(path=str(context), tag=HOSTILE_IMAGE, rm=True, network_mode="none")
    yield HOSTILE_IMAGE
    engine.images.remove(HOSTILE_IMAGE, force=True)


HOSTILE_LIMITS = dict(timeout=60.0, memory_bytes=256 << 20, cpus=1.0, pids=64,
                      output_bytes=32 << 20, log_bytes=8192)


def hostile_inputs(tmp_path: Path, host_port: int) -> list[Path]:
    (tmp_path / "in").mkdir()
    inputs = [tmp_path / "in" / name for name in ("port.txt", "robot.yaml")]
    inputs[0].write_text(str(host_port))
    inputs[1].write_text("mass: 1\n")
    return inputs


def hostile_run(image: str, tmp_path: Path, program: str, host_port: int, **limits):
    out = out_dir(tmp_path / "jobs", "job1")
    spec = RunSpec(program, hostile_inputs(tmp_path, host_port), out, threading.Event())
    result = DockerRunner(image, **{**HOSTILE_LIMITS, **limits}).run(spec)
    assert not (out / "escaped.yaml").exists(), result
    return result


def containers_created(engine, since: float, programs: str) -> int:
    """Containers the engine created since ``since`` (epoch s) for ``programs`` (their label)."""
    events = engine.events(since=int(since) - 1, until=int(time.time()) + 1, decode=True,
                           filters={"type": "container", "event": "create"})
    return sum(e.get("Actor", {}).get("Attributes", {}).get("pibench.pi_program") == programs
               for e in events)


def test_one_container_runs_every_program_each_alone(engine, hostile_image, tmp_path):
    """Three programs of a job in one container: one past its memory limit and one past its
    timeout fail alone, each with its error, and the one after them still runs.
    """
    programs = ("memory", "timeout", "well_behaved")
    inputs = hostile_inputs(tmp_path, 9)
    specs = [RunSpec(name, inputs, out_dir(tmp_path / "jobs", f"job{i}"), threading.Event())
             for i, name in enumerate(programs)]
    since = time.time()
    results = DockerRunner(hostile_image, **{**HOSTILE_LIMITS, "timeout": 3.0}).run_batch(specs)
    assert results[0].error.endswith("memory limit of 268435456 bytes"), results[0]
    assert results[1].error == "timed out after 3 s" and results[1].exit_code == -9
    assert results[2].error is None and results[2].exit_code == 0, results[2]
    assert [p.name for p in specs[2].out_dir.iterdir()] == ["escaped.yaml"]
    assert not any(list(spec.out_dir.iterdir()) for spec in specs[:2])
    assert len({r.program_version for r in results}) == 1 and results[0].program_version
    assert containers_created(engine, since, ",".join(programs)) == 1
    assert_no_container_left(engine)


@pytest.mark.parametrize("program, limits, error, log", [
    ("memory", {}, "memory limit of 268435456 bytes", ""),
    ("timeout", {"timeout": 3.0}, "timed out after 3 s", ""),
])
def test_limits_bite_and_no_container_is_left(engine, hostile_image, tmp_path, program, limits,
                                              error, log):
    started = time.monotonic()
    with socket.create_server(("127.0.0.1", 0)) as listener:
        result = hostile_run(hostile_image, tmp_path, program, listener.getsockname()[1], **limits)
    assert result.error.endswith(error), result
    assert log in result.log
    assert time.monotonic() - started < 60
    assert_no_container_left(engine)


def test_warm_container_keeps_runs_apart(engine, warm_image, hostile_image, tmp_path):
    """In one warm container: what a run leaves behind (a process, a file in /tmp) is gone when
    the next one starts; inputs stay read-only; a link in place of the output folder gives no
    outputs (and moves nothing of the host); a cancel stops the container and the next batch
    gets a fresh one.
    """
    runner = DockerRunner(hostile_image, **HOSTILE_LIMITS, warm_root=tmp_path / "work")
    inputs = hostile_inputs(tmp_path, 9)

    def batch(name: str, programs: list[str], cancel: dict | None = None) -> list:
        specs = [RunSpec(p, inputs, out_dir(tmp_path / name, f"job{i}"),
                         (cancel or {}).get(i, threading.Event())) for i, p in enumerate(programs)]
        return specs, runner.run_batch(specs)

    try:
        specs, results = batch("first", ["stray", "inputs", "link_out"])
        assert results[0].error is None and "left behind" in results[0].log
        assert results[1].error.endswith("exit code 1") and "Permission denied" in results[1].log
        assert inputs[0].read_text() == "9"
        assert results[2].error is None and list(specs[2].out_dir.iterdir()) == []
        specs, results = batch("second", ["look"])
        others, tmp_files = eval((specs[0].out_dir / "seen.txt").read_text())
        assert not any("sleep" in cmd for cmd in others), others
        assert tmp_files == []
        cancel = threading.Event()
        threading.Timer(1.0, cancel.set).start()
        _, results = batch("third", ["timeout", "look"], {0: cancel})
        assert "cancelled" in results[0].error
        assert results[1].error.startswith("not run: the container was stopped")
        _, results = batch("fourth", ["look"])
        assert results[0].error is None
    finally:
        runner.close()
    assert_no_container_left(engine)


#: what the sandbox refuses: program -> its error and a line of its log. ``output`` last: past its
#: cap the runner stops the container, and with it the programs after it
REFUSED = {
    "network": ("the PI program failed with exit code 1", "Network is unreachable"),
    "host_port": ("the PI program failed with exit code 1", "Connection refused"),
    "code": ("the PI program failed with exit code 1", "Read-only file system"),
    "inputs": ("the PI program failed with exit code 1", "Read-only file system"),
    "output": ("output exceeds the cap of 33554432 bytes", ""),
}


def test_sandbox_refusals_each_fail_their_program_and_no_container_is_left(engine, hostile_image,
                                                                           tmp_path):
    """No network, not even the host's loopback; the installed code and the inputs read-only;
    the output capped: the programs of one container (a job's batch), each failing with its error.
    """
    started = time.monotonic()
    with socket.create_server(("127.0.0.1", 0)) as listener:
        inputs = hostile_inputs(tmp_path, listener.getsockname()[1])
        specs = [RunSpec(name, inputs, out_dir(tmp_path / "jobs", f"job{i}"), threading.Event())
                 for i, name in enumerate(REFUSED)]
        results = DockerRunner(hostile_image, **HOSTILE_LIMITS).run_batch(specs)
    for spec, result, (error, log) in zip(specs, results, REFUSED.values(), strict=True):
        assert not (spec.out_dir / "escaped.yaml").exists(), (spec.pi_program, result)
        assert result.error and result.error.endswith(error), (spec.pi_program, result)
        assert log in result.log, (spec.pi_program, result.log)
    assert time.monotonic() - started < 60
    assert_no_container_left(engine)


# ----------------------------------------------------------------------------- service image


def test_service_image_serves_health(engine, tmp_path):
    """The image's ``pibench serve``, hardened as in docker-compose.yml, its file store and
    SQLite database in a host folder (compose: the ``filestore`` volume).
    """
    port = free_port()
    data = tmp_path / "data"
    data.mkdir(mode=0o777)
    data.chmod(0o777)
    container = engine.containers.run(
        IMAGE, command=["pibench", "serve", "--host", "127.0.0.1", "--port", str(port)],
        network_mode="host", read_only=True, cap_drop=["ALL"], security_opt=["no-new-privileges"],
        tmpfs={"/tmp": "rw,size=64m"}, volumes={str(data): {"bind": "/data", "mode": "rw"}},
        detach=True)
    try:
        assert engine.images.get(IMAGE).attrs["Config"]["Cmd"][:2] == ["pibench", "serve"]
        deadline = time.monotonic() + 120
        while True:
            container.reload()
            assert container.status == "running", container.logs().decode()
            try:
                health = httpx.get(f"http://127.0.0.1:{port}/api/v1/health", timeout=2)
                if health.status_code == 200:
                    break
            except httpx.HTTPError:
                pass
            assert time.monotonic() < deadline, container.logs().decode()
            time.sleep(0.5)
        assert health.json()["status"] == "ok" and health.json()["runner"] == "local"
        assert container.attrs["Config"]["User"] == "10001:10001"
    finally:
        container.remove(force=True)
    assert_no_container_left(engine)


def test_worker_container_finishes_jobs_from_postgres(engine, tmp_path, computed):
    """``pibench worker --once`` in the image claims the jobs an API queued in PostgreSQL."""
    base_url = service_url("PIBENCH_TEST_POSTGRES_URL")
    with postgres_schema(base_url) as db_url:
        settings = make_settings(tmp_path, db_url, job_backend="none")
        with api_client(settings) as client:
            robot = upload_robot(client)
            experiment = create_experiment(client, robot.json()["id"])
            run = upload_run(client, experiment["id"], TRIAL).json()
            assert {j["status"] for j in run["jobs"]} == {"queued"}
            # the container's user shares the file store with the API
            subprocess.run(["chmod", "-R", "a+rwX", str(settings.data_dir)], check=True)
            container = engine.containers.run(
                IMAGE, command=["pibench", "worker", "--once"], network_mode="host",
                environment={"PIBENCH_DATABASE_URL": db_url, "PIBENCH_DATA_DIR": "/data"},
                volumes={str(settings.data_dir): {"bind": "/data", "mode": "rw"}},
                read_only=True, tmpfs={"/tmp": "rw,size=256m"}, cap_drop=["ALL"],
                security_opt=["no-new-privileges"], detach=True)
            try:
                exit_code = container.wait(timeout=600)["StatusCode"]
                assert exit_code == 0, container.logs().decode()
            finally:
                container.remove(force=True)
            jobs = assert_run_served(client, run["id"], computed)
            assert all(job["runner"] == "local" and job["attempts"] == 1 for job in jobs)
    assert_no_container_left(engine)
