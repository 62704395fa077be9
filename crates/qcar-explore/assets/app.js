// qcar explore: the page. Builds its controls from /api/meta (the library's parameters,
// presets and road registry), sends the scenario to /api/run on every change and draws
// what comes back. Nothing here computes physics: the numbers are the server's.
"use strict";

const $ = (id) => document.getElementById(id);
const SLIDER_STEPS = 1000;
const COLORS = { road: "#8a8a8a", x1: "#2b6cb0", x2: "#c05621", a1: "#2b6cb0", travel: "#2f855a", load: "#6b46c1", weighted: "#b7791f" };
const PIN = "#d53f8c";
// Plotted lines are one pixel wide: a rasteriser without a GPU (headless Chromium, many
// laptops' canvases) strokes them as hairlines, which halves the time of a redraw
// against 1.5 px lines.
const LINE = 1;

let meta = null;
const state = {
  scenario: { vehicle: { preset: "car" }, road: { type: "sine" }, solver: { method: "rk4" }, duration: 5 },
  frf: { weighted: false },
  metrics: { comfort: { weighting: "wk", method: "exact" } },
  pin: null, // { request, result }
  stepped: null, // the stepped-sine options when the model's own response is asked for
};
let result = null; // the last valid answer
const plots = {}; // uPlot instances by id
let plotsHavePin = null;
let plotsHaveWeighted = null;
let plotsHaveStepped = null;
const anim = { t: 0, playing: false, speed: 0.25, last: null };
// Requests: at most one in flight; a change made meanwhile is sent when it returns.
const net = { inFlight: false, dirty: false, changedAt: null, seq: 0 };
// For tests and curious users: the page's state, its last answer, measured latencies.
window.__qcar = { get state() { return state; }, plots, anim, get result() { return result; }, latencies: [], updates: 0, errors: 0, lastError: null, lastToml: null };

// ---------------------------------------------------------------- numbers and text

function fmt(v, digits = 4) {
  if (v === null || v === undefined || Number.isNaN(v)) return "-";
  if (!Number.isFinite(v)) return String(v);
  if (v === 0) return "0";
  const a = Math.abs(v);
  if (a >= 1e5 || a < 1e-3) return v.toExponential(digits - 1);
  return String(Number(v.toPrecision(digits)));
}
const nice = (v) => Number(v.toPrecision(3));
const clone = (o) => JSON.parse(JSON.stringify(o));
const presetOf = (name) => meta.presets.find((p) => p.name === name) || meta.presets[0];
const roadKind = (name) => meta.roads.find((k) => k.name === name);

// ---------------------------------------------------------------- controls

function option(select, value, text) {
  const o = document.createElement("option");
  o.value = value;
  o.textContent = text;
  select.appendChild(o);
}

function fieldError(field) {
  const el = document.createElement("div");
  el.className = "field-error";
  el.dataset.errorFor = field;
  el.hidden = true;
  return el;
}

// A numeric control: slider (when a range is known) + number box + unit.
function numberRow(container, { id, label, title, unit, field, range, value, placeholder, onValue }) {
  const row = document.createElement("div");
  row.className = "row param";
  row.innerHTML = `<label for="${id}" title="${title || ""}">${label}</label>`;
  let slider = null;
  if (range) {
    slider = document.createElement("input");
    slider.type = "range";
    slider.min = 0;
    slider.max = SLIDER_STEPS;
    slider.id = id + "-slider";
    slider.dataset.field = field;
    slider.setAttribute("aria-label", label);
    row.appendChild(slider);
  } else {
    row.classList.add("no-slider");
  }
  const box = document.createElement("input");
  box.type = "number";
  box.id = id;
  box.step = "any";
  box.dataset.field = field;
  if (placeholder !== undefined) box.placeholder = placeholder;
  row.appendChild(box);
  const u = document.createElement("span");
  u.className = "unit";
  u.textContent = unit || "";
  row.appendChild(u);
  container.appendChild(row);
  container.appendChild(fieldError(field));
  const toPos = (v) => {
    const { min, max, log } = range;
    const f = log ? Math.log(v / min) / Math.log(max / min) : (v - min) / (max - min);
    return Math.round(Math.min(1, Math.max(0, f)) * SLIDER_STEPS);
  };
  const fromPos = (p) => {
    const { min, max, log } = range;
    const f = p / SLIDER_STEPS;
    return nice(log ? min * Math.pow(max / min, f) : min + (max - min) * f);
  };
  const show = (v) => {
    box.value = v === undefined || v === null ? "" : String(v);
    if (slider && typeof v === "number" && Number.isFinite(v)) slider.value = toPos(v);
  };
  show(value);
  if (slider) {
    slider.addEventListener("input", () => {
      const v = fromPos(Number(slider.value));
      box.value = String(v);
      onValue(v);
    });
  }
  box.addEventListener("input", () => {
    if (box.value.trim() === "") return onValue(undefined);
    const v = Number(box.value);
    if (!box.validity.valid || !Number.isFinite(v)) return; // a number being typed
    if (slider) slider.value = toPos(v);
    onValue(v);
  });
  return { show, box, slider, row };
}

function selectRow(container, { id, label, field, values, value, onValue, title }) {
  const row = document.createElement("div");
  row.className = "row";
  row.innerHTML = `<label for="${id}" title="${title || ""}">${label}</label>`;
  const sel = document.createElement("select");
  sel.id = id;
  sel.dataset.field = field;
  for (const [v, t] of values) option(sel, v, t);
  sel.value = value;
  sel.addEventListener("change", () => onValue(sel.value));
  row.appendChild(sel);
  container.appendChild(row);
  container.appendChild(fieldError(field));
  return sel;
}

let paramControls = {};

function buildVehicle() {
  const v = state.scenario.vehicle;
  const preset = presetOf(v.preset || "car");
  const sel = (id, values, value) => {
    const s = $(id);
    s.innerHTML = "";
    for (const [val, text] of values) option(s, val, text);
    s.value = value;
  };
  sel("preset", meta.presets.map((p) => [p.name, p.name]), preset.name);
  $("preset").title = preset.description;
  sel("model", [["", `preset's (${preset.model})`], ...meta.models.map((m) => [m, m])], v.model || "");
  sel("form", [["", "literal (default)"], ...meta.forms.map((m) => [m, m])], v.form || "");
  sel("tyre", [["", "bilateral (default)"], ...meta.tyres.map((m) => [m, m])], v.tyre || "");
  const box = $("parameters");
  box.innerHTML = "";
  paramControls = {};
  const linear = (v.model || preset.model) === "linear";
  for (const p of meta.parameters) {
    const value = v[p.name] !== undefined ? v[p.name] : preset.values[p.name];
    const c = numberRow(box, {
      id: "p-" + p.name,
      label: p.name,
      title: p.description + (p.linear ? "" : " (non-linear model only)"),
      unit: p.unit,
      field: "vehicle." + p.name,
      range: preset.ranges[p.name],
      value,
      onValue: (x) => {
        if (x === undefined || x === preset.values[p.name]) delete v[p.name];
        else v[p.name] = x;
        changed();
      },
    });
    if (!p.linear) {
      c.row.classList.toggle("ignored", linear);
      c.row.title = linear ? "ignored by the linear model" : "";
    }
    paramControls[p.name] = c;
  }
  const fl = $("form").closest(".row");
  fl.classList.toggle("ignored", linear);
}

function buildRoad() {
  const road = state.scenario.road;
  const s = $("road-type");
  s.innerHTML = "";
  for (const k of meta.roads) if (k.available) option(s, k.name, k.name);
  s.value = road.type;
  const kind = roadKind(road.type);
  $("road-description").textContent = kind ? kind.description : "";
  const box = $("road-fields");
  box.innerHTML = "";
  if (!kind) return;
  for (const f of kind.fields) {
    const id = "r-" + f.name;
    const field = "road." + f.name;
    const given = road[f.name];
    const set = (x) => {
      if (x === undefined || x === "") delete road[f.name];
      else road[f.name] = x;
      changed();
    };
    if (f.domain === "name") {
      const dflt = f.default !== "none" && f.default !== "required" ? ` (default)` : "";
      const values = [["", f.default === "none" ? "-" : f.default + dflt], ...f.names.filter((n) => n !== f.default).map((n) => [n, n])];
      selectRow(box, { id, label: f.name, field, values, value: given || "", onValue: set, title: f.doc });
    } else if (f.domain === "path") {
      const row = document.createElement("div");
      row.className = "row";
      row.innerHTML = `<label for="${id}" title="${f.doc}">${f.name}</label>`;
      const t = document.createElement("input");
      t.type = "text";
      t.id = id;
      t.dataset.field = field;
      t.placeholder = "CSV of distance,elevation (on the server's disk)";
      t.value = given || "";
      t.addEventListener("change", () => set(t.value.trim() || undefined));
      row.appendChild(t);
      box.appendChild(row);
      box.appendChild(fieldError(field));
    } else {
      const d = Number(f.default);
      const numeric = f.default !== "none" && f.default !== "required" && Number.isFinite(d);
      let range = null;
      if (f.domain === "number" && numeric && d !== 0) range = d > 0 ? { min: 0, max: nice(4 * d), log: false } : { min: nice(4 * d), max: nice(-4 * d), log: false };
      const c = numberRow(box, {
        id, label: f.name, title: f.doc, unit: f.unit, field, range,
        value: given, placeholder: numeric ? f.default : f.default === "none" ? "not given" : "",
        onValue: (x) => set(f.domain === "integer" && x !== undefined ? Math.round(x) : x),
      });
      if (f.domain === "integer") c.box.step = "1";
      if (range && given === undefined && c.slider) c.slider.value = Math.round(((d - range.min) / (range.max - range.min)) * SLIDER_STEPS);
    }
  }
}

function buildSolver() {
  const sv = state.scenario.solver;
  const s = $("method");
  s.innerHTML = "";
  for (const m of meta.solvers) option(s, m, m);
  s.value = sv.method || "rk4";
  const box = $("solver-fields");
  box.innerHTML = "";
  const fixed = sv.method !== "dopri5";
  const num = (key, label, unit, placeholder, target, field, range) =>
    numberRow(box, {
      id: "s-" + key, label, unit, field, placeholder, range, value: target[key],
      onValue: (x) => { if (x === undefined) delete target[key]; else target[key] = x; changed(); },
    });
  if (fixed) num("step", "step", "s", "0.005", sv, "solver.step");
  else {
    num("rtol", "rtol", "", "1e-6", sv, "solver.rtol");
    num("atol", "atol", "m, m/s", "1e-9", sv, "solver.atol");
    num("max_step", "max_step", "s", "unlimited", sv, "solver.max_step");
  }
  const sc = state.scenario;
  num("duration", "duration", "s", "5", sc, "duration", { min: 0.5, max: Math.min(60, meta.limits.max_duration), log: true });
  num("output_step", "output_step", "s", fixed ? "the step" : "0.005", sc, "output_step");
}

function buildAnalysis() {
  $("weighting").value = state.metrics.comfort.weighting || "wk";
  $("weighting-method").value = state.metrics.comfort.method || "exact";
  $("frf-weighted").checked = !!state.frf.weighted;
  const box = $("frf-fields");
  box.innerHTML = "";
  const d = meta.defaults.frf;
  const row = document.createElement("div");
  row.className = "row";
  row.innerHTML = `<label for="frf-stepped">model</label><label class="check" title="The model's own response, non-linear laws and tyre contact included, by a simulation at each frequency (at most ${meta.limits.max_stepped_frequencies} frequencies; slower)"><input id="frf-stepped" type="checkbox" data-field="stepped"> stepped sine (non-linear)</label>`;
  box.appendChild(row);
  box.appendChild(fieldError("stepped"));
  const check = row.querySelector("input");
  check.checked = !!state.stepped;
  check.addEventListener("change", () => { state.stepped = check.checked ? {} : null; buildAnalysis(); changed(); });
  if (state.stepped) {
    numberRow(box, {
      id: "st-amplitude", label: "amplitude", unit: "m", field: "stepped.amplitude", placeholder: String(meta.defaults.stepped.amplitude), value: state.stepped.amplitude,
      onValue: (x) => { if (x === undefined) delete state.stepped.amplitude; else state.stepped.amplitude = x; changed(); },
    });
  }
  for (const [key, unit] of [["f_min", "Hz"], ["f_max", "Hz"], ["points", ""]]) {
    numberRow(box, {
      id: "f-" + key, label: key, unit, field: "frf." + key, placeholder: String(d[key]), value: state.frf[key],
      onValue: (x) => { if (x === undefined) delete state.frf[key]; else state.frf[key] = key === "points" ? Math.round(x) : x; changed(); },
    });
  }
}

function buildAll() {
  buildVehicle();
  buildRoad();
  buildSolver();
  buildAnalysis();
}

function wireStatic() {
  const v = () => state.scenario.vehicle;
  $("preset").addEventListener("change", () => {
    const keep = {};
    for (const k of ["model", "form", "tyre"]) if (v()[k]) keep[k] = v()[k];
    state.scenario.vehicle = { preset: $("preset").value, ...keep };
    buildVehicle();
    changed();
  });
  for (const k of ["model", "form", "tyre"]) {
    $(k).addEventListener("change", () => {
      if ($(k).value) v()[k] = $(k).value;
      else delete v()[k];
      if (k === "model") buildVehicle();
      changed();
    });
  }
  $("road-type").addEventListener("change", () => {
    state.scenario.road = { type: $("road-type").value };
    buildRoad();
    changed();
  });
  $("method").addEventListener("change", () => {
    state.scenario.solver = { method: $("method").value };
    buildSolver();
    changed();
  });
  $("weighting").addEventListener("change", () => { state.metrics.comfort.weighting = $("weighting").value; changed(); });
  $("weighting-method").addEventListener("change", () => { state.metrics.comfort.method = $("weighting-method").value; changed(); });
  $("frf-weighted").addEventListener("change", () => { state.frf.weighted = $("frf-weighted").checked; changed(); });
  $("pin").addEventListener("click", pin);
  $("unpin").addEventListener("click", unpin);
  $("export").addEventListener("click", exportToml);
  $("import").addEventListener("change", importToml);
  $("copy-link").addEventListener("click", async () => {
    try {
      await navigator.clipboard.writeText(location.href);
      status("link copied");
    } catch (e) {
      status("copy the address bar: it holds this view");
    }
  });
  $("reset").addEventListener("click", () => {
    state.scenario = clone(initialScenario);
    state.frf = { weighted: false };
    state.metrics = { comfort: { weighting: "wk", method: "exact" } };
    state.stepped = null;
    buildAll();
    changed();
  });
  $("play").addEventListener("click", () => setPlaying(!anim.playing));
  $("speed").addEventListener("change", () => { anim.speed = Number($("speed").value); });
  $("scrub").addEventListener("input", () => {
    setPlaying(false);
    anim.t = (Number($("scrub").value) / 1000) * duration();
    drawFrame();
  });
  window.addEventListener("resize", () => { resizePlots(); });
  window.addEventListener("hashchange", () => {
    if (location.hash === lastHash) return;
    readHash();
    buildAll();
    changed();
    if (state.pendingPin) { const p = state.pendingPin; state.pendingPin = null; restorePin(p); }
    else if (state.pin && !location.hash.includes("pin=")) unpin();
  });
}
const initialScenario = { vehicle: { preset: "car" }, road: { type: "sine" }, solver: { method: "rk4" }, duration: 5 };

// ---------------------------------------------------------------- requests

function request() {
  const r = { scenario: state.scenario, frf: state.frf, metrics: state.metrics };
  if (state.stepped) r.stepped = state.stepped;
  return r;
}

async function post(path, body, contentType = "application/json") {
  const r = await fetch(path, { method: "POST", headers: { "Content-Type": contentType }, body });
  const json = await r.json();
  if (!r.ok) throw Object.assign(new Error(json.error ? json.error.message : r.statusText), { api: json.error, status: r.status });
  return json;
}

function changed() {
  if (net.changedAt === null) net.changedAt = performance.now();
  net.dirty = true;
  if (!net.inFlight) send();
}

async function send() {
  net.dirty = false;
  net.inFlight = true;
  const startedAt = net.changedAt;
  net.changedAt = null;
  const body = JSON.stringify(request());
  const seq = ++net.seq;
  try {
    const t0 = performance.now();
    const answer = await post("/api/run", body);
    const fetched = performance.now();
    clearErrors();
    result = answer;
    const r0 = performance.now();
    renderAll();
    // uPlot draws in a microtask queued by setData: wait for it, so that this counts
    // the drawing too.
    await Promise.resolve();
    const rendered = performance.now() - r0;
    writeHash();
    // Drawn on the next frame: the latency counts until the browser has painted.
    await new Promise((res) => requestAnimationFrame(() => res()));
    const done = performance.now();
    const latency = done - (startedAt === null ? t0 : startedAt);
    window.__qcar.latencies.push({ seq, total_ms: latency, round_trip_ms: fetched - t0, draw_ms: done - fetched, render_ms: rendered, server_us: answer.timing_us.total, changed_at: startedAt });
    window.__qcar.updates++;
    status(`updated in ${latency.toFixed(1)} ms (server ${(answer.timing_us.total / 1000).toFixed(2)} ms, ${answer.time.length} samples)`);
  } catch (e) {
    window.__qcar.errors++;
    window.__qcar.lastError = e.api || { message: String(e) };
    showError(e);
  } finally {
    net.inFlight = false;
    if (net.dirty) send();
  }
}

function status(text) { $("status").textContent = text; }

function clearErrors() {
  $("banner").hidden = true;
  document.querySelectorAll(".invalid").forEach((el) => el.classList.remove("invalid"));
  document.querySelectorAll(".field-error").forEach((el) => { el.hidden = true; el.textContent = ""; });
  document.body.classList.remove("stale");
}

function showError(e) {
  clearErrors();
  const err = e.api || { message: e.message };
  const field = err.field;
  let shown = false;
  if (field) {
    document.querySelectorAll(`[data-field="${CSS.escape(field)}"]`).forEach((el) => el.classList.add("invalid"));
    const slot = document.querySelector(`[data-error-for="${CSS.escape(field)}"]`);
    if (slot) {
      slot.textContent = err.allowed ? `expected ${err.allowed}` : err.message;
      slot.hidden = false;
      shown = true;
    }
  }
  const b = $("banner");
  b.textContent = (shown ? "" : "") + err.message + (result ? " (the plots show the last valid design)" : "");
  b.hidden = false;
  if (result) document.body.classList.add("stale");
  status("not updated: " + (field || "error"));
}

// ---------------------------------------------------------------- URL state

let lastHash = "";

function writeHash() {
  const p = new URLSearchParams();
  const sc = state.scenario;
  for (const [k, v] of Object.entries(sc.vehicle)) p.set("v." + k, v);
  for (const [k, v] of Object.entries(sc.road)) p.set("r." + k, v);
  for (const [k, v] of Object.entries(sc.solver)) p.set("s." + k, v);
  if (sc.duration !== undefined) p.set("duration", sc.duration);
  if (sc.output_step !== undefined) p.set("output_step", sc.output_step);
  if (sc.name) p.set("name", sc.name);
  for (const [k, v] of Object.entries(state.frf)) p.set("f." + k, v);
  p.set("m.weighting", state.metrics.comfort.weighting);
  p.set("m.method", state.metrics.comfort.method);
  if (state.stepped) p.set("stepped", JSON.stringify(state.stepped));
  if (state.pin) p.set("pin", JSON.stringify(state.pin.request));
  lastHash = "#" + p.toString();
  history.replaceState(null, "", lastHash);
}

function readHash() {
  if (!location.hash || location.hash.length < 2) return false;
  const p = new URLSearchParams(location.hash.slice(1));
  const sc = { vehicle: {}, road: {}, solver: {} };
  const frf = {};
  const metrics = { comfort: { weighting: "wk", method: "exact" } };
  const num = (v) => (v !== "" && Number.isFinite(Number(v)) ? Number(v) : v);
  let pinReq = null;
  let stepped = null;
  for (const [k, v] of p.entries()) {
    const [head, key] = k.includes(".") ? [k.slice(0, k.indexOf(".")), k.slice(k.indexOf(".") + 1)] : [k, null];
    if (head === "v") sc.vehicle[key] = ["preset", "model", "form", "tyre"].includes(key) ? v : num(v);
    else if (head === "r") sc.road[key] = v;
    else if (head === "s") sc.solver[key] = key === "method" ? v : num(v);
    else if (head === "f") frf[key] = key === "weighted" ? v === "true" : num(v);
    else if (head === "m") metrics.comfort[key === "weighting" ? "weighting" : "method"] = v;
    else if (k === "duration" || k === "output_step") sc[k] = num(v);
    else if (k === "name") sc.name = v;
    else if (k === "pin") { try { pinReq = JSON.parse(v); } catch (e) { pinReq = null; } }
    else if (k === "stepped") { try { stepped = JSON.parse(v); } catch (e) { stepped = null; } }
  }
  // Road values by the registry's domain of each field.
  const kind = roadKind(sc.road.type);
  if (kind) {
    for (const f of kind.fields) {
      if (sc.road[f.name] !== undefined && (f.domain === "number" || f.domain === "integer")) sc.road[f.name] = num(sc.road[f.name]);
    }
  }
  if (!sc.road.type) sc.road.type = "sine";
  if (!sc.solver.method) sc.solver.method = "rk4";
  state.scenario = sc;
  state.frf = frf;
  state.metrics = metrics;
  state.pendingPin = pinReq;
  state.stepped = stepped && typeof stepped === "object" ? stepped : null;
  lastHash = location.hash;
  return true;
}

// ---------------------------------------------------------------- pin, export, import

async function pin() {
  if (!result) return;
  state.pin = { request: clone(request()), result };
  $("unpin").hidden = false;
  renderAll();
  writeHash();
}

function unpin() {
  state.pin = null;
  $("unpin").hidden = true;
  renderAll();
  writeHash();
}

async function restorePin(req) {
  try {
    const answer = await post("/api/run", JSON.stringify(req));
    state.pin = { request: req, result: answer };
    $("unpin").hidden = false;
    renderAll();
    writeHash();
  } catch (e) {
    status("the pinned design of the link does not run: " + e.message);
  }
}

async function exportToml() {
  try {
    const answer = await post("/api/toml", JSON.stringify(request()));
    window.__qcar.lastToml = answer.toml;
    const url = URL.createObjectURL(new Blob([answer.toml], { type: "application/toml" }));
    const a = document.createElement("a");
    a.href = url;
    a.download = answer.filename;
    document.body.appendChild(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(url), 1000);
    status("exported " + answer.filename + ": run it with qcar run -c " + answer.filename);
  } catch (e) {
    showError(e);
  }
}

async function importToml(ev) {
  const file = ev.target.files[0];
  if (!file) return;
  try {
    const answer = await post("/api/import", await file.text(), "application/toml");
    state.scenario = answer.scenario;
    for (const k of ["road", "solver", "vehicle"]) state.scenario[k] = state.scenario[k] || {};
    buildAll();
    changed();
  } catch (e) {
    showError(e);
  }
  ev.target.value = "";
}

// ---------------------------------------------------------------- plots

function duration() { return result ? result.time[result.time.length - 1] : 0; }

function markerHook(u) {
  if (!result) return;
  const x = u.valToPos(anim.t, "x", true);
  if (!(x >= u.bbox.left && x <= u.bbox.left + u.bbox.width)) return;
  const ctx = u.ctx;
  ctx.save();
  ctx.strokeStyle = "#e53e3e";
  ctx.lineWidth = 1.5 * devicePixelRatio;
  ctx.beginPath();
  ctx.moveTo(x, u.bbox.top);
  ctx.lineTo(x, u.bbox.top + u.bbox.height);
  ctx.stroke();
  ctx.restore();
}

function modesHook(u) {
  const r = result;
  if (!r) return;
  const ctx = u.ctx;
  ctx.save();
  ctx.font = `${11 * devicePixelRatio}px sans-serif`;
  const draw = (modes, color, dy) => {
    for (const m of modes) {
      const x = u.valToPos(m.natural_frequency, "x", true);
      if (!(x >= u.bbox.left && x <= u.bbox.left + u.bbox.width)) continue;
      ctx.strokeStyle = color;
      ctx.setLineDash([4 * devicePixelRatio, 4 * devicePixelRatio]);
      ctx.beginPath();
      ctx.moveTo(x, u.bbox.top);
      ctx.lineTo(x, u.bbox.top + u.bbox.height);
      ctx.stroke();
      ctx.fillStyle = color;
      ctx.fillText(`${m.name} ${fmt(m.natural_frequency, 3)} Hz, zeta ${fmt(m.damping_ratio, 2)}`, x + 4 * devicePixelRatio, u.bbox.top + (14 + dy) * devicePixelRatio);
    }
  };
  draw(r.modes, "#4a5568", 0);
  if (state.pin) draw(state.pin.result.modes, PIN, 14);
  ctx.restore();
}

function plotWidth(el) { return Math.max(280, el.clientWidth - 4); }

// One time-history plot: the current signals, and the pinned one's beside them.
function timeSeries(defs, pinned) {
  const series = [{ label: "t [s]", value: (u, v) => (v === null ? "-" : v.toFixed(3)) }];
  for (const d of defs) series.push({ label: d.label, stroke: d.color, width: LINE, spanGaps: true, value: (u, v) => fmt(v) });
  if (pinned) for (const d of defs.filter((d) => d.pin !== false)) series.push({ label: d.label + " (pinned)", stroke: PIN, dash: [6, 4], width: LINE, spanGaps: true, value: (u, v) => fmt(v) });
  return series;
}

function timeData(defs, pinned) {
  const cur = [result.time, ...defs.map((d) => result.signals[d.signal])];
  if (!pinned) return cur;
  const p = state.pin.result;
  const pin = [p.time, ...defs.filter((d) => d.pin !== false).map((d) => p.signals[d.signal])];
  return uPlot.join([cur, pin]);
}

const TIME_PLOTS = [
  { id: "plot-disp", title: "Road and displacements", unit: "m", defs: [
    { label: "road r", signal: "road", color: COLORS.road, pin: false },
    { label: "body x1", signal: "sprung_displacement", color: COLORS.x1 },
    { label: "wheel x2", signal: "unsprung_displacement", color: COLORS.x2 },
  ] },
  { id: "plot-acc", title: "Body acceleration", unit: "m/s²", defs: [{ label: "a1", signal: "sprung_acceleration", color: COLORS.a1 }] },
  { id: "plot-travel", title: "Suspension travel (extension +)", unit: "m", defs: [{ label: "x1 - x2", signal: "suspension_travel", color: COLORS.travel }] },
  { id: "plot-load", title: "Tyre load on the road", unit: "N", defs: [{ label: "Fz", signal: "tyre_load", color: COLORS.load }] },
];

function frfDefs() {
  const defs = [
    { label: "body |x1/r|", key: "sprung_displacement", color: COLORS.x1, scale: "y" },
    { label: "wheel |x2/r|", key: "unsprung_displacement", color: COLORS.x2, scale: "y" },
  ];
  if (result.frf.weighted_acceleration) defs.push({ label: "Wk-weighted |a1/r| [(m/s²)/m]", key: "weighted_acceleration", color: COLORS.weighted, scale: "acc" });
  return defs;
}

const STEPPED = [
  { label: "body |x1/r| stepped", key: "sprung_displacement", color: COLORS.x1 },
  { label: "wheel |x2/r| stepped", key: "unsprung_displacement", color: COLORS.x2 },
];

function frfData(defs, pinned) {
  const cur = [result.frf.frequency, ...defs.map((d) => result.frf[d.key])];
  const tables = [cur];
  const st = result.frf_stepped;
  if (st) tables.push([st.frequency, ...STEPPED.map((d) => st[d.key])]);
  if (pinned) {
    const p = state.pin.result.frf;
    tables.push([p.frequency, ...defs.map((d) => p[d.key] || p.frequency.map(() => null))]);
  }
  return tables.length === 1 ? cur : uPlot.join(tables);
}

function buildPlots() {
  const pinned = !!state.pin;
  for (const id of Object.keys(plots)) { plots[id].destroy(); delete plots[id]; }
  for (const P of TIME_PLOTS) {
    const el = $(P.id);
    el.innerHTML = "";
    plots[P.id] = new uPlot({
      title: `${P.title} [${P.unit}]`,
      width: plotWidth(el),
      height: 200,
      cursor: { sync: { key: "time", setSeries: false }, drag: { x: true, y: false } },
      scales: { x: { time: false } },
      axes: [{ label: "t [s]", size: 36 }, { size: 60, values: (u, v) => v.map((x) => fmt(x, 3)) }],
      series: timeSeries(P.defs, pinned),
      hooks: { draw: [markerHook] },
    }, timeData(P.defs, pinned), el);
  }
  const el = $("plot-frf");
  el.innerHTML = "";
  const defs = frfDefs();
  const series = [{ label: "f [Hz]", value: (u, v) => (v === null ? "-" : fmt(v, 4)) }];
  for (const d of defs) series.push({ label: d.label, stroke: d.color, width: LINE, scale: d.scale, spanGaps: true, value: (u, v) => fmt(v) });
  if (result.frf_stepped) for (const d of STEPPED) series.push({ label: d.label, stroke: d.color, width: 1, scale: "y", paths: () => null, points: { show: true, size: 7, stroke: d.color, fill: "#fff" }, value: (u, v) => fmt(v) });
  if (pinned) for (const d of defs) series.push({ label: d.label + " (pinned)", stroke: PIN, dash: [6, 4], width: LINE, scale: d.scale, spanGaps: true, value: (u, v) => fmt(v) });
  const axes = [{ label: "frequency [Hz]", size: 36 }, { label: "transmissibility [-]", size: 60, scale: "y", values: (u, v) => v.map((x) => fmt(x, 2)) }];
  if (defs.some((d) => d.scale === "acc")) axes.push({ side: 1, scale: "acc", label: "(m/s²)/m", size: 60, grid: { show: false }, values: (u, v) => v.map((x) => fmt(x, 2)) });
  plots["plot-frf"] = new uPlot({
    title: result.frf_stepped
      ? `Frequency response: the linear part (lines), the ${result.model.kind} model by stepped sine (dots); modes marked`
      : "Frequency response to road displacement (linear part), modes marked",
    width: plotWidth(el),
    height: 260,
    cursor: { drag: { x: true, y: false } },
    scales: { x: { time: false, distr: 3, range: (u, lo, hi) => [lo, hi] }, y: { distr: 3 }, acc: { distr: 3 } },
    axes,
    series,
    hooks: { draw: [modesHook] },
  }, frfData(defs, pinned), el);
  plotsHavePin = pinned;
  plotsHaveWeighted = !!result.frf.weighted_acceleration;
  plotsHaveStepped = !!result.frf_stepped;
}

function updatePlots() {
  const pinned = !!state.pin;
  if (plotsHavePin !== pinned || plotsHaveWeighted !== !!result.frf.weighted_acceleration || plotsHaveStepped !== !!result.frf_stepped || !plots["plot-frf"]) return buildPlots();
  for (const P of TIME_PLOTS) plots[P.id].setData(timeData(P.defs, pinned));
  plots["plot-frf"].setData(frfData(frfDefs(), pinned));
}

function resizePlots() {
  for (const [id, u] of Object.entries(plots)) {
    u.setSize({ width: plotWidth($(id)), height: u.height });
  }
}

function redrawMarkers() {
  for (const P of TIME_PLOTS) if (plots[P.id]) plots[P.id].redraw(false, false);
}

// ---------------------------------------------------------------- ride numbers

const RIDE_ROWS = [
  ["a_w (weighted r.m.s.)", "m/s²", (m) => m.comfort.a_w],
  ["comfort (ISO 2631-1)", "", (m) => m.comfort.reactions.map((r) => r.replace(/-/g, " ")).join(" / "), "text"],
  ["VDV", "m/s^1.75", (m) => m.comfort.vdv],
  ["crest factor", "-", (m) => m.comfort.crest_factor],
  ["MTVV", "m/s²", (m) => m.comfort.mtvv],
  ["dynamic load coefficient", "-", (m) => m.road_holding.dynamic_load_coefficient],
  ["peak dynamic load / static", "-", (m) => m.road_holding.dynamic_load_peak_ratio],
  ["least total tyre load", "N", (m) => m.road_holding.min_total_load],
  ["wheel lift-off", "s", (m) => m.road_holding.lift_off_time],
  ["lift-off intervals", "", (m) => m.road_holding.lift_off.length],
  ["suspension travel peak", "m", (m) => m.travel.peak],
  ["largest compression", "m", (m) => m.travel.max_compression],
  ["largest extension", "m", (m) => m.travel.max_extension],
];

function renderNumbers() {
  const body = document.querySelector("#ride tbody");
  body.innerHTML = "";
  const m = result.summary.metrics;
  const pm = state.pin ? state.pin.result.summary.metrics : null;
  document.querySelectorAll(".pinned-col").forEach((el) => { el.hidden = !pm; });
  const rows = RIDE_ROWS.map(([label, unit, get, kind]) => [label, unit, get, kind]);
  const modeRows = result.modes.map((md, i) => [`${md.name}: f_n, zeta`, "Hz, -", (r) => r.modes[i] ? `${fmt(r.modes[i].natural_frequency, 3)}, ${fmt(r.modes[i].damping_ratio, 3)}` : "-", "mode"]);
  for (const [label, unit, get, kind] of [...rows, ...modeRows]) {
    const tr = document.createElement("tr");
    const cell = (text, cls) => { const td = document.createElement("td"); td.textContent = text; if (cls) td.className = cls; tr.appendChild(td); return td; };
    cell(label);
    const value = (metrics, res) => (kind === "mode" ? get(res) : get(metrics));
    const show = (v) => (kind === "text" || kind === "mode" ? v : fmt(v));
    const cur = cell(show(value(m, result)), "num");
    cur.dataset.metric = label;
    if (pm) cell(show(value(pm, state.pin.result)), "num pinned-col");
    cell(unit, "unit");
    body.appendChild(tr);
  }
  drawComfortBar(m.comfort.a_w, pm ? pm.comfort.a_w : null);
}

// a_w on the comfort bands of ISO 2631-1 Annex C, on a log scale from 0.1 to 5 m/s^2.
function drawComfortBar(aw, pinned) {
  const c = $("comfort-bar");
  const ctx = c.getContext("2d");
  const W = c.width, H = c.height;
  ctx.clearRect(0, 0, W, H);
  const lo = Math.log(0.1), hi = Math.log(5);
  const X = (v) => ((Math.log(Math.min(5, Math.max(0.1, v))) - lo) / (hi - lo)) * (W - 20) + 10;
  const colors = ["#c6f6d5", "#fefcbf", "#feebc8", "#fbd38d", "#feb2b2", "#fc8181"];
  meta.comfort_bands.forEach((b, i) => {
    const y = 4 + (i % 2) * 9;
    ctx.fillStyle = colors[i];
    ctx.fillRect(X(Math.max(b.low, 0.1)), y, X(Math.min(b.high, 5)) - X(Math.max(b.low, 0.1)), 9);
  });
  ctx.fillStyle = "#4a5568";
  ctx.font = "10px sans-serif";
  for (const v of [0.1, 0.315, 0.63, 1, 1.6, 2.5, 5]) { ctx.fillText(String(v), X(v) - 8, 36); ctx.fillRect(X(v), 22, 1, 4); }
  const mark = (v, color, label, y) => {
    if (v === null || v === undefined) return;
    ctx.fillStyle = color;
    ctx.beginPath();
    ctx.moveTo(X(v), 23); ctx.lineTo(X(v) - 5, 31); ctx.lineTo(X(v) + 5, 31); ctx.fill();
    ctx.fillRect(X(v) - 1, 2, 2, 22);
    ctx.textAlign = X(v) > W - 110 ? "right" : "left";
    ctx.fillText(label, X(v) + (X(v) > W - 110 ? -6 : 6), y);
    ctx.textAlign = "left";
  };
  mark(aw, "#1a202c", "a_w " + fmt(aw, 3) + " m/s²" + (aw > 5 ? " (off the scale)" : ""), 47);
  mark(pinned, PIN, "pinned " + fmt(pinned, 3), 58);
}

// ---------------------------------------------------------------- animation

function sampleAt(res, name, t) {
  const time = res.time, x = res.signals[name];
  const n = time.length;
  if (t <= time[0]) return x[0];
  if (t >= time[n - 1]) return x[n - 1];
  const dt = time[1] - time[0];
  let i = Math.min(n - 2, Math.floor((t - time[0]) / dt));
  while (i > 0 && time[i] > t) i--;
  while (i < n - 2 && time[i + 1] < t) i++;
  const f = (t - time[i]) / (time[i + 1] - time[i]);
  return x[i] + f * (x[i + 1] - x[i]);
}

function span(res) {
  let m = 1e-6;
  for (const s of ["road", "sprung_displacement", "unsprung_displacement"]) for (const v of res.signals[s]) m = Math.max(m, Math.abs(v));
  return m;
}

function zigzag(ctx, x, y0, y1, w, n) {
  ctx.beginPath();
  ctx.moveTo(x, y0);
  const seg = (y1 - y0) / (n + 2);
  ctx.lineTo(x, y0 + seg);
  for (let i = 0; i < n; i++) ctx.lineTo(x + (i % 2 ? -w : w), y0 + seg * (i + 1.5));
  ctx.lineTo(x, y1 - seg);
  ctx.lineTo(x, y1);
  ctx.stroke();
}

function drawCar(ctx, res, t, cx, scale, ghost, label) {
  const r = sampleAt(res, "road", t), x1 = sampleAt(res, "sprung_displacement", t), x2 = sampleAt(res, "unsprung_displacement", t);
  const load = sampleAt(res, "tyre_load", t);
  const ground = 330, wheelR = 26;
  const yWheel = ground - 40 - wheelR - x2 * scale;
  const yBody = 120 - x1 * scale;
  const yRoad = ground - r * scale;
  const ink = ghost ? PIN : "#2d3748";
  ctx.save();
  ctx.globalAlpha = ghost ? 0.75 : 1;
  ctx.strokeStyle = ink;
  ctx.lineWidth = 2;
  // Tyre: a stiff spring from the contact patch to the wheel.
  const contact = yRoad;
  const bottom = yWheel + wheelR;
  ctx.strokeStyle = load <= 0 ? "#e53e3e" : ink;
  if (bottom < contact - 1) zigzag(ctx, cx, contact, bottom, 5, 4);
  else { ctx.beginPath(); ctx.moveTo(cx - 8, contact); ctx.lineTo(cx + 8, contact); ctx.stroke(); }
  // Wheel.
  ctx.strokeStyle = ink;
  ctx.fillStyle = ghost ? "rgba(213,63,140,0.15)" : "#4a5568";
  ctx.beginPath(); ctx.arc(cx, yWheel, wheelR, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
  ctx.fillStyle = "#e2e8f0";
  ctx.beginPath(); ctx.arc(cx, yWheel, 7, 0, 2 * Math.PI); ctx.fill();
  // Spring (left) and damper (right) between the wheel and the body.
  const top = yBody + 30, hub = yWheel - wheelR + 4;
  zigzag(ctx, cx - 22, hub, top, 9, 8);
  const mid = (top + hub) / 2;
  ctx.beginPath();
  ctx.moveTo(cx + 22, top); ctx.lineTo(cx + 22, mid - 6);
  ctx.moveTo(cx + 14, mid - 6); ctx.lineTo(cx + 30, mid - 6);
  ctx.moveTo(cx + 22, hub); ctx.lineTo(cx + 22, mid + 18);
  ctx.stroke();
  ctx.strokeRect(cx + 12, mid - 12, 20, 30);
  ctx.beginPath(); ctx.moveTo(cx - 22, hub); ctx.lineTo(cx + 22, hub); ctx.stroke();
  // Body.
  ctx.fillStyle = ghost ? "rgba(213,63,140,0.15)" : "#bee3f8";
  ctx.fillRect(cx - 50, yBody - 30, 100, 60);
  ctx.strokeRect(cx - 50, yBody - 30, 100, 60);
  ctx.fillStyle = ink;
  ctx.font = "12px sans-serif";
  ctx.textAlign = "center";
  ctx.fillText(label, cx, yBody - 36);
  ctx.fillText(`x1 ${fmt(x1, 3)} m`, cx, yBody + 4);
  ctx.fillText(`Fz ${fmt(load, 3)} N`, cx, ground + 38);
  ctx.restore();
}

function drawFrame(markers = true) {
  const c = $("car");
  const ctx = c.getContext("2d");
  ctx.clearRect(0, 0, c.width, c.height);
  if (!result) return;
  const t = anim.t;
  const res = [result, ...(state.pin ? [state.pin.result] : [])];
  const scale = 60 / Math.max(...res.map(span));
  // Each car's road, approaching from the right: r(t + tau), the car at tau = 0.
  const road = (res, cx, half) => {
    const ground = 330, pxPerS = 240;
    ctx.strokeStyle = "#718096";
    ctx.lineWidth = 2;
    ctx.beginPath();
    for (let px = cx - half; px <= cx + half; px += 3) {
      const y = ground - sampleAt(res, "road", Math.max(0, t + (px - cx) / pxPerS)) * scale;
      if (px === cx - half) ctx.moveTo(px, y); else ctx.lineTo(px, y);
    }
    ctx.stroke();
  };
  if (state.pin) {
    road(result, c.width * 0.27, c.width * 0.23);
    road(state.pin.result, c.width * 0.75, c.width * 0.23);
  } else {
    road(result, c.width / 2, c.width / 2);
  }
  if (state.pin) {
    drawCar(ctx, result, t, c.width * 0.27, scale, false, "current");
    drawCar(ctx, state.pin.result, t, c.width * 0.75, scale, true, "pinned");
  } else {
    drawCar(ctx, result, t, c.width / 2, scale, false, "current");
  }
  ctx.fillStyle = "#4a5568";
  ctx.font = "11px sans-serif";
  ctx.textAlign = "left";
  ctx.fillText(`displacements magnified: 60 px = ${fmt(60 / scale, 3)} m`, 6, 14);
  $("anim-time").textContent = `t = ${t.toFixed(3)} s`;
  const d = duration();
  $("scrub").value = d > 0 ? Math.round((t / d) * 1000) : 0;
  if (markers) redrawMarkers();
}

function setPlaying(on) {
  anim.playing = on;
  $("play").textContent = on ? "Pause" : "Play";
  anim.last = null;
  if (on) requestAnimationFrame(tick);
}

function tick(now) {
  if (!anim.playing) return;
  if (anim.last !== null && result) {
    anim.t += ((now - anim.last) / 1000) * anim.speed;
    if (anim.t > duration()) anim.t = 0;
  }
  anim.last = now;
  drawFrame();
  requestAnimationFrame(tick);
}

// ---------------------------------------------------------------- everything

function renderAll() {
  if (!result) return;
  if (anim.t > duration()) anim.t = 0;
  updatePlots();
  renderNumbers();
  // The plots were just drawn, with the time marker.
  drawFrame(false);
}

async function main() {
  try {
    meta = await (await fetch("/api/meta")).json();
  } catch (e) {
    status("cannot reach the qcar explore server: " + e);
    return;
  }
  readHash();
  buildAll();
  wireStatic();
  changed();
  if (state.pendingPin) { const p = state.pendingPin; state.pendingPin = null; await restorePin(p); }
}

main();
