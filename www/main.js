// The page glue: load the wasm, start the demo (one `App`), wire the side panel to its methods,
// keep the scene in the URL, and turn any failure into a visible message. Simulation and
// rendering live in Rust.
import init, { App } from "./pkg/panelnav.js";
import { refreshCirculation, wireTopology } from "./topology.js";
import { installLessons } from "./lessons.js";
import { installLessonScreens } from "./lesson.js";
import { installHelp } from "./help.js";
import { installLayout } from "./layout.js";
import { installRecording } from "./recording.js";
import { installView } from "./view.js";

// The running app; `pn` holds its methods under the names `window.panelnav` offers.
let app = null;
const METHODS = [
  "load_preset", "load_scenario_json", "scenario_json", "set_param", "set_paused", "is_paused",
  "step_once", "reset", "set_steps_per_frame", "legend", "set_layer", "toggle_layer",
  "trajectories_csv", "plot_data", "field_at", "gpu_bytes", "predicted_path",
  "obstacle_screen_position", "status", "recover", "set_obstacle_motion", "stop_obstacle",
  "select_obstacle", "set_formation_size",
  "set_field_parts", "field_parts", "stagnation_points", "topology_drawn", "set_obstacle_circulation",
  "circulation_readout",
  "set_ghost", "ghost_status", "ghost_path", "accuracy_error", "accuracy_curve", "accuracy_scene_panels",
  "view", "zoom", "zoom_in", "zoom_out", "zoom_fit", "probe", "probe_at", "particle_budget", "simulate_frame_ms",
  "apply_scene", "lesson_verdict", "lesson_edit", "describe", "describe_focus", "focus", "keys", "add_element",
  "set_element_strength", "elements", "set_particles_paused", "particles_paused", "layers_on", "fling_selected",
];
const pn = {};

const $ = (id) => document.getElementById(id);
const banner = (text) => { const el = $("error"); el.textContent = text; el.hidden = false; };
const note = (text) => { $("dragnote").textContent = text; };
window.addEventListener("error", (e) => banner(`panelnav error: ${e.message}`));
window.addEventListener("unhandledrejection", (e) => banner(`panelnav error: ${e.reason}`));

// Call an app method; a refusal shows in the note line. A call that crashed (a Rust panic
// surfaces as a WebAssembly.RuntimeError) is recovered from at once: the app restarts from the
// last scene that worked and the note says what failed.
const call = (f, ...args) => {
  try { f(...args); note(""); return true; } catch (err) {
    const recovered = err instanceof WebAssembly.RuntimeError ? app?.recover() : undefined;
    note(recovered ?? String(err?.message ?? err));
    return false;
  }
};

// --- scene <-> URL -------------------------------------------------------------------------
const HASH_KEY = "#s=";
let hashTimer = 0;
function saveToUrl() {
  // A lesson keeps its own address (#lesson=ID&step=K).
  if (document.body.classList.contains("lesson-mode")) return;
  clearTimeout(hashTimer);
  hashTimer = setTimeout(() => {
    // The address may have become a lesson's link since this write was scheduled (a click on a
    // lesson, a pasted link); replacing it then would lose the link before the page follows it.
    if (location.hash.startsWith("#lesson=") || document.body.classList.contains("lesson-mode")) return;
    try { history.replaceState(null, "", HASH_KEY + encodeURIComponent(pn.scenario_json(false))); } catch { /* not started */ }
  }, 150);
}
function sceneFromUrl() {
  return location.hash.startsWith(HASH_KEY) ? decodeURIComponent(location.hash.slice(HASH_KEY.length)) : null;
}

// --- parameter inputs ----------------------------------------------------------------------
const paramInputs = [...document.querySelectorAll("[data-path]")];
function valueAt(obj, path) {
  return path.replace(/\]/g, "").split(/[.[]/).reduce((o, k) => (o == null ? o : o[k]), obj);
}
function refreshInputs() {
  const sc = JSON.parse(pn.scenario_json(false));
  for (const el of paramInputs) {
    const v = valueAt(sc, el.dataset.path);
    el.disabled = v === undefined;
    if (v === undefined) continue;
    if (el.type === "checkbox") el.checked = !!v; else el.value = typeof v === "object" ? JSON.stringify(v) : v;
  }
  $("preset").value = [...$("preset").options].some((o) => o.value === sc.name) ? sc.name : "";
  $("formation-size").value = String(sc.robots.length);
  refreshMotion(sc);
}

// The Lab's layer boxes and field-part buttons, after a lesson changed them.
function refreshLab() {
  try {
    refreshInputs();
    const on = pn.layers_on();
    for (const el of document.querySelectorAll("#side [data-layer]")) el.checked = on.includes(el.dataset.layer);
    const parts = pn.field_parts();
    for (const el of document.querySelectorAll("input[name=parts]")) el.checked = el.value === parts;
  } catch (err) { note(String(err?.message ?? err)); }
}

// --- motion of the selected obstacle -------------------------------------------------------
let shownSelection = null;
function refreshMotion(sc, selected = shownSelection) {
  shownSelection = selected;
  const o = selected == null ? undefined : sc.obstacles[selected];
  $("motion-selected").textContent = o ? `obstacle ${selected}${o.motion ? "" : " (still)"}` : "none (click an obstacle)";
  const v = o?.motion?.velocity ?? [0, 0];
  $("motion-vx").value = String(v[0]); $("motion-vy").value = String(v[1]);
  $("motion-spin").value = String(o?.motion?.angular_velocity ?? 0);
}
for (const el of paramInputs) {
  el.addEventListener("change", () => {
    const raw = el.type === "checkbox" ? String(el.checked) : el.dataset.json === "string" ? JSON.stringify(el.value) : el.value;
    if (call(pn.set_param, el.dataset.path, raw)) saveToUrl();
    refreshInputs();
  });
}

// --- live plot -----------------------------------------------------------------------------
const COLORS = ["#3aa0ff", "#5cd07a", "#c890ff", "#ffb020"];
function drawPlot() {
  const cv = $("plot"), g = cv.getContext("2d");
  const d = JSON.parse(pn.plot_data());
  g.clearRect(0, 0, cv.width, cv.height);
  g.font = "12px system-ui, sans-serif";
  const L = 40, R = 8, T = 8, B = 22, W = cv.width - L - R, H = cv.height - T - B;
  const tMax = Math.max(1, d.t.at(-1) ?? 1);
  const yMax = Math.max(0.1, ...d.series.flatMap((s) => [s.desired, ...s.values])) * 1.15;
  const X = (t) => L + (t / tMax) * W, Y = (v) => T + H - (v / yMax) * H;
  g.strokeStyle = "#39414f"; g.fillStyle = "#9aa3b2"; g.lineWidth = 1;
  g.strokeRect(L, T, W, H);
  for (let k = 0; k <= 4; k++) { const v = (yMax * k) / 4; g.fillText(v.toFixed(2), 2, Y(v) + 4); }
  g.fillText(`${tMax.toFixed(0)} s`, L + W - 30, T + H + 16);
  g.fillText("m", 2, T + 10);
  d.series.forEach((s, k) => {
    g.strokeStyle = COLORS[k % COLORS.length];
    g.setLineDash([5, 4]); g.beginPath(); g.moveTo(X(0), Y(s.desired)); g.lineTo(X(tMax), Y(s.desired)); g.stroke();
    g.setLineDash([]); g.beginPath();
    s.values.forEach((v, i) => (i ? g.lineTo(X(d.t[i]), Y(v)) : g.moveTo(X(d.t[i]), Y(v))));
    g.stroke();
    g.fillStyle = COLORS[k % COLORS.length]; g.fillText(s.label, L + 8 + 40 * k, T + 14);
  });
  if (!d.series.length) { g.fillStyle = "#9aa3b2"; g.fillText("one robot: no formation", L + 10, T + 20); }
  // Leader speed on its own scale (right edge), in grey.
  const vMax = Math.max(1e-3, ...d.speed) * 1.15;
  g.strokeStyle = "#8a93a3"; g.setLineDash([]); g.beginPath();
  d.speed.forEach((v, i) => { const y = T + H - (v / vMax) * H; i ? g.lineTo(X(d.t[i]), y) : g.moveTo(X(d.t[i]), y); });
  g.stroke();
  g.fillStyle = "#8a93a3"; g.fillText(`leader speed (max ${(vMax / 1.15 * 100).toFixed(1)} cm/s)`, L + W - 190, T + 14);
}

// --- colour legend -------------------------------------------------------------------------
function ticks(el, marks) {
  el.replaceChildren(...marks.map(([pos, text]) => {
    const span = document.createElement("span");
    span.style.left = `${(100 * pos).toFixed(1)}%`;
    span.textContent = text;
    return span;
  }));
}
function drawLegend() {
  const l = JSON.parse(pn.legend());
  // The composite pass colours sqrt(speed / max): a tick at speed v sits at sqrt(v / max).
  const m = l.speed_max_mps, fmt = (v) => (v >= 1 ? v.toFixed(1) : v.toPrecision(2));
  ticks($("speed-ticks"), [[0, "0"], [0.25, fmt(m / 16)], [0.5, fmt(m / 4)], [1, fmt(m)]]);
  $("panel-quantity").textContent = `Panels: ${l.panel_quantity}`;
  const s = l.panel_max_abs;
  ticks($("strength-ticks"), [[0, (-s).toPrecision(2)], [0.5, "0"], [1, s.toPrecision(2)]]);
  $("particles").textContent = l.particles;
}

// --- files ---------------------------------------------------------------------------------
function download(name, blob) {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob); a.download = name; a.click();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

async function main() {
  await init({ module_or_path: new URL("./pkg/panelnav_bg.wasm", import.meta.url) });
  const preset = new URLSearchParams(location.search).get("preset") ?? undefined;
  app = await App.start(preset);
  for (const name of METHODS) pn[name] = (...args) => app[name](...args);
  pn.preset_names = () => App.preset_names();
  $("loading").hidden = true;
  const shared = sceneFromUrl();
  if (shared && !call(pn.load_scenario_json, shared)) banner(`the scene in this link could not be loaded: ${$("dragnote").textContent}`);

  const select = $("preset");
  select.append(new Option("(edited)", ""));
  for (const name of pn.preset_names()) select.append(new Option(name, name));
  select.addEventListener("change", () => { if (select.value && call(pn.load_preset, select.value)) { refreshInputs(); saveToUrl(); } });
  $("play").addEventListener("click", () => { pn.set_paused(!pn.is_paused()); });
  $("step").addEventListener("click", () => { pn.set_paused(true); call(pn.step_once); });
  $("reset").addEventListener("click", () => call(pn.reset));
  $("speed").addEventListener("change", (e) => pn.set_steps_per_frame(Number(e.target.value)));
  for (const el of document.querySelectorAll("[data-layer]")) el.addEventListener("change", () => call(pn.set_layer, el.dataset.layer, el.checked));
  $("export").addEventListener("click", () => download("panelnav-scenario.json", new Blob([pn.scenario_json(true)], { type: "application/json" })));
  $("csv").addEventListener("click", () => download("panelnav-trajectories.csv", new Blob([pn.trajectories_csv()], { type: "text/csv" })));
  // Read the canvas in the frame after the demo drew it, while its contents are still current.
  $("png").addEventListener("click", () => requestAnimationFrame(() => $("view").toBlob((b) => b ? download("panelnav.png", b) : note("the browser did not return the canvas image"))));
  $("import").addEventListener("change", async (e) => {
    const file = e.target.files?.[0];
    if (!file) return;
    if (call(pn.load_scenario_json, await file.text())) { refreshInputs(); saveToUrl(); }
    e.target.value = "";
  });
  const canvas = $("view");
  for (const ev of ["pointerup", "wheel", "dblclick", "contextmenu"]) canvas.addEventListener(ev, saveToUrl);
  // A fling changes the picked obstacle's motion: show it.
  canvas.addEventListener("pointerup", () => {
    try { refreshMotion(JSON.parse(pn.scenario_json(false)), JSON.parse(pn.status()).selected); } catch (err) { note(String(err?.message ?? err)); }
  });
  window.addEventListener("keydown", (e) => { if (["Delete", "Backspace", "q", "e"].includes(e.key)) saveToUrl(); });
  canvas.addEventListener("pointermove", (e) => {
    const f = pn.field_at(e.offsetX, e.offsetY);
    if (f) $("probe").textContent = `(${f[0].toFixed(2)}, ${f[1].toFixed(2)}) m   u ${f[2].toFixed(3)}  v ${f[3].toFixed(3)} m/s   psi ${f[4].toFixed(3)} m²/s`;
  });
  $("panel-toggle").addEventListener("click", (e) => {
    const collapsed = $("side").classList.toggle("collapsed");
    e.target.setAttribute("aria-expanded", String(!collapsed));
  });
  $("motion-set").addEventListener("click", () => {
    const num = (id) => Number($(id).value);
    if (call(pn.set_obstacle_motion, num("motion-vx"), num("motion-vy"), num("motion-spin"))) saveToUrl();
    refreshMotion(JSON.parse(pn.scenario_json(false)));
  });
  $("motion-stop").addEventListener("click", () => {
    if (call(pn.stop_obstacle)) saveToUrl();
    refreshMotion(JSON.parse(pn.scenario_json(false)));
  });
  $("formation-size").addEventListener("change", (e) => {
    if (call(pn.set_formation_size, Number(e.target.value))) saveToUrl();
    refreshInputs();
  });
  $("legend-toggle").addEventListener("change", (e) => { $("legend").hidden = !e.target.checked; });
  setInterval(() => {
    try {
      const st = JSON.parse(pn.status());
      $("play").textContent = st.paused ? "Play" : "Pause";
      if ([...$("speed").options].some((o) => Number(o.value) === st.steps_per_frame)) $("speed").value = String(st.steps_per_frame);
      if (st.selected !== shownSelection) refreshMotion(JSON.parse(pn.scenario_json(false)), st.selected);
      refreshCirculation(pn, st.selected ?? null);
      drawPlot(); drawLegend();
    } catch (err) { note(app?.recover() ?? String(err?.message ?? err)); }
  }, 400);
  wireTopology(pn, call, saveToUrl, () => JSON.parse(pn.status()).selected ?? null);
  drawLegend();
  refreshInputs();
  // The lesson screens set the page's mode before the address is first written.
  const screens = installLessonScreens(pn, { call, note, refreshLab: () => refreshLab() });
  saveToUrl();
  const lessons = installLessons(pn, $, call, note);
  installView(pn, $);
  installHelp(pn, $);
  // A small handle for tests and guided tours.
  window.panelnav = { ...pn, obstacleScreenPosition: (k) => pn.obstacle_screen_position(k), ...lessons, ...screens };
  installLayout(app, $);
  installRecording($, () => JSON.parse(pn.scenario_json(false)).name);
}

main().catch((err) => {
  $("loading").hidden = true;
  banner(`panelnav could not start: ${err?.message ?? err}`);
});
