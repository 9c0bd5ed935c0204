// One whole lesson with the keyboard alone ("Circulation and stagnation points"): Tab to the
// prediction buttons and answer with Enter and Space, the circulation slider with the arrow
// keys, into the arena where Tab selects the circle (a focus ring is drawn on the canvas and
// the live region names it), the arrow keys move it until the task is met (the leader passes
// it on its right), Tab past the last
// thing leaves the arena, and `?` opens the help with every key. `ctx`: { browser, url, mode,
// check, decodePng, changedFraction }.
import { openPage } from "./lesson_screens.mjs";
import { frames, until } from "./wait.mjs";

/** Press Tab until the focused element matches `selector` (at most `max` presses). */
async function tabTo(page, selector, max = 80) {
  for (let i = 0; i < max; i++) {
    if (await page.evaluate((s) => !!document.activeElement?.matches(s), selector)) return true;
    await page.keyboard.press("Tab");
  }
  return false;
}

export async function checkKeyboard(ctx) {
  const { browser, url, mode, check, decodePng, changedFraction } = ctx;
  const t0 = Date.now();
  const errors = [];
  // Every key waits for the page: the desktop viewport is small for that (see DESKTOP).
  const { context, page } = await openPage(browser, `${url}#lesson=circulation`, errors);
  const state = () => page.evaluate(() => window.panelnav.lesson_state());
  const said = () => page.evaluate(() => window.__said.at(-1) ?? "");
  try {
    // Step 1: a prediction, answered with Enter.
    check(await tabTo(page, '[data-predict="stall"]'), "keyboard: Tab reaches the prediction buttons");
    await page.keyboard.press("Enter");
    const fb1 = await page.$eval("#lesson-feedback", (e) => e.dataset.right);
    check(fb1 === "true" && !(await page.evaluate(() => window.panelnav.is_paused())), `keyboard: Enter answers step 1 (right: ${fb1}) and the run starts`);
    check(await tabTo(page, "#lesson-next"), "keyboard: Tab reaches Next");
    await page.keyboard.press("Enter");
    // Step 2: answered with Space, which presses the button and does not also pause the run.
    check((await state())?.step === 2, `keyboard: Enter on Next opens step 2 (${(await state())?.step})`);
    check(await tabTo(page, '[data-predict="right"]'), "keyboard: Tab reaches step 2's choices");
    await page.keyboard.press(" ");
    const s2 = await page.evaluate(() => [document.getElementById("lesson-feedback").dataset.right, window.panelnav.is_paused()]);
    check(s2[0] === "true" && s2[1] === false, `keyboard: Space answers step 2 and the run starts, unpaused (${s2})`);
    await tabTo(page, "#lesson-next");
    await page.keyboard.press("Enter");
    // Step 3: the circulation slider with the keys.
    check((await state())?.step === 3, "keyboard: step 3");
    check(await tabTo(page, '#lesson-controls input[type="range"]'), "keyboard: Tab reaches the circulation slider");
    const unmet = await page.$eval("#lesson-task-status", (e) => e.dataset.met);
    await page.keyboard.press("Home");
    const met3 = await until(page, () => document.getElementById("lesson-task-status")?.dataset.met === "true");
    const g = await page.evaluate(() => JSON.parse(window.panelnav.circulation_readout(0)).own);
    check(unmet === "false" && met3 && g === -5, `keyboard: the slider (Home: ${g} m²/s) meets step 3's task (unmet before: ${unmet === "false"})`);
    await tabTo(page, "#lesson-next");
    await page.keyboard.press("Enter");
    // Step 4: into the arena; Tab selects the circle, the arrows move it.
    check((await state())?.step === 4, "keyboard: step 4");
    check(await tabTo(page, "#view"), "keyboard: Tab reaches the arena");
    await page.keyboard.press("p"); // still particles: the picture changes only by what the keys do
    await frames(page);
    const box = await page.locator("#view").boundingBox();
    const [cx, cy] = Array.from(await page.evaluate(() => window.panelnav.obstacleScreenPosition(0)));
    const clip = { x: box.x + cx - 90, y: box.y + cy - 90, width: 180, height: 180 };
    await frames(page);
    const before = decodePng(await page.screenshot({ clip }));
    await page.keyboard.press("Tab");
    await frames(page); await frames(page);
    const ringed = decodePng(await page.screenshot({ clip }));
    const ring = changedFraction(before, ringed);
    const f = await page.evaluate(() => JSON.parse(window.panelnav.focus()));
    const named = await said();
    check(f?.kind === "obstacle" && f.index === 0 && named.startsWith("Circle at (1.20, 1.60) m"),
      `keyboard: Tab in the arena selects the circle and the live region names it ("${named}")`);
    check(ring > 0.01, `keyboard: the focus ring is drawn on the canvas (${(ring * 100).toFixed(1)} % of the pixels round the circle)`);
    const c0 = await page.evaluate(() => JSON.parse(window.panelnav.scenario_json(false)).obstacles[0].circle.center);
    for (let k = 0; k < 4; k++) await page.keyboard.press("ArrowLeft");
    const c1 = await page.evaluate(() => JSON.parse(window.panelnav.scenario_json(false)).obstacles[0].circle.center);
    const moved = c0[0] - c1[0];
    const met4 = await until(page, () => document.getElementById("lesson-task-status")?.dataset.met === "true");
    const where = await page.evaluate(() => window.__said.filter((t) => t.startsWith("Circle at")).at(-1) ?? "");
    check(Math.abs(moved - 0.2) < 1e-9 && c1[1] === c0[1], `keyboard: four presses of ArrowLeft move the circle 0.2 m (${moved.toFixed(3)} m)`);
    check(met4 && where.startsWith("Circle at (1.00, 1.60) m"), `keyboard: moving the circle meets step 4's task ("${where}")`);
    await page.keyboard.press("Shift+ArrowUp");
    const c2 = await page.evaluate(() => JSON.parse(window.panelnav.scenario_json(false)).obstacles[0].circle.center);
    check(Math.abs(c2[1] - c1[1] - 0.25) < 1e-9, `keyboard: Shift+ArrowUp moves it 0.25 m (${(c2[1] - c1[1]).toFixed(3)} m)`);
    // The target and the robot next, then out of the arena.
    await page.keyboard.press("Tab");
    const target = await page.evaluate(() => JSON.parse(window.panelnav.focus())?.kind);
    await page.keyboard.press("Tab");
    const robot = await page.evaluate(() => JSON.parse(window.panelnav.focus())?.name);
    await page.keyboard.press("Tab");
    const left = await page.evaluate(() => [document.activeElement?.id, window.panelnav.focus()]);
    check(target === "target" && robot === "leader" && left[0] !== "view" && left[1] === "null",
      `keyboard: Tab goes on to the target, the leader, then out of the arena (${target}, ${robot}, then #${left[0]})`);
    // The whole lesson is done, and kept.
    const done = await state();
    check(Object.keys(done.progress.answers).length === 2 && Object.keys(done.progress.tasks).length === 2,
      `keyboard: the whole lesson is done (${JSON.stringify(done.progress)})`);
    // `?` lists every key; Escape closes the list.
    await tabTo(page, "#view");
    await page.keyboard.press("?");
    const help = await until(page, () => document.getElementById("help").open && document.querySelectorAll("#help-keys tbody tr").length);
    const keys = JSON.parse(await page.evaluate(() => window.panelnav.keys())).length;
    await page.keyboard.press("Escape");
    const closed = await page.evaluate(() => !document.getElementById("help").open);
    check(help === keys + 1 && closed, `keyboard: ? opens the help listing every key (${help} rows for ${keys} + 0) and Escape closes it`);
    // The view by keys: with nothing selected the arrows pan, ] zooms in, w probes the velocity.
    await tabTo(page, "#view");
    await page.keyboard.press("Escape");
    const v0 = Array.from(await page.evaluate(() => window.panelnav.view()));
    await page.keyboard.press("ArrowRight");
    const v1 = Array.from(await page.evaluate(() => window.panelnav.view()));
    await page.keyboard.press("]");
    const zoom = await page.evaluate(() => window.panelnav.zoom());
    await page.keyboard.press("w");
    const probe = await until(page, () => window.__said.find((t) => t.startsWith("Velocity at")) && window.panelnav.probe());
    await page.keyboard.press("0");
    check(v1[0] > v0[0] + 0.1 && Math.abs(v1[1] - v0[1]) < 1e-9 && zoom > 1.2 && !!probe,
      `keyboard: with nothing selected ArrowRight pans the view (x ${v0[0].toFixed(2)} -> ${v1[0].toFixed(2)} m), ] zooms in (${zoom.toFixed(2)}x), w probes ("${await page.evaluate(() => window.__said.find((t) => t.startsWith("Velocity at")))}")`);
  } finally {
    await context.close();
  }
  check(errors.length === 0, `keyboard: no console error${errors.length ? `: ${errors.join(" | ")}` : ""}`);
  console.log(`info [${mode}] keyboard lesson took ${((Date.now() - t0) / 1000).toFixed(1)} s`);
}
