// Thin loader: fetch the wasm module, start the demo, and turn any failure into a visible message.
import init, { start, obstacle_screen_position } from "./pkg/panelnav.js";

const banner = (text) => {
  const el = document.getElementById("error");
  el.textContent = text;
  el.hidden = false;
};

window.addEventListener("error", (e) => banner(`panelnav error: ${e.message}`));
window.addEventListener("unhandledrejection", (e) => banner(`panelnav error: ${e.reason}`));

try {
  await init({ module_or_path: new URL("./pkg/panelnav_bg.wasm", import.meta.url) });
  const preset = new URLSearchParams(location.search).get("preset") ?? undefined;
  await start(preset);
  // A small handle for tests and guided tours.
  window.panelnav = { obstacleScreenPosition: (k) => obstacle_screen_position(k) };
  document.getElementById("loading").hidden = true;
} catch (err) {
  document.getElementById("loading").hidden = true;
  banner(`panelnav could not start: ${err?.message ?? err}`);
}
