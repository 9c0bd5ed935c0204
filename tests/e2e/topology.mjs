import { frames as waitFrames } from "./wait.mjs";

// Superposition and flow topology, in the page: each part of the flow alone changes the
// picture and the sum restores it; the stagnation layer finds and draws points and dividing
// streamlines; the circulation control moves the selected obstacle's stagnation points and
// the auto read-out is shown. `ctx`: { mode, check, decodePng, changedFraction, canvas }.
export async function checkTopology(page, { check, decodePng, changedFraction, canvas }) {
  // Paused with the particles off, the picture changes only by what these checks do.
  await page.evaluate(() => { window.panelnav.set_paused(true); window.panelnav.set_layer("particles", false); });
  await page.check("#stagnation-layer");
  await page.evaluate(() => window.panelnav.select_obstacle(0));
  // A square from the middle of the canvas is enough to see a picture change, and cheaper to
  // read back than the whole canvas on a software renderer.
  const box = await canvas.boundingBox();
  const side = Math.min(240, box.width, box.height);
  const clip = { x: box.x + (box.width - side) / 2, y: box.y + (box.height - side) / 2, width: side, height: side };
  // Two animation frames after a change, the frame that draws it has been presented.
  const frames = () => waitFrames(page, 2);
  const shot = async () => { await frames(); return decodePng(await page.screenshot({ clip })); };
  const sum = await shot();
  const diffs = [];
  for (const part of ["freestream", "sink", "panels"]) {
    await page.check(`#parts-${part}`);
    const shown = await page.evaluate(() => window.panelnav.field_parts());
    diffs.push([part, shown, changedFraction(sum, await shot())]);
  }
  await page.check("#parts-sum");
  const back = await shot();
  const restored = changedFraction(sum, back);
  const text = diffs.map(([p, s, d]) => `${p} (${s}): ${(d * 100).toFixed(1)} %`).join(", ");
  check(diffs.every(([p, s, d]) => s === p && d > 0.05), `each part alone changes the picture (${text})`);
  check(restored < 0.005, `back to the sum restores the picture (${(restored * 100).toFixed(2)} % of pixels differ)`);

  const drawn = JSON.parse(await page.evaluate(() => window.panelnav.topology_drawn()));
  check(drawn.points > 0 && drawn.dividing > 0, `the stagnation layer draws points and dividing streamlines (${JSON.stringify(drawn)})`);
  const readout = JSON.parse(await page.evaluate(() => window.panelnav.circulation_readout(0)));
  const onBody = async (bodies) => JSON.parse(await page.evaluate(() => window.panelnav.stagnation_points()))
    .filter((p) => bodies.includes(p.body)).map((p) => p.position);
  const before = await onBody(readout.bodies);
  const auto = readout.auto ?? 1;
  const own = -Math.sign(auto || 1) * Math.min(10, Math.max(1, Math.round(Math.abs(auto) * 20) / 20));
  await page.fill("#circ-slider", String(own));
  const changed = changedFraction(back, await shot());
  check(changed > 0.02, `the circulation changes the drawn flow (${(changed * 100).toFixed(1)} % of pixels)`);
  const set = JSON.parse(await page.evaluate(() => window.panelnav.circulation_readout(0)));
  const after = await onBody(set.bodies);
  const moved = before.length && after.length
    ? Math.max(...after.map((a) => Math.min(...before.map((b) => Math.hypot(a[0] - b[0], a[1] - b[1])))))
    : 0;
  check(Math.abs(set.own - own) < 1e-9 && Math.abs(set.used - own) < 1e-9, `the circulation control sets obstacle 0's own value (${own}: ${JSON.stringify(set)})`);
  check(moved > 0.02, `the stagnation points move with the circulation (${before.length} -> ${after.length} points, ${(moved * 100).toFixed(1)} cm)`);
  // The side panel refreshes its read-outs every 400 ms.
  const inUse = `in use: ${own >= 0 ? "+" : ""}${own.toFixed(2)}`;
  await page.waitForFunction((t) => document.getElementById("circ-auto")?.textContent.includes(t), inUse, { timeout: 3000 })
    .catch(() => {});
  const autoText = await page.textContent("#circ-auto");
  check(readout.auto != null && /auto: [+-]\d/.test(autoText) && /passes on the (left|right)/.test(autoText) && autoText.includes(inUse), `the auto read-out is shown (${autoText})`);
  const hashed = await page.evaluate(() => decodeURIComponent(location.hash));
  check(hashed.includes('"circulation"'), "the address keeps the obstacle's circulation");
  await page.click("#circ-clear");
  const cleared = JSON.parse(await page.evaluate(() => window.panelnav.circulation_readout(0)));
  check(cleared.own === null, `"Use the policy's value" clears it (${JSON.stringify(cleared)})`);
  await page.uncheck("#stagnation-layer");
  await page.evaluate(() => { window.panelnav.set_layer("particles", true); window.panelnav.set_paused(false); });
}
