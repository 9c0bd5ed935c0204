// The help: every key of the one key map (the app's `keys()`, the list the native window
// prints too) and the pointer's gestures, in a dialog opened by the Keys button or `?`. And
// the particles' motion: still from the start where the reader asked for reduced motion.

/** Wire the help dialog and the particle-motion switch to the app's methods `pn`. */
export function installHelp(pn, $) {
  const dialog = $("help");
  const rows = JSON.parse(pn.keys()).map(([keys, what]) => {
    const tr = document.createElement("tr");
    const k = document.createElement("td");
    keys.split(" / ").forEach((key, i) => {
      if (i) k.append(" / ");
      k.append(Object.assign(document.createElement("kbd"), { textContent: key }));
    });
    tr.append(k, Object.assign(document.createElement("td"), { textContent: what }));
    return tr;
  });
  const fit = document.createElement("tr");
  fit.append(Object.assign(document.createElement("td"), { innerHTML: "<kbd>0</kbd>" }),
    Object.assign(document.createElement("td"), { textContent: "fit the arena into the view" }));
  dialog.querySelector("tbody").replaceChildren(...rows, fit);

  const open = () => { if (!dialog.open) dialog.showModal(); };
  $("help-open").addEventListener("click", open);
  $("help-close").addEventListener("click", () => dialog.close());
  window.addEventListener("panelnav-help", open);

  const moving = $("particles-moving");
  if (window.matchMedia("(prefers-reduced-motion: reduce)").matches) pn.set_particles_paused(true);
  moving.addEventListener("change", () => pn.set_particles_paused(!moving.checked));
  // `p` in the arena switches them too: keep the box in step.
  setInterval(() => { try { moving.checked = !pn.particles_paused(); } catch { /* busy */ } }, 500);
}
