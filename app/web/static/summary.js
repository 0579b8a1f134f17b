/*
 * Experiment summary: the protocol score, the levels walked, and the protocol's main PIs
 * (inter-run mean per level, error bars: its 95 % bootstrap interval across the repetitions,
 * none with one run) against the difficulty level, from
 * GET /api/v1/experiments/{id}/summary (pi_algorithms.protocol.summarize_experiment's document).
 * Runs still queued or running are polled; the summary is refreshed when they are done.
 */
"use strict";
(function () {
  function fmt(x) { return x === null || x === undefined ? "—" : (Number.isInteger(x) ? String(x) : Number(x).toPrecision(4)); }

  /** "95 % interval [100, 110] % knee height (percentile bootstrap, 2000 resamples; ≥ 3 runs per level)", or why there is none. */
  function scoreInterval(summary) {
    const stats = summary.score && summary.score.statistics;
    if (!stats || summary.score.value === null || summary.score.value === undefined) return "";
    if (!stats.ci) return "Interval across repetitions: n=" + stats.n + " (needs at least 2 runs per level).";
    const method = summary.statistics;
    const bound = (b) => (b === null ? "no level" : fmt(b));
    return Math.round(method.confidence * 100) + " % interval [" + bound(stats.ci[0]) + ", " + bound(stats.ci[1]) + "] " +
      (summary.score.unit || "") + " (" + method.method + ", " + method.resamples + " resamples; ≥ " + stats.n + " runs per level)";
  }

  function levelsTable(conditions) {
    const body = document.querySelector("#levels tbody");
    if (!conditions.length) return;  // keep the server's "no run has succeeded yet" row
    body.innerHTML = "";
    for (const c of conditions) {
      const tr = document.createElement("tr");
      for (const [text, cls] of [[fmt(c.level), "num"], [c.n_runs, "num"], [c.successes, "num"], [c.achieved ? "yes" : "no", ""]]) {
        const td = document.createElement("td");
        td.textContent = text;
        td.className = cls;
        tr.appendChild(td);
      }
      body.appendChild(tr);
    }
  }

  /** Asymmetric error bars from each level's interval of the mean (0 where n = 1: no interval). */
  function intervalBars(aggregates) {
    const ci = aggregates.map((a) => (a.ci && a.ci.mean && a.ci.mean[0] !== null && a.ci.mean[1] !== null
      ? a.ci.mean : [a.mean, a.mean]));
    return { type: "data", symmetric: false, visible: true,
      array: aggregates.map((a, k) => ci[k][1] - a.mean), arrayminus: aggregates.map((a, k) => a.mean - ci[k][0]) };
  }

  /** The main PIs (mean and interval per level) against the level, in ``element``; units by PI name. */
  function levelPlot(element, summary, names, units) {
    const conditions = summary.conditions || [];
    const shown = names.filter((n) => conditions.some((c) => c.pis && c.pis[n] && typeof c.pis[n].mean === "number"));
    pibench.plots = pibench.plots || {};
    if (!shown.length) {
      element.classList.add("empty");
      element.textContent = "No PI value yet: the plot appears when the runs' PIs are computed.";
      pibench.plots[element.id] = [];
      return;
    }
    const traces = shown.map((name, i) => {
      const rows = conditions.filter((c) => c.pis[name] && typeof c.pis[name].mean === "number");
      return {
        type: "scatter", mode: "lines+markers", name: name, xaxis: "x", yaxis: i ? "y" + (i + 1) : "y",
        x: rows.map((c) => c.level), y: rows.map((c) => c.pis[name].mean),
        line: { color: pibench.COLOURS[i % pibench.COLOURS.length] }, marker: { size: 8 },
        error_y: intervalBars(rows.map((c) => c.pis[name])),
      };
    });
    const variable = summary.difficulty.variable, reversed = summary.difficulty.harder === "lower";
    const layout = {
      title: pibench.title("Main PIs against " + variable + " (mean; bars: 95 % interval, n ≥ 2)"), showlegend: false,
      height: 170 * shown.length + 96, grid: { rows: shown.length, columns: 1, pattern: "coupled" },
      margin: { l: 84, r: 20, t: pibench.TITLE_MARGIN, b: 64 },
    };
    traces.forEach((trace, i) => {
      const unit = units[trace.name] || "";
      // explicit ranges with the error bars inside: one level or equal means would get Plotly's ± 1
      const spread = trace.y.map((y, k) => [y - trace.error_y.arrayminus[k], y + trace.error_y.array[k]]);
      layout["yaxis" + (i ? i + 1 : "")] = { title: { text: trace.name + (unit ? " [" + unit + "]" : ""), font: { size: 11 } },
        range: pibench.paddedRange([].concat(...spread)) };
    });
    const range = pibench.paddedRange([].concat(...traces.map((t) => t.x)));
    layout.xaxis = {
      title: { text: variable + " [" + (summary.difficulty.unit || "") + "]" +
        (reversed ? ", reversed axis: lower is harder, harder to the right →" : ", harder to the right →") },
      range: reversed ? [range[1], range[0]] : range,
    };
    element.style.height = layout.height + "px";  // sized before drawing: no reflow
    Plotly.newPlot(element, traces, layout, pibench.plotConfig(element.dataset.filename || "experiment-levels"));
    pibench.plots[element.id] = traces.map((t) => ({ name: t.name, points: t.x.length }));
  }

  /** Follow the runs still queued/running (their status badges), then refresh the summary. */
  async function watchRuns(context) {
    const active = () => Array.from(document.querySelectorAll("tr[data-run] .badge"))
      .filter((badge) => ["queued", "running"].includes(badge.textContent));
    if (!active().length) return;
    for (const badge of active()) {
      try {
        const run = await pibench.api("/api/v1/runs/" + badge.closest("tr").dataset.run);
        badge.textContent = run.status;
        badge.className = "badge " + run.status;
      } catch (error) { /* keep the last known status and try again */ }
    }
    if (!active().length) await main();
    else window.setTimeout(() => watchRuns(context), context.poll_ms);
  }

  async function main() {
    const context = JSON.parse(document.getElementById("experiment-context").textContent);
    const score = document.getElementById("score");
    let summary;
    try {
      [summary] = await Promise.all([pibench.api(context.summary_url), pibench.plotly()]);
    } catch (error) {
      score.textContent = "not available";
      document.getElementById("score-rule").textContent = error.message;
      return;
    }
    performance.mark("pibench:data");
    summary = summary.summary || summary;
    const value = summary.score ? summary.score.value : null;
    score.textContent = value === null || value === undefined ? "no level achieved yet" : fmt(value) + " " + (summary.score.unit || "");
    document.getElementById("score-rule").textContent = summary.score ? summary.score.rule : "";
    document.getElementById("score-interval").textContent = scoreInterval(summary);
    levelsTable(summary.conditions || []);
    levelPlot(document.getElementById("plot-levels"), summary, context.plot_pis, context.units);
    performance.mark("pibench:plots");
    document.body.dataset.plotsReady = "1";
  }

  pibench.levelPlot = levelPlot;  // also drawn by the experiment report (report.js)
  document.addEventListener("DOMContentLoaded", () => {
    if (!document.getElementById("experiment-context")) return;
    const context = JSON.parse(document.getElementById("experiment-context").textContent);
    main().then(() => window.setTimeout(() => watchRuns(context), context.poll_ms));
  });
})();
