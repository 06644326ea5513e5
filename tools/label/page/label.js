// terrafis label: the rating page's behaviour. One sample at a time; every rating is sent to the
// server at once, which stores it in the set's manifest before it answers.
"use strict";

const $ = (id) => document.getElementById(id);
let state = null;      // /api/state
let current = 0;       // index into state.samples (the presentation order)
let view = null;       // which image is shown: the phase's, or "processed" in the raw phase
let showFeatures = false;
let busy = false;      // a request is in flight: keys wait for it (keeps the order of ratings)
window.labelSaved = 0; // ratings the server confirmed (the end-to-end test waits on it)

function setStatus(text, error) {
  const el = $("status");
  el.textContent = text;
  el.className = error ? "status error" : "status";
}

async function api(method, path, body) {
  const response = await fetch(path, {
    method,
    headers: body ? { "Content-Type": "application/json" } : {},
    body: body ? JSON.stringify(body) : undefined,
  });
  const data = await response.json().catch(() => ({ error: "bad reply" }));
  if (!response.ok) throw new Error(data.error || response.statusText);
  return data;
}

function sample() { return state.samples[current]; }

function firstToDo(from) {
  const n = state.samples.length;
  for (const wantSkipped of [false, true]) {
    for (let k = 0; k < n; k++) {
      const s = state.samples[(from + k) % n];
      if (s.rating === null && s.skipped === wantSkipped) return (from + k) % n;
    }
  }
  return -1;
}

function renderProgress() {
  const p = state.progress;
  $("progress-text").textContent =
    `rated ${p.rated} / ${p.total}` + (p.skipped ? ` · skipped ${p.skipped}` : "");
  $("progress-bar").style.width = `${(100 * p.rated) / Math.max(1, p.total)}%`;
  const strip = $("strip");
  strip.replaceChildren();
  state.samples.forEach((s, i) => {
    const dot = document.createElement("span");
    dot.className = (s.rating !== null ? "rated" : s.skipped ? "skipped" : "") +
      (i === current ? " current" : "");
    dot.title = `${i + 1}: ${s.id}` + (s.rating !== null ? ` = ${s.rating}` : "");
    dot.onclick = () => show(i);
    strip.appendChild(dot);
  });
  const notice = $("notice");
  if (p.rated === p.total) {
    let text = `All ${p.total} samples are rated and stored. `;
    if (state.phase === "raw" && state.processed_available) {
      text += "Processed images can now be viewed with p. ";
    }
    notice.innerHTML = text + 'See the <a href="/report.html">report</a>.';
    notice.hidden = false;
  } else {
    notice.hidden = true;
  }
}

function renderFeatures() {
  const s = sample();
  const box = $("features-box");
  if (state.phase !== "processed" || !showFeatures || !s.features) {
    box.hidden = true;
    return;
  }
  const table = $("features");
  table.replaceChildren();
  for (const [name, value] of Object.entries(s.features)) {
    const row = table.insertRow();
    row.insertCell().textContent = name;
    row.insertCell().textContent = Number(value).toFixed(3);
  }
  box.hidden = false;
}

function show(index) {
  current = (index + state.samples.length) % state.samples.length;
  const s = sample();
  $("sample-id").textContent = s.id;
  $("sample-pos").textContent = `(${current + 1} of ${state.samples.length})`;
  $("sample-state").textContent = s.rating !== null ? `rated ${s.rating}` : s.skipped ? "skipped" : "";
  const img = $("image");
  img.src = `/api/image?id=${encodeURIComponent(s.id)}&view=${view}`;
  const value = $("rating-value");
  if (s.rating !== null) {
    value.textContent = s.rating;
    value.className = "big";
    $("slider").value = s.rating;
  } else {
    value.textContent = "–";
    value.className = "big unrated";
  }
  renderFeatures();
  renderProgress();
  window.labelCurrent = s.id;
}

async function rate(rating) {
  if (busy) return;
  busy = true;
  const s = sample();
  try {
    const reply = await api("POST", "/api/rate", { id: s.id, rating });
    Object.assign(s, reply.sample);
    state.progress = reply.progress;
    window.labelSaved++;
    setStatus(rating === null ? `cleared ${s.id}` : `saved ${s.id} = ${rating}`);
    if (rating === null) {
      show(current);
    } else {
      const next = firstToDo(current + 1);
      show(next >= 0 ? next : current);
    }
  } catch (e) {
    setStatus(`not saved: ${e.message}`, true);
  } finally {
    busy = false;
  }
}

async function skip() {
  if (busy) return;
  busy = true;
  const s = sample();
  try {
    const reply = await api("POST", "/api/skip", { id: s.id });
    Object.assign(s, reply.sample);
    state.progress = reply.progress;
    setStatus(`skipped ${s.id}`);
    const next = firstToDo(current + 1);
    show(next >= 0 ? next : current + 1);
  } catch (e) {
    setStatus(`skip failed: ${e.message}`, true);
  } finally {
    busy = false;
  }
}

function nudge(delta) {
  const slider = $("slider");
  slider.value = Math.min(10, Math.max(0, Number(slider.value) + delta));
  $("rating-value").textContent = slider.value;
  $("rating-value").className = "big";
}

document.addEventListener("keydown", (event) => {
  if (!state || event.ctrlKey || event.metaKey || event.altKey) return;
  const key = event.key;
  let handled = true;
  if (key >= "0" && key <= "9" && key.length === 1) rate(Number(key));
  else if (key === "t" || key === "T") rate(10);
  else if (key === "ArrowLeft") show(current - 1);
  else if (key === "ArrowRight") show(current + 1);
  else if (key === "ArrowUp") nudge(0.5);
  else if (key === "ArrowDown") nudge(-0.5);
  else if (key === "Enter") rate(Number($("slider").value));
  else if (key === "s" || key === "S") skip();
  else if (key === "n" || key === "N") { const i = firstToDo(current + 1); if (i >= 0) show(i); }
  else if (key === "Delete" || key === "Backspace") rate(null);
  else if ((key === "f" || key === "F") && state.phase === "processed") { showFeatures = !showFeatures; renderFeatures(); }
  else if ((key === "p" || key === "P") && state.phase === "raw") toggleProcessed();
  else handled = false;
  if (handled) event.preventDefault();
});

async function toggleProcessed() {
  // Asks the server again: it decides whether the raw phase is finished.
  state = Object.assign(state, await api("GET", "/api/state").catch(() => ({})));
  if (state.processed_hidden) {
    setStatus("processed images stay hidden until every raw image is rated", true);
    return;
  }
  view = view === "processed" ? "raw" : "processed";
  show(current);
}

$("slider").addEventListener("input", () => {
  $("rating-value").textContent = $("slider").value;
  $("rating-value").className = "big";
});
// The slider must not keep the focus: arrow keys move between samples.
$("slider").addEventListener("change", () => $("slider").blur());
$("save").onclick = () => rate(Number($("slider").value));
$("skip").onclick = () => skip();
$("prev").onclick = () => show(current - 1);
$("next").onclick = () => show(current + 1);

(async function start() {
  try {
    state = await api("GET", "/api/state");
  } catch (e) {
    setStatus(`cannot load the set: ${e.message}`, true);
    return;
  }
  view = state.phase;
  $("set").textContent = state.set;
  $("phase").textContent = state.phase;
  $("rater").textContent = state.rater + (state.second_rater ? " (second rater)" : "");
  if (state.phase === "processed") $("keys-extra").innerHTML = "<kbd>f</kbd> feature values";
  else if (state.processed_available) $("keys-extra").innerHTML = "<kbd>p</kbd> processed image (after the last rating)";
  const start = firstToDo(0);
  show(start >= 0 ? start : 0);
  window.labelReady = true;
})();
