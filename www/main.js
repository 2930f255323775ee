// App start-up and wiring: the WASM engine, the two views, tabs, file drop, exports, and the
// read-only `window.mktState` that tests (and curious users) can read.

import { initEngine } from "./engine.js";
import { FIGURES, figureById } from "./figures.js";
import { HandwritingView, K_CHOICES, prefetchLetter } from "./handwriting.js";
import { decodeState, encodeState, loadLocal, loadSession, saveLocal, saveSession, startHash } from "./persist.js";
import { PickPlaceView } from "./pickplace.js";
import { TARGET_COLOUR } from "./render2d.js";
import { $, installHelpTips, messageOf, setStatus, showError } from "./ui.js";

const app = { engine: null, hw: null, pp: null, view: "hw", ready: false, error: null, loadMs: null, ppStarted: null };

Object.defineProperty(window, "mktState", {
  enumerable: true,
  get() {
    return Object.freeze({
      ready: app.ready,
      error: app.error,
      view: app.view,
      loadMs: app.loadMs,
      // Where the start-up time went (ms): the WASM engine's load, the saved state's restore.
      loadStages: app.stages ? { ...app.stages } : null,
      figure: app.figure || null,
      linkHeld: app.heldLink !== undefined,
      figureReady: app.figureReady || 0,
      engineVersion: app.engine ? app.engine.version : null,
      caps: app.engine ? { ...app.engine.caps } : null,
      handwriting: app.hw ? app.hw.state() : null,
      pickPlace: app.pp ? app.pp.state() : null,
    });
  },
});

/**
 * Shows `view`. `push`: a new history entry (a tab click), so Back returns to the previous
 * view; otherwise the current entry is rewritten (start-up, Back/Forward, a typed hash).
 */
function selectView(view, { push = false } = {}) {
  const changed = app.view !== view;
  app.view = view;
  for (const tab of document.querySelectorAll(".tabs [role=tab]")) tab.setAttribute("aria-selected", String(tab.dataset.view === view));
  for (const sec of document.querySelectorAll("main > .view")) sec.hidden = sec.dataset.view !== view;
  const hash = currentHash();
  if (push && changed) history.pushState(null, "", `#${hash}`);
  else saveStateNow();
  if (view === "pp") startPickPlace();
  else app.hw?.redraw();
  if (view === "pp") app.pp?.redraw();
}

/** The state as a hash (persist.js): the view, the handwriting task, the robot settings. */
function currentHash() {
  const hw = app.hw ? app.hw.persistState() : null;
  const pp = app.pp ? app.pp.persistState() : null;
  return encodeState({ view: app.view, hw, pp });
}

/**
 * Writes the state to the URL and localStorage soon (coalesced: many edits in a burst make one
 * write, as browsers throttle history writes).
 */
function saveState() {
  if (app.saveTimer) return;
  app.saveTimer = setTimeout(() => {
    app.saveTimer = 0;
    saveStateNow();
  }, 150);
}

/**
 * Writes the state to the URL (replacing the entry) and to localStorage, when it changed.
 * Not during a drag (a via-point moves every frame; the release writes it).
 */
function saveStateNow() {
  if (!app.ready || !app.hw) return;
  const hw = app.hw.persistState();
  if (hw && (hw.dragging || hw.busy)) return;
  const hash = currentHash();
  // A link naming a file this browser does not have stays in the address bar (so it can be
  // copied on, or reloaded once the file is opened) until the user changes what is shown.
  if (app.heldLink !== undefined) {
    if (hash === app.heldBase) return;
    app.heldLink = undefined;
  }
  const previous = location.hash.slice(1);
  if (previous !== hash) {
    history.replaceState(null, "", `#${hash}`);
    // Only on a change: a repeated write (the coalesced one, then `pagehide`) must not forget
    // the hash a reload begun in between still carries.
    saveSession(previous, hash);
  }
  saveLocal(hash);
}

/**
 * Back, Forward or a typed or pasted link: a hash that is not the app's own state is applied
 * like a link opened in a new tab (letter or file, K, method, via-points, robot), then the view
 * it names is shown. A state it cannot apply leaves the current one as it was.
 */
async function onHashChange() {
  if (!app.ready) return;
  const hash = location.hash.slice(1);
  const linked = decodeState(location.hash);
  if (hash !== currentHash() && (linked.hw || linked.pp)) {
    app.ready = false; // no state write while the link is applied
    try {
      const notes = await restore(linked, { fromLink: true });
      if (app.heldLink !== undefined) app.heldBase = currentHash();
      if (notes.length) setStatus(`link: ${notes.join("; ")}`, true);
    } catch (e) {
      setStatus(`link not applied: ${messageOf(e)}`, true);
    } finally {
      app.ready = true;
    }
  }
  selectView(linked.view || app.view || "hw");
  saveStateNow();
}

/** Copies a link to this state (the URL) to the clipboard; says where it is if that fails. */
async function copyLink() {
  saveStateNow();
  const url = location.href;
  try {
    await navigator.clipboard.writeText(url);
    setStatus("link copied");
  } catch {
    setStatus(`link: ${url}`);
  }
  app.copiedLink = url;
}

/**
 * Restores a saved state: the letter or file with its K, the method, the via-points, the robot.
 * Returns what could not be applied as it was, in words (a K outside the list, a file this
 * browser does not keep); `fromLink`: the state came from the URL, which is then kept as it is
 * when its file is missing.
 */
async function restore(saved, { fromLink = false } = {}) {
  const hw = { ...(saved.hw || {}) };
  const notes = [];
  if (typeof hw.k === "number" && !K_CHOICES.includes(hw.k)) {
    const k = Math.min(K_CHOICES[K_CHOICES.length - 1], Math.max(K_CHOICES[0], hw.k));
    notes.push(`K = ${hw.k} is not offered (K = ${K_CHOICES[0]}–${K_CHOICES[K_CHOICES.length - 1]} or auto); K = ${k} is used`);
    hw.k = k;
  }
  if (hw.method) app.hw.setMethod(hw.method);
  let loaded = false;
  let missing = null;
  if (hw.file) {
    loaded = await app.hw.loadKeptFile(hw.file, { k: hw.k, dtw: hw.dtw });
    if (!loaded) {
      const text = `This ${fromLink ? "link" : "saved state"} shows the file “${hw.file}”, which this browser does not have (files stay on the computer that opened them). Open ${hw.file} with “Open file…” to see it${hw.via ? " (its via-points then come back)" : ""}; letter W is shown meanwhile.${fromLink ? " The link stays in the address bar." : ""}`;
      missing = text;
      notes.push(`${hw.file} is not in this browser: open it to see the linked state`);
      if (fromLink) app.heldLink = location.hash.slice(1);
    }
  }
  if (!loaded && hw.letter && LETTER_RE.test(hw.letter)) loaded = await app.hw.loadLetter(hw.letter, { k: hw.k });
  if (loaded) {
    if (hw.letter || hw.file) $("hw-letter").value = hw.letter || "";
  } else await app.hw.loadLetter("W");
  if (loaded && hw.via) app.hw.setViaPoints(hw.via);
  if (saved.pp) app.pp.setSettings(saved.pp);
  // Shown once W is in (its load clears the demos' error box).
  if (missing) showError("err-demos", missing);
  return notes;
}

const LETTER_RE = /^[A-Z]$/;

/** A 3D file opened or dropped in the handwriting view: opened in the pick-and-place view. */
async function openThreeD(name, bytes) {
  selectView("pp", { push: true });
  await app.ppStarted;
  const ok = await app.pp.openUserBytes(name, bytes);
  if (ok) setStatus(`${name}: 3D demonstrations, opened in the pick-and-place view`);
  return ok;
}

/** Sets up one of the paper's experiments (figures.js) and says what its figure shows. */
async function applyFigure(id) {
  const f = figureById(id);
  app.figure = f ? f.id : null;
  $("hw-figure-info").textContent = f ? f.text : "";
  if (!f) return;
  if (f.view === "pp") {
    selectView("pp", { push: true });
    await app.ppStarted;
    const all = $("pp-all");
    if (!all.checked) {
      all.checked = true;
      all.dispatchEvent(new Event("change"));
    }
    return;
  }
  if (app.view !== "hw") selectView("hw", { push: true });
  app.hw.setMethod(f.method);
  $("hw-letter").value = f.letter;
  if (!(await app.hw.loadLetter(f.letter, { k: f.k, via: f.via }))) return;
  const start = app.hw.persistState();
  if (start && start.via) {
    const keep = f.keep ? f.keep(start.via.times.length) : start.via.times.map((_, i) => i);
    const times = keep.map((i) => start.via.times[i]);
    app.hw.setViaPoints({ times, target: f.targets(keep.map((i) => start.via.target[i])) });
  }
  // The figure's task in view: demos, both curves and every via-point.
  app.hw.fitView();
  app.figureReady = (app.figureReady || 0) + 1;
}

function wireFigures() {
  const select = $("hw-figure");
  for (const f of FIGURES) {
    const o = document.createElement("option");
    o.value = f.id;
    o.textContent = f.label;
    select.appendChild(o);
  }
  select.addEventListener("change", () => applyFigure(select.value));
  // Another letter or file: the figure's set-up is left, so its line goes.
  const leave = () => {
    select.value = "";
    applyFigure("");
  };
  $("hw-letter").addEventListener("change", leave);
  $("hw-file").addEventListener("change", leave);
}

function startPickPlace() {
  if (!app.pp || app.ppStarted) return app.ppStarted;
  // The package's robot module (IK, joint paths) is loaded here, on the first visit, not at start.
  app.ppStarted = app.engine
    .loadRobot()
    .then(() => app.pp.start($("pp-dataset").value))
    .then(() => app.pp.redraw());
  return app.ppStarted;
}

function wireDrop() {
  const overlay = $("drop-overlay");
  let depth = 0;
  window.addEventListener("dragenter", (e) => {
    if (!e.dataTransfer || ![...e.dataTransfer.types].includes("Files")) return;
    depth++;
    overlay.hidden = false;
  });
  window.addEventListener("dragleave", () => {
    depth = Math.max(0, depth - 1);
    if (!depth) overlay.hidden = true;
  });
  window.addEventListener("dragover", (e) => e.preventDefault());
  window.addEventListener("drop", async (e) => {
    e.preventDefault();
    depth = 0;
    overlay.hidden = true;
    const file = e.dataTransfer && e.dataTransfer.files[0];
    if (!file) return;
    // Into the view on screen: the handwriting view hands 3D files on to pick and place.
    if (app.view === "pp") await app.pp.loadFile(file);
    else await app.hw.loadFile(file);
  });
}

function wireExports() {
  for (const b of document.querySelectorAll("#view-hw [data-export]")) b.addEventListener("click", () => app.hw.exportAs(b.dataset.export));
  for (const b of document.querySelectorAll("#view-pp [data-export]")) b.addEventListener("click", () => app.pp.exportAs(b.dataset.export));
}

async function start() {
  const t0 = performance.now();
  for (const tab of document.querySelectorAll(".tabs [role=tab]")) tab.addEventListener("click", () => selectView(tab.dataset.view, { push: true }));
  window.addEventListener("hashchange", onHashChange);
  window.addEventListener("popstate", onHashChange);
  window.addEventListener("pagehide", saveStateNow);
  $("copy-link").addEventListener("click", copyLink);
  // The URL's state, or this tab's newer one if the URL is what the tab last wrote (an edit
  // just before a reload), else the last visit's (localStorage), else letter W. Its letter is
  // fetched while the WASM module compiles.
  const fromUrl = decodeState(startHash(location.hash, loadSession()));
  const linked = !!(fromUrl.hw || fromUrl.pp);
  const saved = linked ? fromUrl : { ...decodeState(loadLocal() || ""), view: fromUrl.view };
  const firstLetter = saved.hw && saved.hw.letter && LETTER_RE.test(saved.hw.letter) ? saved.hw.letter : "W";
  prefetchLetter(firstLetter);
  // One source for the target colour: the canvas's (render2d.js); the legend's CSS reads it.
  document.documentElement.style.setProperty("--target", TARGET_COLOUR);
  installHelpTips();
  try {
    app.engine = await initEngine();
    app.stages = { engine: performance.now() - t0 };
  } catch (e) {
    app.error = `The WASM package could not be loaded: ${messageOf(e)}. Build it with scripts/build-wasm.sh (scripts/run.sh does it for you).`;
    setStatus("WASM package missing", true);
    showError("err-canvas", app.error);
    return;
  }
  app.hw = new HandwritingView(app.engine, { onState: saveState, onThreeD: openThreeD });
  app.pp = new PickPlaceView(app.engine, { onState: saveState });
  wireDrop();
  wireExports();
  wireFigures();
  let resizeFrame = 0;
  window.addEventListener("resize", () => {
    cancelAnimationFrame(resizeFrame);
    resizeFrame = requestAnimationFrame(() => {
      if (app.view === "hw") {
        app.hw.redraw();
        app.hw.updatePanels();
      } else {
        app.pp.redraw();
        app.pp.drawJoints();
      }
    });
  });
  const initial = fromUrl.view || saved.view || "hw";
  const tRestore = performance.now();
  const notes = await restore(saved, { fromLink: linked && location.hash.length > 1 });
  app.stages.restore = performance.now() - tRestore;
  app.view = initial;
  selectView(initial);
  if (initial === "pp") await app.ppStarted;
  app.loadMs = performance.now() - t0;
  app.ready = true;
  if (app.heldLink !== undefined) app.heldBase = currentHash();
  saveStateNow();
  setStatus(`WASM ${app.engine.version} · ready in ${Math.round(app.loadMs)} ms${notes.length ? ` · ${linked ? "link" : "last visit"}: ${notes.join("; ")}` : ""}`, notes.length > 0);
}

start().catch((e) => {
  app.error = messageOf(e);
  setStatus("start-up failed", true);
  console.error(e);
});
