// The teaching panels in the page: the planner comparison (an APF ghost in the u-trap stalls
// inside the trap while the flow leader goes on) and the accuracy lesson (the error read-out
// falls when N doubles; the plotted curves of three methods fall with N).
import { writeFileSync } from "node:fs";

export async function checkLessons(page, ctx) {
  const { check, mode, outDir } = ctx;
  const t0 = Date.now();
  // --- planner comparison: u-trap with the ghost, at the fastest time scale ---
  await page.evaluate(() => {
    window.panelnav.load_preset("u-trap");
    window.panelnav.set_ghost(true);
  });
  // The read-out is written by the next frame, and the ghost's path grows as frames step it.
  await page.waitForFunction(() => document.getElementById("ghost-status")?.textContent.startsWith("APF: ")
    && window.panelnav.ghost_path().length > 2, null, { timeout: 60_000, polling: "raf" }).catch(() => {});
  const shown = await page.textContent("#ghost-status");
  check(shown.startsWith("APF: "), `the ghost read-out is shown (${shown})`);
  const path0 = (await page.evaluate(() => window.panelnav.ghost_path())).length / 2;
  check(path0 > 1, `the ghost has a path (${path0} points)`);
  // The APF run stalls after 40 s of simulated time (800 steps). Stepped here while paused,
  // in one call: the frame rate of a software renderer on a loaded machine does not bound it.
  const stalled = await page.evaluate(() => {
    const pn = window.panelnav;
    pn.set_paused(true);
    const t0 = performance.now();
    let g = JSON.parse(pn.ghost_status());
    for (let k = 0; k < 2000 && g?.state === "running"; k++) {
      pn.step_once();
      if (k % 20 === 19) g = JSON.parse(pn.ghost_status());
    }
    g = JSON.parse(pn.ghost_status());
    return g?.state === "stalled" ? { g, main: JSON.parse(pn.status()), ms: performance.now() - t0 } : null;
  });
  check(!!stalled, `the APF ghost stalls in the u-trap${stalled ? ` (at ${stalled.g.time_s.toFixed(1)} s sim time, stepped in ${(stalled.ms / 1000).toFixed(1)} s)` : ""}`);
  if (stalled) {
    const [x, y] = stalled.g.stalled_at;
    check(x > 0.8 && x < 1.6 && y < 1.9, `it stalls in the trap's mouth, between its arms (${x.toFixed(2)}, ${y.toFixed(2)})`);
    check(stalled.g.path_points > 20, `the ghost's path is drawn from ${stalled.g.path_points} points`);
    // In lockstep up to the stall; the loop looks every 20 steps (1 s) and the flow run goes on.
    const lead = stalled.main.sim_time_s - stalled.g.time_s;
    check(stalled.main.status !== "stalled" && lead >= -1e-6 && lead < 1.0,
      `the flow leader, in lockstep, has not stalled by then (${stalled.main.status} at ${stalled.main.sim_time_s.toFixed(1)} s)`);
    // The read-out is written by the next frame, which on a loaded software renderer may take
    // seconds: wait for it rather than for a fixed time.
    await page.waitForFunction(
      () => /^APF: stalled at/.test(document.getElementById("ghost-status")?.textContent ?? ""),
      null, { timeout: 20_000 }).catch(() => {});
    const text = await page.textContent("#ghost-status");
    check(/^APF: stalled at \(\d/.test(text), `#ghost-status says so (${text})`);
    writeFileSync(new URL(`${mode}-ghost.png`, outDir), await page.locator("#view").screenshot());
    // The flow leader goes on round the trap to the target.
    const main = await page.evaluate(() => {
      const pn = window.panelnav;
      let st = JSON.parse(pn.status());
      for (let k = 0; k < 1500 && st.status === "paused"; k++) {
        pn.step_once();
        if (k % 20 === 19) st = JSON.parse(pn.status());
      }
      st = JSON.parse(pn.status());
      return st;
    });
    check(main.status === "reached the target", `the flow leader reaches the target (${main.status} at ${main.sim_time_s.toFixed(1)} s)`);
  }
  await page.evaluate(() => window.panelnav.set_paused(false));
  await page.evaluate(() => window.panelnav.set_ghost(false));
  const off = await page.evaluate(() => [window.panelnav.ghost_status(), window.panelnav.ghost_path().length]);
  check(off[0] === "null" && off[1] === 0, `the ghost switches off (${off})`);

  // --- accuracy lesson: the cylinder, N and 2N ---
  await page.evaluate(() => window.panelnav.load_preset("cylinder"));
  await page.evaluate(() => { document.getElementById("accuracy").open = true; });
  const errorAt = async (n) => {
    await page.fill("#accuracy-n", String(n));
    await page.dispatchEvent("#accuracy-n", "change");
    return page.$eval("#accuracy-error", (e) => [Number(e.dataset.error), e.textContent]);
  };
  const [e16, t16] = await errorAt(16);
  const [e32, t32] = await errorAt(32);
  check(e16 > 0 && e32 > 0 && e32 < e16 / 2, `the error read-out falls when N doubles (16: ${t16}; 32: ${t32})`);
  await page.click("#accuracy-compute");
  const curve = await page.evaluate(() => JSON.parse(window.panelnav.accuracy_curve()));
  const falling = curve.methods.filter((m) => m.max_error.every((e, i) => i === 0 || e < m.max_error[i - 1]));
  check(curve.methods.length >= 3 && falling.length === curve.methods.length,
    `the plot has ${curve.methods.length} methods, ${falling.length} with errors falling in N (${curve.methods.map((m) => `${m.name} ${m.max_error.at(-1).toExponential(1)}`).join(", ")})`);
  const ms = await page.$eval("#accuracy-plot", (e) => e.dataset.ms);
  console.log(`info [${mode}] accuracy curve (3 methods x 6 panel counts) in ${ms} ms in the page`);
  await page.evaluate(() => window.panelnav.load_preset("paper-fig4"));
  console.log(`info [${mode}] lesson checks took ${((Date.now() - t0) / 1000).toFixed(1)} s`);
}
