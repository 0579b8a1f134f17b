"""Service benchmark on loopback: upload-to-results time for one REEM-C trial, then the latency
(p50/p99) of result queries under 50 concurrent clients.

Starts ``pibench serve --no-samples`` (SQLite, local runner, in-process workers) in a fresh data
dir, or uses ``--url`` of a running service. Targets: p99 < 50 ms for queries, < 3 s from upload
to stored results.

    python3 benchmarks/api_latency.py [--clients 50] [--requests 40] [--trial 477_104] [--json]
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from contextlib import ExitStack, contextmanager
from pathlib import Path

import httpx

REPO = Path(__file__).resolve().parents[1]
SAMPLE = REPO / "sample_data" / "reemc_sts"
TRIAL_FILES = ("pos.csv", "vel.csv", "acc.csv", "trq.csv", "ftl.csv", "ftr.csv", "chair_z_pre.csv")
TARGET_P99_MS = 50.0
TARGET_UPLOAD_S = 3.0


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


@contextmanager
def served(workers: int):
    """``pibench serve`` on a free loopback port with a temporary data dir; yields its URL."""
    port = free_port()
    with tempfile.TemporaryDirectory(prefix="pibench-bench-") as data:
        env = dict(os.environ, PIBENCH_DATA_DIR=data, PIBENCH_WORKERS=str(workers),
                   PIBENCH_POLL_SECONDS="0.05")
        proc = subprocess.Popen([sys.executable, "-m", "pi_algorithms.cli", "serve", "--no-samples",
                                 "--port", str(port)], env=env, cwd=REPO,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        url = f"http://127.0.0.1:{port}"
        try:
            deadline = time.monotonic() + 60
            while True:
                try:
                    if httpx.get(f"{url}/api/v1/health", timeout=1).status_code == 200:
                        break
                except httpx.HTTPError:
                    pass
                if proc.poll() is not None or time.monotonic() > deadline:
                    raise SystemExit("pibench serve did not start")
                time.sleep(0.1)
            yield url
        finally:
            proc.terminate()
            proc.wait(timeout=30)


def upload_to_results(client: httpx.Client, trial: str) -> tuple[int, dict]:
    """Upload the robot, an experiment and one trial; time from the run upload to all results."""
    with open(SAMPLE / "robot.yaml", "rb") as y, open(SAMPLE / "reemc_identified.urdf", "rb") as u:
        robot = client.post("/api/v1/robots", files={"robot_yaml": ("robot.yaml", y),
                                                     "urdf": ("reemc_identified.urdf", u)})
    robot.raise_for_status()
    experiment = client.post("/api/v1/experiments", json={
        "protocol_id": "sts_chair_height", "robot_id": robot.json()["id"], "name": "benchmark"})
    experiment.raise_for_status()
    started = time.perf_counter()
    with ExitStack() as stack:
        files = [("files", (n, stack.enter_context(open(SAMPLE / trial / n, "rb")))) for n in TRIAL_FILES]
        run = client.post(f"/api/v1/experiments/{experiment.json()['id']}/runs", files=files,
                          data={"chair_height_pct": "100", "foot_position_pct": "25", "repetition": "1"})
    run.raise_for_status()
    uploaded = time.perf_counter()
    run_id = run.json()["id"]
    while (status := client.get(f"/api/v1/runs/{run_id}").json()["status"]) in ("queued", "running"):
        time.sleep(0.02)
    done = time.perf_counter()
    jobs = [client.get(f"/api/v1/jobs/{j['id']}").json() for j in run.json()["jobs"]]
    return run_id, {"status": status, "upload_s": uploaded - started, "upload_to_results_s": done - started,
                    "jobs": {j["pi_program"]: j["status"] for j in jobs}}


async def query_latencies(url: str, paths: list[str], clients: int, requests: int
                          ) -> tuple[list[float], int]:
    """``clients`` concurrent connections, each issuing ``requests`` GETs: latencies (ms) of the
    successful ones and the number of failed requests."""
    latencies: list[float] = []
    errors = 0
    limits = httpx.Limits(max_connections=clients, max_keepalive_connections=clients)
    async with httpx.AsyncClient(base_url=url, limits=limits, timeout=30) as client:
        async def one_client(k: int) -> None:
            nonlocal errors
            for i in range(requests):
                t0 = time.perf_counter()
                try:
                    response = await client.get(paths[(k + i) % len(paths)])
                    response.raise_for_status()
                except httpx.HTTPError:
                    errors += 1
                    continue
                latencies.append((time.perf_counter() - t0) * 1e3)

        await asyncio.gather(*(one_client(k) for k in range(clients)))
    return latencies, errors


def percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(round(q / 100 * (len(ordered) - 1))))]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--url", help="a running service (default: start pibench serve)")
    parser.add_argument("--clients", type=int, default=50)
    parser.add_argument("--requests", type=int, default=40, help="per client")
    parser.add_argument("--workers", type=int, default=3, help="in-process PI workers of the server")
    parser.add_argument("--trial", default="477_104")
    parser.add_argument("--json", action="store_true", help="print the report as JSON only")
    args = parser.parse_args()
    with ExitStack() as stack:
        url = args.url or stack.enter_context(served(args.workers))
        with httpx.Client(base_url=url, timeout=60) as client:
            run_id, e2e = upload_to_results(client, args.trial)
        paths = [f"/api/v1/runs/{run_id}/results", f"/api/v1/runs/{run_id}",
                 f"/api/v1/runs/{run_id}/results?format=csv"]
        asyncio.run(query_latencies(url, paths, 5, 4))  # warm-up
        started = time.perf_counter()
        latencies, errors = asyncio.run(query_latencies(url, paths, args.clients, args.requests))
        wall = time.perf_counter() - started
    report = {
        "upload_to_results": e2e,
        "queries": {"clients": args.clients, "requests": len(latencies), "errors": errors,
                    "paths": paths,
                    "p50_ms": statistics.median(latencies), "p99_ms": percentile(latencies, 99),
                    "max_ms": max(latencies), "throughput_rps": len(latencies) / wall},
        "targets": {"p99_ms": TARGET_P99_MS, "upload_to_results_s": TARGET_UPLOAD_S},
        "cpus": os.cpu_count(), "load_average_1min": os.getloadavg()[0],
    }
    report["met"] = {"p99": report["queries"]["p99_ms"] < TARGET_P99_MS and not errors,
                     "upload_to_results": e2e["upload_to_results_s"] < TARGET_UPLOAD_S}
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        q = report["queries"]
        print(f"upload-to-results ({args.trial}): {e2e['upload_to_results_s']:.2f} s "
              f"(upload + validation {e2e['upload_s']:.2f} s; jobs {e2e['jobs']}), "
              f"target < {TARGET_UPLOAD_S:g} s")
        print(f"result queries, {q['clients']} clients, {q['requests']} requests ({q['errors']} failed): "
              f"p50 {q['p50_ms']:.1f} ms, "
              f"p99 {q['p99_ms']:.1f} ms, max {q['max_ms']:.1f} ms, {q['throughput_rps']:.0f} req/s, "
              f"target p99 < {TARGET_P99_MS:g} ms")
        print(f"machine: {report['cpus']} CPUs, load average {report['load_average_1min']:.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
