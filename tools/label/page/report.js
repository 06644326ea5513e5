// terrafis label: fills the report page from /api/report.
"use strict";

const fmt = (v, d = 2) => (v === null || v === undefined ? "–" : Number(v).toFixed(d));

function addRow(table, cells, flagIndex) {
  const row = table.insertRow();
  cells.forEach((text, i) => {
    const cell = row.insertCell();
    cell.textContent = text;
    if (i === flagIndex) cell.className = "flag";
  });
}

(async function () {
  const report = await (await fetch("/api/report")).json();
  document.getElementById("who").textContent =
    `raw ratings by ${report.raw_rater || "nobody yet"}, processed ratings by ` +
    `${report.processed_rater || "nobody yet"}; fuzzy output of ${report.fuzzy_source}.`;
  document.getElementById("points").textContent = report.flag_points;
  const summary = document.getElementById("summary");
  for (const [name, key, pi] of [["raw vs processed", "raw_vs_processed", null],
                                 ["raw vs fuzzy", "raw_vs_fuzzy", "raw_fuzzy_pi"],
                                 ["processed vs fuzzy", "processed_vs_fuzzy", "processed_fuzzy_pi"]]) {
    const a = report[key];
    addRow(summary, [name, a.samples, fmt(a.mean_abs_diff), fmt(a.spearman), fmt(a.weighted_kappa),
                     pi ? fmt(report[pi]) : ""]);
  }
  const raters = document.getElementById("raters");
  if (report.raters.length === 0) addRow(raters, ["", "one rater per phase so far", "", "", "", ""]);
  for (const pair of report.raters) {
    const a = pair.agreement;
    addRow(raters, [pair.phase, `${pair.a} vs ${pair.b}`, a.samples, fmt(a.mean_abs_diff),
                    fmt(a.spearman), fmt(a.weighted_kappa)]);
  }
  const samples = document.getElementById("samples");
  for (const s of report.samples) {
    addRow(samples, [s.id, fmt(s.raw, 1), fmt(s.processed, 1), fmt(s.fuzzy, 1), s.flag], 4);
  }
})();
