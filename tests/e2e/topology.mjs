// Superposition and flow topology, in the page: each part of the flow alone changes the
// picture and the sum restores it; the stagnation layer finds and draws points and dividing
// streamlines; the circulation control moves the selected obstacle's stagnation points and
// the auto read-out is shown. `ctx`: { mode, check, decodePng, changedFraction, canvas }.
export async function checkTopology(page, { check, decodePng, changedFraction, canvas }) {
  // Paused with the particles off, the picture changes only by what these checks do.
  await page.evaluate(() => { window.panelnav.set_paused(true); window.panelnav.set_layer("particles", false); });
  const shot = async () => { await page.waitForTimeout(400); return decodePng(await canvas.screenshot()); };
  const sum = await shot();
  const diffs = [];
  for (const part of ["freestream", "sink", "panels"]) {
    await page.check(`#parts-${part}`);
    const shown = await page.evaluate(() => window.panelnav.field_parts());
    diffs.push([part, shown, changedFraction(sum, await shot())]);
  }
  await page.check("#parts-sum");
  const restored = changedFraction(sum, await shot());
  const text = diffs.map(([p, s, d]) => `${p} (${s}): ${(d * 100).toFixed(1)} %`).join(", ");
  check(diffs.every(([p, s, d]) => s === p && d > 0.05), `each part alone changes the picture (${text})`);
  check(restored < 0.005, `back to the sum restores the picture (${(restored * 100).toFixed(2)} % of pixels differ)`);

  await page.check("#stagnation-layer");
  await page.evaluate(() => window.panelnav.select_obstacle(0));
  await page.waitForTimeout(600);
  const drawn = JSON.parse(await page.evaluate(() => window.panelnav.topology_drawn()));
  check(drawn.points > 0 && drawn.dividing > 0, `the stagnation layer draws points and dividing streamlines (${JSON.stringify(drawn)})`);
  const readout = JSON.parse(await page.evaluate(() => window.panelnav.circulation_readout(0)));
  const onBody = async (bodies) => JSON.parse(await page.evaluate(() => window.panelnav.stagnation_points()))
    .filter((p) => bodies.includes(p.body)).map((p) => p.position);
  const before = await onBody(readout.bodies);
  const auto = readout.auto ?? 1;
  const own = -Math.sign(auto || 1) * Math.min(10, Math.max(1, Math.round(Math.abs(auto) * 20) / 20));
  await page.fill("#circ-slider", String(own));
  await page.waitForTimeout(500);
  const set = JSON.parse(await page.evaluate(() => window.panelnav.circulation_readout(0)));
  const after = await onBody(set.bodies);
  const moved = before.length && after.length
    ? Math.max(...after.map((a) => Math.min(...before.map((b) => Math.hypot(a[0] - b[0], a[1] - b[1])))))
    : 0;
  check(Math.abs(set.own - own) < 1e-9 && Math.abs(set.used - own) < 1e-9, `the circulation control sets obstacle 0's own value (${own}: ${JSON.stringify(set)})`);
  check(moved > 0.02, `the stagnation points move with the circulation (${before.length} -> ${after.length} points, ${(moved * 100).toFixed(1)} cm)`);
  await page.waitForTimeout(500);
  const autoText = await page.textContent("#circ-auto");
  check(readout.auto != null && /auto: [+-]\d/.test(autoText) && /passes on the (left|right)/.test(autoText), `the auto read-out is shown (${autoText})`);
  const hashed = await page.evaluate(() => decodeURIComponent(location.hash));
  check(hashed.includes('"circulation"'), "the address keeps the obstacle's circulation");
  await page.click("#circ-clear");
  const cleared = JSON.parse(await page.evaluate(() => window.panelnav.circulation_readout(0)));
  check(cleared.own === null, `"Use the policy's value" clears it (${JSON.stringify(cleared)})`);
  await page.uncheck("#stagnation-layer");
  await page.evaluate(() => { window.panelnav.set_layer("particles", true); window.panelnav.set_paused(false); });
}
