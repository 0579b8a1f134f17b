"""The local subprocess runner against real limits (timeout, memory, output cap, cancellation,
minimal environment). The docker runner runs on a real engine in
tests/service/test_containers_engine.py.
"""

from __future__ import annotations

import sys
import textwrap
import threading
import time
from pathlib import Path

import pytest
from helpers.data import STS_EXPERIMENT

from app.core.config import Settings
from app.jobs.runners.base import RunSpec, cap_text, out_dir
from app.jobs.runners.local import LocalRunner

PROGRAM = textwrap.dedent('''
    import os, sys, time
    name, *inputs, out = sys.argv[1:]
    print("inputs", *[os.path.basename(p) for p in inputs], flush=True)
    if name == "ok":
        open(os.path.join(out, "x.yaml"), "w").write("type: scalar\\nvalue: 1.5\\n")
        print("env", sorted(os.environ), flush=True)
    elif name == "sleep":
        time.sleep(60)
    elif name == "memory":
        blob = bytearray(600 * 1024 * 1024)
    elif name == "spam":
        with open(os.path.join(out, "big.bin"), "wb") as f:
            for _ in range(200):
                f.write(b"0" * 1024 * 1024)
                f.flush()
                time.sleep(0.01)
    elif name == "family":  # a grandchild in the same group, its pid in the output
        import subprocess
        child = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
        open(os.path.join(out, "grandchild.pid"), "w").write(str(child.pid))
        time.sleep(60)
    elif name == "fail":
        print("something broke", file=sys.stderr)
        sys.exit(3)
    elif name == "parricide":  # kills the process that started it (warm mode: its warm process)
        import signal
        os.kill(os.getppid(), signal.SIGKILL)
        time.sleep(60)
    elif name == "meet":  # waits until every "meet" program of its run is running too
        here = os.path.join(out, "..", "..")
        open(os.path.join(here, f"arrived-{os.getpid()}"), "w").close()
        while sum(n.startswith("arrived-") for n in os.listdir(here)) < 2:
            time.sleep(0.01)
    elif name == "prepared":  # what the run process's prepare left in this (forked) process
        print("prepared", sys.modules["fake_prepare"].SEEN if "fake_prepare" in sys.modules
              else None, "in", os.getppid() == sys.modules["fake_prepare"].PID, flush=True)
''')


@pytest.fixture
def job_dir(tmp_path) -> Path:
    (tmp_path / "in").mkdir()
    (tmp_path / "out").mkdir()
    (tmp_path / "in" / "pos.csv").write_text("time\n0\n")
    (tmp_path / "in" / "robot.yaml").write_text("mass: 1\n")
    return tmp_path


@pytest.fixture(params=[False, True], ids=["subprocess", "warm"])
def runner(request, tmp_path_factory) -> LocalRunner:
    """The local runner, cold (a fresh interpreter per program) and warm (forked in-process)."""
    script = tmp_path_factory.mktemp("prog") / "fake_run_pi.py"
    script.write_text(PROGRAM)
    runner = LocalRunner([sys.executable, str(script)], timeout=20, memory_bytes=400 * 2**20,
                         output_bytes=20 * 2**20, log_bytes=4096, warm=request.param)
    assert runner.wait_warm(60 if request.param else 0.2) == request.param  # cold: none to wait for
    yield runner
    runner.close()


def spec(job_dir: Path, name: str, cancel: threading.Event | None = None) -> RunSpec:
    return RunSpec(name, sorted((job_dir / "in").iterdir()), job_dir / "out",
                   cancel or threading.Event())


def test_local_success_logs_and_minimal_environment(runner, job_dir, monkeypatch):
    monkeypatch.setenv("PIBENCH_DATABASE_URL", "postgresql://secret@db/x")
    result = runner.run(spec(job_dir, "ok"))
    assert result.exit_code == 0 and result.error is None
    assert "inputs pos.csv robot.yaml" in result.log
    assert "PIBENCH_DATABASE_URL" not in result.log and "'OMP_NUM_THREADS'" in result.log
    assert result.program.endswith("fake_run_pi.py ok")
    assert (job_dir / "out" / "x.yaml").read_text().startswith("type: scalar")


def test_local_failure_keeps_log(runner, job_dir):
    result = runner.run(spec(job_dir, "fail"))
    assert result.exit_code == 3 and "exit code 3" in result.error
    assert "something broke" in result.log


def test_local_timeout_kills_the_process_group(runner, job_dir):
    runner.timeout = 1.0
    started = time.monotonic()
    result = runner.run(spec(job_dir, "sleep"))
    assert time.monotonic() - started < 5
    assert result.error == "timed out after 1 s" and result.exit_code == -9


def test_local_timeout_kills_the_programs_children(runner, job_dir):
    runner.timeout = 3.0
    result = runner.run(spec(job_dir, "family"))
    assert result.error == "timed out after 3 s" and result.exit_code == -9
    grandchild = int((job_dir / "out" / "grandchild.pid").read_text())
    deadline = time.monotonic() + 5
    while _alive(grandchild) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not _alive(grandchild)


def _alive(pid: int) -> bool:
    """True while ``pid`` runs (a zombie awaiting its reaper counts as ended)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().split(")")[-1].split()[0] != "Z"
    except FileNotFoundError:
        return False


def test_warm_process_serves_every_job_and_is_replaced_when_it_dies(runner, job_dir):
    results = [runner.run(spec(job_dir, "ok")) for _ in range(2)]
    done = []
    worker = threading.Thread(target=lambda: done.append(runner.run(spec(job_dir, "ok"))))
    worker.start()
    worker.join()
    assert [r.exit_code for r in results + done] == [0, 0, 0]
    assert len(runner._zygotes) == (1 if runner.warm else 0)
    if runner.warm:
        runner._zygotes[0].kill()
        runner._zygotes[0].wait()
        assert runner.run(spec(job_dir, "ok")).exit_code == 0  # as a subprocess meanwhile
        assert runner.wait_warm(60) and len(runner._zygotes) == 2
        assert runner.run(spec(job_dir, "ok")).exit_code == 0


def test_program_that_kills_its_warm_process_fails_alone(runner, job_dir):
    if not runner.warm:
        pytest.skip("cold: the program's parent is this test process")
    result = runner.run(spec(job_dir, "parricide"))
    assert result.error == "the warm worker process died while the program ran (it is replaced)"
    assert runner.wait_warm(60) and len(runner._zygotes) == 2
    assert runner.run(spec(job_dir, "ok")).exit_code == 0


def test_local_memory_limit(runner, job_dir):
    result = runner.run(spec(job_dir, "memory"))
    assert result.exit_code not in (0, None) and "MemoryError" in result.log


def test_local_output_cap(runner, job_dir):
    result = runner.run(spec(job_dir, "spam"))
    assert result.error == f"output exceeds the cap of {20 * 2**20} bytes"
    assert result.exit_code == -9


def test_local_cancel(runner, job_dir):
    cancel = threading.Event()
    threading.Timer(0.5, cancel.set).start()
    result = runner.run(spec(job_dir, "sleep", cancel))
    assert "cancelled" in result.error and result.exit_code == -9


PREPARE = textwrap.dedent('''
    import os
    SEEN, PID = [], None

    def prepare(inputs):
        global PID
        SEEN.extend(os.path.basename(p) for p in inputs)
        PID = os.getpid()
''')


@pytest.fixture
def batch_runner(tmp_path_factory, monkeypatch) -> LocalRunner:
    """The warm local runner with a ``prepare`` whose state its programs can print."""
    folder = tmp_path_factory.mktemp("prepare")
    (folder / "fake_prepare.py").write_text(PREPARE)
    (folder / "fake_run_pi.py").write_text(PROGRAM)
    monkeypatch.setenv("PYTHONPATH", str(folder))  # the warm process's environment passes it on
    runner = LocalRunner([sys.executable, str(folder / "fake_run_pi.py")], timeout=20,
                         memory_bytes=400 * 2**20, output_bytes=20 * 2**20, log_bytes=4096,
                         warm=True, prepare="fake_prepare:prepare", parallel=2)
    assert runner.batches and runner.wait_warm(60)
    yield runner
    runner.close()


def batch_specs(job_dir: Path, names: list[str], cancel: dict[int, threading.Event] | None = None
                ) -> list[RunSpec]:
    """One spec per program, each with its own job folder, the inputs shared."""
    inputs = sorted((job_dir / "in").iterdir())
    return [RunSpec(name, inputs, out_dir(job_dir / "jobs", f"job{i}"),
                    (cancel or {}).get(i, threading.Event())) for i, name in enumerate(names)]


def test_batch_programs_fork_from_one_prepared_run_process(batch_runner, job_dir):
    """Every program of the run inherits what ``prepare`` computed once in their parent, and each
    keeps its own exit code, log and outputs.
    """
    results = batch_runner.run_batch(batch_specs(job_dir, ["prepared", "fail", "ok", "prepared"]))
    assert [r.exit_code for r in results] == [0, 3, 0, 0]
    assert results[1].error.endswith("exit code 3") and "something broke" in results[1].log
    assert "something broke" not in results[0].log + results[2].log
    for result in (results[0], results[3]):
        assert "prepared ['pos.csv', 'robot.yaml'] in True" in result.log
    assert (job_dir / "jobs" / "job2" / "out" / "x.yaml").is_file()
    assert not (job_dir / "jobs" / "job0" / "out" / "x.yaml").exists()


def test_batch_runs_programs_at_once_and_reports_each_as_it_ends(batch_runner, job_dir):
    """Two programs that each wait for the other (one after the other, the first would time out)
    run side by side, the second starting when the quick one between them ended; each result is
    handed over as its program ends.
    """
    batch_runner.timeout = 10.0
    reported = []
    results = batch_runner.run_batch(batch_specs(job_dir, ["meet", "ok", "meet"]),
                                     lambda key, result: reported.append((key, result)))
    assert [r.error for r in results] == [None, None, None]
    assert reported[0][0] == 1 and sorted(key for key, _ in reported) == [0, 1, 2]
    assert [result for _, result in sorted(reported, key=lambda item: item[0])] == results


def test_batch_whose_result_handler_fails_leaves_nothing_running(batch_runner, job_dir):
    """A failing ``on_result`` ends the call with its error; the run's other program is killed
    with it, and the warm process serves the next run.
    """
    def fail(key, result):
        raise RuntimeError("cannot store")

    started = time.monotonic()
    with pytest.raises(RuntimeError, match="cannot store"):
        batch_runner.run_batch(batch_specs(job_dir, ["ok", "sleep"]), fail)
    assert time.monotonic() - started < 30
    again = RunSpec("ok", sorted((job_dir / "in").iterdir()), out_dir(job_dir / "again", "job0"),
                    threading.Event())
    assert batch_runner.run_batch([again])[0].error is None
    assert len(batch_runner._zygotes) == 1


def test_batch_cancel_stops_that_program_only(batch_runner, job_dir):
    cancel = threading.Event()
    threading.Timer(0.5, cancel.set).start()
    results = batch_runner.run_batch(batch_specs(job_dir, ["sleep", "ok"], {0: cancel}))
    assert "cancelled" in results[0].error and results[0].exit_code == -9
    assert results[1].exit_code == 0 and results[1].error is None


def test_batch_timeout_and_output_cap_per_program(batch_runner, job_dir):
    batch_runner.timeout = 1.0
    results = batch_runner.run_batch(batch_specs(job_dir, ["sleep", "spam", "ok"]))
    assert results[0].error == "timed out after 1 s" and results[0].exit_code == -9
    assert results[1].error == f"output exceeds the cap of {20 * 2**20} bytes"
    assert results[2].exit_code == 0


def test_batch_program_killing_its_run_process_fails_alone(batch_runner, job_dir):
    """The run process dies with the program that killed it: that program fails, the ones after it
    run alone (a fresh fork of the warm process, which survives).
    """
    batch_runner.parallel = 1
    results = batch_runner.run_batch(batch_specs(job_dir, ["ok", "parricide", "ok"]))
    assert results[1].error == "the warm run process died while the program ran"
    assert [results[0].exit_code, results[2].exit_code] == [0, 0]
    assert len(batch_runner._zygotes) == 1


def test_cap_text_keeps_head_and_tail():
    text = cap_text(b"A" * 100 + b"B" * 1000 + b"C" * 100, 200)
    assert text.startswith("A" * 100) and text.endswith("C" * 100) and "1000 bytes cut" in text


@pytest.fixture(scope="module")
def real_runners():
    """The service's own local runner (``run_pi`` of this interpreter), warm and cold."""
    settings = Settings()
    limits = dict(memory_bytes=settings.job_memory_bytes, output_bytes=settings.job_output_bytes,
                  log_bytes=settings.job_log_bytes)
    made = {warm: LocalRunner(settings.pi_command, timeout=300, warm=warm,
                              preload=settings.pi_preload, prepare=settings.pi_prepare, **limits)
            for warm in (True, False)}
    assert made[True].warm and made[True].wait_warm(300)
    yield made
    for runner in made.values():
        runner.close()


def test_warm_and_cold_programs_write_the_same_files(real_runners, tmp_path):
    """A real PI program on the REEM-C trial: forked, after another program, from the warm run
    process that prepared the run's result, it writes exactly the files of a fresh interpreter.
    """
    inputs = []
    (tmp_path / "in").mkdir()
    for src in [STS_EXPERIMENT / "robot.yaml", STS_EXPERIMENT / "reemc_identified.urdf",
                *sorted((STS_EXPERIMENT / "477_104").iterdir())]:
        inputs.append(tmp_path / "in" / src.name)
        inputs[-1].write_bytes(src.read_bytes())
    written = {}
    for warm, runner in real_runners.items():
        programs = ["zmp", "sit_to_stand"] if warm else ["sit_to_stand"]
        specs = [RunSpec(name, inputs, out_dir(tmp_path / f"jobs{warm}", name), threading.Event())
                 for name in programs]
        results = runner.run_batch(specs)
        assert [r.error for r in results] == [None] * len(specs), results[-1].log
        written[warm] = {p.name: p.read_bytes() for p in sorted(specs[-1].out_dir.iterdir())}
    assert len(written[False]) > 5 and "sts_success.yaml" in written[False]
    assert written[True] == written[False]
