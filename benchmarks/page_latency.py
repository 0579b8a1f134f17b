"""Page load times of the web front end on loopback, for a run of 2,000 frames (target < 300 ms).

Starts a real server (uvicorn, temp data dir, local runner), uploads the REEM-C robot and a
REEM-C sit-to-stand trial resampled to ``--frames`` frames, waits for its jobs, then measures

- server: the HTML of every main page and the JSON the run and experiment pages fetch (plot data
  with the BoS overlay, experiment summary), ``--repeats`` sequential requests each, p50 / p95 in
  ms;
- browser: headless Chromium (PIBENCH_CHROMIUM or /usr/bin/chromium), warm cache, from navigation
  start: HTML received, first contentful paint, DOM ready, load event, and on the pages with
  plots, plot data + Plotly ready, the plots in the first viewport drawn (run page) and every
  plot drawn; p50 / max in ms.

The load average (/proc/loadavg, 1 min) before and after is printed: the machine is shared.

Exit code 1 when a page's median load event is over the target.

    python3 benchmarks/page_latency.py [--frames 2000] [--repeats 20] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

REPO = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(REPO), str(REPO / "tests")]  # the service, and the served app of the tests

from helpers.devserver import CHROMIUM_ARGS, chromium_executable, running_server  # noqa: E402

SAMPLE = REPO / "sample_data" / "reemc_sts"
TRIAL = SAMPLE / "498_125"
RESAMPLED = ("pos.csv", "vel.csv", "acc.csv", "trq.csv", "ftl.csv", "ftr.csv")
TARGET_MS = 300.0


def resampled_run(frames: int, out: Path) -> Path:
    """The trial with its time series linearly interpolated onto ``frames`` uniform samples over
    the same time span (same motion, a finer clock); the chair file is copied unchanged.
    """
    out.mkdir(parents=True, exist_ok=True)
    span = pd.read_csv(TRIAL / "pos.csv", sep=";")["time"]
    clock = np.linspace(span.iloc[0], span.iloc[-1], frames)
    for name in RESAMPLED:
        table = pd.read_csv(TRIAL / name, sep=";")
        data = {"time": clock}
        data.update(
            {c: np.interp(clock, table["time"], table[c]) for c in table.columns if c != "time"}
        )
        pd.DataFrame(data).to_csv(out / name, sep=";", index=False, float_format="%.9g")
    (out / "chair_z_pre.csv").write_bytes((TRIAL / "chair_z_pre.csv").read_bytes())
    return out


def setup(client, run_dir: Path) -> dict:
    """Upload robot, experiment and run; wait for the jobs; return the ids."""
    robot = client.post("/api/v1/robots", files={
        "robot_yaml": ("robot.yaml", (SAMPLE / "robot.yaml").read_bytes()),
        "urdf": ("reemc_identified.urdf", (SAMPLE / "reemc_identified.urdf").read_bytes())}).json()
    experiment = client.post(
        "/api/v1/experiments",
        json={
            "protocol_id": "sts_chair_height",
            "robot_id": robot["id"],
            "name": "latency benchmark",
        },
    ).json()
    files = [("files", (p.name, p.read_bytes())) for p in sorted(run_dir.iterdir())]
    response = client.post(
        f"/api/v1/experiments/{experiment['id']}/runs",
        files=files,
        data={"chair_height_pct": "100", "foot_position_pct": "25", "repetition": "1"},
    )
    response.raise_for_status()
    run = response.json()
    deadline = time.monotonic() + 300
    while run["status"] in ("queued", "running"):
        if time.monotonic() > deadline:
            raise RuntimeError("jobs did not finish within 300 s")
        time.sleep(0.5)
        run = client.get(f"/api/v1/runs/{run['id']}").json()
    return {
        "robot": robot["id"],
        "experiment": experiment["id"],
        "run": run["id"],
        "status": run["status"],
    }


def server_times(client, paths: dict[str, str], repeats: int) -> dict[str, dict]:
    out = {}
    for label, path in paths.items():
        client.get(path).raise_for_status()  # warm caches (plot data, kinematic tree)
        samples = []
        for _ in range(repeats):
            start = time.perf_counter()
            client.get(path).raise_for_status()
            samples.append((time.perf_counter() - start) * 1e3)
        out[label] = {"p50_ms": statistics.median(samples),
                      "p95_ms": float(np.percentile(samples, 95)), "n": repeats}
    return out


#: milestones of one page load in the browser, ms from navigation start
TIMES_JS = """async () => {
  // paint entries
  await new Promise((resolve) => requestAnimationFrame(() => setTimeout(resolve, 0)));
  const nav = performance.getEntriesByType('navigation')[0];
  const mark = (name) => (performance.getEntriesByName(name)[0] || {}).startTime ?? null;
  const paint = (performance.getEntriesByName('first-contentful-paint')[0] || {}).startTime ?? null;
  return {html: nav.responseEnd, first_paint: paint, dom_ready: nav.domContentLoadedEventEnd,
          load: nav.loadEventEnd,
          data_and_plotly: mark('pibench:data'), plots_in_view: mark('pibench:plots-visible'),
          plots_drawn: mark('pibench:plots')};
}"""


def browser_times(base: str, pages: dict[str, tuple[str, bool]], repeats: int) -> dict[str, dict]:
    from playwright.sync_api import sync_playwright

    chromium = chromium_executable()
    out = {}
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=chromium, args=CHROMIUM_ARGS)
        page = browser.new_page(viewport={"width": 1280, "height": 900})
        for label, (path, plots) in pages.items():
            samples: dict[str, list[float]] = {}
            for i in range(repeats + 1):  # the first load fills the cache
                page.goto(base + path, wait_until="load")
                if plots:
                    page.wait_for_selector("body[data-plots-ready='1']", timeout=60_000)
                times = page.evaluate(TIMES_JS)
                for key, value in times.items():
                    if i and value is not None:
                        samples.setdefault(key, []).append(value)
            out[label] = {
                key: {"p50_ms": statistics.median(v), "max_ms": max(v)}
                for key, v in samples.items()
            }
        browser.close()
    return out


def load_average() -> float:
    """The 1-minute load average of the machine (Linux /proc/loadavg)."""
    return float(Path("/proc/loadavg").read_text().split()[0])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=20)
    parser.add_argument("--browser-repeats", type=int, default=5)
    parser.add_argument("--json", type=Path, help="also write the figures to this file")
    args = parser.parse_args(argv)
    import httpx

    load_before = load_average()
    with tempfile.TemporaryDirectory(prefix="pibench-latency-") as tmp:
        run_dir = resampled_run(args.frames, Path(tmp) / "run")
        with (
            running_server(Path(tmp) / "data") as base,
            httpx.Client(base_url=base, timeout=300) as client,
        ):
            ids = setup(client, run_dir)
            run, exp, robot = ids["run"], ids["experiment"], ids["robot"]
            html = {"home": "/", "robots": "/robots", "robot": f"/robots/{robot}",
                    "experiment": f"/experiments/{exp}", "run": f"/runs/{run}",
                    "leaderboard": "/protocols/sts_chair_height/leaderboard"}
            data = {"run plot data JSON": f"/runs/{run}/plot-data.json",
                    "experiment summary": f"/api/v1/experiments/{exp}/summary",
                    "API metrics JSON": f"/api/v1/runs/{run}/metrics?format=json"}
            figures = {
                "frames": args.frames,
                "run_status": ids["status"],
                "server": server_times(client, {**html, **data}, args.repeats),
                "browser": browser_times(
                    base,
                    {k: (v, k in ("run", "experiment")) for k, v in html.items()},
                    args.browser_repeats,
                ),
            }
    figures["loadavg_1min"] = {"before": load_before, "after": load_average()}
    print(
        f"page latency on loopback, run of {args.frames} frames (jobs: {figures['run_status']}), "
        f"target < {TARGET_MS:.0f} ms"
    )
    print(
        f"load average (1 min) before / after: {load_before:.2f} / "
        f"{figures['loadavg_1min']['after']:.2f}"
    )
    print("server, one request (ms):            p50     p95")
    for label, row in figures["server"].items():
        print(f"  {label:32s} {row['p50_ms']:7.1f} {row['p95_ms']:7.1f}")
    print("browser, from navigation start (ms, p50 / max):")
    for label, milestones in figures["browser"].items():
        cells = "  ".join(f"{k} {v['p50_ms']:.0f}/{v['max_ms']:.0f}" for k, v in milestones.items())
        print(f"  {label:12s} {cells}")
    if args.json:
        args.json.write_text(json.dumps(figures, indent=2))
    worst = max(m["load"]["p50_ms"] for m in figures["browser"].values())
    return 0 if worst < TARGET_MS else 1


if __name__ == "__main__":
    sys.exit(main())
