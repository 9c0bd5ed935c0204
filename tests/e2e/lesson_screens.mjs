// The lesson screens in the page: every lesson opens from its deep link with no console error
// and its scene drawn (each link followed by the running page; a step's own link loaded
// afresh), with `flows` each prediction shows the right feedback for a right and for a wrong
// answer (and only then reveals), each task is unmet at its start and met by its worked
// example, progress is kept, the embed mode shows only the arena and the lesson and gives its
// iframe code, and window.panelnav.lessons() lists them all; `axe(page, name)` runs on every
// screen. `ctx`: { browser, url, mode, check, decodePng, stats, flows, axe }.

import { DESKTOP, until } from "./wait.mjs";

/** A fresh page (its own context, as axe needs) on `address`, started; console errors go to `errors`. */
export async function openPage(browser, address, errors, options = {}) {
  const context = await browser.newContext({ viewport: DESKTOP, ...options });
  // Everything the live region says, in order (window.__said), for the checks.
  await context.addInitScript(() => {
    window.__said = [];
    document.addEventListener("DOMContentLoaded", () => {
      const live = document.getElementById("live");
      if (live) new MutationObserver(() => { if (live.textContent) window.__said.push(live.textContent); })
        .observe(live, { childList: true, characterData: true, subtree: true });
    });
  });
  const page = await context.newPage();
  page.on("console", (m) => { if (m.type() === "error") errors.push(`${address}: ${m.text()}`); });
  page.on("pageerror", (e) => errors.push(`${address}: ${e}`));
  await page.goto(address);
  await page.waitForFunction(() => {
    const b = document.getElementById("backend")?.textContent;
    const err = document.getElementById("error");
    return (b && b !== "-" && window.panelnav?.lessons?.().length > 0) || (err && !err.hidden);
  }, null, { timeout: 90_000 });
  return { context, page };
}


const banner = (page) => page.$eval("#error", (e) => (e.hidden ? "" : e.textContent));

export async function checkLessonScreens(ctx) {
  const { browser, url, mode, check, axe, flows: runFlows, decodePng, stats } = ctx;
  const t0 = Date.now();
  const data = await (await fetch(new URL("lessons.json", url))).json();
  const errors = [];
  // One context for every page: the browser keeps the compiled wasm between loads.
  const { context, page } = await openPage(browser, `${url}#lab`, errors);
  try {
    if (axe) await axe(page, "Lab");
    // --- every lesson from its deep link, followed by the page ---
    for (const [i, l] of data.lessons.entries()) {
      // The first link is set just after the Lab scheduled a write of its own address (a
      // pointer released on the arena, as after a drag): the write must not replace the link.
      await page.evaluate(([id, racing]) => {
        if (racing) document.getElementById("view").dispatchEvent(new PointerEvent("pointerup"));
        location.hash = `lesson=${id}`;
      }, [l.id, i === 0]);
      await until(page, (id) => window.panelnav?.lesson_state?.()?.lesson === id || !document.getElementById("error").hidden, l.id, 90_000);
      // Past the Lab's 150 ms address write, so a link it replaced shows in `hash`.
      if (i === 0) await page.waitForTimeout(400);
      await page.evaluate(() => new Promise((ok) => requestAnimationFrame(() => requestAnimationFrame(ok))));
      const shown = await page.evaluate(() => ({
        step: document.querySelector("[data-lesson-step]")?.textContent,
        title: document.getElementById("lesson-title")?.textContent,
        lessonMode: document.body.classList.contains("lesson-mode"),
        controls: document.querySelectorAll("#lesson-controls .lc").length,
        state: window.panelnav.lesson_state(),
        hash: location.hash,
      }));
      const b = await banner(page);
      // A square from the middle of the arena: enough to see it drawn, cheap to read back.
      const box = await page.locator("#view").boundingBox();
      const side = Math.min(200, box.width, box.height);
      const clip = { x: box.x + (box.width - side) / 2, y: box.y + (box.height - side) / 2, width: side, height: side };
      const luma = stats(decodePng(await page.screenshot({ clip }))).std;
      check(!b && shown.title === l.title && shown.step === l.steps[0].text && shown.state?.step === 1
        && shown.lessonMode === (l.id !== "lab") && (l.id === "lab" || shown.hash.startsWith(`#lesson=${l.id}`)) && shown.controls === l.controls.length && shown.controls <= 6 && luma > 5,
      `#lesson=${l.id} followed: "${l.title}" at step 1, its scene drawn (luma std ${luma.toFixed(1)}; ${shown.controls} controls; address ${shown.hash.slice(0, 40)})${b ? `; banner: ${b}` : ""}`);
      if (axe) await axe(page, l.title);
    }
    // A step's own link opens that step, its scene set up as the step says.
    await page.goto("about:blank");
    await page.goto(`${url}#lesson=circulation&step=3`);
    await until(page, () => window.panelnav?.lesson_state?.()?.step === 3, null, 90_000);
    const s3 = await page.evaluate(() => [document.querySelector("[data-lesson-step]")?.textContent, window.panelnav.is_paused(),
      JSON.parse(window.panelnav.circulation_readout(0)).own]);
    const circulation = data.lessons.find((l) => l.id === "circulation");
    check(s3[0] === circulation.steps[2].text && s3[1] === true && s3[2] === 2,
      `#lesson=circulation&step=3 loads step 3 with its scene (paused ${s3[1]}, circulation ${s3[2]})`);
    check(errors.length === 0, `the lessons open with no console error${errors.length ? `: ${errors.join(" | ")}` : ""}`);
    console.log(`info [${mode}] ${data.lessons.length} lessons opened from their links (followed in the page) in ${((Date.now() - t0) / 1000).toFixed(1)} s`);
    if (runFlows) await flows(page, data, ctx, errors);
  } finally {
    await context.close();
  }
  check(errors.length === 0, `the lesson screens run with no console error${errors.length ? `: ${errors.join(" | ")}` : ""}`);
  console.log(`info [${mode}] lesson screen checks took ${((Date.now() - t0) / 1000).toFixed(1)} s`);
}

/** Every prediction (a right and a wrong answer), every task (unmet, then met by its
 * example), the progress kept, the embed mode and its code. */
async function flows(page, data, { url, mode, check }) {
  const t1 = Date.now();
  // A small page: the pictures are not looked at here, and a software GPU draws it faster.
  await page.setViewportSize({ width: 800, height: 560 });
  await page.goto(`${url}#lesson=elements`);
  await until(page, () => window.panelnav?.lesson_state?.()?.lesson === "elements", null, 90_000);
  // Still particles: the picture is not looked at here, and a software GPU has less to do.
  await page.evaluate(() => window.panelnav.set_particles_paused(true));
  const listed = await page.evaluate(() => window.panelnav.lessons());
  check(listed.length === 8 && listed.every((l, i) => l.id === data.lessons[i].id && l.title === data.lessons[i].title && l.steps.length === data.lessons[i].steps.length),
    `window.panelnav.lessons() lists the eight lessons with their steps (${listed.map((l) => `${l.id}:${l.steps.length}`).join(", ")})`);
  let predictions = 0, tasks = 0;
  for (const l of data.lessons) {
    for (const [k, s] of l.steps.entries()) {
      if (s.predict) { await checkPrediction(page, l, k, check); predictions++; }
      if (s.task) { await checkTask(page, l, k, check); tasks++; }
    }
  }
  console.log(`info [${mode}] ${predictions} predictions (right and wrong) and ${tasks} tasks (unmet and met) in ${((Date.now() - t1) / 1000).toFixed(1)} s`);
  // Progress is kept: the first answer of each prediction, each task met; the picker marks it.
  const kept = await page.evaluate(() => JSON.parse(localStorage.getItem("panelnav-progress-v1") ?? "{}"));
  check(Object.keys(kept.circulation?.tasks ?? {}).length === 2 && kept.minima?.answers?.[0] === "flow" && kept.minima?.right?.[0] === true,
    `progress is kept in localStorage (circulation tasks ${JSON.stringify(kept.circulation?.tasks)}, minima answers ${JSON.stringify(kept.minima?.answers)})`);
  await page.goto(`${url}#lab`);
  await page.reload();
  await until(page, () => document.querySelectorAll("#lesson-list a").length === 8, null, 90_000);
  const marks = await page.$$eval("#lesson-list li", (li) => li.map((x) => x.textContent));
  check(marks.length === 8 && marks.every((m) => m.endsWith("done")), `after a reload the picker shows every lesson done (${marks.join(" | ")})`);

  // --- the embed mode and its code ---
  await page.goto(`${url}#lesson=minima`);
  // The lesson open and its panel laid out: under load a frame takes seconds, and the click
  // below must not race the layout. If the panel never shows, say what the page holds.
  const shown = await until(page, () => {
    const b = document.getElementById("lesson-embed");
    return window.panelnav.lesson_state()?.lesson === "minima" && !!b && b.getClientRects().length > 0;
  }, null, 90_000);
  if (!shown) {
    const state = await page.evaluate(() => ({
      lesson: window.panelnav.lesson_state(), hash: location.hash, body: document.body.className,
      panelHidden: document.getElementById("lesson-panel")?.hidden,
      side: document.getElementById("side")?.className,
    }));
    check(false, `the minima lesson's embed button shows (page: ${JSON.stringify(state)})`);
    return;
  }
  await page.click("#lesson-embed");
  const code = await page.inputValue("#lesson-embed-code");
  check(code.startsWith("<iframe") && code.includes("?embed&lesson=minima") && code.includes('title="panelnav lesson: Local minima"'),
    `"Copy embed code" gives the iframe snippet (${code})`);
  const src = code.match(/src="([^"]+)"/)?.[1];
  await page.setViewportSize({ width: 960, height: 640 });
  await page.goto(src);
  await until(page, () => window.panelnav?.lesson_state?.()?.lesson === "minima", null, 90_000);
  const embed = await page.evaluate(() => {
    const visible = (id) => { const e = document.getElementById(id); return !!e && e.getClientRects().length > 0; };
    return { embed: document.body.classList.contains("embed"), canvas: visible("view"), step: visible("lesson-step-text"),
      picker: visible("lesson-picker"), lab: visible("preset"), share: visible("lesson-embed"), back: visible("lesson-back"),
      scroll: document.documentElement.scrollWidth };
  });
  check(embed.embed && embed.canvas && embed.step && !embed.picker && !embed.lab && !embed.share && !embed.back && embed.scroll <= 960,
    `?embed&lesson=minima shows only the arena and the lesson (${JSON.stringify(embed)})`);
}

/** Each prediction of step `k` of lesson `l`: opened afresh, a right and then a wrong answer
 * clicked, in one call into the page each (a round trip per action costs seconds on a software
 * GPU): the feedback says right or not quite with the why, the reveal happens only after the
 * answer, and the live region says it. */
async function checkPrediction(page, l, k, check) {
  const p = l.steps[k].predict;
  const at = `${l.id} step ${k + 1}`;
  for (const right of [true, false]) {
    const choice = right ? p.answer : p.choices.find((c) => c.id !== p.answer).id;
    const r = await page.evaluate(async ([id, step, choice, reveal]) => {
      const pn = window.panelnav;
      const shows = () => {
        const on = pn.layers_on();
        return (reveal.paused === undefined || pn.is_paused() === reveal.paused)
          && (reveal.parts === undefined || pn.field_parts() === reveal.parts)
          && Object.entries(reveal.layers ?? {}).every(([name, want]) => on.includes(name) === want);
      };
      pn.open_lesson(id, step);
      const opened = pn.lesson_state()?.step === step;
      const before = shows();
      const buttons = [...document.querySelectorAll("[data-predict]")].map((b) => b.dataset.predict);
      document.querySelector(`[data-predict="${choice}"]`).click();
      const fb = document.getElementById("lesson-feedback");
      const after = shows();
      pn.set_paused(true); // seen; the run need not go on
      await new Promise((ok) => setTimeout(ok, 100));
      return { opened, before, after, buttons, right: fb.dataset.right, text: fb.textContent, said: window.__said.includes(fb.textContent) };
    }, [l.id, k + 1, choice, p.reveal]);
    const hidden = Object.keys(p.reveal).length === 0 || !r.before;
    check(r.opened && r.buttons.length === p.choices.length && r.right === String(right)
      && r.text.startsWith(right ? "Right." : "Not quite") && r.text.includes(p.why) && r.after && hidden && r.said,
    `${at}: a ${right ? "right" : "wrong"} answer ("${choice}") is told ${right ? "right" : "not quite"} with why, and only then revealed (before ${r.before}, after ${r.after}, live region ${r.said})`);
  }
}

/** The task of step `k` of lesson `l`: unmet when the step opens, met once its worked example
 * is made (the page's own check, every 500 ms, says so). */
async function checkTask(page, l, k, check) {
  const t = l.steps[k].task;
  const at = `${l.id} step ${k + 1}`;
  const t0 = Date.now();
  const r = await page.evaluate(async ([id, step, answer, example]) => {
    const pn = window.panelnav;
    pn.open_lesson(id, step);
    // A prediction first: answer it to see the task.
    if (answer) document.querySelector(`[data-predict="${answer}"]`).click();
    pn.set_paused(true);
    const st = document.getElementById("lesson-task-status");
    const start = [st.dataset.met, st.textContent];
    pn.lesson_edit(JSON.stringify(example));
    for (let i = 0; i < 40 && st.dataset.met !== "true"; i++) await new Promise((ok) => setTimeout(ok, 100));
    return { start, met: st.dataset.met, text: st.textContent };
  }, [l.id, k + 1, l.steps[k].predict?.answer ?? null, t.example]);
  check(r.start[0] === "false" && r.start[1].startsWith("Not yet") && r.met === "true" && r.text === `Done. ${t.met}`,
    `${at}: the task is not met at the start ("${r.start[1].slice(0, 40)}...") and met by its example ("${r.text.slice(0, 40)}...", ${((Date.now() - t0) / 1000).toFixed(1)} s)`);
}
