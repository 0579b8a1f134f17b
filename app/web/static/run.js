/* Run page: poll the run's status while its jobs are queued or running; reload when it settles. */
"use strict";
(function () {
  const TERMINAL = ["succeeded", "failed", "cancelled"];
  const context = JSON.parse(document.getElementById("run-context").textContent);
  const badge = document.getElementById("run-status");

  function showJobs(jobs) {
    for (const job of jobs || []) {
      const cell = document.querySelector('tr[data-job="' + job.id + '"] .badge');
      if (cell) { cell.textContent = job.status; cell.className = "badge " + job.status; }
    }
  }

  async function poll() {
    try {
      const run = await pibench.api("/api/v1/runs/" + context.run_id);
      badge.textContent = run.status;
      badge.className = "badge " + run.status;
      showJobs(run.jobs);
      if (TERMINAL.includes(run.status)) { window.location.reload(); return; }
    } catch (error) {
      badge.textContent = "status unavailable, retrying";
    }
    window.setTimeout(poll, context.poll_ms);
  }

  document.addEventListener("DOMContentLoaded", () => {
    if (!TERMINAL.includes(context.status)) window.setTimeout(poll, context.poll_ms);
    document.querySelectorAll("button[data-retry]").forEach((button) => button.addEventListener("click", async () => {
      button.disabled = true;
      try {
        await pibench.api("/api/v1/jobs/" + button.dataset.retry + "/retry", { method: "POST" });
        window.location.reload();
      } catch (error) {
        button.disabled = false;
        button.insertAdjacentText("afterend", " Retry refused: " + error.message);
      }
    }));
  });
})();
