/*
 * Manage forms of the robot, experiment and run pages (rename, label, publish, retract, restore):
 * each <form data-manage data-endpoint="/api/v1/..." data-method="PATCH|DELETE|POST"> sends its
 * fields to the REST API (JSON body; for DELETE as query parameters) with the page's CSRF token
 * (pibench.api) and reloads the page when the API accepts; a refusal (403, 409, 422) is shown in
 * the form's [role=alert]. A submit button's name=value pair is sent too ("published": true|false).
 */
"use strict";
(function () {
  function fields(form, submitter) {
    const out = {};
    for (const [key, value] of new FormData(form, submitter)) {
      out[key] = value === "true" ? true : value === "false" ? false : value;
    }
    return out;
  }

  function setup(form) {
    const alert = form.querySelector("[role=alert]");
    form.addEventListener("submit", async (event) => {
      event.preventDefault();
      const values = fields(form, event.submitter);
      const method = form.dataset.method;
      let path = form.dataset.endpoint;
      const options = { method: method, headers: { Accept: "application/json" } };
      if (method === "DELETE") {
        const query = new URLSearchParams(Object.entries(values).filter(([, v]) => v !== "")).toString();
        if (query) path += "?" + query;
      } else {
        options.body = JSON.stringify(values);
        options.headers["Content-Type"] = "application/json";
      }
      form.querySelectorAll("button").forEach((b) => { b.disabled = true; });
      try {
        await pibench.api(path, options);
        window.location.reload();
      } catch (error) {
        pibench.say(alert, "Not changed (HTTP " + (error.status || "?") + "): " + error.message, "error");
        form.querySelectorAll("button").forEach((b) => { b.disabled = false; });
      }
    });
  }

  document.addEventListener("DOMContentLoaded", () => document.querySelectorAll("form[data-manage]").forEach(setup));
})();
