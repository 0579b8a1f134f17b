/*
 * Run page plots (Plotly, served locally). Data from /runs/{id}/plot-data.json: the plotted
 * columns of the per-frame table (SI units, metres, world frame z up; chair_force in N) and
 * the base of support polygon(s); the seat-off time (s) from the page context.
 * After drawing, window.pibench.plots[divId] lists {name, points} per trace (read by tests).
 */
"use strict";
(function () {
  const COLOURS = { zmp: pibench.COLOURS[0], cop: pibench.COLOURS[1], cp: pibench.COLOURS[2], fpe: pibench.COLOURS[3] };
  const LABELS = { zmp: "ZMP", cop: "CoP", cp: "capture point", fpe: "FPE" };
  const LAYOUT = { margin: { l: 60, r: 20, t: pibench.TITLE_MARGIN, b: 40 }, height: 440, font: { size: 13 },
    legend: { orientation: "h", x: 0, y: -0.26, yanchor: "top" } };

  function seatOffShapes(seatOff) {
    if (seatOff === null || seatOff === undefined) return [];
    return [{ type: "line", xref: "x", yref: "paper", x0: seatOff, x1: seatOff, y0: 0, y1: 1, line: { dash: "dash", color: "#000", width: 1.5 } }];
  }

  function seatOffNote(seatOff) {
    if (seatOff === null || seatOff === undefined) return [];
    return [{ x: seatOff, y: 1, xref: "x", yref: "paper", text: "seat-off", showarrow: false, xanchor: "left", yanchor: "bottom" }];
  }

  function record(id, traces) {
    pibench.plots[id] = traces.map((t) => ({ name: t.name, points: (t.x || []).length }));
  }

  /** Draw traces in the div ``id``, or show ``empty`` (what is missing) when no trace has data. */
  function draw(id, traces, layout, empty) {
    const element = document.getElementById(id);
    if (!traces.some((t) => t.x && t.x.length)) {
      element.classList.add("empty");
      element.textContent = empty;
      record(id, []);
      return;
    }
    // a deep copy: Plotly writes into the layout it draws, and the pieces are shared between plots
    const full = JSON.parse(JSON.stringify(Object.assign({}, LAYOUT, layout)));
    full.title = pibench.title(layout.title);
    const ys = [].concat(...traces.map((t) => t.y || [])).filter(Number.isFinite);
    if (ys.length && Math.min(...ys) === Math.max(...ys)) {
      full.yaxis.range = pibench.paddedRange(ys);  // a constant series: not Plotly's value ± 1
    }
    Plotly.newPlot(element, traces, full, pibench.plotConfig(element.dataset.filename || id));
    record(id, traces);
  }

  function line(cols, x, y, name, colour) {
    return { type: "scatter", mode: "lines", x: cols[x], y: cols[y], name: name, line: { color: colour, width: 1.8 } };
  }

  function trajectories(cols, bos) {
    const traces = (bos || []).map((support, i) => ({
      type: "scatter", mode: "lines", fill: "toself", fillcolor: "rgba(120,120,120,0.15)",
      x: support.polygon.map((p) => p[0]).concat([support.polygon[0][0]]),
      y: support.polygon.map((p) => p[1]).concat([support.polygon[0][1]]),
      name: support.label, line: { color: "#444", width: 1, dash: i ? "dot" : "solid" },
    }));
    for (const key of ["zmp", "cop", "cp", "fpe"]) {
      if (cols[key + "_x"]) traces.push(line(cols, key + "_x", key + "_y", LABELS[key], COLOURS[key]));
    }
    return traces;
  }

  /** The four figures: [div id (after ``prefix``), traces, layout, text shown when there is no data]. */
  function figures(cols, bos, seatOff, prefix) {
    prefix = prefix || "";
    const timeAxes = {
      xaxis: { title: { text: "time [s]" } }, shapes: seatOffShapes(seatOff), annotations: seatOffNote(seatOff),
    };
    const dist = ["zmp", "cop", "cp", "fpe"].filter((k) => cols["d_bos_" + k])
      .map((k) => line(cols, "time", "d_bos_" + k, LABELS[k], COLOURS[k]));
    const am = ["am_x", "am_y", "am_z"].filter((k) => cols[k])
      .map((k, i) => line(cols, "time", k, "L" + k.slice(3), [COLOURS.zmp, COLOURS.cop, COLOURS.cp][i]));
    const chairKey = Object.keys(cols).find((k) => /^chair/.test(k));
    return [
      [prefix + "plot-bos", trajectories(cols, bos), {
        title: "Trajectories over the base of support",
        xaxis: { title: { text: "x [m]" } }, yaxis: { title: { text: "y [m]" }, scaleanchor: "x", scaleratio: 1 },
      }, "No ZMP/CoP/CP/FPE columns in the per-frame table."],
      [prefix + "plot-dist", dist, Object.assign({
        title: "Distance to the BoS (> 0 inside)",
        yaxis: { title: { text: "distance [m]" }, zeroline: true, zerolinewidth: 2 },
      }, timeAxes), "No BoS distance columns in the per-frame table."],
      [prefix + "plot-am", am, Object.assign({
        title: "Centroidal angular momentum / (m l²)", yaxis: { title: { text: "[1/s]" } },
      }, timeAxes), "No angular momentum columns in the per-frame table."],
      [prefix + "plot-chair", chairKey ? [line(cols, "time", chairKey, "chair force", "#333")] : [], Object.assign({
        title: "Vertical chair force", yaxis: { title: { text: "force [N]" } }, showlegend: true,
      }, timeAxes), "This run has no chair force (not a sit-to-stand run, or no chair file uploaded)."],
    ];
  }

  function inView(id) {
    const box = document.getElementById(id).getBoundingClientRect();
    return box.bottom > 0 && box.top < window.innerHeight;
  }

  /** Resolves when the div comes near the viewport, or when the browser is idle (at most 1 s later). */
  function nearOrIdle(id) {
    return new Promise((resolve) => {
      const observer = new IntersectionObserver((entries) => {
        if (entries.some((e) => e.isIntersecting)) done();
      }, { rootMargin: "200px" });
      const idle = window.requestIdleCallback || ((f) => window.setTimeout(f, 50));
      function done() { observer.disconnect(); resolve(); }
      observer.observe(document.getElementById(id));
      idle(done, { timeout: 1000 });
    });
  }

  async function main() {
    const context = JSON.parse(document.getElementById("run-context").textContent);
    pibench.plots = {};
    let data;
    try {
      [data] = await Promise.all([pibench.api(context.data_url), pibench.plotly()]);
    } catch (error) {
      document.getElementById("plots-h").insertAdjacentHTML("afterend", '<p class="alert error"></p>');
      document.querySelector("#plots-h + .alert").textContent = "The plot data could not be loaded: " + error.message +
        ". Reload the page; if it persists, check the job logs above.";
      document.querySelector(".grid.plots").hidden = true;
      return;
    }
    performance.mark("pibench:data");  // plot data and Plotly ready (read by benchmarks/page_latency.py)
    // the figures in view first; the others when scrolled to or when the browser is idle
    const all = figures(data.columns, data.bos, context.seat_off);
    const later = all.filter(([id]) => !inView(id));
    all.filter((f) => !later.includes(f)).forEach((f) => draw(...f));
    performance.mark("pibench:plots-visible");
    await Promise.all(later.map((f) => nearOrIdle(f[0]).then(() => draw(...f))));
    performance.mark("pibench:plots");
    document.body.dataset.plotsReady = "1";
  }

  pibench.runFigures = figures;  // also drawn by the experiment report (report.js)
  pibench.drawFigure = draw;
  document.addEventListener("DOMContentLoaded", () => { if (document.getElementById("run-context")) main(); });
})();
