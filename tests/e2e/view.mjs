import { frames as waitFrames } from "./wait.mjs";

// Pan, zoom, the velocity probe and the particle budget (issue 15, items 6 and 8).
// Called from browser.mjs as checkView(page, ctx) with ctx = { check, decodePng, changedFraction, mode }.

const width = (v) => v[2] - v[0];
const height = (v) => v[3] - v[1];

export async function checkView(page, { check, decodePng, changedFraction, mode }) {
  const t0 = Date.now();
  const canvas = await page.$("#view");
  const box = await canvas.boundingBox();
  const shot = async () => decodePng(await canvas.screenshot());
  const view = () => page.evaluate(() => Array.from(window.panelnav.view()));
  // Two animation frames: the camera's change has been drawn and mapped through.
  const frames = () => waitFrames(page, 2);
  // browser.mjs has just loaded paper-fig4.
  await page.evaluate(() => { window.panelnav.zoom_fit(); window.panelnav.set_paused(true); });
  await frames();
  const v0 = await view();
  // A point left of the arena (the canvas is wider than the arena's aspect): empty space.
  const empty = { x: box.x + 12, y: box.y + box.height / 2 };
  const inArena = await page.evaluate(([x, y]) => {
    const w = Array.from(window.panelnav.field_at(x, y));
    return w[0] > 0 && w[0] < 2.4;
  }, [12, box.height / 2]);
  check(!inArena, `the probe point lies outside the arena (empty space)`);

  // Zoom in with the button: the view shrinks and the picture changes.
  const before = await shot();
  await page.click("#zoom-in");
  await frames();
  const v1 = await view();
  const after = await shot();
  const zoomChange = changedFraction(before, after);
  check(Math.abs(width(v0) / width(v1) - 1.5) < 1e-6 && Math.abs(height(v0) / height(v1) - 1.5) < 1e-6,
    `Zoom in shrinks the view 1.5 times (${width(v0).toFixed(3)} x ${height(v0).toFixed(3)} -> ${width(v1).toFixed(3)} x ${height(v1).toFixed(3)} m)`);
  check(zoomChange > 0.1, `zooming in changes the picture (${(zoomChange * 100).toFixed(1)} % of pixels)`);
  const zoomedText = await page.textContent("#zoom-level");
  check(zoomedText.startsWith("1.50"), `the zoom level read-out says 1.50x (${zoomedText})`);

  // Fit restores the initial view exactly.
  await page.click("#zoom-fit");
  await frames();
  const vFit = await view();
  check(vFit.every((x, k) => Math.abs(x - v0[k]) < 1e-9), `Fit restores the initial view (${vFit.map((x) => x.toFixed(3))})`);

  // The wheel zooms about the pointer: the world point under it stays put.
  const p0 = await page.evaluate((o) => Array.from(window.panelnav.obstacleScreenPosition(0)), null);
  const w0 = await page.evaluate(([x, y]) => Array.from(window.panelnav.field_at(x, y)).slice(0, 2), p0);
  await page.mouse.move(box.x + p0[0], box.y + p0[1]);
  await page.mouse.wheel(0, -300);
  await frames();
  const v2 = await view();
  const w1 = await page.evaluate(([x, y]) => Array.from(window.panelnav.field_at(x, y)).slice(0, 2), p0);
  check(width(v2) < width(v0) * 0.8, `the wheel zooms in (${width(v0).toFixed(3)} -> ${width(v2).toFixed(3)} m wide)`);
  // The wheel event's position is whole CSS pixels: the anchor may sit half a pixel away.
  check(Math.hypot(w1[0] - w0[0], w1[1] - w0[1]) < width(v0) / box.width, `the wheel zooms about the pointer (world point ${w0.map((x) => x.toFixed(4))} -> ${w1.map((x) => x.toFixed(4))})`);

  // Picking in the zoomed view: dragging obstacle 0 moves it by the drag times the zoomed scale.
  const p1 = await page.evaluate(() => Array.from(window.panelnav.obstacleScreenPosition(0)));
  check(Math.hypot(p1[0] - p0[0], p1[1] - p0[1]) < 2, `obstacle 0 stays under the pointer while zooming (${p0.map((x) => x.toFixed(1))} -> ${p1.map((x) => x.toFixed(1))} px)`);
  const centroid = () => page.evaluate(() => {
    const poly = JSON.parse(window.panelnav.scenario_json(false)).obstacles[0].polygon;
    return [poly.reduce((s, p) => s + p[0], 0) / poly.length, poly.reduce((s, p) => s + p[1], 0) / poly.length];
  });
  const c0 = await centroid();
  await page.mouse.move(box.x + p1[0], box.y + p1[1]);
  await page.mouse.down();
  for (let k = 1; k <= 4; k++) { await page.mouse.move(box.x + p1[0] + 10 * k, box.y + p1[1]); await page.waitForTimeout(40); }
  await page.mouse.up();
  await frames();
  const c1 = await centroid();
  const mPerCss = width(v2) / box.width;
  const expectedM = 40 * mPerCss;
  check(Math.abs(c1[0] - c0[0] - expectedM) < 0.2 * expectedM && Math.abs(c1[1] - c0[1]) < 0.2 * expectedM,
    `a 40 px drag in the zoomed view moves obstacle 0 by ${(c1[0] - c0[0]).toFixed(4)} m (expected ${expectedM.toFixed(4)} m)`);
  const vAfterDrag = await view();
  check(vAfterDrag.every((x, k) => Math.abs(x - v2[k]) < 1e-9), "dragging an obstacle does not pan the view");

  // A drag on empty space pans: the view moves by the drag, its size stays.
  await page.evaluate(() => window.panelnav.zoom_fit());
  await frames();
  // Dispatched in the page with their own time stamps: on a slow software renderer a round
  // trip per mouse event would hold the press still past the probe's hold time.
  await page.evaluate(([x, y]) => {
    const cv = document.getElementById("view"), r = cv.getBoundingClientRect();
    const fire = (type, dx, dy) => cv.dispatchEvent(new PointerEvent(type, {
      bubbles: true, cancelable: true, pointerId: 7, isPrimary: true, buttons: type === "pointerup" ? 0 : 1,
      clientX: r.left + x + dx, clientY: r.top + y + dy,
    }));
    fire("pointerdown", 0, 0);
    for (let k = 1; k <= 5; k++) fire("pointermove", 20 * k, 8 * k);
    fire("pointerup", 100, 40);
  }, [12, Math.round(box.height / 2)]);
  await frames();
  const vPan = await view();
  const mPerCssFit = width(v0) / box.width;
  check(Math.abs(width(vPan) - width(v0)) < 1e-9 && Math.abs((v0[0] - vPan[0]) - 100 * mPerCssFit) < 0.05 * 100 * mPerCssFit
    && Math.abs((vPan[1] - v0[1]) - 40 * mPerCssFit) < 0.05 * 40 * mPerCssFit,
    `a drag on empty space pans the view (x min ${v0[0].toFixed(3)} -> ${vPan[0].toFixed(3)}, y min ${v0[1].toFixed(3)} -> ${vPan[1].toFixed(3)} m)`);
  await page.keyboard.press("0");
  await frames();
  const vKey = await view();
  check(vKey.every((x, k) => Math.abs(x - v0[k]) < 1e-9), "the 0 key fits the arena again");

  // The probe: a press held still on empty space shows the velocity and its parts.
  await page.mouse.move(empty.x, empty.y);
  await page.mouse.down();
  await page.waitForTimeout(350);
  await frames();
  const probe = await page.evaluate(() => JSON.parse(window.panelnav.probe() ?? "null"));
  const text = await page.textContent("#probe-parts");
  const arrows = await page.evaluate(() => {
    const cv = document.getElementById("probe-arrows"), g = cv.getContext("2d");
    const d = g.getImageData(0, 0, cv.width, cv.height).data;
    let lit = 0;
    for (let i = 3; i < d.length; i += 4) if (d[i] > 0) lit++;
    return lit;
  });
  await page.mouse.up();
  await frames();
  const vProbe = await view();
  check(probe !== null, `holding still on empty space shows the probe (${JSON.stringify(probe?.world)})`);
  if (probe) {
    const sum = [0, 1].map((k) => probe.freestream[k] + probe.sink[k] + probe.panels[k]);
    check(Math.hypot(sum[0] - probe.total[0], sum[1] - probe.total[1]) < 1e-9 && Math.hypot(...probe.total) > 1e-4,
      `the probe's parts sum to the total (${sum.map((x) => x.toFixed(5))} vs ${probe.total.map((x) => x.toFixed(5))} m/s)`);
  }
  const rows = Object.fromEntries(text.split("\n").slice(1).map((l) => { const f = l.trim().split(/\s+/); return [f[0], [Number(f[1]), Number(f[2])]]; }));
  const ok = ["total", "freestream", "sink", "panels"].every((k) => rows[k]?.every(Number.isFinite));
  check(ok && [0, 1].every((k) => Math.abs(rows.freestream[k] + rows.sink[k] + rows.panels[k] - rows.total[k]) < 3e-4),
    `the probe read-out's parts add up to its total (${text.replace(/\n/g, " | ")})`);
  check(arrows > 50, `the probe draws its arrows on the canvas (${arrows} pixels)`);
  check(vProbe.every((x, k) => Math.abs(x - v0[k]) < 1e-9), "holding still does not pan the view");
  const gone = await page.evaluate(() => window.panelnav.probe());
  check(gone == null, "the probe ends when the press ends");

  // The particle budget reacts to frame times (fed through the test hook in one task, so that
  // no real frame lands in between): fast frames grow it, slow frames shrink it.
  const budget = await page.evaluate(() => {
    const pn = window.panelnav;
    const start = pn.particle_budget();
    const grown = pn.simulate_frame_ms(5, 360);
    const shrunk = pn.simulate_frame_ms(100, 60);
    return { start, grown, shrunk };
  });
  check(budget.grown > budget.start && budget.shrunk < budget.grown,
    `the particle budget grows after fast frames and falls after slow ones (${budget.start} -> ${budget.grown} -> ${budget.shrunk})`);
  const drawn = await page.evaluate(() => new Promise((ok) => requestAnimationFrame(() => requestAnimationFrame(() => {
    ok({ budget: window.panelnav.particle_budget(), legend: JSON.parse(window.panelnav.legend()).particles, shown: document.getElementById("particle-count").textContent });
  }))));
  check(drawn.legend.startsWith(`${drawn.budget} of 262144`) && drawn.shown === String(drawn.budget),
    `the renderer runs the budget's particles (${drawn.legend}; read-out ${drawn.shown})`);
  console.log(`info [${mode}] particle budget on this renderer: ${drawn.budget} (before the hook: ${budget.start}); view checks took ${((Date.now() - t0) / 1000).toFixed(1)} s`);
  await page.evaluate(() => { window.panelnav.zoom_fit(); window.panelnav.set_paused(false); });
}
