/*
 * Compare page: GET /api/v1/compare (app.services.compare) drawn as overlays and a PI table.
 * Series are in SI units (m, 1/s) on the common aligned time grid (s, the event at t = 0); each
 * run has its own colour and its own base of support polygon(s). Changing the runs, the event,
 * the reference or the PI set fetches again (and updates the address); the quantity, distance and
 * momentum choices only redraw. After drawing, pibench.plots[divId] lists {name, points} per trace.
 */
"use strict";
(function () {
  const context = JSON.parse(document.getElementById("compare-context").textContent);
  const LAYOUT = { margin: { l: 64, r: 20, t: 40, b: 40 }, height: 460, font: { size: 13 },
    legend: { orientation: "h", x: 0, y: -0.3, yanchor: "top" } };
  const DASH = { com: "solid", zmp: "dash", cop: "dot" };
  let data = null;

  function colour(i) { return pibench.COLOURS[i % pibench.COLOURS.length]; }
  function fmt(x, digits) { return x === null || x === undefined ? "—" : Number(x).toPrecision(digits || 4); }
  function cell(row, text, cls) {
    const td = document.createElement(row.parentElement && row.parentElement.tagName === "THEAD" ? "th" : "td");
    td.textContent = text;
    if (cls) td.className = cls;
    row.appendChild(td);
    return td;
  }

  function query() {
    const params = new URLSearchParams({ runs: context.runs.join(","), align: context.align, pis: context.pis });
    if (context.reference) params.set("reference", context.reference);
    return params;
  }

  function runsTable() {
    const body = document.querySelector("#compare-runs-table tbody");
    body.innerHTML = "";
    data.runs.forEach((run, i) => {
      const tr = body.insertRow();
      const first = cell(tr, "");
      const swatch = document.createElement("span");
      swatch.className = "swatch";
      swatch.style.background = colour(i);
      const link = document.createElement("a");
      link.href = "/runs/" + run.run_id;
      link.textContent = "Run #" + run.run_id + (run.run_id === data.reference_run_id ? " (reference)" : "") +
        (run.retracted ? " (retracted)" : "");
      first.append(swatch, link);
      cell(tr, run.robot_name);
      cell(tr, run.experiment_name);
      cell(tr, run.protocol_id);
      cell(tr, Object.entries(run.condition || {}).filter(([k]) => k !== "protocol").map(([k, v]) => k + " = " + v).join(", "));
      cell(tr, run.event ? run.event.name.replace("_", "-") + " (" + run.event.source + ")" : run.note);
      cell(tr, run.event ? fmt(run.event.time) : "—", "num");
      cell(tr, run.frames, "num");
    });
  }

  function record(id, traces) {
    pibench.plots[id] = traces.map((t) => ({ name: t.name, points: (t.x || []).filter((v) => v !== null).length }));
  }

  function draw(id, traces, layout, empty) {
    const element = document.getElementById(id);
    if (!traces.some((t) => t.x && t.x.length)) {
      Plotly.purge(element);
      element.classList.add("empty");
      element.textContent = empty;
      record(id, []);
      return;
    }
    element.classList.remove("empty");
    element.textContent = "";
    Plotly.react(element, traces, Object.assign({}, JSON.parse(JSON.stringify(LAYOUT)), layout),
      { responsive: true, displaylogo: false });
    record(id, traces);
  }

  /** The events the runs are aligned at ("seat-off", or "seat-off / push" for mixed runs). */
  function eventNames() {
    const names = data.runs.filter((r) => r.event).map((r) => r.event.name.replace("_", "-"));
    return Array.from(new Set(names)).join(" / ");
  }

  function eventMarker() {
    return { shapes: [{ type: "line", xref: "x", yref: "paper", x0: 0, x1: 0, y0: 0, y1: 1, line: { dash: "dash", color: "#000", width: 1.5 } }],
      annotations: [{ x: 0, y: 1, xref: "x", yref: "paper", text: "t = 0: " + eventNames(), showarrow: false, xanchor: "left", yanchor: "bottom" }],
      xaxis: { title: { text: "time from the event [s]" } } };
  }

  function overlay() {
    const chosen = Array.from(document.querySelectorAll("input[name=point]:checked")).map((c) => c.value);
    const traces = [];
    data.runs.forEach((run, i) => {
      if (!run.series) return;
      run.bos.forEach((support, k) => traces.push({
        type: "scatter", mode: "lines", fill: "toself", fillcolor: "rgba(120,120,120,0.08)", hoverinfo: "skip",
        x: support.polygon.map((p) => p[0]).concat([support.polygon[0][0]]),
        y: support.polygon.map((p) => p[1]).concat([support.polygon[0][1]]),
        name: "#" + run.run_id + " " + support.label, line: { color: colour(i), width: 1, dash: k ? "dot" : "longdash" },
      }));
      for (const key of chosen) {
        if (!run.series[key + "_x"]) continue;
        traces.push({ type: "scatter", mode: "lines", x: run.series[key + "_x"], y: run.series[key + "_y"],
          name: "#" + run.run_id + " " + context.points[key], line: { color: colour(i), width: 1.8, dash: DASH[key] } });
      }
    });
    draw("compare-bos", traces, { title: { text: "Trajectories over each run's base of support" }, height: 600,
      xaxis: { title: { text: "x [m]" } }, yaxis: { title: { text: "y [m]" }, scaleanchor: "x", scaleratio: 1 } },
    "None of the runs has a per-frame table yet.");
  }

  function timePlot(id, column, title, unit, transform) {
    const traces = data.runs.map((run, i) => ({ run: run, i: i })).filter((r) => r.run.series)
      .map(({ run, i }) => ({ type: "scatter", mode: "lines", x: data.time, y: transform(run.series),
        name: "#" + run.run_id + " " + run.robot_name, line: { color: colour(i), width: 1.8 }, connectgaps: false }))
      .filter((t) => t.y);
    draw(id, traces, Object.assign({ title: { text: title }, yaxis: { title: { text: unit } } }, eventMarker()),
      "No " + column + " column in the runs' per-frame tables.");
  }

  function momentum(series) {
    const part = document.getElementById("compare-momentum").value;
    if (part !== "norm") return series["am_" + part];
    if (!series.am_x) return null;
    return series.am_x.map((x, k) => (x === null || series.am_y[k] === null || series.am_z[k] === null ? null
      : Math.hypot(x, series.am_y[k], series.am_z[k])));
  }

  function plots() {
    const point = document.getElementById("compare-distance").value;
    overlay();
    timePlot("compare-dist", "d_bos_" + point, "Distance of the " + context.distances[point] + " to the BoS (> 0 inside)",
      "distance [m]", (s) => s["d_bos_" + point]);
    timePlot("compare-am", "am", "Centroidal angular momentum / (m l²)", "[1/s]", momentum);
    document.body.dataset.plotsReady = "1";
  }

  function piTable() {
    const table = document.getElementById("compare-table");
    const head = table.tHead;
    head.innerHTML = "";
    const ref = data.runs.findIndex((r) => r.run_id === data.reference_run_id);
    const hr = head.insertRow();
    cell(hr, "PI");
    cell(hr, "Unit");
    data.runs.forEach((run, i) => {
      cell(hr, "#" + run.run_id + (i === ref ? " (ref)" : ""), "num");
      if (i !== ref) cell(hr, "Δ #" + run.run_id + " − #" + data.reference_run_id, "num");
    });
    hr.querySelectorAll("th").forEach((th) => th.setAttribute("scope", "col"));
    const body = table.tBodies[0];
    body.innerHTML = "";
    for (const row of data.pis) {
      const tr = body.insertRow();
      tr.dataset.pi = row.name;
      const name = document.createElement("th");
      name.scope = "row";
      name.innerHTML = "<code></code>";
      name.firstChild.textContent = row.name;
      tr.appendChild(name);
      cell(tr, row.unit || "");
      row.values.forEach((value, i) => {
        cell(tr, fmt(value), "num");
        if (i === ref) return;
        const diff = row.differences[i];
        const rel = row.relative[i];
        const td = cell(tr, diff === null ? "—" : (diff > 0 ? "+" : "") + fmt(diff, 3) + (rel === null ? "" : " (" + (rel > 0 ? "+" : "") + rel.toFixed(1) + " %)"), "num delta");
        td.dataset.value = diff === null ? "" : String(diff);
      });
    }
    if (!data.pis.length) body.innerHTML = '<tr><td class="muted">No scalar PI is stored for these runs.</td></tr>';
    const link = document.getElementById("compare-json");
    link.innerHTML = "";
    const a = document.createElement("a");
    a.href = context.api_url + "?" + query().toString();
    a.textContent = "This comparison as JSON (GET /api/v1/compare)";
    link.appendChild(a);
  }

  async function load() {
    const alert = document.getElementById("compare-error");
    delete document.body.dataset.plotsReady;
    try {
      [data] = await Promise.all([pibench.api(context.api_url + "?" + query().toString()), pibench.plotly()]);
    } catch (error) {
      pibench.say(alert, "The comparison could not be made: " + error.message, "error");
      document.body.dataset.plotsReady = "error";
      return;
    }
    pibench.say(alert, "");
    runsTable();
    piTable();
    plots();
  }

  function refetchOn(id, key) {
    document.getElementById(id).addEventListener("change", (event) => {
      context[key] = event.target.value;
      history.replaceState(null, "", "?" + query().toString());
      load();
    });
  }

  document.addEventListener("DOMContentLoaded", () => {
    pibench.plots = {};
    refetchOn("compare-align", "align");
    refetchOn("compare-reference", "reference");
    refetchOn("compare-pis", "pis");
    document.querySelectorAll("input[name=point], #compare-distance, #compare-momentum")
      .forEach((control) => control.addEventListener("change", () => { if (data) plots(); }));
    load();
  });
})();
