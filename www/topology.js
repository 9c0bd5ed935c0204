// The superposition and flow-topology controls: which parts of the flow the field shows, the
// stagnation layer, and the selected obstacle's own circulation with the auto rule's value.
const $ = (id) => document.getElementById(id);
const fmt = (g) => (g == null ? "-" : `${g >= 0 ? "+" : ""}${g.toFixed(2)} m²/s`);

// Show the circulation read-out of obstacle `selected` (null: none picked).
export function refreshCirculation(pn, selected) {
  const slider = $("circ-slider");
  if (selected == null) {
    $("circ-selected").textContent = "no obstacle (click one)";
    $("circ-value").textContent = "-";
    $("circ-auto").textContent = "auto: -";
    slider.disabled = true;
    return;
  }
  const r = JSON.parse(pn.circulation_readout(selected));
  slider.disabled = false;
  $("circ-selected").textContent = `obstacle ${selected}`;
  if (document.activeElement !== slider) slider.value = String(r.own ?? r.used ?? 0);
  $("circ-value").textContent = r.own == null ? `policy (${fmt(r.used)})` : fmt(r.own);
  $("circ-auto").textContent = r.auto == null
    ? "auto: the laser has not seen this obstacle yet"
    : `auto: ${fmt(r.auto)}, passes on the ${r.auto_side}; in use: ${fmt(r.used)}, the ${r.used_side} side (seen along the flow)`;
}

// Wire the controls; `selected()` gives the obstacle picked now.
export function wireTopology(pn, call, saveToUrl, selected) {
  for (const el of document.querySelectorAll("input[name=parts]")) {
    el.addEventListener("change", () => { if (el.checked) call(pn.set_field_parts, el.value); });
  }
  $("circ-slider").addEventListener("input", (e) => {
    const k = selected();
    if (k == null) return;
    if (call(pn.set_obstacle_circulation, k, Number(e.target.value))) saveToUrl();
    refreshCirculation(pn, k);
  });
  $("circ-clear").addEventListener("click", () => {
    const k = selected();
    if (k == null) return;
    if (call(pn.set_obstacle_circulation, k, null)) saveToUrl();
    refreshCirculation(pn, k);
  });
}
