// The responsive layout's glue. The canvas takes the arena's aspect (CSS variable
// --arena-aspect on #stage), so on a phone the arena fills the width and the controls follow
// below; the colour legend is a strip under the canvas, never over the arena, and collapses to
// one button. window.panelnav gains the read-outs the browser test checks the layout with.

const PHONE = window.matchMedia("(max-width: 760px)");

// Keep --arena-aspect at the framed arena's width / height. Polled: a preset, an import, a
// shared link or a parameter edit may each change the arena, and the call is cheap.
function followArenaAspect(app, stage) {
  let shown = 0;
  const update = () => {
    let heightOverWidth;
    try { heightOverWidth = app.arena_aspect(); } catch { return; /* busy: next time */ }
    if (!(heightOverWidth > 0) || Math.abs(heightOverWidth - shown) < 1e-6) return;
    shown = heightOverWidth;
    stage.style.setProperty("--arena-aspect", `1 / ${heightOverWidth.toFixed(6)}`);
  };
  update();
  setInterval(update, 500);
}

// The legend's collapse button: collapsed, only the button shows. A phone starts expanded too:
// the strip is small and sits below the arena.
function wireLegendCollapse($) {
  const legend = $("legend"), button = $("legend-collapse");
  const set = (collapsed) => {
    legend.classList.toggle("collapsed", collapsed);
    button.setAttribute("aria-expanded", String(!collapsed));
    button.textContent = collapsed ? "Legend" : "Hide";
    button.title = collapsed ? "Show the colour legend" : "Collapse the colour legend";
  };
  button.addEventListener("click", () => set(!legend.classList.contains("collapsed")));
  set(false);
}

// The stage's overlays that sit at its bottom (the probe read-out) stay above the legend strip:
// --legend-height follows the strip's height (0 while the legend is hidden).
function followLegendHeight(stage, legend) {
  const update = () => stage.style.setProperty("--legend-height", `${legend.hidden ? 0 : legend.offsetHeight}px`);
  new ResizeObserver(update).observe(legend); // hiding it resizes it to 0 too
  update();
}

const rectOf = (el) => {
  const r = el.getBoundingClientRect();
  return { x: r.left, y: r.top, width: r.width, height: r.height };
};

/** Install the layout on the started `app`; `$` looks an element up by id. */
export function installLayout(app, $) {
  const stage = $("stage");
  followArenaAspect(app, stage);
  wireLegendCollapse($);
  followLegendHeight(stage, $("legend"));
  // What the page looks like now, in CSS pixels of the viewport: for the browser test and for
  // anyone checking a layout by hand from the console.
  window.panelnav.layout_report = () => {
    const canvas = rectOf($("view"));
    const legendEl = $("legend");
    const xy = Array.from(app.robot_screen_positions());
    const robots = [];
    for (let k = 0; k + 1 < xy.length; k += 2) robots.push([canvas.x + xy[k], canvas.y + xy[k + 1]]);
    return {
      phone: PHONE.matches,
      viewport: { width: window.innerWidth, height: window.innerHeight },
      scroll_width: document.documentElement.scrollWidth,
      canvas,
      legend: legendEl.hidden ? null : rectOf(legendEl),
      legend_collapsed: legendEl.classList.contains("collapsed"),
      robots,
      robot_radius_px: app.robot_screen_radius(),
      arena_aspect: app.arena_aspect(),
    };
  };
}
