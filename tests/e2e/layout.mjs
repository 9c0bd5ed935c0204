// The responsive layout, checked on the desktop page the other checks use and on the same page
// resized to a phone's 390 x 844 CSS px (a second page would cost a wasm start on SwiftShader;
// the device pixel ratio stays 1): the arena canvas fills the phone's width at the arena's
// aspect, the colour legend is a small strip that covers neither the arena nor a robot and
// collapses, the controls follow below, nothing scrolls sideways, and the canvas is not blank.
import { writeFileSync } from "node:fs";
import { frames, until } from "./wait.mjs";

const PHONE = { width: 390, height: 844 };

/** Area of the intersection of two `{x, y, width, height}` rectangles. */
function overlapArea(a, b) {
  const w = Math.min(a.x + a.width, b.x + b.width) - Math.max(a.x, b.x);
  const h = Math.min(a.y + a.height, b.y + b.height) - Math.max(a.y, b.y);
  return w > 0 && h > 0 ? w * h : 0;
}

/** Whether a disc of radius `r` about `[x, y]` touches the rectangle. */
function discTouches([x, y], r, rect) {
  const dx = Math.max(rect.x - x, 0, x - (rect.x + rect.width));
  const dy = Math.max(rect.y - y, 0, y - (rect.y + rect.height));
  return dx * dx + dy * dy < r * r;
}

const fmt = (r) => (r ? `${r.width.toFixed(0)}x${r.height.toFixed(0)}+${r.x.toFixed(0)}+${r.y.toFixed(0)}` : "none");

/** The legend checks every layout shares; `where` names the layout in the messages. */
function checkLegend(r, where, check) {
  check(r.legend !== null, `${where}: the colour legend is shown`);
  if (!r.legend) return;
  const canvasArea = r.canvas.width * r.canvas.height;
  const share = (r.legend.width * r.legend.height) / canvasArea;
  check(share <= 0.1, `${where}: the legend is at most a tenth of the canvas area (${(100 * share).toFixed(1)} %, legend ${fmt(r.legend)})`);
  const over = overlapArea(r.legend, r.canvas);
  check(over === 0, `${where}: the legend covers none of the arena canvas (${over.toFixed(0)} px² of ${fmt(r.canvas)})`);
  const covered = r.robots.filter((p) => discTouches(p, r.robot_radius_px + 2, r.legend));
  check(r.robots.length > 0 && covered.length === 0,
    `${where}: the legend is over none of the ${r.robots.length} robots (${covered.length} covered)`);
}

/** Run the layout checks on the running demo `page`; `ctx` holds `mode`, `check`, `decodePng`, `stats`, `outDir`. */
export async function checkLayout(page, ctx) {
  const { check } = ctx;
  const desktop = await page.evaluate(() => window.panelnav.layout_report());
  check(!desktop.phone && desktop.scroll_width <= desktop.viewport.width,
    `desktop: nothing scrolls sideways (${desktop.scroll_width} <= ${desktop.viewport.width} px)`);
  checkLegend(desktop, "desktop", check);

  const desktopSize = page.viewportSize();
  const phone = page;
  await phone.setViewportSize(PHONE);
  try {
    // The layout and the backing store follow the new size on the next frames.
    await until(phone, (w) => {
      const r = window.panelnav.layout_report();
      return r.phone && Math.abs(r.canvas.width - w) <= 1;
    }, PHONE.width);
    await frames(phone, 3);
    const r = await phone.evaluate(() => window.panelnav.layout_report());
    const scene = await phone.evaluate(() => JSON.parse(window.panelnav.scenario_json(false)).name);
    console.log(`info [${ctx.mode}] phone layout (${scene}): canvas ${fmt(r.canvas)}, legend ${fmt(r.legend)}, scroll width ${r.scroll_width}, arena aspect ${r.arena_aspect.toFixed(3)}`);
    check(r.phone, "phone: the page takes its phone layout at 390 px");
    check(Math.abs(r.canvas.width - PHONE.width) <= 1 && Math.abs(r.canvas.x) <= 1,
      `phone: the canvas fills the width (${r.canvas.width.toFixed(1)} of ${PHONE.width} px at x ${r.canvas.x.toFixed(1)})`);
    check(scene === "paper-fig4" && r.canvas.height >= 0.5 * PHONE.height,
      `phone: the ${scene} canvas is at least half the viewport tall (${r.canvas.height.toFixed(0)} >= ${0.5 * PHONE.height} px)`);
    // At the arena's aspect, to a pixel's rounding, while that fits 85 % of the viewport.
    const expected = Math.min(r.canvas.width * r.arena_aspect, 0.85 * PHONE.height);
    check(Math.abs(r.canvas.height - expected) <= 1.5,
      `phone: the canvas has the arena's aspect (${r.canvas.height.toFixed(1)} px tall, ${expected.toFixed(1)} expected)`);
    check(r.scroll_width <= r.viewport.width, `phone: nothing scrolls sideways (${r.scroll_width} <= ${r.viewport.width} px)`);
    checkLegend(r, "phone", check);
    const side = await phone.evaluate(() => {
      const s = document.getElementById("side").getBoundingClientRect();
      return { top: s.top, visible: s.height > 0 };
    });
    check(side.visible && side.top >= r.canvas.y + r.canvas.height,
      `phone: the controls follow below the arena (panel top ${side.top.toFixed(0)} px, canvas bottom ${(r.canvas.y + r.canvas.height).toFixed(0)} px)`);

    await phone.click("#legend-collapse");
    const collapsed = await phone.evaluate(() => window.panelnav.layout_report());
    check(collapsed.legend_collapsed && collapsed.legend.height < r.legend.height / 1.5,
      `phone: the legend collapses (${r.legend.height.toFixed(0)} -> ${collapsed.legend.height.toFixed(0)} px tall)`);
    await phone.click("#legend-collapse");
    const expanded = await phone.evaluate(() => window.panelnav.layout_report());
    check(!expanded.legend_collapsed && Math.abs(expanded.legend.height - r.legend.height) < 1, "phone: and expands again");

    const shot = await (await phone.$("#view")).screenshot();
    writeFileSync(new URL(`${ctx.mode}-phone.png`, ctx.outDir), shot);
    writeFileSync(new URL(`${ctx.mode}-phone-page.png`, ctx.outDir), await phone.screenshot());
    const s = ctx.stats(ctx.decodePng(shot));
    check(s.std > 10, `phone: the canvas is not blank (luma std ${s.std.toFixed(1)})`);
    const banner = await phone.$eval("#error", (e) => (e.hidden ? "" : e.textContent));
    check(!banner, `phone: no error banner${banner ? `: ${banner}` : ""}`);
  } finally {
    await phone.setViewportSize(desktopSize);
  }
}
