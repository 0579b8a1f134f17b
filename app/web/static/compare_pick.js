/*
 * The runs picked for comparison, kept in localStorage across pages (so that runs of several
 * experiments can be compared): the "Compare" boxes of a runs table and the link to /compare.
 */
"use strict";
(function () {
  const KEY = "pibench.compare";
  const read = () => { try { return JSON.parse(localStorage.getItem(KEY)) || []; } catch (e) { return []; } };
  const write = (ids) => localStorage.setItem(KEY, JSON.stringify(ids));

  function show(ids) {
    const link = document.getElementById("compare-link");
    link.href = "/compare?runs=" + ids.join(",");
    link.setAttribute("aria-disabled", String(ids.length < 2));
    document.getElementById("compare-count").textContent = ids.length
      ? ids.length + " run" + (ids.length > 1 ? "s" : "") + " picked: #" + ids.join(", #") + (ids.length < 2 ? " (pick one more)" : "")
      : "No run picked.";
    document.querySelectorAll("input.compare-pick").forEach((box) => { box.checked = ids.includes(box.value); });
  }

  document.addEventListener("DOMContentLoaded", () => {
    document.querySelectorAll("input.compare-pick").forEach((box) => box.addEventListener("change", () => {
      const ids = read().filter((id) => id !== box.value);
      if (box.checked) ids.push(box.value);
      write(ids);
      show(ids);
    }));
    document.getElementById("compare-clear").addEventListener("click", () => { write([]); show([]); });
    show(read());
  });
})();
