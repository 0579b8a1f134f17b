/*
 * Plain API forms (robot upload, experiment creation): submit to the REST API with fetch and show
 * the server's problems next to the field they name (by file name or form key).
 *
 * Markup: <form data-api-form data-endpoint="..." data-redirect="/robots/{id}" [data-json]>;
 * each field is wrapped in .field with an empty .file-error span; one [role=alert] per form.
 */
"use strict";
(function () {
  function fieldFor(form, problem) {
    for (const input of form.querySelectorAll("input, select, textarea")) {
      const names = input.files ? Array.from(input.files).map((f) => f.name) : [];
      if ((problem.file && names.includes(problem.file)) || (problem.key && problem.key.split(".")[0] === input.name)) return input;
    }
    return null;
  }

  function body(form) {
    if (!("json" in form.dataset)) return new FormData(form);
    const out = {};
    for (const [key, value] of new FormData(form)) {
      if (value === "") continue;
      if (key === "metadata") {
        try { out[key] = JSON.parse(value); } catch (e) { throw new Error("Metadata must be a JSON object, e.g. {\"operator\": \"lab A\"}"); }
      } else out[key] = /_id$/.test(key) && /^\d+$/.test(value) ? Number(value) : value;
    }
    return JSON.stringify(out);
  }

  function setup(form) {
    const alert = form.querySelector("[role=alert]");
    const submit = form.querySelector("button[type=submit]");
    form.addEventListener("submit", async (event) => {
      event.preventDefault();
      form.querySelectorAll(".file-error").forEach((el) => { el.textContent = ""; });
      form.querySelectorAll("[aria-invalid]").forEach((el) => el.removeAttribute("aria-invalid"));
      pibench.say(alert, "");
      let payload;
      try { payload = body(form); } catch (error) { pibench.say(alert, error.message, "error"); return; }
      const headers = { Accept: "application/json" };
      if ("json" in form.dataset) headers["Content-Type"] = "application/json";
      submit.disabled = true;
      try {
        const created = await pibench.api(form.dataset.endpoint, { method: "POST", body: payload, headers: headers });
        window.location.assign(form.dataset.redirect.replace("{id}", created.id));
      } catch (error) {
        const leftover = [];
        for (const problem of pibench.problems(error.body)) {
          const input = fieldFor(form, problem);
          const slot = input && input.closest(".field") && input.closest(".field").querySelector(".file-error");
          if (slot) {
            slot.textContent = pibench.where(problem);
            input.setAttribute("aria-invalid", "true");
          } else leftover.push(pibench.where(problem));
        }
        const lead = error.status === 422 ? "The server rejected this; see the marked fields." : "Request failed (HTTP " + (error.status || "?") + ").";
        pibench.say(alert, [lead].concat(leftover).join("\n"), "error");
        submit.disabled = false;
      }
    });
  }

  document.addEventListener("DOMContentLoaded", () => document.querySelectorAll("form[data-api-form]").forEach(setup));
})();
