// The page's drag re-plan times alone (the e2e's measurement, drag_replan.mjs), to compare
// builds: serve each build, run this against each, on the same machine, one after the other.
// usage: node drag_timing.mjs URL (webgpu|webgl2) CHROMIUM_PATH [ROUNDS] [forest]
// (`forest` measures that scene instead of the e2e's two.)
import { chromium } from "playwright-core";
import { chromiumArgs } from "./chromium.mjs";
import { FOREST_SCENE, describeDragReplans, measureDragReplans } from "./drag_replan.mjs";
import { DESKTOP } from "./wait.mjs";

const [url, mode, executablePath, roundsArg, sceneArg] = process.argv.slice(2);
const rounds = Number(roundsArg ?? 2);
if (!url || !["webgpu", "webgl2"].includes(mode) || !executablePath || !(rounds >= 1)) {
  console.error("usage: node drag_timing.mjs URL (webgpu|webgl2) CHROMIUM_PATH [ROUNDS] [forest]");
  process.exit(2);
}
const browser = await chromium.launch({ executablePath, headless: true, args: chromiumArgs(mode) });
try {
  const page = await browser.newPage({ viewport: DESKTOP });
  await page.goto(url);
  await page.waitForFunction(() => {
    const b = document.getElementById("backend")?.textContent;
    return window.panelnav !== undefined && b && b !== "-";
  }, null, { timeout: 90_000 });
  const scenes = sceneArg === "forest" ? FOREST_SCENE : undefined;
  for (const result of await measureDragReplans(page, { rounds, scenes })) {
    console.log(`[${mode}] ${describeDragReplans(result)}`);
    console.log(`[${mode}]   each step (ms, path): ${result.each.join(", ")}`);
  }
} finally {
  await browser.close();
}
