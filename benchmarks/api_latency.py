"""Service benchmark on loopback: upload-to-results time for one REEM-C trial, then the latency
(p50/p99) of result queries under 50 concurrent clients, and of the per-frame metrics JSON.

Starts ``pibench serve --no-samples`` (SQLite, local runner, in-process workers) in a fresh data
dir, or uses ``--url`` of a running service. The queries (run, results JSON and CSV, cycled) run
twice: open loop (every client polls at ``--rate`` req/s) and closed loop (back to back, the
saturation throughput; its latency is clients / throughput). Targets: p99 < 50 ms for queries,
< 3 s from upload to stored results.

    python3 benchmarks/api_latency.py [--clients 50] [--requests 40] [--rate 4] \
        [--trial 477_104] [--json]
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
        env = dict(os.environ, PIBENCH_DATA_DIR=data, PIBENCH_WORKERS=str(workers))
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


def metrics_latency(client: httpx.Client, run_id: int, repeats: int = 20) -> dict:
    """``GET /runs/{id}/metrics?format=json`` (the per-frame table, ~1 MB): the first request
    (built from the stored CSV) and the median of ``repeats`` more (cached), in ms.
    """
    url = f"/api/v1/runs/{run_id}/metrics?format=json"
    times = []
    for _ in range(repeats + 1):
        started = time.perf_counter()
        response = client.get(url)
        response.raise_for_status()
        times.append((time.perf_counter() - started) * 1e3)
    return {"first_ms": times[0], "cached_p50_ms": statistics.median(times[1:]),
            "bytes": len(response.content), "frames": response.json()["frames"]}


def upload_to_results(client: httpx.Client, trial: str) -> tuple[int, dict]:
    """Upload the robot, an experiment (both published: public dashboards are what polls run
    views) and one trial; time from the run upload to all results.
    """
    with open(SAMPLE / "robot.yaml", "rb") as y, open(SAMPLE / "reemc_identified.urdf", "rb") as u:
        robot = client.post("/api/v1/robots", files={"robot_yaml": ("robot.yaml", y),
                                                     "urdf": ("reemc_identified.urdf", u)})
    robot.raise_for_status()
    experiment = client.post("/api/v1/experiments", json={
        "protocol_id": "sts_chair_height", "robot_id": robot.json()["id"], "name": "benchmark"})
    experiment.raise_for_status()
    for path in (
        f"/api/v1/robots/{robot.json()['id']}",
        f"/api/v1/experiments/{experiment.json()['id']}",
    ):
        client.patch(path, json={"published": True}).raise_for_status()
    started = time.perf_counter()
    with ExitStack() as stack:
        files = [
            ("files", (n, stack.enter_context(open(SAMPLE / trial / n, "rb")))) for n in TRIAL_FILES
        ]
        run = client.post(
            f"/api/v1/experiments/{experiment.json()['id']}/runs",
            files=files,
            data={"chair_height_pct": "100", "foot_position_pct": "25", "repetition": "1"},
        )
    run.raise_for_status()
    uploaded = time.perf_counter()
    run_id = run.json()["id"]
    while (status := client.get(f"/api/v1/runs/{run_id}").json()["status"]) in (
        "queued",
        "running",
    ):
        time.sleep(0.02)
    done = time.perf_counter()
    jobs = [client.get(f"/api/v1/jobs/{j['id']}").json() for j in run.json()["jobs"]]
    return run_id, {
        "status": status,
        "upload_s": uploaded - started,
        "upload_to_results_s": done - started,
        "jobs": {j["pi_program"]: j["status"] for j in jobs},
    }


class Connection:
    """A minimal keep-alive HTTP/1.1 GET client on asyncio streams: it costs the client far less
    CPU than a full client library, so on a small machine the latency measured is the server's.
    """

    def __init__(self, host: str, port: int) -> None:
        self.host, self.port = host, port
        self.reader = self.writer = None

    async def get(self, path: str) -> int:
        """GET ``path``; returns the status (the body is read and dropped)."""
        if self.writer is None:
            self.reader, self.writer = await asyncio.open_connection(self.host, self.port)
        self.writer.write(f"GET {path} HTTP/1.1\r\nHost: {self.host}\r\n\r\n".encode())
        await self.writer.drain()
        head = await self.reader.readuntil(b"\r\n\r\n")
        lines = head.decode("latin-1").split("\r\n")
        headers = dict(line.split(": ", 1) for line in lines[1:] if ": " in line)
        length = int({k.lower(): v for k, v in headers.items()}.get("content-length", 0))
        await self.reader.readexactly(length)
        return int(lines[0].split()[1])

    def close(self) -> None:
        """Close the output file, if one was opened."""
        if self.writer is not None:
            self.writer.close()


async def query_latencies(url: str, paths: list[str], clients: int, requests: int, rate: float = 0.0
                          ) -> tuple[list[float], int]:
    """``clients`` concurrent connections, each issuing ``requests`` GETs, back to back
    (``rate`` 0: a closed loop, i.e. saturation) or ``rate`` per second each on a fixed schedule
    (an open loop, e.g. dashboards polling). Latencies (ms) of the successful ones and the number
    of failed requests.
    """
    host, port = url.removeprefix("http://").split(":")
    latencies: list[float] = []
    errors = 0

    async def one_client(k: int) -> None:
        nonlocal errors
        conn = Connection(host, int(port))
        await conn.get(paths[0])  # all clients connect first, then start together
        await asyncio.sleep(max(0.0, t_start - time.perf_counter()))
        start = t_start + (k / clients) / rate if rate else 0.0
        try:
            for i in range(requests):
                if rate:
                    await asyncio.sleep(max(0.0, start + i / rate - time.perf_counter()))
                t0 = time.perf_counter()
                try:
                    status = await conn.get(paths[(k + i) % len(paths)])
                except (OSError, asyncio.IncompleteReadError):
                    errors += 1
                    conn.close()
                    conn = Connection(host, int(port))
                    continue
                if status != 200:
                    errors += 1
                    continue
                latencies.append((time.perf_counter() - t0) * 1e3)
        finally:
            conn.close()

    t_start = time.perf_counter() + 1.0 + clients * 0.01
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
    parser.add_argument("--rate", type=float, default=4.0,
                        help="per-client request rate of the open-loop run (req/s)")
    parser.add_argument(
        "--workers", type=int, default=3, help="in-process PI workers of the server"
    )
    parser.add_argument("--trial", default="477_104")
    parser.add_argument("--json", action="store_true", help="print the report as JSON only")
    args = parser.parse_args()
    with ExitStack() as stack:
        url = args.url or stack.enter_context(served(args.workers))
        with httpx.Client(base_url=url, timeout=60) as client:
            run_id, e2e = upload_to_results(client, args.trial)
            metrics = metrics_latency(client, run_id)
        paths = [f"/api/v1/runs/{run_id}/results", f"/api/v1/runs/{run_id}",
                 f"/api/v1/runs/{run_id}/results?format=csv"]
        asyncio.run(query_latencies(url, paths, 5, 4))  # warm-up
        runs = {}
        for name, rate in (("open_loop", args.rate), ("closed_loop", 0.0)):
            started = time.perf_counter()
            latencies, errors = asyncio.run(
                query_latencies(url, paths, args.clients, args.requests, rate)
            )
            wall = time.perf_counter() - started
            runs[name] = {
                "clients": args.clients,
                "rate_per_client": rate or None,
                "requests": len(latencies),
                "errors": errors,
                "p50_ms": statistics.median(latencies),
                "p99_ms": percentile(latencies, 99),
                "max_ms": max(latencies),
                "throughput_rps": len(latencies) / wall,
            }
    report = {
        "upload_to_results": e2e,
        "metrics_json": metrics,
        "paths": paths,
        "queries": runs,
        "targets": {"p99_ms": TARGET_P99_MS, "upload_to_results_s": TARGET_UPLOAD_S},
        "cpus": os.cpu_count(), "load_average_1min": os.getloadavg()[0],
    }
    report["met"] = {
        name: q["p99_ms"] < TARGET_P99_MS and not q["errors"] for name, q in runs.items()
    }
    report["met"]["upload_to_results"] = e2e["upload_to_results_s"] < TARGET_UPLOAD_S
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        print(f"upload-to-results ({args.trial}): {e2e['upload_to_results_s']:.2f} s "
              f"(upload + validation {e2e['upload_s']:.2f} s; jobs {e2e['jobs']}), "
              f"target < {TARGET_UPLOAD_S:g} s")
        print(f"metrics JSON ({metrics['frames']} frames, {metrics['bytes'] / 1e6:.1f} MB): first "
              f"{metrics['first_ms']:.0f} ms, then {metrics['cached_p50_ms']:.1f} ms (p50, cached)")
        for name, q in runs.items():
            load = (
                f"{q['rate_per_client']:g} req/s each" if q["rate_per_client"] else "back to back"
            )
            print(
                f"result queries, {name} ({q['clients']} clients, {load}; {q['requests']} "
                "requests, "
                f"{q['errors']} failed): p50 {q['p50_ms']:.1f} ms, p99 {q['p99_ms']:.1f} ms, "
                f"max {q['max_ms']:.1f} ms, {q['throughput_rps']:.0f} req/s; target p99 < "
                f"{TARGET_P99_MS:g} ms"
            )
        print(f"machine: {report['cpus']} CPUs, load average {report['load_average_1min']:.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
