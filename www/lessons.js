// The teaching panels: the planner comparison (an APF ghost leader on the same scene) and the
// accuracy lesson (each panel method against the exact flow past a cylinder, with a log-log
// plot of the error against the panel count). Numbers come from the app; this draws them.

const LESSON_COLORS = { "linear-vortex": "#5cd07a", "source-vortex": "#3aa0ff", "lumped-vortex": "#ffb020" };

// A log-log plot of every method's max error against N, on the canvas `cv`.
export function drawAccuracy(cv, curve, current) {
  const g = cv.getContext("2d");
  g.clearRect(0, 0, cv.width, cv.height);
  g.font = "12px system-ui, sans-serif";
  const L = 52, R = 10, T = 10, B = 34, W = cv.width - L - R, H = cv.height - T - B;
  const ns = curve.methods.flatMap((m) => m.n), errs = curve.methods.flatMap((m) => m.max_error).filter((e) => e > 0);
  const x0 = Math.log10(Math.min(...ns)), x1 = Math.log10(Math.max(...ns));
  const y0 = Math.floor(Math.log10(Math.min(...errs))), y1 = Math.ceil(Math.log10(Math.max(...errs)));
  const X = (n) => L + ((Math.log10(n) - x0) / Math.max(1e-9, x1 - x0)) * W;
  const Y = (e) => T + H - ((Math.log10(e) - y0) / Math.max(1e-9, y1 - y0)) * H;
  g.strokeStyle = "#39414f"; g.fillStyle = "#9aa3b2"; g.lineWidth = 1;
  g.strokeRect(L, T, W, H);
  for (let k = y0; k <= y1; k++) {
    g.beginPath(); g.moveTo(L, Y(10 ** k)); g.lineTo(L + W, Y(10 ** k)); g.stroke();
    g.fillText(`1e${k}`, 4, Y(10 ** k) + 4);
  }
  for (const n of curve.methods[0]?.n ?? []) g.fillText(String(n), X(n) - 8, T + H + 14);
  g.fillText("panels N (log)", L + W / 2 - 40, T + H + 28);
  g.fillText("max |v - v_exact| / U", L + 6, T + H - 6);
  curve.methods.forEach((m, k) => {
    const c = LESSON_COLORS[m.name] ?? "#c890ff";
    g.strokeStyle = c; g.fillStyle = c; g.lineWidth = 2; g.beginPath();
    m.n.forEach((n, i) => (i ? g.lineTo(X(n), Y(m.max_error[i])) : g.moveTo(X(n), Y(m.max_error[i]))));
    g.stroke();
    m.n.forEach((n, i) => { g.beginPath(); g.arc(X(n), Y(m.max_error[i]), 2.5, 0, 2 * Math.PI); g.fill(); });
    g.fillText(m.name, L + W - 100, T + 16 + 15 * k);
  });
  if (current && current.max_error > 0 && current.n >= Math.min(...ns) && current.n <= Math.max(...ns)) {
    g.strokeStyle = "#ffffff"; g.lineWidth = 1.5; g.beginPath();
    g.arc(X(current.n), Y(current.max_error), 5, 0, 2 * Math.PI); g.stroke();
  }
}

// Wire the two lesson panels to the app's methods (`pn`); `call` reports refusals in the note.
export function installLessons(pn, $, call, note) {
  // --- planner comparison ---
  const toggle = $("ghost-toggle");
  toggle.addEventListener("change", () => { call(pn.set_ghost, toggle.checked); });
  // The ghost may be switched from elsewhere (window.panelnav): keep the box in step.
  setInterval(() => { try { toggle.checked = pn.ghost_status() !== "null"; } catch { /* busy */ } }, 500);
  $("ghost-utrap").addEventListener("click", () => {
    $("preset").value = "u-trap";
    $("preset").dispatchEvent(new Event("change"));
    toggle.checked = true;
    call(pn.set_ghost, true);
  });

  // --- accuracy lesson ---
  let curve = null, current = null;
  const show = () => {
    const n = Number($("accuracy-n").value);
    const out = $("accuracy-error");
    try {
      const t0 = performance.now();
      current = JSON.parse(pn.accuracy_error(n));
      const ms = performance.now() - t0;
      out.textContent = `${current.max_error.toExponential(2)} of U (N = ${current.n}, ${current.method})`;
      out.dataset.error = String(current.max_error);
      out.dataset.n = String(current.n);
      $("accuracy-note").textContent = `one solve and 360 ring points: ${ms.toFixed(1)} ms`;
    } catch (err) {
      current = null;
      out.textContent = "-"; delete out.dataset.error;
      $("accuracy-note").textContent = String(err?.message ?? err);
    }
    if (curve) drawAccuracy($("accuracy-plot"), curve, current);
  };
  const compute = () => {
    try {
      const t0 = performance.now();
      curve = JSON.parse(pn.accuracy_curve());
      const ms = performance.now() - t0;
      $("accuracy-plot").dataset.ms = ms.toFixed(1);
      $("accuracy-curve-ms").textContent = `${curve.methods.length} methods x ${curve.methods[0].n.length} panel counts in ${ms.toFixed(0)} ms; ring r = ${curve.ring_radius_m.toFixed(3)} m`;
      drawAccuracy($("accuracy-plot"), curve, current);
    } catch (err) { curve = null; note(String(err?.message ?? err)); }
  };
  $("accuracy-n").addEventListener("change", show);
  // Another method or scene: the read-out shown follows (main.js has applied the change).
  for (const el of [document.querySelector('[data-path="flow.method"]'), $("preset")]) {
    el?.addEventListener("change", () => { if ($("accuracy-error").dataset.error) show(); });
  }
  $("accuracy-compute").addEventListener("click", () => { show(); compute(); });
  $("accuracy-cylinder").addEventListener("click", () => {
    $("preset").value = "cylinder";
    $("preset").dispatchEvent(new Event("change"));
    try { $("accuracy-n").value = String(pn.accuracy_scene_panels()); } catch { /* no cylinder */ }
    show(); compute();
  });
  return { showAccuracy: show, computeAccuracy: compute };
}
