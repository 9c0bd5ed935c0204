// Record the arena canvas to a WebM clip (canvas.captureStream + MediaRecorder) and offer it
// for download as panelnav-<scene>.webm. Where the browser cannot, the page says why.

/** WebM types to try, best first. */
const WEBM_TYPES = ["video/webm;codecs=vp9", "video/webm;codecs=vp8", "video/webm"];
/** Frames per second asked of the canvas stream. */
const FPS = 30;
/** A clip stops by itself after this long, so that a forgotten recording cannot fill memory. */
const MAX_CLIP_MS = 120_000;

/**
 * The WebM type this browser records, or the reason it cannot: `{ mimeType }` or `{ reason }`.
 * `env` holds what is checked (`MediaRecorder` and the `canvas`), so the test can ask about a
 * browser that lacks each of them.
 */
export function recordingSupport(env) {
  const Recorder = env.MediaRecorder;
  if (typeof Recorder !== "function") {
    return { reason: "Recording is not available: this browser has no MediaRecorder." };
  }
  if (typeof env.canvas?.captureStream !== "function") {
    return { reason: "Recording is not available: this browser cannot capture a canvas as video (no captureStream)." };
  }
  const isSupported = typeof Recorder.isTypeSupported === "function" ? (t) => Recorder.isTypeSupported(t) : () => false;
  const mimeType = WEBM_TYPES.find(isSupported);
  if (!mimeType) {
    return { reason: "Recording is not available: this browser cannot record WebM video." };
  }
  return { mimeType };
}

/** A file-name-safe form of the scene's name. */
function clipName(sceneName) {
  const slug = String(sceneName || "scene").toLowerCase().replace(/[^a-z0-9-]+/g, "-").replace(/^-+|-+$/g, "");
  return `panelnav-${slug || "scene"}.webm`;
}

/**
 * Wire the Record button; `sceneName()` names the clip. Adds `start_recording`,
 * `stop_recording` (a promise of the clip's size in bytes), `is_recording`,
 * `recording_bytes` (what the running recorder has delivered so far: the recorder hands over
 * its data every second), `last_recording_bytes` and `last_recording_name` to `window.panelnav`.
 */
export function installRecording($, sceneName) {
  const canvas = $("view"), button = $("record"), link = $("record-link"), note = $("record-note");
  let recorder = null, stopTimer = 0, finished = null;
  let last = { bytes: 0, name: "", url: "" };
  // Bytes the running recorder has delivered so far (0 when none is running).
  let deliveredBytes = 0;

  const showButton = (recording) => {
    button.textContent = recording ? "Stop recording" : "Record clip";
    button.setAttribute("aria-pressed", String(recording));
  };

  const start = () => {
    if (recorder) return true;
    const support = recordingSupport({ MediaRecorder: window.MediaRecorder, canvas });
    if (support.reason) { note.textContent = support.reason; return false; }
    let stream;
    try {
      stream = canvas.captureStream(FPS);
      recorder = new MediaRecorder(stream, { mimeType: support.mimeType });
    } catch (err) {
      stream?.getTracks().forEach((t) => t.stop());
      recorder = null;
      note.textContent = `Recording could not start: ${err?.message ?? err}`;
      return false;
    }
    const chunks = [], name = clipName(sceneName());
    deliveredBytes = 0;
    recorder.addEventListener("dataavailable", (e) => {
      if (e.data.size) { chunks.push(e.data); deliveredBytes += e.data.size; }
    });
    finished = new Promise((resolve) => {
      recorder.addEventListener("stop", () => {
        stream.getTracks().forEach((t) => t.stop());
        clearTimeout(stopTimer);
        if (last.url) URL.revokeObjectURL(last.url);
        const blob = new Blob(chunks, { type: support.mimeType });
        last = { bytes: blob.size, name, url: blob.size ? URL.createObjectURL(blob) : "" };
        recorder = null;
        deliveredBytes = 0;
        showButton(false);
        if (last.url) {
          link.href = last.url;
          link.download = name;
          link.textContent = `Download ${name} (${(blob.size / 1024).toFixed(0)} KiB)`;
          link.hidden = false;
          note.textContent = "";
        } else {
          link.hidden = true;
          note.textContent = "The browser recorded no frames: the clip is empty.";
        }
        resolve(blob.size);
      }, { once: true });
    });
    // Deliver data every second: a clip cut short by a closed tab still has its first seconds.
    recorder.start(1000);
    stopTimer = setTimeout(() => { note.textContent = `Stopped after ${MAX_CLIP_MS / 1000} s.`; stop(); }, MAX_CLIP_MS);
    showButton(true);
    note.textContent = "Recording the arena...";
    return true;
  };

  const stop = () => {
    if (!recorder) return Promise.resolve(last.bytes);
    if (recorder.state !== "inactive") recorder.stop();
    return finished;
  };

  button.addEventListener("click", () => { if (recorder) stop(); else start(); });
  showButton(false);
  const support = recordingSupport({ MediaRecorder: window.MediaRecorder, canvas });
  if (support.reason) note.textContent = support.reason;

  Object.assign(window.panelnav, {
    start_recording: start,
    stop_recording: stop,
    is_recording: () => recorder !== null,
    recording_bytes: () => deliveredBytes,
    last_recording_bytes: () => last.bytes,
    last_recording_name: () => last.name,
  });
}
