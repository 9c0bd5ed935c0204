// The View controls (zoom buttons; Rust writes the zoom level) and the velocity probe's arrows
// and read-out.
// The gestures themselves (pan, pinch, wheel, the press held still that starts the probe) run
// in Rust (src/web/navigate.rs); this draws what `probe()` returns on a 2-D canvas over the
// view, every animation frame.

// Arrow colours: total, then the parts chained tip to tail so that they visibly add up to it.
const PARTS = [["freestream", "#5aa9ff"], ["sink", "#5cd07a"], ["panels", "#ffa640"]];
const TOTAL = "#ffffff";
// The freestream arrow is this long (CSS px); no arrow is longer than MAX_ARROW_PX.
const FREESTREAM_PX = 60, MAX_ARROW_PX = 240;

function arrow(g, x0, y0, x1, y1, color) {
  const dx = x1 - x0, dy = y1 - y0, len = Math.hypot(dx, dy);
  g.strokeStyle = color; g.fillStyle = color; g.lineWidth = 2.5;
  g.beginPath(); g.moveTo(x0, y0); g.lineTo(x1, y1); g.stroke();
  if (len < 2) return;
  const ux = dx / len, uy = dy / len, h = Math.min(10, len / 2);
  g.beginPath(); g.moveTo(x1, y1);
  g.lineTo(x1 - h * ux + 0.5 * h * uy, y1 - h * uy - 0.5 * h * ux);
  g.lineTo(x1 - h * ux - 0.5 * h * uy, y1 - h * uy + 0.5 * h * ux);
  g.closePath(); g.fill();
}

const fmt = (v) => (v >= 0 ? " " : "") + v.toFixed(4);

function drawProbe(cv, out, p) {
  const dpr = window.devicePixelRatio || 1;
  const w = Math.round(cv.clientWidth * dpr), h = Math.round(cv.clientHeight * dpr);
  if (cv.width !== w || cv.height !== h) { cv.width = w; cv.height = h; }
  const g = cv.getContext("2d");
  g.setTransform(1, 0, 0, 1, 0, 0);
  g.clearRect(0, 0, w, h);
  if (!p) return;
  g.setTransform(dpr, 0, 0, dpr, 0, 0);
  const fs = Math.hypot(...p.freestream);
  const longest = Math.max(fs, ...PARTS.map(([k]) => Math.hypot(...p[k])), Math.hypot(...p.total), 1e-9);
  // Freestream at FREESTREAM_PX unless that makes some arrow longer than MAX_ARROW_PX.
  const pxPerMps = Math.min(fs > 1e-9 ? FREESTREAM_PX / fs : Infinity, MAX_ARROW_PX / longest);
  const [x, y] = p.css;
  // World y points up, CSS y down.
  const to = (x0, y0, v) => [x0 + v[0] * pxPerMps, y0 - v[1] * pxPerMps];
  let [cx, cy] = [x, y];
  for (const [k, color] of PARTS) {
    const [nx, ny] = to(cx, cy, p[k]);
    arrow(g, cx, cy, nx, ny, color);
    [cx, cy] = [nx, ny];
  }
  const [tx, ty] = to(x, y, p.total);
  arrow(g, x, y, tx, ty, TOTAL);
  g.fillStyle = TOTAL; g.beginPath(); g.arc(x, y, 3, 0, 2 * Math.PI); g.fill();
  out.textContent = [
    `probe at (${p.world[0].toFixed(3)}, ${p.world[1].toFixed(3)}) m     u (m/s)   v (m/s)`,
    ...[["total", p.total], ...PARTS.map(([k]) => [k, p[k]])].map(([k, v]) => `${k.padEnd(11)} ${fmt(v[0])}  ${fmt(v[1])}`),
  ].join("\n");
}

// Wire the View fieldset and start the probe's drawing loop.
export function installView(pn, $) {
  $("zoom-in").addEventListener("click", () => pn.zoom_in());
  $("zoom-out").addEventListener("click", () => pn.zoom_out());
  $("zoom-fit").addEventListener("click", () => pn.zoom_fit());
  const cv = $("probe-arrows"), out = $("probe-parts");
  let wasShown = false;
  const tick = () => {
    requestAnimationFrame(tick);
    let p = null;
    try { const s = pn.probe(); p = s ? JSON.parse(s) : null; } catch { p = null; }
    // The read-out keeps the last probe's numbers after release; the arrows go.
    if (p) out.hidden = false;
    if (p || wasShown) drawProbe(cv, out, p);
    wasShown = !!p;
  };
  requestAnimationFrame(tick);
}
