// The lesson screens: a picker and one screen per lesson (www/lessons.json) over the same app
// and renderer. A step sets its scene, may ask for a prediction (buttons with data-predict:
// the run starts or the layer shows only after the answer, then the page says whether it was
// right and why) and may set a task checked from the simulation's own state. Progress is kept
// in localStorage. `#lesson=ID` and `#lesson=ID&step=K` (K from 1) link to a lesson and a
// step; `#s=` links, `#lab` and no hash open the Lab (today's full page); `?embed&lesson=ID`
// shows only the arena and the lesson, for an iframe. Scenes, checks and edits run in Rust
// (src/session/lesson); this module draws the screen and never blocks the Lab: if the lessons
// cannot load, the Lab works as always and says so.
import { makeControl } from "./lesson-controls.js";

const STORE = "panelnav-progress-v1";
const $ = (id) => document.getElementById(id);
const parse = (s) => { try { return JSON.parse(s); } catch { return null; } };

// --- progress in the browser's storage (absent storage: progress lasts the visit) ---------
let memory = {};
function progress() {
  try { return JSON.parse(localStorage.getItem(STORE) ?? "{}") ?? {}; } catch { return memory; }
}
function saveProgress(p) {
  memory = p;
  try { localStorage.setItem(STORE, JSON.stringify(p)); } catch { /* private mode: memory only */ }
}
function lessonProgress(id) {
  const p = progress();
  p[id] ??= { step: 0, answers: {}, right: {}, tasks: {} };
  return [p, p[id]];
}

// --- where the address points ---------------------------------------------------------------
/** `{lesson, step, embed}` from the query (`?embed&lesson=ID&step=K`) or the hash. */
export function route() {
  const q = new URLSearchParams(location.search);
  const embed = q.has("embed");
  const h = location.hash.startsWith("#lesson=") ? new URLSearchParams(location.hash.slice(1)) : null;
  const from = embed && q.has("lesson") ? q : h;
  const lesson = from?.get("lesson") ?? null;
  const step = Math.max(0, (parseInt(from?.get("step") ?? "1", 10) || 1) - 1);
  return { lesson, step, embed };
}

/** Whether the address opens a lesson screen (not the Lab); read before the lessons load. */
export function opensLesson() {
  const r = route();
  return r.lesson !== null && r.lesson !== "lab";
}

/**
 * Install the lesson screens on the started app. `pn`: the app's methods; `call(f, ...args)`
 * reports a refusal in the note line; `refreshLab()` brings the Lab's inputs up to date.
 * Returns the handle `window.panelnav` gains: `lessons()`, `open_lesson(id, step)`,
 * `lesson_state()`.
 */
export function installLessonScreens(pn, { call, note, refreshLab }) {
  const body = document.body;
  const r0 = route();
  body.classList.toggle("embed", r0.embed);
  body.classList.toggle("lesson-mode", opensLesson());
  let lessons = [];
  let current = null; // { lesson, step, answered, taskMet }
  let controls = [];

  const say = (text) => {
    const live = $("live");
    if (!live || !text) return;
    // The same text twice is still news: clear, then set in the next task.
    live.textContent = "";
    setTimeout(() => { live.textContent = text; }, 30);
  };
  const applyScene = (spec) => (spec && Object.keys(spec).length ? call(pn.apply_scene, JSON.stringify(spec)) : true);

  // --- the picker ---
  function drawPicker() {
    const list = $("lesson-list");
    const p = progress();
    list.replaceChildren(...lessons.map((l, i) => {
      const steps = l.steps.length;
      const lp = p[l.id];
      const done = lp ? stepsDone(l, lp) : 0;
      const a = Object.assign(document.createElement("a"), { href: `#lesson=${l.id}`, textContent: `${i + 1}. ${l.title}` });
      a.dataset.lessonLink = l.id;
      const mark = Object.assign(document.createElement("span"), { className: "small lesson-mark" });
      mark.textContent = done >= steps ? " done" : done ? ` ${done} of ${steps} steps` : "";
      const li = document.createElement("li");
      li.append(a, mark);
      return li;
    }));
  }
  function stepsDone(l, lp) {
    return l.steps.filter((s, k) => (!s.predict || lp.answers?.[k] != null) && (!s.task || lp.tasks?.[k])
      && (s.predict || s.task || lp.seen?.[k])).length;
  }

  // --- one step ---
  function chain(l, k) {
    const start = Math.max(0, l.steps.slice(0, k + 1).map((s) => !!(s.scene?.preset || s.scene?.scenario)).lastIndexOf(true));
    return l.steps.slice(start, k + 1).map((s) => s.scene ?? {});
  }
  function showStep(l, k, fresh) {
    k = Math.min(Math.max(0, k), l.steps.length - 1);
    const s = l.steps[k];
    current = { lesson: l, step: k, answered: null, taskMet: false };
    const scenes = fresh ? chain(l, k) : [s.scene ?? {}];
    let ok = true;
    for (const spec of scenes) ok = applyScene(spec) && ok;
    if (!ok) note(`this step's scene could not be set: ${$("dragnote").textContent}`);
    const [p, lp] = lessonProgress(l.id);
    lp.step = k;
    (lp.seen ??= {})[k] = true;
    saveProgress(p);
    $("lesson-title").textContent = l.title;
    $("lesson-progress").textContent = `Step ${k + 1} of ${l.steps.length}`;
    $("lesson-step-title").textContent = s.title;
    const text = $("lesson-step-text");
    text.textContent = s.text;
    text.dataset.step = String(k + 1);
    $("lesson-feedback").textContent = "";
    delete $("lesson-feedback").dataset.right;
    // The prediction.
    const pr = s.predict;
    $("lesson-predict").hidden = !pr;
    if (pr) {
      $("lesson-question").textContent = pr.question;
      $("lesson-choices").replaceChildren(...pr.choices.map((c) => {
        const b = Object.assign(document.createElement("button"), { type: "button", textContent: c.label });
        b.dataset.predict = c.id;
        b.setAttribute("aria-pressed", "false");
        b.addEventListener("click", () => answer(c.id));
        return b;
      }));
    }
    // The task, once any prediction is answered.
    $("lesson-task").hidden = !s.task || !!pr;
    if (s.task) $("lesson-task-text").textContent = s.task.text;
    $("lesson-task-status").textContent = "";
    delete $("lesson-task-status").dataset.met;
    // Controls and navigation.
    $("lesson-prev").disabled = k === 0;
    const last = k === l.steps.length - 1;
    const next = lessons[lessons.indexOf(l) + 1];
    $("lesson-next").textContent = last ? (next ? `Next lesson: ${next.title}` : "All lessons") : "Next step";
    setAddress(l.id, k);
    refresh();
    say(`${l.title}, step ${k + 1} of ${l.steps.length}: ${s.title}. ${s.text}`);
  }
  function answer(choice) {
    const c = current;
    const pr = c?.lesson.steps[c.step].predict;
    if (!pr) return;
    const first = c.answered === null;
    if (first) c.answered = choice;
    for (const b of $("lesson-choices").children) b.setAttribute("aria-pressed", String(b.dataset.predict === c.answered));
    const right = c.answered === pr.answer;
    const label = pr.choices.find((x) => x.id === pr.answer)?.label ?? pr.answer;
    const text = (right ? "Right. " : `Not quite: it is "${label}". `) + pr.why;
    const fb = $("lesson-feedback");
    fb.textContent = first ? text : `You answered first: ${pr.choices.find((x) => x.id === c.answered)?.label}. ${text}`;
    fb.dataset.right = String(right);
    if (first) {
      applyScene(pr.reveal);
      if (pr.show) controls.find((x) => x.spec.type === pr.show)?.show?.();
      const [p, lp] = lessonProgress(c.lesson.id);
      // The first answer ever given is the one kept.
      lp.answers[c.step] ??= choice;
      lp.right[c.step] ??= right;
      saveProgress(p);
      if (c.lesson.steps[c.step].task) $("lesson-task").hidden = false;
    }
    say(fb.textContent);
    drawPicker();
  }
  function checkTask() {
    const c = current;
    const task = c?.lesson.steps[c.step].task;
    if (!task || $("lesson-task").hidden) return;
    let verdicts;
    try { verdicts = JSON.parse(pn.lesson_verdict(JSON.stringify(task.goals))); } catch { return; /* busy */ }
    // Once met it stays met for this visit: a finished run restarts after a pause.
    const met = c.taskMet || verdicts.every((v) => v.met);
    const st = $("lesson-task-status");
    st.dataset.met = String(met);
    st.dataset.values = JSON.stringify(verdicts.map((v) => v.value));
    st.textContent = met ? `Done. ${task.met}` : `Not yet. ${task.hint}`;
    if (met && !c.taskMet) {
      c.taskMet = true;
      const [p, lp] = lessonProgress(c.lesson.id);
      lp.tasks[c.step] = true;
      saveProgress(p);
      say(`Task done. ${task.met}`);
      drawPicker();
    }
  }
  function refresh() {
    for (const c of controls) { try { c.refresh?.(); } catch { /* busy: next time */ } }
    checkTask();
  }

  // --- one lesson ---
  function openLesson(id, step = 0) {
    const l = lessons.find((x) => x.id === id);
    if (!l) { note(`no lesson '${id}'`); openLab(); return; }
    const lab = l.id === "lab";
    body.classList.toggle("lesson-mode", !lab);
    $("lesson-picker").hidden = true;
    $("lesson-panel").hidden = false;
    controls = [];
    const box = $("lesson-controls");
    box.replaceChildren();
    const ctx = { pn, call, note, say, changed: () => setTimeout(refresh, 0) };
    for (const spec of l.controls) {
      const c = makeControl(spec, ctx);
      if (c) { c.spec = spec; controls.push(c); box.append(c.node); }
    }
    box.hidden = controls.length === 0;
    $("lesson-goal").textContent = l.goal;
    showStep(l, step, true);
    if (lab) refreshLab();
  }
  function openLab() {
    current = null;
    controls = [];
    body.classList.remove("lesson-mode");
    $("lesson-panel").hidden = true;
    $("lesson-picker").hidden = false;
    // Lesson-only state goes; the scene stays, so a lesson's scene can be tried in the Lab.
    call(pn.apply_scene, JSON.stringify({ elements: [], allow_elements: false }));
    refreshLab();
    drawPicker();
  }
  function setAddress(id, k) {
    const r = route();
    const url = r.embed ? `?embed&lesson=${id}&step=${k + 1}` : `#lesson=${id}&step=${k + 1}`;
    try { history.replaceState(null, "", url); } catch { /* a sandboxed frame */ }
  }
  function follow(r = route()) {
    if (r.lesson) openLesson(r.lesson, r.step); else if (current) openLab();
  }

  // --- wiring ---
  $("lesson-prev").addEventListener("click", () => current && showStep(current.lesson, current.step - 1, true));
  $("lesson-next").addEventListener("click", () => {
    if (!current) return;
    const l = current.lesson;
    if (current.step + 1 < l.steps.length) { showStep(l, current.step + 1, false); return; }
    const next = lessons[lessons.indexOf(l) + 1];
    if (next) location.hash = `lesson=${next.id}`; else location.hash = "lab";
  });
  $("lesson-embed").addEventListener("click", async () => {
    if (!current) return;
    const l = current.lesson;
    const src = `${location.origin}${location.pathname}?embed&lesson=${l.id}`;
    const code = `<iframe src="${src}" title="panelnav lesson: ${l.title}" width="960" height="640" style="border:0;max-width:100%" loading="lazy"></iframe>`;
    const area = $("lesson-embed-code");
    area.value = code;
    area.hidden = false;
    let copied = false;
    try { await navigator.clipboard.writeText(code); copied = true; } catch { /* no clipboard here */ }
    area.select();
    $("lesson-embed-note").textContent = copied ? "Embed code copied." : "Select the code above and copy it.";
  });
  window.addEventListener("hashchange", () => follow());
  setInterval(() => { if (current) refresh(); }, 500);

  // --- the lessons ---
  fetch(new URL("./lessons.json", import.meta.url))
    .then((r) => { if (!r.ok) throw new Error(`HTTP ${r.status}`); return r.json(); })
    .then((data) => {
      lessons = data.lessons;
      drawPicker();
      // The address as the page opened: the Lab may have written its scene over it since.
      follow(r0.lesson ? r0 : route());
      if (!current) openLab();
    })
    .catch((err) => {
      body.classList.remove("lesson-mode");
      $("lesson-panel").hidden = true;
      $("lesson-load-note").textContent = `The lessons could not be loaded (${err?.message ?? err}); the Lab below works as always.`;
    });

  return {
    lessons: () => lessons.map((l) => ({
      id: l.id, title: l.title,
      steps: l.steps.map((s) => ({ title: s.title, text: s.text, predict: !!s.predict, task: !!s.task })),
    })),
    open_lesson: (id, step = 1) => openLesson(id, Math.max(0, step - 1)),
    lesson_state: () => current && {
      lesson: current.lesson.id, step: current.step + 1, answered: current.answered, task_met: current.taskMet,
      progress: progress()[current.lesson.id] ?? null,
    },
  };
}
