// Recording a clip: the Record button records the canvas until the recorder has delivered data
// (it hands it over every second; a loaded machine may take several seconds before its first
// frame reaches the encoder, so the check waits for data, not for a fixed time) and offers a WebM
// download named after the scene; where the browser lacks what that needs, the page says so
// (checked for each missing piece through the support test the button uses).

/** Run the recording checks on the running demo `page`; `ctx` holds `mode` and `check`. */
export async function checkRecording(page, ctx) {
  const { check } = ctx;
  const reasons = await page.evaluate(async () => {
    const { recordingSupport } = await import(new URL("recording.js", location.href).href);
    const canvas = document.getElementById("view");
    const noWebm = Object.assign(function FakeRecorder() {}, { isTypeSupported: () => false });
    return {
      noRecorder: recordingSupport({ canvas }).reason,
      noCapture: recordingSupport({ MediaRecorder: window.MediaRecorder ?? noWebm, canvas: {} }).reason,
      noWebm: recordingSupport({ MediaRecorder: noWebm, canvas }).reason,
      here: recordingSupport({ MediaRecorder: window.MediaRecorder, canvas }),
    };
  });
  check(/MediaRecorder/.test(reasons.noRecorder ?? ""), `without MediaRecorder the page says so (${reasons.noRecorder})`);
  check(/captureStream/.test(reasons.noCapture ?? ""), `without captureStream the page says so (${reasons.noCapture})`);
  check(/WebM/.test(reasons.noWebm ?? ""), `without a WebM type the page says so (${reasons.noWebm})`);

  if (reasons.here.reason) {
    // This browser cannot record: the page shows the reason where the button is.
    const note = await page.textContent("#record-note");
    check(note === reasons.here.reason, `this browser cannot record and the page says why (${note})`);
    return;
  }
  await page.evaluate(() => window.panelnav.set_paused(false));
  await page.click("#record");
  check(await page.evaluate(() => window.panelnav.is_recording()), `Record starts recording (${reasons.here.mimeType})`);
  const t0 = Date.now();
  const delivered = await page.waitForFunction(() => window.panelnav.recording_bytes() > 0, null, { timeout: 60_000 })
    .then(() => true, () => false);
  const recordedMs = Date.now() - t0;
  check(delivered, `the recorder delivers data while recording (after ${recordedMs} ms)`);
  await page.click("#record");
  await page.waitForFunction(() => !window.panelnav.is_recording() && !document.getElementById("record-link").hidden,
    null, { timeout: 30_000 }).catch(() => {});
  const clip = await page.evaluate(async () => {
    const a = document.getElementById("record-link");
    const head = a.href ? new Uint8Array(await (await fetch(a.href)).arrayBuffer()).subarray(0, 4) : [];
    return {
      bytes: window.panelnav.last_recording_bytes(), name: a.download, href: a.href, hidden: a.hidden,
      magic: Array.from(head).map((b) => b.toString(16).padStart(2, "0")).join(""),
    };
  });
  console.log(`info [${ctx.mode}] recorded ${clip.bytes} bytes in ${(recordedMs / 1000).toFixed(1)} s as ${clip.name}`);
  check(clip.bytes > 0 && !clip.hidden && clip.href.startsWith("blob:"), `Stop offers a non-empty clip (${clip.bytes} bytes)`);
  check(clip.name === "panelnav-paper-fig4.webm", `the clip is named after the scene (${clip.name})`);
  // Every WebM file opens with the EBML magic number.
  check(clip.magic === "1a45dfa3", `the clip is WebM (starts with ${clip.magic})`);
}
