// Browser end-to-end test of the demo in headless Chromium.
// usage: node browser.mjs URL (webgpu|webgl2) CHROMIUM_PATH [--backend-only]
// Checks: backend reported, canvas not blank, picture changes over time, dragging an obstacle
// re-plans and changes the picture, moving obstacles move and keep their motion in the JSON and
// the address, a Shift-fling and the motion controls give an obstacle a motion, the formation-size
// control rebuilds the robots, bad input (a panel length of 1e-300) is refused and the page keeps
// running, pan/zoom/fit, the velocity probe and the particle budget (view.mjs), no console
// errors. Exits non-zero with a reason on failure.
import { chromium } from "playwright-core";
import { inflateSync } from "node:zlib";
import { mkdirSync, writeFileSync } from "node:fs";
import { checkTopology } from "./topology.mjs";
import { checkLessons } from "./lessons.mjs";
import { checkLayout } from "./layout.mjs";
import { checkRecording } from "./recording.mjs";
import { checkView } from "./view.mjs";
import { DESKTOP, frames, until } from "./wait.mjs";
import { checkLessonScreens } from "./lesson_screens.mjs";
import { checkKeyboard } from "./keyboard.mjs";
import { axeCheck, checkA11y } from "./a11y.mjs";
import { DRAG_SCENES, FOREST_SCENE, describeDragReplans, measureDragReplans } from "./drag_replan.mjs";
import { chromiumArgs } from "./chromium.mjs";

const [url, mode, executablePath, scope] = process.argv.slice(2);
if (!url || !["webgpu", "webgl2"].includes(mode) || !executablePath || ![undefined, "--backend-only"].includes(scope)) {
  console.error("usage: node browser.mjs URL (webgpu|webgl2) CHROMIUM_PATH [--backend-only]");
  process.exit(2);
}
// The checks no backend can change (parameters, the address, imports, motions and formation
// edits, bad input, the lessons' simulations, the layout) run once: `--backend-only` skips
// them (`cargo xtask test` passes it for the WebGPU run; the WebGL2 run has every check).
const shared = scope !== "--backend-only";
const expected = mode === "webgpu" ? "WebGPU" : "WebGL2";
const args = chromiumArgs(mode);

// Minimal PNG decoder (8-bit RGB/RGBA, non-interlaced): enough for Chromium screenshots.
function decodePng(buf) {
  let pos = 8, width = 0, height = 0, colorType = 0;
  const idat = [];
  while (pos < buf.length) {
    const len = buf.readUInt32BE(pos);
    const type = buf.toString("ascii", pos + 4, pos + 8);
    const data = buf.subarray(pos + 8, pos + 8 + len);
    if (type === "IHDR") { width = data.readUInt32BE(0); height = data.readUInt32BE(4); colorType = data[9]; }
    if (type === "IDAT") idat.push(data);
    pos += 12 + len;
  }
  const bpp = colorType === 6 ? 4 : 3;
  const raw = inflateSync(Buffer.concat(idat));
  const stride = width * bpp;
  const out = Buffer.alloc(width * height * 4);
  const prev = Buffer.alloc(stride), cur = Buffer.alloc(stride);
  for (let y = 0; y < height; y++) {
    const f = raw[y * (stride + 1)];
    const line = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
    for (let x = 0; x < stride; x++) {
      const a = x >= bpp ? cur[x - bpp] : 0, b = prev[x], c = x >= bpp ? prev[x - bpp] : 0;
      let v = line[x];
      if (f === 1) v += a; else if (f === 2) v += b; else if (f === 3) v += (a + b) >> 1;
      else if (f === 4) { const p = a + b - c, pa = Math.abs(p - a), pb = Math.abs(p - b), pc = Math.abs(p - c); v += pa <= pb && pa <= pc ? a : pb <= pc ? b : c; }
      cur[x] = v & 255;
    }
    for (let x = 0; x < width; x++) {
      for (let k = 0; k < 3; k++) out[(y * width + x) * 4 + k] = cur[x * bpp + k];
      out[(y * width + x) * 4 + 3] = bpp === 4 ? cur[x * bpp + 3] : 255;
    }
    cur.copy(prev);
  }
  return { width, height, data: out };
}

function stats(img) {
  const n = img.width * img.height;
  let sum = 0, sum2 = 0;
  for (let i = 0; i < n; i++) {
    const l = (img.data[4 * i] + img.data[4 * i + 1] + img.data[4 * i + 2]) / 3;
    sum += l; sum2 += l * l;
  }
  const mean = sum / n;
  return { mean, std: Math.sqrt(Math.max(0, sum2 / n - mean * mean)) };
}

function changedFraction(a, b) {
  let changed = 0;
  const n = a.width * a.height;
  for (let i = 0; i < n; i++) {
    const d = Math.abs(a.data[4 * i] - b.data[4 * i]) + Math.abs(a.data[4 * i + 1] - b.data[4 * i + 1]) + Math.abs(a.data[4 * i + 2] - b.data[4 * i + 2]);
    if (d > 24) changed++;
  }
  return changed / n;
}

const failures = [];
const check = (ok, what) => { console.log(`${ok ? "ok  " : "FAIL"} [${mode}] ${what}`); if (!ok) failures.push(what); };
const outDir = new URL("./out/", import.meta.url);
mkdirSync(outDir, { recursive: true });

const browser = await chromium.launch({ executablePath, headless: true, args });
const errors = [];
let page = null;
try {
  page = await browser.newPage({ viewport: DESKTOP });
  page.on("console", (m) => { if (m.type() === "error") errors.push(m.text()); });
  page.on("pageerror", (e) => errors.push(String(e)));
  const t0 = Date.now();
  await page.goto(url);
  await page.waitForFunction(() => {
    const b = document.getElementById("backend")?.textContent;
    const err = document.getElementById("error");
    return (b && b !== "-") || (err && !err.hidden);
  }, null, { timeout: 90_000 });
  const firstFrameMs = Date.now() - t0;
  const banner = await page.$eval("#error", (e) => (e.hidden ? "" : e.textContent));
  check(!banner, `no error banner${banner ? `: ${banner}` : ""}`);
  const backend = await page.textContent("#backend");
  check(backend === expected, `backend is ${expected} (page says ${backend})`);
  console.log(`info [${mode}] first frame after ${firstFrameMs} ms`);

  const canvas = await page.$("#view");
  // Some simulated time and enough frames for the particles to have spread.
  await until(page, () => parseFloat(document.getElementById("simtime")?.textContent) > 0.5, null, 60_000);
  await frames(page, 10);
  const shotA = await canvas.screenshot();
  writeFileSync(new URL(`${mode}-a.png`, outDir), shotA);
  const a = decodePng(shotA);
  const s = stats(a);
  check(s.std > 10, `canvas is not blank (luma std ${s.std.toFixed(1)})`);
  await frames(page, 30);
  const b = decodePng(await canvas.screenshot());
  const moved = changedFraction(a, b);
  check(moved > 0.0005, `picture changes over time (${(moved * 100).toFixed(2)} % of pixels)`);

  // Particles: they run on the GPU on both backends and keep moving while the simulation is
  // paused; with the layer off a paused picture stands still.
  const particles = await page.textContent("#particles");
  check(/^\d+ of \d+ on the GPU/.test(particles), `particles run (${particles})`);
  const legend = await page.textContent("#speed-ticks");
  check(/\d/.test(legend), `the speed legend has a range (${legend})`);
  await page.evaluate(() => window.panelnav.set_paused(true));
  await frames(page, 3);
  const p0 = decodePng(await canvas.screenshot());
  await frames(page, 20);
  const particleMotion = changedFraction(p0, decodePng(await canvas.screenshot()));
  check(particleMotion > 0.002, `particles animate while paused (${(particleMotion * 100).toFixed(2)} % of pixels)`);
  await page.evaluate(() => window.panelnav.set_layer("particles", false));
  // The particle trails fade over a few frames.
  await frames(page, 20);
  const q0 = decodePng(await canvas.screenshot());
  await frames(page, 12);
  const still = changedFraction(q0, decodePng(await canvas.screenshot()));
  check(still < particleMotion / 4, `without particles a paused picture stands still (${(still * 100).toFixed(3)} % of pixels)`);
  await page.evaluate(() => { window.panelnav.set_layer("particles", true); window.panelnav.set_paused(false); });

  const replansBefore = Number(await page.textContent("#replans"));
  const pos = await page.evaluate(() => window.panelnav?.obstacleScreenPosition(0) ?? null);
  const box = await canvas.boundingBox();
  check(pos && pos.length === 2, `obstacle 0 has a screen position (${pos ? Array.from(pos).map((v) => v.toFixed(0)) : pos})`);
  const pathBefore = Array.from(await page.evaluate(() => window.panelnav.predicted_path()));
  const before = decodePng(await canvas.screenshot());
  const [px, py] = pos && pos.length === 2 ? Array.from(pos) : [box.width / 2, box.height / 2];
  const x0 = box.x + px, y0 = box.y + py;
  await page.mouse.move(x0, y0);
  await page.mouse.down();
  for (let k = 1; k <= 8; k++) {
    await page.mouse.move(x0 - 8 * k, y0 - 3 * k);
    await page.waitForTimeout(60);
  }
  await page.mouse.up();
  // The drag's re-plans show in the read-out the next frame writes.
  await until(page, (n) => Number(document.getElementById("replans")?.textContent) > n, replansBefore);
  await frames(page, 2);
  const replansAfter = Number(await page.textContent("#replans"));
  check(replansAfter > replansBefore, `dragging obstacle 0 re-plans (${replansBefore} -> ${replansAfter})`);
  const pathAfter = Array.from(await page.evaluate(() => window.panelnav.predicted_path()));
  check(pathAfter.length > 0 && JSON.stringify(pathAfter) !== JSON.stringify(pathBefore),
    `the drag changes the leader's predicted path (${pathBefore.length / 2} -> ${pathAfter.length / 2} points)`);
  const after = await canvas.screenshot();
  writeFileSync(new URL(`${mode}-dragged.png`, outDir), after);
  const dragChange = changedFraction(before, decodePng(after));
  check(dragChange > 0.01, `the drag changes the picture (${(dragChange * 100).toFixed(1)} % of pixels)`);
  if (shared) {
    // Changing a parameter changes the simulation: the desired side on the plot follows.
    await page.fill('[data-path="formation.distances[2][2]"]', "0.4");
    await page.dispatchEvent('[data-path="formation.distances[2][2]"]', "change");
    await frames(page, 2);
    const plotted = await page.evaluate(() => JSON.parse(window.panelnav.plot_data()).series.map((s) => s.desired));
    check(plotted[2] === 0.4, `editing D12 changes the plotted desired side (${plotted})`);

    // The URL restores the edited scene (the drag above and the D12 edit): the page writes the
    // address a moment after the last edit.
    await until(page, () => location.hash.startsWith("#s=")
      && decodeURIComponent(location.hash.slice(3)) === window.panelnav.scenario_json(false));
    const sharedUrl = await page.evaluate(() => location.href);
    const edited = await page.evaluate(() => JSON.parse(window.panelnav.scenario_json(false)));
    const page2 = await browser.newPage({ viewport: DESKTOP });
    page2.on("console", (m) => { if (m.type() === "error") errors.push(`(reload) ${m.text()}`); });
    await page2.goto(sharedUrl);
    await page2.waitForFunction(() => window.panelnav !== undefined, null, { timeout: 90_000 });
    const restored = await page2.evaluate(() => JSON.parse(window.panelnav.scenario_json(false)));
    const banner3 = await page2.$eval("#error", (e) => (e.hidden ? "" : e.textContent));
    if (banner3) console.log(`info [${mode}] reload banner: ${banner3}; url length ${sharedUrl.length}`);
    check(JSON.stringify(restored.obstacles) === JSON.stringify(edited.obstacles) && restored.formation.distances[2][2] === 0.4,
      `the URL round-trip restores the edited scene${JSON.stringify(restored.obstacles) === JSON.stringify(edited.obstacles) ? "" : `: ${JSON.stringify(restored.obstacles[0])} vs ${JSON.stringify(edited.obstacles[0])}`} (D12 ${restored.formation.distances[2][2]})`);
    await page2.close();

    // A malformed import shows what is wrong and keeps the scene.
    const beforeImport = await page.evaluate(() => window.panelnav.scenario_json(false));
    await page.evaluate(() => { document.getElementById("dragnote").textContent = ""; });
    await page.setInputFiles("#import", { name: "bad.json", mimeType: "application/json",
      buffer: Buffer.from('{"target": [1, 3], "robots": [[1, 0.3, 0]], "obstacles": [{"polygon": [[0, 0], [1]]}]}') });
    // The import reads the file asynchronously: wait for its verdict rather than a fixed delay.
    await page.waitForFunction(() => document.getElementById("dragnote")?.textContent, null, { timeout: 10_000 })
      .catch(() => {});
    const importNote = await page.textContent("#dragnote");
    const afterImport = await page.evaluate(() => window.panelnav.scenario_json(false));
    check(importNote.includes("obstacles[0].polygon[1]"), `a malformed import names the bad value (${importNote})`);
    check(afterImport === beforeImport, "a malformed import keeps the current scene");

    // The dynamic world: a moving obstacle moves on screen and its motion is saved; a Shift-fling
    // gives a still obstacle a motion; the motion controls set one; the formation-size control
    // rebuilds the robots.
    await page.selectOption("#preset", "crossing");
    await page.evaluate(() => window.panelnav.set_steps_per_frame(10));
    await frames(page, 2);
    const crossing = await page.evaluate(() => window.panelnav.scenario_json(false));
    check(crossing.includes('"motion"'), "the crossing scene's JSON keeps its obstacle's motion");
    const m0 = Array.from(await page.evaluate(() => window.panelnav.obstacleScreenPosition(0)));
    const shift = await until(page, ([x, y]) => {
      const [x1, y1] = Array.from(window.panelnav.obstacleScreenPosition(0));
      const d = Math.hypot(x1 - x, y1 - y);
      return d > 0.5 ? d : 0;
    }, m0);
    check(shift > 0.5, `the moving obstacle moves on screen (${shift.toFixed(1)} px)`);
    await until(page, () => decodeURIComponent(location.hash).includes('"motion"'));
    const hashed = await page.evaluate(() => decodeURIComponent(location.hash));
    check(hashed.includes('"motion"'), "the address keeps the motion");

    await page.selectOption("#preset", "paper-fig4");
    await page.evaluate(() => window.panelnav.set_steps_per_frame(2));
    await frames(page, 2);
    // The fling is dispatched in the page in one task, its 25 ms between moves waited out there:
    // the page reads each event's own time stamp, and a timer would let a frame run between two
    // moves (a second and more on a loaded software renderer), so the pointer seemed to rest
    // and the fling stopped the obstacle (a flaky null motion).
    await page.evaluate(() => {
      const cv = document.getElementById("view"), r = cv.getBoundingClientRect();
      const [x, y] = Array.from(window.panelnav.obstacleScreenPosition(1));
      const fire = (type, dx) => cv.dispatchEvent(new PointerEvent(type, {
        bubbles: true, cancelable: true, pointerId: 1, isPrimary: true, shiftKey: true, buttons: type === "pointerup" ? 0 : 1,
        clientX: r.left + x - dx, clientY: r.top + y,
      }));
      const pause = (ms) => { const t = performance.now(); while (performance.now() - t < ms) { /* busy: no frame between */ } };
      fire("pointerdown", 0);
      for (let k = 1; k <= 3; k++) { pause(25); fire("pointermove", 10 * k); }
      pause(25);
      fire("pointermove", 40);
      fire("pointerup", 40);
    });
    await until(page, () => JSON.parse(window.panelnav.scenario_json(false)).obstacles[1].motion != null, null, 10_000);
    const flung = await page.evaluate(() => JSON.parse(window.panelnav.scenario_json(false)).obstacles[1].motion ?? null);
    check(flung?.velocity?.[0] < 0, `a Shift-fling to the left gives obstacle 1 a velocity (${JSON.stringify(flung)})`);
    const flungHash = await until(page, () => {
      const h = decodeURIComponent(location.hash);
      return h.includes('"velocity"') ? h : "";
    }, null, 10_000);
    check(flungHash.includes('"velocity"'), "the address keeps the flung motion");

    await page.evaluate(() => window.panelnav.select_obstacle(0));
    await frames(page, 2);
    await page.fill("#motion-vx", "0.01");
    await page.fill("#motion-vy", "0");
    await page.fill("#motion-spin", "0.1");
    await page.click("#motion-set");
    const set = await page.evaluate(() => JSON.parse(window.panelnav.scenario_json(false)).obstacles[0].motion ?? null);
    check(set?.velocity?.[0] === 0.01 && set?.angular_velocity === 0.1, `the motion controls set obstacle 0's motion (${JSON.stringify(set)})`);
    await page.fill("#motion-vx", "5");
    await page.click("#motion-set");
    const tooFast = await page.textContent("#dragnote");
    check(tooFast.includes("velocity"), `a motion too fast is refused with a reason (${tooFast})`);
    await page.click("#motion-stop");
    const stopped = await page.evaluate(() => JSON.parse(window.panelnav.scenario_json(false)).obstacles[0].motion ?? null);
    check(stopped === null, `Stop removes obstacle 0's motion (${JSON.stringify(stopped)})`);

    await page.fill("#formation-size", "5");
    await page.dispatchEvent("#formation-size", "change");
    await frames(page, 2);
    const five = await page.evaluate(() => [JSON.parse(window.panelnav.status()).robots, JSON.parse(window.panelnav.scenario_json(false)).robots.length]);
    check(five[0] === 5 && five[1] === 5, `the formation-size control gives 5 robots (${five})`);
    await page.evaluate(() => window.panelnav.load_preset("paper-fig4"));
    await frames(page, 2);
  }

  // Soak: repeated random drags; GPU buffers and the JS heap stay bounded. It runs for
  // `soakMs` and for SOAK_DRAGS drags at the least, however long those take: a loaded software
  // renderer may take seconds a drag (23 s each were seen with three compiles beside it, and a
  // cap of eight times `soakMs` once ended a loaded WebGPU soak at 11 drags in 247 s).
  const soakMs = Number(process.env.PANELNAV_SOAK_MS ?? 30000);
  const SOAK_DRAGS = 12;
  const heap = () => page.evaluate(() => performance.memory?.usedJSHeapSize ?? 0);
  const gpuBytes = () => page.evaluate(() => window.panelnav.gpu_bytes());
  const heap0 = await heap(), gpu0 = await gpuBytes();
  const tSoak = Date.now();
  let drags = 0;
  let seed = 12345;
  const rand = () => ((seed = (seed * 1103515245 + 12345) % 2147483648) / 2147483648);
  while (Date.now() - tSoak < soakMs || drags < SOAK_DRAGS) {
    const k = Math.floor(rand() * 2);
    const p = await page.evaluate((k) => window.panelnav.obstacleScreenPosition(k), k);
    if (!p) break;
    const sx = box.x + p[0], sy = box.y + p[1];
    await page.mouse.move(sx, sy);
    await page.mouse.down();
    await page.mouse.move(sx + (rand() - 0.5) * 120, sy + (rand() - 0.5) * 120, { steps: 4 });
    await page.mouse.up();
    drags++;
  }
  const heap1 = await heap(), gpu1 = await gpuBytes();
  console.log(`info [${mode}] soak: ${drags} drags in ${((Date.now() - tSoak) / 1000).toFixed(0)} s, JS heap ${(heap0 / 1e6).toFixed(1)} -> ${(heap1 / 1e6).toFixed(1)} MB, GPU buffers ${gpu0} -> ${gpu1} B`);
  check(drags >= SOAK_DRAGS, `the soak made ${SOAK_DRAGS} drags or more (${drags})`);
  check(gpu1 <= Math.max(gpu0 * 2, gpu0 + (1 << 20)), `GPU buffers stay bounded (${gpu0} -> ${gpu1} B)`);
  check(heap1 < heap0 + 32e6, `JS heap stays bounded (${(heap0 / 1e6).toFixed(1)} -> ${(heap1 / 1e6).toFixed(1)} MB)`);
  const banner2 = await page.$eval("#error", (e) => (e.hidden ? "" : e.textContent));
  check(!banner2, `no error banner after the soak${banner2 ? `: ${banner2}` : ""}`);

  if (shared) {
    // Bad input never wedges the page: a panel length of 1e-300 typed into its field is refused
    // (or, should it crash, recovered from), the refusal is shown, and the simulation goes on.
    const panelLength = '[data-path="flow.panel_length"]';
    await page.fill(panelLength, "1e-300");
    await page.dispatchEvent(panelLength, "change");
    await until(page, () => document.getElementById("dragnote")?.textContent, null, 10_000);
    const refusal = await page.textContent("#dragnote");
    check(refusal.includes("panel_length"), `a panel length of 1e-300 is refused with a reason (${refusal})`);
    const simTime = async () => parseFloat(await page.textContent("#simtime"));
    const tRefused = await simTime();
    // Going on, not frozen: the run may also finish meanwhile, wait 2.5 s and restart, so the
    // time is polled for a change for longer than that pause.
    await until(page, (t) => parseFloat(document.getElementById("simtime")?.textContent) !== t, tRefused, 60_000);
    const tLater = await simTime();
    check(tLater !== tRefused, `the simulation goes on after the refusal (${tRefused} -> ${tLater} s)`);
    const calls = await page.evaluate(() => { window.panelnav.set_paused(false); return JSON.parse(window.panelnav.status()).status; });
    check(calls !== undefined, `later calls answer (status: ${calls})`);
    const value = await page.inputValue(panelLength);
    check(value !== "1e-300", `the field shows the panel length in use again (${value})`);
  }

  // Drag re-plans in dense known-map scenes, forest's thousands of panels among them, on both
  // backends (measured and reported, not asserted; see drag_replan.mjs).
  const dragScenes = [...DRAG_SCENES, ...FOREST_SCENE];
  for (const result of await measureDragReplans(page, { scenes: dragScenes })) {
    console.log(`info [${mode}] ${describeDragReplans(result)}`);
  }
  await page.evaluate(() => { window.panelnav.load_preset("paper-fig4"); window.panelnav.set_paused(false); });
  // A dense scene's redraws can queue up GPU work on a software renderer on a loaded machine,
  // and no animation frame runs until it has drained. Wait for frames to flow again
  // (page.evaluate waits as long as that takes), then for some simulated time.
  await frames(page, 3);
  await until(page, () => parseFloat(document.getElementById("simtime")?.textContent) > 1, null, 120_000);
  await checkTopology(page, { mode, check, decodePng, changedFraction, canvas });

  await checkView(page, { check, decodePng, changedFraction, mode });

  const solve = await page.textContent("#solvems");
  const frame = await page.textContent("#framems");
  const panels = await page.textContent("#panels");
  console.log(`info [${mode}] panels ${panels}, last re-plan ${solve}, frame ${frame}`);
  if (shared) await checkLessons(page, { check, mode, outDir });
  const ctx = { browser, url, mode, check, decodePng, stats, outDir, errors };
  await checkRecording(page, ctx);
  if (shared) await checkLayout(page, ctx);
  // The lessons: every lesson's deep link and scene on both backends, followed in the running
  // page (a step's own link is loaded afresh on both: the page starting from a lesson address);
  // what reads the DOM and the app's state rather than the field passes (axe, the phone,
  // reduced motion on WebGL2; the prediction and task flows and the keyboard lesson, whose
  // focus ring is the overlay pass both backends share, on WebGPU) runs on one backend only.
  // Loading all eight afresh took 250 s of a loaded WebGL2 run against 85 s followed.
  const gl = mode === "webgl2";
  await checkLessonScreens({ ...ctx, flows: !gl, axe: gl ? (p, name) => axeCheck(p, name, check) : null });
  if (!gl) await checkKeyboard({ ...ctx, changedFraction });
  if (gl) await checkA11y({ ...ctx, changedFraction });
} catch (err) {
  // A check that threw (a time-out, most often): say where the page stood, for the log.
  failures.push(String(err?.message ?? err).split("\n")[0]);
  console.error(`FAIL [${mode}] ${err?.stack ?? err}`);
  if (page) {
    const state = await page.evaluate(() => ({
      status: window.panelnav?.status?.(), error: document.getElementById("error")?.textContent,
      note: document.getElementById("dragnote")?.textContent, frame: document.getElementById("framems")?.textContent,
    })).catch((e) => `page did not answer: ${e}`);
    console.error(`info [${mode}] page state at the failure: ${JSON.stringify(state)}`);
    await page.screenshot({ path: new URL(`${mode}-failure.png`, outDir).pathname }).catch(() => {});
  }
} finally {
  await browser.close();
}
check(errors.length === 0, `no console errors${errors.length ? `: ${errors.join(" | ")}` : ""}`);
if (failures.length) {
  console.error(`${failures.length} browser check(s) failed in ${mode} mode`);
  process.exit(1);
}
console.log(`all browser checks passed in ${mode} mode`);
