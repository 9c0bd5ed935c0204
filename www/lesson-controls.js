// The controls a lesson screen may show (at most six, named in www/lessons.json), each made
// here from the app's own methods: the same calls the Lab's controls make. `make(spec, ctx)`
// returns the control's element and a `refresh()` that brings it up to date with the app.
import { drawAccuracy } from "./lessons.js";

let serial = 0;
const el = (tag, props = {}, ...children) => {
  const e = Object.assign(document.createElement(tag), props);
  e.append(...children);
  return e;
};
const uid = (base) => `lc-${base}-${++serial}`;
const labelled = (text, input) => el("label", {}, `${text} `, input);
const fmt = (g) => (g == null ? "-" : `${g >= 0 ? "+" : ""}${g.toFixed(2)} m²/s`);
const parse = (s) => { try { return JSON.parse(s); } catch { return null; } };

// Each maker: (spec, ctx) -> { node, refresh }. ctx: { pn, call, changed, say }.
const MAKERS = {
  play({ pn }) {
    const b = el("button", { type: "button", id: uid("play") }, "Play");
    b.addEventListener("click", () => pn.set_paused(!pn.is_paused()));
    return { node: b, refresh: () => { b.textContent = pn.is_paused() ? "Play" : "Pause"; } };
  },
  reset({ pn, call, changed }) {
    const b = el("button", { type: "button", id: uid("reset") }, "Reset");
    b.addEventListener("click", () => { call(pn.reset); changed(); });
    return { node: b };
  },
  speed({ pn }) {
    const s = el("select", { id: uid("speed") });
    for (const v of [1, 2, 5, 10]) s.append(new Option(`${v}x`, String(v)));
    s.addEventListener("change", () => pn.set_steps_per_frame(Number(s.value)));
    return {
      node: labelled("Speed", s),
      refresh: () => {
        const st = parse(pn.status());
        if (st && document.activeElement !== s && [...s.options].some((o) => Number(o.value) === st.steps_per_frame)) s.value = String(st.steps_per_frame);
      },
    };
  },
  parts({ pn, call }, spec) {
    const labels = { sum: "Sum", freestream: "Freestream", sink: "Sink", panels: "Panels", ...(spec.labels ?? {}) };
    const name = uid("parts");
    const box = el("fieldset", { className: "buttons lc-parts" }, el("legend", { className: "small" }, "Field shows"));
    const radios = Object.entries(labels).map(([value, text]) => {
      const r = el("input", { type: "radio", name, value, id: `${name}-${value}` });
      r.addEventListener("change", () => { if (r.checked) call(pn.set_field_parts, value); });
      box.append(el("label", { className: "check" }, r, ` ${text}`));
      return r;
    });
    return {
      node: box,
      refresh: () => {
        const now = pn.field_parts();
        for (const r of radios) r.checked = r.value === now;
      },
    };
  },
  "add-element"({ pn, call, changed, say }, spec) {
    const b = el("button", { type: "button", id: uid(`add-${spec.kind}`) }, `Add a ${spec.kind}`);
    b.title = spec.kind === "vortex" ? "v" : "o";
    b.addEventListener("click", () => { if (call(pn.add_element, spec.kind)) { changed(); say(pn.describe_focus()); } });
    return { node: b };
  },
  strength({ pn, call, changed }) {
    const r = el("input", { type: "range", min: "-3", max: "3", step: "0.05", value: "0", id: uid("strength"), disabled: true });
    const out = el("output", { htmlFor: r.id }, "-");
    let k = null;
    r.addEventListener("input", () => {
      if (k == null) return;
      if (call(pn.set_element_strength, k, Number(r.value))) changed();
      out.textContent = fmt(Number(r.value));
    });
    return {
      node: el("div", { className: "lc-row" }, labelled("Strength of the selected element", r), " ", out),
      refresh: () => {
        const f = parse(pn.focus());
        k = f?.kind === "element" ? f.index : null;
        r.disabled = k == null;
        const e = k == null ? null : parse(pn.elements())?.[k];
        if (e && document.activeElement !== r) r.value = String(e.strength);
        out.textContent = e ? `${f.name}: ${fmt(e.strength)}` : "select a vortex or source";
      },
    };
  },
  "panel-length"({ pn, call, changed }) {
    const i = el("input", { type: "number", min: "0.002", max: "0.2", step: "0.005", id: uid("panel-length") });
    i.addEventListener("change", () => { if (call(pn.set_param, "flow.panel_length", i.value)) changed(); });
    return {
      node: labelled("Panel length (m)", i),
      refresh: () => { if (document.activeElement !== i) i.value = String(parse(pn.scenario_json(false))?.flow?.panel_length ?? ""); },
    };
  },
  method({ pn, call, changed }) {
    const s = el("select", { id: uid("method") });
    for (const [v, t] of [["linear-vortex", "linear-vortex (second order)"], ["source-vortex", "source-vortex"], ["lumped-vortex", "lumped-vortex (paper)"]]) s.append(new Option(t, v));
    s.addEventListener("change", () => { if (call(pn.set_param, "flow.method", JSON.stringify(s.value))) changed(); });
    return {
      node: labelled("Method", s),
      refresh: () => { if (document.activeElement !== s) s.value = parse(pn.scenario_json(false))?.flow?.method ?? "linear-vortex"; },
    };
  },
  "accuracy-plot"({ pn, note }) {
    const b = el("button", { type: "button", id: uid("plot") }, "Plot error against N");
    const cv = el("canvas", { width: 560, height: 260, className: "lc-plot", id: uid("plot-canvas") });
    cv.setAttribute("role", "img");
    cv.setAttribute("aria-label", "Largest velocity error against the panel count, log-log, one line per panel method");
    cv.hidden = true;
    const out = el("p", { className: "small", id: uid("accuracy") });
    let curve = null;
    const current = () => {
      try {
        const n = pn.accuracy_scene_panels();
        const e = parse(pn.accuracy_error(n));
        out.textContent = `This scene: ${e.n} panels, ${e.method}: largest error ${(100 * e.max_error).toPrecision(2)} % of U`;
        out.dataset.error = String(e.max_error);
        return e;
      } catch (err) { out.textContent = String(err?.message ?? err); return null; }
    };
    const plot = () => {
      try { curve = parse(pn.accuracy_curve()); cv.hidden = false; drawAccuracy(cv, curve, current()); } catch (err) { note(String(err?.message ?? err)); }
    };
    b.addEventListener("click", plot);
    let shown = "";
    return {
      node: el("div", { className: "lc-accuracy" }, b, cv, out),
      show: plot,
      refresh: () => {
        // Recompute only when the scene's method or panel length changed.
        const sc = parse(pn.scenario_json(false));
        const key = `${sc?.flow?.method} ${sc?.flow?.panel_length}`;
        if (key === shown) return;
        shown = key;
        const e = current();
        if (curve && e) drawAccuracy(cv, curve, e);
      },
    };
  },
  circulation({ pn, call, changed }, spec) {
    const k = spec.obstacle ?? 0;
    const r = el("input", { type: "range", min: "-5", max: "5", step: "0.1", value: "0", id: uid("circulation") });
    const out = el("output", { htmlFor: r.id }, "-");
    const clear = el("button", { type: "button", id: uid("circulation-policy") }, "Policy's value");
    r.addEventListener("input", () => { if (call(pn.set_obstacle_circulation, k, Number(r.value))) changed(); });
    clear.addEventListener("click", () => { if (call(pn.set_obstacle_circulation, k, null)) changed(); });
    return {
      node: el("div", { className: "lc-row" }, labelled("Circulation Γ", r), " ", out, " ", clear),
      refresh: () => {
        const c = parse(pn.circulation_readout(k));
        if (!c) return;
        if (document.activeElement !== r) r.value = String(c.own ?? c.used ?? 0);
        out.textContent = `${fmt(c.used)}${c.own == null ? " (policy)" : ""}, ${c.used_side ?? "-"} side`;
      },
    };
  },
  layer({ pn, call }, spec) {
    const c = el("input", { type: "checkbox", id: uid(`layer-${spec.layer}`) });
    c.addEventListener("change", () => call(pn.set_layer, spec.layer, c.checked));
    return {
      node: el("label", { className: "check" }, c, ` ${spec.label ?? spec.layer}`),
      refresh: () => { c.checked = pn.layers_on().includes(spec.layer); },
    };
  },
  memory({ pn, call, changed }) {
    const s = el("select", { id: uid("memory") });
    s.append(new Option("current scan (paper)", "current-scan"), new Option("accumulate", "accumulate"));
    s.addEventListener("change", () => { if (call(pn.set_param, "sensor.memory", JSON.stringify(s.value))) changed(); });
    return {
      node: labelled("Memory", s),
      refresh: () => { if (document.activeElement !== s) s.value = parse(pn.scenario_json(false))?.sensor?.memory ?? "accumulate"; },
    };
  },
  "follower-law"({ pn, call, changed }) {
    const s = el("select", { id: uid("follower-law") });
    s.append(new Option("paper (eq. 20)", "paper"), new Option("slot-flow (own flow to the slot)", "slot-flow"));
    s.addEventListener("change", () => { if (call(pn.set_param, "control.follower_law", JSON.stringify(s.value))) changed(); });
    return {
      node: labelled("Follower law", s),
      refresh: () => { if (document.activeElement !== s) s.value = parse(pn.scenario_json(false))?.control?.follower_law ?? "slot-flow"; },
    };
  },
  fling({ pn, call, changed, say }) {
    const b = el("button", { type: "button", id: uid("fling") }, "Fling the selected obstacle");
    b.title = "f";
    b.addEventListener("click", () => {
      const f = parse(pn.focus());
      if (f?.kind !== "obstacle") { say("Select an obstacle first: click it, or Tab to it in the arena."); return; }
      if (call(pn.fling_selected)) { changed(); say(pn.describe_focus()); }
    });
    return { node: b };
  },
  readout({ pn }, spec) {
    const p = el("p", { className: "small lc-readout", id: uid(`readout-${spec.of}`) });
    return {
      node: p,
      refresh: () => {
        if (spec.of === "replans") p.textContent = `Re-plans: ${parse(pn.status())?.replans ?? "-"}`;
        if (spec.of === "ghost") p.textContent = parse(pn.ghost_status())?.text ?? "APF: off";
      },
    };
  },
};

/** Make the control `spec` (`{type, ...}`); null for an unknown type. */
export function makeControl(spec, ctx) {
  const make = MAKERS[spec.type];
  if (!make) return null;
  const c = make(ctx, spec);
  c.node.classList.add("lc");
  c.node.dataset.control = spec.type;
  return c;
}
