/* Shared helpers of the pibench pages: JSON fetches and error normalisation. */
"use strict";
window.pibench = window.pibench || {};

/** Okabe-Ito colours (colour-blind safe), in the order the plots use them. */
pibench.COLOURS = ["#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000"];

/**
 * Fetch a JSON resource of the REST API; throws an Error carrying .status and .body on non-2xx.
 * State-changing requests carry the page session's CSRF token (meta csrf-token) in X-CSRF-Token.
 */
pibench.api = async function (path, options) {
  options = Object.assign({ headers: { Accept: "application/json" } }, options || {});
  const csrf = document.querySelector("meta[name=csrf-token]");
  if (options.method && options.method !== "GET" && csrf) {
    options.headers = Object.assign({}, options.headers, { "X-CSRF-Token": csrf.content });
  }
  const response = await fetch(path, options);
  const text = await response.text();
  let body = null;
  try { body = text ? JSON.parse(text) : null; } catch (e) { body = text; }
  if (!response.ok) {
    const error = new Error(pibench.describe(body) || response.statusText);
    error.status = response.status;
    error.body = body;
    throw error;
  }
  return body;
};

/**
 * The problems of an error response as a list of {file, row, column, key, message}.
 * Accepts the service's InputError form ({detail: {file, row, column, message}}), lists of
 * them (detail: [...] or detail: {errors: [...]}) and FastAPI's own validation errors ({loc, msg}).
 */
pibench.problems = function (body) {
  if (body && typeof body === "object" && body.error && typeof body.error === "object" && !Array.isArray(body.error)) {
    const nested = Array.isArray(body.error.errors) ? body.error.errors : [Object.assign({ message: body.detail }, body.error)];
    return pibench.problems(nested);
  }
  let detail = body && typeof body === "object" && "detail" in body ? body.detail : body;
  if (detail && typeof detail === "object" && !Array.isArray(detail) && Array.isArray(detail.errors)) detail = detail.errors;
  const items = Array.isArray(detail) ? detail : [detail];
  return items.filter((x) => x !== null && x !== undefined).map((item) => {
    if (typeof item === "string") return { message: item };
    if (item.loc && item.msg) return { key: item.loc.filter((p) => p !== "body").join("."), message: item.msg };
    return { file: item.file, row: item.row, column: item.column, key: item.key || item.field, message: item.message || item.detail || JSON.stringify(item) };
  });
};

/** One line per problem: "pos.csv, row 12, column 'time': message". */
pibench.describe = function (body) {
  return pibench.problems(body).map(pibench.where).join("\n");
};

pibench.where = function (p) {
  const message = String(p.message);
  const parts = [];
  if (p.file) parts.push(p.file);
  if (p.row !== undefined && p.row !== null) parts.push("row " + p.row);
  if (p.column) parts.push("column '" + p.column + "'");
  if (p.key) parts.push("key '" + p.key + "'");
  const missing = parts.filter((part) => !message.includes(part));  // the service may have located it already
  return (missing.length ? missing.join(", ") + ": " : "") + message;
};

/** Show a message in a live region element (role=alert / aria-live) with a kind: ok | error. */
pibench.say = function (element, message, kind) {
  element.hidden = !message;
  element.className = "alert " + (kind || "error");
  element.textContent = message || "";
};

/**
 * Plotly, loaded on demand after the page's content is painted (the page preloads it with
 * <link rel=preload>), so that evaluating the 4.8 MB bundle never delays the first paint of tables
 * and text.
 */
pibench.plotly = function () {
  if (!pibench.plotlyLoading) {
    pibench.plotlyLoading = new Promise((resolve, reject) => {
      if (window.Plotly) { resolve(window.Plotly); return; }
      const script = document.createElement("script");
      script.src = document.querySelector("link[rel=preload][as=script]").href;
      script.addEventListener("load", () => resolve(window.Plotly));
      script.addEventListener("error", () => reject(new Error("the plotting library could not be loaded")));
      // after the next frame: the content is painted before the bundle is evaluated
      requestAnimationFrame(() => window.setTimeout(() => document.head.appendChild(script), 0));
    });
  }
  return pibench.plotlyLoading;
};

/**
 * Plotly's config for every figure of the pages: the modebar keeps zoom, pan, reset and the two
 * downloads, "Download as PNG" (Plotly's camera button, 2x scale) and "Download as SVG" (a
 * button of ours calling Plotly.downloadImage), both named after ``filename``.
 */
pibench.plotConfig = function (filename) {
  const svg = {
    name: "downloadSvg", title: "Download plot as an SVG",
    icon: { width: 1000, height: 1000, path: "M100 900h800v-100h-800zM450 100h100v450l150-150 70 70-270 270-270-270 70-70 150 150z" },
    click: (gd) => Plotly.downloadImage(gd, { format: "svg", filename: filename }),
  };
  return {
    responsive: true, displaylogo: false, displayModeBar: true,
    toImageButtonOptions: { format: "png", filename: filename, scale: 2 },
    modeBarButtonsToRemove: ["select2d", "lasso2d", "autoScale2d", "toggleSpikelines",
      "hoverClosestCartesian", "hoverCompareCartesian", "zoomIn2d", "zoomOut2d"],
    modeBarButtonsToAdd: [svg],
  };
};

/**
 * A title left-aligned above the plot area, below the modebar's strip at the top right: the
 * toolbar never covers it (the layout needs ``margin.t`` >= TITLE_MARGIN).
 */
pibench.TITLE_MARGIN = 64;
pibench.title = function (text) {
  return { text: text, x: 0, xref: "paper", xanchor: "left", y: 1, yref: "container", yanchor: "top",
    pad: { t: 30 }, font: { size: 15 } };
};

/**
 * An explicit axis range for values Plotly would autorange badly: with one distinct value (one
 * level, a constant series) Plotly draws value ± 1, a useless axis for a few millimetres. Padding:
 * 8 % of the span, or 10 % of the magnitude when there is no span. Null when there is no value.
 */
pibench.paddedRange = function (values) {
  const finite = values.filter((v) => typeof v === "number" && Number.isFinite(v));
  if (!finite.length) return null;
  const low = Math.min(...finite), high = Math.max(...finite);
  const pad = high > low ? 0.08 * (high - low) : (Math.abs(low) * 0.1 || 1e-3);
  return [low - pad, high + pad];
};
