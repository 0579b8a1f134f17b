/*
 * Experiment report: draws the level plot (summary.js) and every run's four plots (plots.js) at
 * a fixed width that fits a printed A4/Letter page, then sets body[data-plots-ready]. The print
 * button opens the browser's print dialog ("Save as PDF").
 */
"use strict";
(function () {
  const PRINT_WIDTH = 680;  // px: the printable width of A4 at 96 dpi with 15 mm margins

  async function main() {
    const context = JSON.parse(document.getElementById("report-context").textContent);
    document.getElementById("print-report").addEventListener("click", () => window.print());
    pibench.plots = {};
    await pibench.plotly();
    const levels = document.getElementById("report-plot-levels");
    pibench.levelPlot(levels, context.summary, context.plot_pis, context.units);
    for (const run of context.runs) {
      const data = await pibench.api(run.data_url);
      for (const figure of pibench.runFigures(data.columns, data.bos, run.seat_off, "run-" + run.run_id + "-")) {
        figure[2] = Object.assign({}, figure[2], { width: PRINT_WIDTH });
        pibench.drawFigure(...figure);
      }
    }
    document.body.dataset.plotsReady = "1";
  }

  document.addEventListener("DOMContentLoaded", main);
})();
