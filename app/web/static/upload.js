/*
 * Upload forms: drag-and-drop of a run's files (or one zip), client-side checks, multipart POST to
 * the REST API, and the server's 422 problems shown next to the offending file (row / column).
 *
 * Markup contract: <form data-upload data-endpoint="..." data-redirect="/runs/{id}"> containing
 * a .dropzone with an <input type=file data-files-field="files" multiple>, a <ul class="files">,
 * and a [role=alert] element for form-level messages. Other inputs are sent as form fields.
 */
"use strict";
(function () {
  const KNOWN = [/^(pos|vel|acc|trq|ftl|ftr)\.csv$/, /^chair.*\.csv$/, /^condition.*\.yaml$/, /^gaitEvents\.yaml$/, /^ground_truth\.csv$/];
  const REQUIRED = ["pos.csv", "vel.csv", "acc.csv", "trq.csv", "ftl.csv", "ftr.csv"];  // unless the form says
  const FT_COLUMNS = ["force_x", "force_y", "force_z", "torque_x", "torque_y", "torque_z"];

  /** Client-side problems of one file (name, size, CSV header); [] when it looks right. */
  async function checkFile(file, maxBytes) {
    const problems = [];
    if (maxBytes && file.size > maxBytes) problems.push("too large: " + file.size + " bytes (limit " + maxBytes + ")");
    if (file.size === 0) problems.push("empty file");
    if (/\.zip$/i.test(file.name)) return problems;
    if (!KNOWN.some((re) => re.test(file.name))) {
      problems.push("not a file of the unified format (expected pos/vel/acc/trq/ftl/ftr.csv, chair*.csv, condition.yaml)");
      return problems;
    }
    if (/\.csv$/.test(file.name) && file.size > 0) {
      const head = await file.slice(0, 8192).text();
      const header = head.split(/\r?\n/)[0];
      const sep = header.includes(";") ? ";" : ",";
      const columns = header.split(sep).map((c) => c.trim());
      if (/^chair/.test(file.name)) {
        if (!columns.includes("force_z")) problems.push("row 1: no 'force_z' column in the header");
      } else if (columns[0] !== "time") {
        problems.push("row 1, column 1: the first column must be 'time', found '" + columns[0] + "'");
      } else if (/^ft[lr]\.csv$/.test(file.name)) {
        const missing = FT_COLUMNS.filter((c) => !columns.includes(c));
        if (missing.length) problems.push("row 1: missing column(s) " + missing.join(", "));
      }
    }
    return problems;
  }

  /** Problems of the set: missing required files (the protocol's list), duplicates, zip mixed with files. */
  function checkSet(files, required) {
    const names = files.map((f) => f.name);
    const zips = names.filter((n) => /\.zip$/i.test(n));
    if (zips.length > 1 || (zips.length === 1 && names.length > 1)) return ["send either one zip or the run's files, not both"];
    if (zips.length === 1) return [];
    const missing = required.filter((n) => !names.includes(n));
    const duplicates = names.filter((n, i) => names.indexOf(n) !== i);
    const out = [];
    if (missing.length) out.push("missing file(s): " + missing.join(", "));
    if (duplicates.length) out.push("duplicate file(s): " + duplicates.join(", "));
    return out;
  }

  function setup(form) {
    const input = form.querySelector("input[data-files-field]");
    const zone = form.querySelector(".dropzone");
    const list = form.querySelector("ul.files");
    const alert = form.querySelector("[role=alert]");
    const submit = form.querySelector("button[type=submit]");
    const maxBytes = Number(form.dataset.maxBytes || 0);
    const required = form.dataset.required ? form.dataset.required.split(",") : REQUIRED;
    let files = [];
    const rows = new Map();

    let generation = 0;

    /** Rebuild the file list, then run the client-side checks (form.dataset.checked = "1" when done). */
    async function render() {
      const mine = ++generation;
      form.dataset.checked = "0";
      list.innerHTML = "";
      rows.clear();
      for (const file of files) {
        const li = document.createElement("li");
        li.dataset.file = file.name;
        li.innerHTML = '<span class="name"></span><span class="muted"></span>' +
          '<button type="button" class="secondary">remove</button>';
        li.querySelector(".name").textContent = file.name;
        li.querySelector(".muted").textContent = (file.size / 1024).toFixed(1) + " KiB";
        const remove = li.querySelector("button");
        remove.setAttribute("aria-label", "remove " + file.name);
        remove.addEventListener("click", () => { files = files.filter((f) => f !== file); render(); });
        list.appendChild(li);
        rows.set(file.name, li);
      }
      const checks = await Promise.all(files.map((file) => checkFile(file, maxBytes)));
      if (mine !== generation) return;  // a newer render replaced this list
      files.forEach((file, i) => checks[i].forEach((problem) => markFile(file.name, problem)));
      pibench.say(alert, (files.length ? checkSet(files, required) : []).join("\n"), "error");
      form.dataset.checked = "1";
    }

    function markFile(name, message) {
      const li = rows.get(name);
      if (!li) return false;
      li.classList.add("has-error");
      const p = document.createElement("span");
      p.className = "file-error";
      p.textContent = message;
      li.appendChild(p);
      return true;
    }

    /** Show a problem under the condition field it names (e.g. key 'chair_height_pct'). */
    function markField(key, message) {
      const input = key && form.elements.namedItem(key);
      if (!input || !input.closest(".field")) return false;
      input.setAttribute("aria-invalid", "true");
      let slot = input.closest(".field").querySelector(".file-error");
      if (!slot) {
        slot = document.createElement("span");
        slot.className = "file-error";
        input.closest(".field").appendChild(slot);
      }
      slot.textContent = message;
      return true;
    }

    function add(fileList) {
      for (const file of fileList) {
        files = files.filter((f) => f.name !== file.name);
        files.push(file);
      }
      render();
    }

    input.addEventListener("change", () => { add(input.files); input.value = ""; });
    zone.addEventListener("dragover", (e) => { e.preventDefault(); zone.classList.add("over"); });
    zone.addEventListener("dragleave", () => zone.classList.remove("over"));
    zone.addEventListener("drop", (e) => { e.preventDefault(); zone.classList.remove("over"); add(e.dataTransfer.files); });

    form.addEventListener("submit", async (event) => {
      event.preventDefault();
      if (!files.length) { pibench.say(alert, "Add the run's files first: drop them on the box or choose them.", "error"); return; }
      if (form.dataset.checked !== "1") await render();
      if (list.querySelector(".has-error") || checkSet(files, required).length) {
        pibench.say(alert, ["Fix or remove the marked files first."].concat(checkSet(files, required)).join("\n"), "error");
        return;
      }
      const data = new FormData();
      for (const el of form.elements) {
        if (el.name && el.type !== "file" && el.value !== "") data.append(el.name, el.value);
      }
      for (const file of files) data.append(input.dataset.filesField, file, file.name);
      submit.disabled = true;
      pibench.say(alert, "");
      form.querySelectorAll("fieldset .file-error").forEach((el) => el.remove());
      form.querySelectorAll("fieldset [aria-invalid]").forEach((el) => el.removeAttribute("aria-invalid"));
      try {
        const created = await pibench.api(form.dataset.endpoint, { method: "POST", body: data });
        window.location.assign(form.dataset.redirect.replace("{id}", created.id));
      } catch (error) {
        await render();
        const leftover = [];
        for (const problem of pibench.problems(error.body)) {
          const text = pibench.where(problem);
          if (!(problem.file && markFile(problem.file, text)) && !markField(problem.key, text)) leftover.push(text);
        }
        const lead = error.status === 422 ? "The server rejected the run; fix the marked files and send again." : "Upload failed (HTTP " + error.status + ").";
        pibench.say(alert, [lead].concat(leftover).join("\n"), "error");
        submit.disabled = false;
      }
    });
  }

  document.addEventListener("DOMContentLoaded", () => document.querySelectorAll("form[data-upload]").forEach(setup));
})();
