// Waiting for the page, never for the clock: a software renderer on a loaded machine may take
// 50 ms or 2 s a frame, so a check waits for frames drawn or for the state it needs.

/**
 * Resolve after the page has run `n` animation frames. The app's frame callback was queued
 * before this one, so each frame counted here has also been simulated and drawn.
 */
export function frames(page, n = 2) {
  return page.evaluate((n) => new Promise((ok) => {
    let left = n;
    const tick = () => (--left <= 0 ? ok() : requestAnimationFrame(tick));
    requestAnimationFrame(tick);
  }), n);
}

/**
 * Poll `f(arg)` in the page once per animation frame until it returns a truthy value or
 * `timeoutMs` pass; resolves to the last value (falsy on time-out, so the check reports it).
 */
export async function until(page, f, arg = null, timeoutMs = 30_000) {
  return page.waitForFunction(f, arg, { timeout: timeoutMs, polling: "raf" })
    .then((h) => h.jsonValue(), async () => page.evaluate(f, arg));
}

/**
 * The desktop viewport every desktop page of the e2e opens at: just wider than the phone
 * layout's 760 px. Headless Chromium draws and composites the canvas on the CPU, about 100 ms
 * a frame at 1100x800 on WebGPU whatever the layers, so the pixels set how long every wait
 * for frames takes: at 820x600 a frame costs about half as much.
 */
export const DESKTOP = { width: 820, height: 600 };
