// Accessibility and the small screen: axe-core (WCAG 2.1 A and AA rules) finds no serious or
// critical violation on any lesson screen or on the Lab (axeCheck, called on each screen by
// lesson_screens.mjs); a lesson works on a 390 x 844 phone; with prefers-reduced-motion the
// particles start still. These read the page's DOM and the app's state, which do not depend on
// the GPU backend (the pictures are checked on both by the other modules), so browser.mjs runs
// them on one backend only. `ctx`: { browser, url, mode, check, decodePng, changedFraction }.
import { AxeBuilder } from "@axe-core/playwright";
import { openPage } from "./lesson_screens.mjs";
import { frames, until } from "./wait.mjs";

const TAGS = ["wcag2a", "wcag2aa", "wcag21a", "wcag21aa"];

/** Run axe on `page` as it is; `name` names the screen in the message. */
export async function axeCheck(page, name, check) {
  const result = await new AxeBuilder({ page }).withTags(TAGS).analyze();
  const bad = result.violations.filter((v) => v.impact === "serious" || v.impact === "critical");
  const all = result.violations.map((v) => `${v.id} (${v.impact}, ${v.nodes.length})`);
  check(bad.length === 0, `axe, ${name}: no serious or critical WCAG 2.1 A/AA violation${bad.length ? `: ${bad.map((v) => `${v.id}: ${v.nodes.map((n) => n.target.join(" ")).join(", ")}`).join("; ")}` : ""}${all.length ? ` (others: ${all.join(", ")})` : ""}`);
}

/** The phone and reduced motion (axe runs on each screen in lesson_screens.mjs). */
export async function checkA11y(ctx) {
  const { browser, url, mode, check, decodePng, changedFraction } = ctx;
  const t0 = Date.now();
  const errors = [];

  // A lesson on a phone: the arena fills the width, the step and its choices follow below,
  // nothing scrolls sideways, and a prediction can be answered by touch.
  {
    const { context, page } = await openPage(browser, `${url}#lesson=minima`, errors,
      { viewport: { width: 390, height: 844 }, isMobile: true, hasTouch: true });
    try {
      await until(page, () => window.panelnav.lesson_state()?.lesson === "minima", null, 30_000);
      const r = await page.evaluate(() => {
        const rect = (id) => { const b = document.getElementById(id).getBoundingClientRect(); return { x: b.x, y: b.y, w: b.width, h: b.height }; };
        return { canvas: rect("view"), step: rect("lesson-step-text"), scroll: document.documentElement.scrollWidth, width: innerWidth };
      });
      check(Math.abs(r.canvas.w - 390) <= 1 && r.step.y >= r.canvas.y + r.canvas.h - 1 && r.scroll <= r.width,
        `phone: the arena fills the width (${r.canvas.w.toFixed(0)} px), the step follows below (y ${r.step.y.toFixed(0)}), nothing scrolls sideways (${r.scroll} px)`);
      await page.tap('[data-predict="flow"]');
      const fb = await page.$eval("#lesson-feedback", (e) => e.dataset.right);
      check(fb === "true", `phone: a prediction is answered by touch (right: ${fb})`);
    } finally {
      await context.close();
    }
  }

  // prefers-reduced-motion: the particles start still, and stay still in a paused picture.
  {
    const { context, page } = await openPage(browser, `${url}#lab`, errors, { reducedMotion: "reduce" });
    try {
      await page.evaluate(() => window.panelnav.set_paused(true));
      await frames(page, 3);
      const still = await page.evaluate(() => window.panelnav.particles_paused());
      const canvas = await page.$("#view");
      const a = decodePng(await canvas.screenshot());
      // Twelve frames: with moving particles that changes far more than the bound below.
      await frames(page, 12);
      const moved = changedFraction(a, decodePng(await canvas.screenshot()));
      const box = await page.isChecked("#particles-moving");
      check(still && !box && moved < 0.001, `reduced motion: the particles start still (paused ${still}, box ${box}, ${(moved * 100).toFixed(3)} % of pixels change while paused)`);
    } finally {
      await context.close();
    }
  }
  check(errors.length === 0, `a11y and phone: no console error${errors.length ? `: ${errors.join(" | ")}` : ""}`);
  console.log(`info [${mode}] accessibility, phone and reduced-motion checks took ${((Date.now() - t0) / 1000).toFixed(1)} s`);
}
