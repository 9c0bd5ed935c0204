// The page's drag re-plans in dense known-map scenes, measured as issue 25 asks: the run
// paused, obstacle 1 dragged in separate steps (the pointer goes down, which announces the drag
// to the planner, then moves a few pixels at a time), and after each step status() names the
// re-plan that step caused: its solve time and the planner's path. The field layers are off
// meanwhile: each dense redraw would evaluate every panel per pixel and queue up a minute of
// work on a software renderer. Used by browser.mjs (reported, not asserted) and, alone, by
// `node drag_timing.mjs` to compare builds.
import { frames, until } from "./wait.mjs";

/** The scenes measured: paper-fig4 at 1 000 panels (two bodies, the dragged disc over a third
 * of the unknowns) and cluttered at 1 000 (six), as preset and panel length (m). In both the
 * dragged circle lies clear of the other bodies, so its steps take the far drag (nothing
 * refilled; `far-drag`). */
export const DRAG_SCENES = [["paper-fig4", "0.0043"], ["cluttered", "0.0075"]];

/** `forest` at its own panel length (5 745 panels, on the hierarchical factorisation): its
 * dragged pillar passes others, so steps take the Schur path with a near set, and where the
 * inflated pillars touch they merge into one body (a new topology, a full factorisation). */
export const FOREST_SCENE = [["forest", null]];

/**
 * Drag obstacle 1 of each scene in `steps` separate steps, `rounds` times, the field layers off
 * (restored after). Resolves to one entry per scene: `{ preset, panels, times_ms, paths }`,
 * `times_ms` the solve time of each step's re-plan (steps that re-planned nothing left out) and
 * `paths` how many re-plans took each planner path.
 */
export async function measureDragReplans(page, { steps = 12, rounds = 1, scenes = DRAG_SCENES } = {}) {
  const box = await (await page.$("#view")).boundingBox();
  const status = async () => JSON.parse(await page.evaluate(() => window.panelnav.status()));
  // The layers are the page's, not the scene's: read once, off for every scene, restored after.
  const layersOn = await page.evaluate(() => window.panelnav.layers_on());
  const fieldLayers = ["speed", "streamlines", "particles"].filter((l) => layersOn.includes(l));
  await page.evaluate((ls) => ls.forEach((l) => window.panelnav.set_layer(l, false)), fieldLayers);
  // The main thread's time for each pointer move, the canvas's handlers and all: a listener on
  // the window in the capture phase runs first, one in the bubble phase last.
  await page.evaluate(() => {
    let start = 0;
    window.addEventListener("pointermove", () => { start = performance.now(); }, true);
    window.addEventListener("pointermove", () => { window.__dragStepMs = performance.now() - start; });
    // The pointer going down announces the drag to the planner (its static block solved).
    let down = 0;
    window.addEventListener("pointerdown", () => { down = performance.now(); }, true);
    window.addEventListener("pointerdown", () => { window.__dragDownMs = performance.now() - down; });
  });
  const results = scenes.map(([preset]) => ({ preset, panels: 0, times_ms: [], step_ms: [], down_ms: [], paths: {}, each: [] }));
  for (let round = 0; round < rounds; round++) {
    for (const [k, [preset, panelLength]] of scenes.entries()) {
      const result = results[k];
      await page.evaluate((name) => window.panelnav.load_preset(name), preset);
      await page.evaluate(() => window.panelnav.set_param("sensor.known_map", "true"));
      if (panelLength !== null) {
        await page.evaluate((l) => window.panelnav.set_param("flow.panel_length", l), panelLength);
      }
      await page.evaluate(() => window.panelnav.set_paused(true));
      await frames(page, 2);
      const p = await page.evaluate(() => window.panelnav.obstacleScreenPosition(1));
      if (!p) continue;
      const sx = box.x + p[0], sy = box.y + p[1];
      await page.mouse.move(sx, sy);
      await page.mouse.down();
      const downMs = await page.evaluate(() => window.__dragDownMs);
      if (typeof downMs === "number") result.down_ms.push(downMs);
      for (let s = 1; s <= steps; s++) {
        const before = (await status()).replans;
        await page.mouse.move(sx + 3 * s, sy + 2 * s);
        await until(page, (b) => JSON.parse(window.panelnav.status()).replans !== b, before, 5_000);
        const now = await status();
        if (now.replans === before) continue;
        result.times_ms.push(now.last_replan_ms);
        result.step_ms.push(await page.evaluate(() => window.__dragStepMs));
        result.paths[now.last_replan_path] = (result.paths[now.last_replan_path] || 0) + 1;
        result.each.push(`${now.last_replan_ms.toFixed(1)} ${now.last_replan_path}`);
      }
      await page.mouse.up();
      result.panels = (await status()).panels;
    }
  }
  await page.evaluate((ls) => ls.forEach((l) => window.panelnav.set_layer(l, true)), fieldLayers);
  return results;
}

/** One line for a scene's result: median and worst solve time over its steps, the paths, and
 * the median time the page's pointer-move handling took (the re-plan, the leader's predicted
 * path and the rest of the edit: what a drag step holds the main thread for, frames aside),
 * and the worst pointer-down handling (the drag's announcement). */
export function describeDragReplans({ preset, panels, times_ms, step_ms, down_ms, paths }) {
  if (times_ms.length === 0) return `drag re-plan, ${preset}, ${panels} panels: no step re-planned`;
  const sorted = [...times_ms].sort((a, b) => a - b);
  const median = sorted[Math.floor(sorted.length / 2)];
  const steps = [...step_ms].sort((a, b) => a - b);
  const kinds = Object.entries(paths).map(([k, v]) => `${k} ${v}`).join(", ");
  return `drag re-plan, ${preset}, ${panels} panels: median ${median.toFixed(1)} ms, worst ${sorted[sorted.length - 1].toFixed(1)} ms over ${sorted.length} steps (${kinds}); pointer move handled in (median) ${steps[Math.floor(steps.length / 2)].toFixed(1)} ms, pointer down in ${down_ms.length ? `${Math.max(...down_ms).toFixed(1)} ms (worst)` : "(not measured)"}`;
}
