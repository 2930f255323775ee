// The handwriting view: demonstrations → model → via-points → transferred trajectory.
// Every number shown comes from the engine (WASM); this file holds UI state, hit-testing and
// drawing calls only.

import { History } from "./history.js";
import { drawPanels } from "./hw-panels.js";
import { loadFile, saveFile } from "./persist.js";
import * as R from "./render2d.js";
import { $, clearError, download, fillSelect, fmt, messageOf, oneBased, showError, showNotes, urscriptOptions, wireUrscriptControl } from "./ui.js";

export const LETTERS = ["A", "B", "C", "D", "E", "F", "G", "H", "I", "K", "L", "M", "O", "Q", "T", "U", "V", "W", "X", "Z"];
// Starting settings for the built-in letters (the user can change both): the number of
// components and where the via-points start. "junctions": start, the K−1 component junctions
// and end (paper Case 1: one component per segment); "ends": start and end only (Case 2).
const PRESETS = {
  W: { k: 4, via: "junctions" }, V: { k: 2, via: "junctions" }, L: { k: 2, via: "junctions" },
  Z: { k: 3, via: "junctions" }, M: { k: 4, via: "junctions" }, N: { k: 3, via: "junctions" },
  C: { k: 3, via: "ends" }, O: { k: 4, via: "ends" }, U: { k: 3, via: "ends" }, G: { k: 5, via: "ends" },
};
const DEFAULT_PRESET = { k: "auto", via: "ends" };
/** The fixed K values the K list offers (besides auto); a link's K outside them is clamped. */
export const K_CHOICES = Array.from({ length: 12 }, (_, i) => i + 1);
// A component needs a few samples of its own: below this many per component, the fit is
// mostly its regularisation (a warning says so).
const MIN_SAMPLES_PER_COMPONENT = 5;
// The µs column: the median of this many timed batches, each of at least TIMING_BATCH_MS.
const TIMING_RUNS = 7;
const TIMING_BATCH_MS = 1;
// A drag frame's work above this (ms, running average) compares the other methods on every other frame.
const FRAME_BUDGET_MS = 12;
const SAMPLES = 200;
const HIT_VIA_PX = 13;
const HIT_LINE_PX = 9;
const HIT_VIA_TOUCH_PX = 22; // a 44 px target under a finger
const DRAWN_FILE = "drawn-demos.json"; // drawn strokes are kept (IndexedDB) under this name
const KEY_STEP_PX = 4; // an arrow key moves the selected via-point this far on screen
const KEY_STEP_LARGE_PX = 40; // with Shift
// Letters fetched ahead (prefetchLetter): the start page asks for its letter while the WASM
// module compiles; loadLetter takes the bytes from here once.
const prefetched = new Map();

/** Starts fetching built-in letter `letter`'s demonstrations now (the start page's, in parallel with the engine). */
export function prefetchLetter(letter) {
  if (prefetched.has(letter)) return;
  const bytes = fetchLetter(letter);
  bytes.catch(() => {}); // a failure is reported by loadLetter, if the letter is still wanted
  prefetched.set(letter, bytes);
}

async function fetchLetter(letter) {
  const res = await fetch(`/data/letters/${letter}.json`);
  if (!res.ok) throw new Error(`/data/letters/${letter}.json: HTTP ${res.status}; is the server serving data/?`);
  return new Uint8Array(await res.arrayBuffer());
}

export class HandwritingView {
  constructor(engine, { onState, onThreeD } = {}) {
    this.engine = engine;
    this.onState = onState || (() => {});
    // Where a 3D file goes (the pick-and-place view); it resolves to whether it was opened there.
    this.onThreeD = onThreeD || null;
    this.canvas = $("hw-canvas");
    this.history = new History();
    this.s = {
      sourceName: null, // "letter W", a file name, or "3 drawn demos"
      demos: null, // engine DemoSet (JS view: {dim, demos: [{t, x}]})
      fit: null, // engine Fit
      k: "auto",
      viaStyle: "junctions",
      dtw: false,
      method: "auto",
      overlay: false,
      via: null, // {times: number[], src: [x,y][], tgt: [x,y][]}
      selected: -1,
      hover: -1,
      session: null,
      traj: null, // {t: Float64Array, x: Float64Array} shown target (last valid)
      result: null, // full result of the last valid transfer
      others: [], // [{method, x}] overlay
      viaError: null, // {text, index}
      bounds: [0, 0, 1, 1],
      drawing: false,
      strokes: [], // drawn demos in world coordinates: [{t: [], xy: [[x, y]]}]
      ink: null, // the stroke being drawn, screen + world
      drag: null,
      dragTimes: [],
      frameTimes: [],
      lastDragMs: null,
      busy: false,
    };
    this.pending = null;
    this.frame = 0;
    this.view = null;
    this.zoom = { z: 1, px: 0, py: 0 }; // the user's zoom and pan (R.zoomView)
    this.pan = null;
    this.bindControls();
  }

  // ------------------------------------------------------------------ controls
  bindControls() {
    const s = this.s;
    fillSelect($("hw-letter"), [["", "—"], ...LETTERS.map((l) => [l, `letter ${l}`])], "W");
    fillSelect($("hw-k"), [["auto", "auto (BIC)"], ...K_CHOICES.map((k) => [k, String(k)])], "auto");
    $("hw-letter").addEventListener("change", (e) => e.target.value && this.loadLetter(e.target.value));
    $("hw-open").addEventListener("click", () => $("hw-file").click());
    $("hw-file").addEventListener("change", async (e) => {
      const f = e.target.files[0];
      e.target.value = "";
      if (f) await this.loadFile(f);
    });
    $("hw-dtw").addEventListener("change", (e) => {
      s.dtw = e.target.checked;
      if (s.demos) this.refit();
    });
    $("hw-k").addEventListener("change", async (e) => {
      s.k = e.target.value === "auto" ? "auto" : Number(e.target.value);
      $("hw-model-info").textContent = s.k === "auto" ? "fitting K = 2…15 and comparing BIC…" : `fitting K = ${s.k}…`;
      await nextPaint();
      this.refit({ keepVia: true });
    });
    $("hw-method").addEventListener("change", (e) => {
      s.method = e.target.value;
      this.showMethodHelp();
      this.rebuildSession();
    });
    this.showMethodHelp();
    wireUrscriptControl("hw", () => clearError("err-export-hw"));
    $("hw-overlay").addEventListener("change", (e) => {
      s.overlay = e.target.checked;
      this.computeOthers();
      this.redraw();
    });
    for (const id of ["show-demos", "show-ellipses", "show-source", "show-tube"]) $(id).addEventListener("change", () => this.redraw());
    $("hw-delete").addEventListener("click", () => this.deleteSelected());
    $("hw-undo").addEventListener("click", () => this.undo());
    $("hw-redo").addEventListener("click", () => this.redo());
    $("hw-reset").addEventListener("click", () => this.resetTargets());
    $("hw-draw").addEventListener("click", () => this.setDrawing(!s.drawing));
    $("hw-fit-drawn").addEventListener("click", () => this.fitDrawn());
    $("hw-clear-drawn").addEventListener("click", () => {
      s.strokes = [];
      this.updateDrawButtons();
      this.redraw();
    });
    this.canvas.addEventListener("keydown", (e) => this.onKey(e));
    this.canvas.addEventListener(
      "wheel",
      (e) => {
        e.preventDefault();
        const [px, py] = this.pointerPos(e);
        this.zoomBy(Math.exp(-e.deltaY * 0.0015), px, py);
      },
      { passive: false },
    );
    $("hw-fit-view").addEventListener("click", () => this.fitView());
    $("hw-zoom-in").addEventListener("click", () => this.zoomBy(1.25));
    $("hw-zoom-out").addEventListener("click", () => this.zoomBy(0.8));
    $("show-target-ellipses").addEventListener("change", () => this.redraw());
    this.canvas.addEventListener("pointerdown", (e) => this.onPointerDown(e));
    this.canvas.addEventListener("pointermove", (e) => this.onPointerMove(e));
    this.canvas.addEventListener("pointerup", (e) => this.onPointerUp(e));
    this.canvas.addEventListener("pointercancel", (e) => this.onPointerUp(e));
    this.canvas.addEventListener("lostpointercapture", (e) => {
      this.touches?.delete(e.pointerId);
      if (this.s.drag && this.s.drag.pointerId === e.pointerId) this.endDrag();
    });
  }

  /** The chosen method's help (its option's title), shown under the list for keyboard and touch users. */
  showMethodHelp() {
    const o = $("hw-method").selectedOptions[0];
    $("hw-method-help").textContent = o ? o.title : "";
  }

  onKey(e) {
    const s = this.s;
    const n = s.via && !s.drawing ? s.via.tgt.length : 0;
    const arrows = { ArrowLeft: [-1, 0], ArrowRight: [1, 0], ArrowUp: [0, 1], ArrowDown: [0, -1] };
    if (e.key === "Tab" && n && !e.ctrlKey && !e.altKey && !e.metaKey) {
      // Tab / Shift+Tab walk through the via-points; past the last (or first) one, focus leaves.
      const j = s.selected < 0 ? (e.shiftKey ? n - 1 : 0) : s.selected + (e.shiftKey ? -1 : 1);
      if (j < 0 || j >= n) {
        this.select(-1);
        return;
      }
      e.preventDefault();
      this.select(j);
    } else if (arrows[e.key] && n && !e.ctrlKey && !e.metaKey && !e.altKey) {
      e.preventDefault();
      if (s.selected < 0) this.select(0);
      else this.nudgeSelected(arrows[e.key], e.shiftKey ? KEY_STEP_LARGE_PX : KEY_STEP_PX);
    } else if ((e.key === "Insert" || e.key === "+") && n && !e.ctrlKey && !e.metaKey && !e.altKey) {
      e.preventDefault();
      this.addViaAfterSelected();
    } else if (e.key === "Delete" || e.key === "Backspace") {
      e.preventDefault();
      this.deleteSelected();
    } else if ((e.ctrlKey || e.metaKey) && e.key.toLowerCase() === "z") {
      e.preventDefault();
      if (e.shiftKey) this.redo();
      else this.undo();
    } else if ((e.ctrlKey || e.metaKey) && e.key.toLowerCase() === "y") {
      e.preventDefault();
      this.redo();
    } else if (e.key === "Escape" && this.s.drawing) {
      this.setDrawing(false);
    }
  }

  /** Zooms by `factor` about canvas point (px, py) (default: the centre). */
  zoomBy(factor, px = this.canvas.clientWidth / 2, py = this.canvas.clientHeight / 2) {
    this.zoom = R.zoomAbout(this.canvas, this.zoom, factor, px, py);
    this.redraw();
  }

  /** Fit to view: no zoom, and bounds that hold the demos, both curves and every via-point. */
  fitView() {
    const s = this.s;
    this.zoom = { z: 1, px: 0, py: 0 };
    if (s.fit && s.demos) {
      const arrays = [...s.demos.demos.map((d) => d.x), s.fit.repro.x];
      if (s.traj) arrays.push(s.traj.x);
      if (s.via) arrays.push(s.via.tgt.flat(), s.via.src.flat());
      s.bounds = R.boundsOf(arrays);
    }
    this.redraw();
  }

  /** Selects via-point `i` (−1: none) and says which one it is to a screen reader. */
  select(i) {
    const s = this.s;
    s.selected = i;
    this.updateButtons();
    this.redraw();
    this.announce();
  }

  /** Moves the selected via-point's target by `px` screen pixels in direction `dir` (y up). */
  nudgeSelected(dir, px) {
    const s = this.s;
    const i = s.selected;
    if (i < 0 || !this.view) return;
    const d = px / this.view.scale;
    const p = s.via.tgt[i];
    s.via.tgt[i] = [p[0] + dir[0] * d, p[1] + dir[1] * d];
    this.history.push(this.snapshot());
    if (!s.session) this.rebuildSession();
    else {
      try {
        s.session.setTarget(i, s.via.tgt[i]);
      } catch (e) {
        this.setViaError(e);
      }
      this.commitResult();
    }
    this.updateButtons();
    this.announce();
  }

  announce() {
    const s = this.s;
    const i = s.selected;
    const el = $("hw-announce");
    if (i < 0 || !s.via) {
      el.textContent = "";
      return;
    }
    const p = s.via.tgt[i];
    el.textContent = `via-point ${i + 1} of ${s.via.tgt.length} at x ${fmt(p[0], 2)}, y ${fmt(p[1], 2)}${s.viaError ? `: ${firstLine(oneBased(s.viaError.text))}` : ""}`;
  }

  // ------------------------------------------------------------------ loading
  /** Loads a built-in letter with its preset (or the given K and via-point style: a restored state, a paper figure). */
  async loadLetter(letter, { k, via } = {}) {
    const preset = { ...(PRESETS[letter] || DEFAULT_PRESET), ...(k !== undefined ? { k } : {}), ...(via ? { via } : {}) };
    let bytes;
    try {
      const ahead = prefetched.get(letter);
      prefetched.delete(letter);
      bytes = await (ahead || fetchLetter(letter));
    } catch (e) {
      showError("err-demos", `Could not load letter ${letter}: ${messageOf(e)}`);
      return false;
    }
    const ok = await this.useBytes(`${letter}.json`, bytes, { label: `letter ${letter}`, preset });
    if (ok) {
      this.s.origin = { letter };
      this.publish();
    }
    return ok;
  }

  /** A user's file: fitted, and kept (persist.js, IndexedDB) so a reload can open it again. */
  async loadFile(file) {
    const bytes = new Uint8Array(await file.arrayBuffer());
    return this.loadFileBytes(file.name, bytes, { keep: true });
  }

  /**
   * A file's bytes (opened, dropped or kept from an earlier visit), with K and DTW if restored.
   * `keep`: once fitted, the file is kept (IndexedDB) before the URL names it.
   */
  async loadFileBytes(name, bytes, { k, dtw, keep = false } = {}) {
    if (dtw !== undefined) $("hw-dtw").checked = dtw;
    const preset = { ...DEFAULT_PRESET, ...(k !== undefined ? { k } : {}) };
    const ok = await this.useBytes(name, bytes, { label: name, preset, fromFile: true });
    if (ok) {
      if (keep) await saveFile(name, bytes);
      this.s.origin = { file: name };
      this.publish();
    }
    return ok;
  }

  /** Opens the file kept under `name` (IndexedDB); false if it is not kept. */
  async loadKeptFile(name, options) {
    const bytes = await loadFile(name);
    return bytes ? this.loadFileBytes(name, bytes, options) : false;
  }

  /** Chooses the transfer method (a value of the #hw-method list); unknown names are ignored. */
  setMethod(method) {
    const select = $("hw-method");
    if (![...select.options].some((o) => o.value === method) || method === this.s.method) return;
    select.value = method;
    this.s.method = method;
    this.showMethodHelp();
    if (this.s.fit) this.rebuildSession();
  }

  /** Puts the via-points at the given times and targets (a restored state); sources from the model. */
  setViaPoints({ times, target }) {
    const s = this.s;
    if (!s.fit || times.length !== target.length || times.length < 2) return false;
    this.cancelPointer();
    s.via = { times: [...times], src: this.engine.sourceAt(s.fit, times), tgt: target.map((p) => [...p]) };
    s.selected = -1;
    this.history.push(this.snapshot());
    this.rebuildSession();
    this.updateButtons();
    return true;
  }

  /** What a link or a reload needs to come back here (persist.js encodes it). */
  persistState() {
    const s = this.s;
    if (!s.fit) return null;
    if (!s.origin) return { busy: true }; // demos being kept: nothing to write yet
    const via = s.via && s.via.times ? { times: [...s.via.times], target: s.via.tgt.map((p) => [...p]) } : null;
    return { ...s.origin, k: s.k, method: s.method, dtw: s.dtw, via, dragging: !!s.drag };
  }

  /** Imports `bytes` and fits them; on any error the previous demos, model and edits stay. */
  async useBytes(name, bytes, { label, preset, fromFile = false }) {
    let demos;
    try {
      demos = await this.engine.importFile(name, bytes);
    } catch (e) {
      showError("err-demos", messageOf(e));
      this.publish();
      return false;
    }
    if (demos.dim !== 2) {
      const dim = demos.dim;
      demos.free?.();
      if (dim === 3 && this.onThreeD && (await this.onThreeD(name, bytes))) {
        clearError("err-demos");
        return false;
      }
      showError("err-demos", `${name}: the handwriting view needs 2D demonstrations (x, y); this file has ${dim} spatial axes.${dim === 3 ? " Open it with “Open 3D demos…” in the pick-and-place view." : ""}`);
      this.publish();
      return false;
    }
    // Built-in letters are recorded evenly: plain time alignment. A file keeps the checkbox.
    const ok = await this.fitDemos(demos, { label, preset, dtw: fromFile ? $("hw-dtw").checked : false });
    if (ok) {
      clearError("err-demos");
      if (fromFile) $("hw-letter").value = "";
    }
    return ok;
  }

  /**
   * Fits `demos` with K (a number: here, at once; `auto`: in the fit worker, the page live
   * meanwhile). Resolves to the fit, or to null when a newer fit was started in the meantime
   * (this one, or its error, is then dropped); rejects with the core's error.
   */
  async fitModel(demos, options) {
    const generation = (this.fitGeneration = (this.fitGeneration || 0) + 1);
    const current = () => generation === this.fitGeneration;
    let fit;
    try {
      fit = options.k === "auto" ? await this.engine.fitInBackground(demos, options) : this.engine.fit(demos, options);
    } catch (e) {
      if (current()) throw e;
      return null;
    }
    if (current()) return fit;
    fit.free();
    return null;
  }

  /** Fits new demos; commits them only if the fit and transfer set-up succeed. */
  async fitDemos(demos, { label, preset, dtw }) {
    const s = this.s;
    const k = preset ? preset.k : s.k;
    if (k === "auto") $("hw-model-info").textContent = `${label}: fitting K = 2…15 and comparing BIC…`;
    let fit;
    try {
      fit = await this.fitModel(demos, { k, dtw, samples: SAMPLES });
    } catch (e) {
      demos.free?.();
      showError("err-demos", `${label}: ${messageOf(e)}`);
      this.updateInfo();
      this.publish();
      return false;
    }
    if (!fit) {
      demos.free?.();
      return false;
    }
    this.cancelPointer();
    this.s.demos?.free?.();
    this.s.fit?.free?.();
    s.demos = demos;
    s.fit = fit;
    s.sourceName = label;
    s.origin = null; // set by the caller once the source can be named in a link (letter, kept file)
    if (preset) {
      s.k = preset.k;
      s.viaStyle = preset.via;
      $("hw-k").value = String(preset.k);
    }
    s.dtw = dtw;
    this.goodK = s.k;
    this.goodDtw = dtw;
    s.modelWarning = modelWarningFor(k, demos, fit);
    $("hw-dtw").checked = dtw;
    clearError("err-model");
    s.bounds = R.boundsOf([...demos.demos.map((d) => d.x), fit.repro.x]);
    s.via = this.defaultVia(fit, s.viaStyle);
    s.selected = -1;
    this.history.reset(this.snapshot());
    s.traj = null;
    s.result = null;
    this.rebuildSession();
    this.updateInfo();
    this.loads = (this.loads || 0) + 1;
    this.publish();
    return true;
  }

  /**
   * Refits the current demos with the current K and DTW setting; keeps the user's via-points.
   * All or nothing: the new model is used only if its fit and its transfer both succeed; on
   * any error every panel (curve, β plot, tables, K list) stays on the last good model.
   */
  async refit({ keepVia = true, snapshot = null } = {}) {
    const s = this.s;
    if (!s.demos) return;
    const goodK = s.fit ? s.fit.k : null;
    const goodSetting = this.goodK ?? s.k;
    const refuse = (e) => {
      const stays = goodK !== null ? `\nThe model stays at K = ${goodK}${goodSetting === "auto" ? " (auto)" : ""}; choose another K.` : "";
      showError("err-model", `K = ${s.k}: ${messageOf(e)}${stays}`);
      if (goodK !== null) {
        s.k = goodSetting;
        $("hw-k").value = String(goodSetting);
        s.dtw = this.goodDtw ?? s.dtw;
        $("hw-dtw").checked = s.dtw;
      }
      this.updateInfo();
      this.publish();
    };
    let fit;
    try {
      fit = await this.fitModel(s.demos, { k: s.k, dtw: s.dtw, samples: SAMPLES });
    } catch (e) {
      refuse(e);
      return;
    }
    if (!fit) return;
    const edited = s.via && s.via.tgt.some((p, i) => p[0] !== s.via.src[i][0] || p[1] !== s.via.src[i][1]);
    // The user's via-points stay (positions, not times): their times are found again on the
    // new source reproduction.
    // An undo or redo across a K change (`snapshot`): that state's own via-points, times and all.
    const via = snapshot
      ? { times: snapshot.times ? [...snapshot.times] : null, src: snapshot.src.map((p) => [...p]), tgt: snapshot.tgt.map((p) => [...p]) }
      : !keepVia || !edited
        ? this.defaultVia(fit, s.viaStyle)
        : { times: null, src: s.via.src.map((p) => [...p]), tgt: s.via.tgt.map((p) => [...p]) };
    let opened;
    try {
      opened = this.openSession(fit, via, s.method);
    } catch (e) {
      fit.free();
      refuse(e);
      return;
    }
    clearError("err-model");
    this.cancelPointer();
    s.fit?.free?.();
    s.fit = fit;
    this.goodK = s.k;
    this.goodDtw = s.dtw;
    s.modelWarning = modelWarningFor(s.k, s.demos, fit);
    s.via = via;
    if (snapshot) s.selected = snapshot.selected;
    else if (!keepVia || !edited) s.selected = -1;
    s.selected = Math.min(s.selected, via.tgt.length - 1);
    // One history entry per K change, holding that K: an undo brings back the K with its via-points.
    if (!snapshot) this.history.push(this.snapshot());
    s.session?.free?.();
    s.session = opened.session;
    this.takeResult(opened.result);
    this.updateInfo();
  }

  /**
   * A transfer session for (fit, via-points, method) with its targets set and its full result
   * read. Throws the core's error (and frees the session) if the task is refused. Fills in
   * `via.times` when they were not given.
   */
  openSession(fit, via, method) {
    const session = this.engine.session(fit, { method, sourceVia: via.src, sourceViaTimes: via.times });
    try {
      const times = via.times || [...session.viaTimes()];
      via.tgt.forEach((p, i) => session.setTarget(i, p));
      const result = session.result();
      if (!via.times) via.times = times;
      return { session, result };
    } catch (e) {
      session.free();
      throw e;
    }
  }

  defaultVia(fit, style) {
    const times = this.engine.defaultViaTimes(fit, style);
    const src = this.engine.sourceAt(fit, times);
    return { times: [...times], src, tgt: src.map((p) => [...p]) };
  }

  // ------------------------------------------------------------------ transfer
  /** Builds the interactive transfer for the current model, via-points and method. */
  rebuildSession() {
    const s = this.s;
    if (!s.fit || !s.via) return;
    s.session?.free?.();
    s.session = null;
    try {
      const session = this.engine.session(s.fit, { method: s.method, sourceVia: s.via.src, sourceViaTimes: s.via.times });
      s.session = session;
      if (!s.via.times) s.via.times = [...session.viaTimes()];
      s.via.tgt.forEach((p, i) => session.setTarget(i, p));
      this.commitResult();
    } catch (e) {
      this.setViaError(e);
    }
    this.updatePanels();
    this.redraw();
  }

  /** Full result of the session (trajectory, knowledge, metrics, warnings) after an edit. */
  commitResult() {
    const s = this.s;
    if (!s.session) return;
    let result = null;
    try {
      result = s.session.result();
    } catch (e) {
      this.setViaError(e);
    }
    if (result) this.takeResult(result);
    else {
      this.computeOthers();
      this.updatePanels();
      this.redraw();
    }
  }

  /** Each via-point's distance to the transferred curve at its time (engine, target model). */
  measureViaErrors() {
    const s = this.s;
    try {
      s.viaErrors = s.session && s.via && s.via.times ? s.session.viaErrors(s.via.times, s.via.tgt) : null;
    } catch {
      s.viaErrors = null;
    }
  }

  /** Shows a new valid result: the curve, the overlay, every panel. */
  takeResult(result) {
    const s = this.s;
    s.result = result;
    s.resultK = s.fit.k;
    s.traj = { t: result.t, x: result.x, cov: result.cov };
    s.viaError = null;
    clearError("err-via");
    clearError("err-canvas");
    this.measureViaErrors();
    this.computeOthers({ timed: true });
    this.updatePanels();
    this.redraw();
  }

  setViaError(e) {
    const text = messageOf(e);
    const s = this.s;
    s.viaError = { text, index: viaIndexIn(text, s.via ? s.via.tgt.length : 0, s.selected) };
    showError("err-via", `${oneBased(text)}\nThe last valid trajectory stays on screen; move, delete or undo the via-point.`);
    this.publish();
  }

  /**
   * Every method on the current task (the overlay and the metrics table). `timed`: also time
   * each method's transfer with the browser's clock (engine.timeTransfer; after an edit, not
   * on every drag frame).
   */
  computeOthers({ timed = false } = {}) {
    const s = this.s;
    s.others = [];
    s.compare = null;
    if (!s.fit || !s.via || !s.via.times || s.viaError) return;
    const task = { sourceVia: s.via.src, sourceViaTimes: s.via.times, targetVia: s.via.tgt };
    // With the demos at hand, the ProMP baseline (promp) comes too: overlay and metrics only
    // (it needs the demos, so it is no interactive Transfer method). Should it refuse the task,
    // the other methods are still compared, and its message is kept (state `prompError`).
    s.prompError = null;
    try {
      try {
        s.compare = this.engine.compare(s.fit, task, s.demos);
      } catch (e) {
        if (!s.demos) throw e;
        s.compare = this.engine.compare(s.fit, task);
        s.prompError = messageOf(e);
      }
      s.others = s.compare.filter((c) => c.method !== s.method && c.x);
    } catch (e) {
      s.compare = null;
    }
    if (timed) this.scheduleTiming(task);
  }

  /**
   * The µs column, measured once the task has stayed unchanged for a moment (not on the edit's
   * own frame, nor at start-up): per method, the median of TIMING_RUNS batches of repeats, each
   * batch at least TIMING_BATCH_MS long (the browser's clock is coarse), one method per task so
   * the page stays live. A single timing swung 49–2 400 µs with the garbage collector and the
   * JIT; the median of batches is steady. Until measured, the column shows "…".
   */
  scheduleTiming(task) {
    const s = this.s;
    clearTimeout(this.timingTimer);
    const token = (this.timingToken = (this.timingToken || 0) + 1);
    s.timing = null;
    const methods = (s.compare || [{ method: s.method }]).map((c) => c.method);
    const fit = s.fit;
    const step = (i, acc) => {
      if (token !== this.timingToken || s.fit !== fit) return;
      if (i >= methods.length) {
        s.timing = acc;
        this.updatePanels();
        return;
      }
      const method = methods[i];
      const row = (s.compare || []).find((c) => c.method === method);
      if (method === "promp" || method === "kmp") {
        // promp and kmp give a trajectory, not a Transfer: the time measured around their call
        // in compareMethods(WithDemos) (metrics.timeMs), one run.
        const us = Number.isFinite(row?.metrics?.timeMs) ? row.metrics.timeMs * 1000 : NaN;
        acc[method] = { median: us, runs: [us], single: true };
      } else {
        try {
          const runs = [];
          for (let r = 0; r < TIMING_RUNS; r++) runs.push(this.engine.timeTransfer(fit, { method, ...task }, TIMING_BATCH_MS));
          acc[method] = { median: medianOf(runs), runs };
        } catch {
          acc[method] = { median: NaN, runs: [] };
        }
      }
      this.timingTimer = setTimeout(() => step(i + 1, acc), 0);
    };
    this.timingTimer = setTimeout(() => step(0, {}), 250);
  }

  // ------------------------------------------------------------------ edits
  snapshot() {
    const v = this.s.via;
    return v ? { k: this.s.k, times: v.times ? [...v.times] : null, src: v.src.map((p) => [...p]), tgt: v.tgt.map((p) => [...p]), selected: this.s.selected } : null;
  }

  restore(snap) {
    if (!snap) return;
    const s = this.s;
    this.cancelPointer();
    if (snap.k !== undefined && snap.k !== s.k && s.demos) {
      // The state undone to had another K: refit with it, then show that state's via-points.
      s.k = snap.k;
      $("hw-k").value = String(snap.k);
      $("hw-model-info").textContent = `fitting K = ${snap.k}…`;
      this.updateButtons();
      return this.refit({ snapshot: snap });
    }
    const structural = !s.via || !snap.times || !s.via.times || snap.times.length !== s.via.times.length || snap.times.some((t, i) => t !== s.via.times[i]);
    s.via = { times: snap.times ? [...snap.times] : null, src: snap.src.map((p) => [...p]), tgt: snap.tgt.map((p) => [...p]) };
    s.selected = Math.min(snap.selected, s.via.tgt.length - 1);
    if (structural || !s.session) this.rebuildSession();
    else {
      try {
        s.via.tgt.forEach((p, i) => s.session.setTarget(i, p));
      } catch (e) {
        this.setViaError(e);
      }
      this.commitResult();
    }
    this.updateButtons();
  }

  undo() {
    return this.restore(this.history.undo());
  }

  redo() {
    return this.restore(this.history.redo());
  }

  resetTargets() {
    const s = this.s;
    if (!s.fit) return;
    this.cancelPointer();
    s.via = this.defaultVia(s.fit, s.viaStyle);
    s.selected = -1;
    this.history.push(this.snapshot());
    this.rebuildSession();
  }

  deleteSelected() {
    const s = this.s;
    if (!s.via || s.selected < 0) return;
    if (s.via.tgt.length <= 2) {
      showError("err-via", "Start and end must stay: a task needs at least two via-points.");
      return;
    }
    const i = s.selected;
    s.via.times.splice(i, 1);
    s.via.src.splice(i, 1);
    s.via.tgt.splice(i, 1);
    s.selected = -1;
    this.history.push(this.snapshot());
    this.rebuildSession();
    this.updateButtons();
  }

  /**
   * The keyboard's way to add a via-point: on the red line halfway (in time) between the
   * selected via-point and the next one (the last selected, or none: before the last).
   */
  addViaAfterSelected() {
    const s = this.s;
    if (!s.traj || !s.via || !s.via.times || s.viaError) return;
    const n = s.via.times.length;
    const a = s.selected >= 0 && s.selected < n - 1 ? s.selected : n - 2;
    const t = (s.via.times[a] + s.via.times[a + 1]) / 2;
    const T = s.traj.t;
    let best = 0;
    for (let i = 1; i < T.length; i++) if (Math.abs(T[i] - t) < Math.abs(T[best] - t)) best = i;
    this.addViaAt(best);
    this.announce();
  }

  /** Adds a via-point at sample `i` of the shown target trajectory (the nearest time). */
  addViaAt(i) {
    const s = this.s;
    const t = s.traj.t[i];
    if (s.via.times.some((u) => Math.abs(u - t) < 1e-9)) return;
    const pos = this.engine.sourceAt(s.fit, [t])[0];
    const tgt = [s.traj.x[2 * i], s.traj.x[2 * i + 1]];
    let j = s.via.times.findIndex((u) => u > t);
    if (j < 0) j = s.via.times.length;
    s.via.times.splice(j, 0, t);
    s.via.src.splice(j, 0, pos);
    s.via.tgt.splice(j, 0, tgt);
    s.selected = j;
    this.history.push(this.snapshot());
    this.rebuildSession();
    this.updateButtons();
  }

  // ------------------------------------------------------------------ pointer
  pointerPos(e) {
    const r = this.canvas.getBoundingClientRect();
    return [e.clientX - r.left, e.clientY - r.top];
  }

  hitVia(px, py, radius = HIT_VIA_PX) {
    const s = this.s;
    if (!s.via || !this.view) return -1;
    let best = -1, bd = radius;
    s.via.tgt.forEach((p, i) => {
      const [qx, qy] = this.view.toScreen(p[0], p[1]);
      const d = Math.hypot(qx - px, qy - py);
      if (d <= bd) { bd = d; best = i; }
    });
    return best;
  }

  hitLine(px, py) {
    const s = this.s;
    if (!s.traj || !this.view) return -1;
    let best = -1, bd = HIT_LINE_PX;
    const x = s.traj.x;
    for (let i = 0; i < x.length / 2; i++) {
      const [qx, qy] = this.view.toScreen(x[2 * i], x[2 * i + 1]);
      const d = Math.hypot(qx - px, qy - py);
      if (d < bd) { bd = d; best = i; }
    }
    return best;
  }

  onPointerDown(e) {
    const s = this.s;
    this.canvas.focus();
    const [px, py] = this.pointerPos(e);
    if (e.pointerType === "touch") {
      this.touches = this.touches || new Map();
      this.touches.set(e.pointerId, [px, py]);
      if (this.touches.size === 2 && !s.drawing) {
        // A second finger: pinch to zoom (and pan with the fingers' midpoint). A via-point
        // drag the first finger began is undone.
        if (s.drag) {
          const d = s.drag;
          this.cancelPointer();
          s.via.tgt[d.index] = d.start;
          this.rebuildSession();
        }
        this.pan = null;
        this.canvas.setPointerCapture(e.pointerId);
        const [a, b] = [...this.touches.values()];
        this.pinch = { d: Math.hypot(a[0] - b[0], a[1] - b[1]) || 1, mid: [(a[0] + b[0]) / 2, (a[1] + b[1]) / 2], zoom: { ...this.zoom } };
        return;
      }
    }
    if (s.drawing) {
      this.canvas.setPointerCapture(e.pointerId);
      s.ink = { screen: [[px, py]], world: [this.view.toWorld(px, py)], t: [0], t0: e.timeStamp };
      this.redraw();
      return;
    }
    const i = this.hitVia(px, py, e.pointerType === "touch" ? HIT_VIA_TOUCH_PX : HIT_VIA_PX);
    if (i >= 0) {
      this.canvas.setPointerCapture(e.pointerId);
      s.selected = i;
      s.drag = { index: i, start: [...s.via.tgt[i]], pointerId: e.pointerId };
      this.updateButtons();
      this.redraw();
      this.announce();
      return;
    }
    const j = this.hitLine(px, py);
    if (j >= 0 && !s.viaError) {
      this.addViaAt(j);
      return;
    }
    // Empty canvas: a drag pans the view; a click without movement clears the selection.
    this.canvas.setPointerCapture(e.pointerId);
    this.pan = { x: px, y: py, zoom: { ...this.zoom }, moved: false };
  }

  onPointerMove(e) {
    const s = this.s;
    const [px, py] = this.pointerPos(e);
    if (this.touches && this.touches.has(e.pointerId)) this.touches.set(e.pointerId, [px, py]);
    if (this.pinch) {
      if (this.touches.size >= 2) {
        const [a, b] = [...this.touches.values()];
        const d = Math.hypot(a[0] - b[0], a[1] - b[1]) || 1;
        const mid = [(a[0] + b[0]) / 2, (a[1] + b[1]) / 2];
        const p = this.pinch;
        const z = R.zoomAbout(this.canvas, p.zoom, d / p.d, p.mid[0], p.mid[1]);
        this.zoom = { ...z, px: z.px + mid[0] - p.mid[0], py: z.py + mid[1] - p.mid[1] };
        this.requestFrame();
      }
      return;
    }
    if (this.pan) {
      const dx = px - this.pan.x, dy = py - this.pan.y;
      if (Math.hypot(dx, dy) > 3) this.pan.moved = true;
      if (this.pan.moved) {
        this.zoom = { ...this.pan.zoom, px: this.pan.zoom.px + dx, py: this.pan.zoom.py + dy };
        this.requestFrame();
      }
      return;
    }
    if (s.drawing && s.ink) {
      const evs = e.getCoalescedEvents ? e.getCoalescedEvents() : [e];
      for (const ev of evs.length ? evs : [e]) {
        const q = this.pointerPos(ev);
        s.ink.screen.push(q);
        s.ink.world.push(this.view.toWorld(q[0], q[1]));
        s.ink.t.push((ev.timeStamp - s.ink.t0) / 1000);
      }
      this.requestFrame();
      return;
    }
    if (s.drag) {
      // Kept on the canvas: a via-point dragged past the edge stops at it (never lost).
      const w = this.canvas.clientWidth, h = this.canvas.clientHeight;
      this.pending = this.view.toWorld(Math.min(w - 2, Math.max(2, px)), Math.min(h - 2, Math.max(2, py)));
      this.requestFrame();
      return;
    }
    const h = this.hitVia(px, py);
    const onLine = h < 0 && this.hitLine(px, py) >= 0;
    this.canvas.style.cursor = s.drawing ? "crosshair" : h >= 0 ? "grab" : onLine ? "copy" : "default";
    if (h !== s.hover) {
      s.hover = h;
      this.redraw();
    }
  }

  onPointerUp(e) {
    const s = this.s;
    if (this.touches) this.touches.delete(e.pointerId);
    if (this.pinch) {
      if (!this.touches || this.touches.size < 2) this.pinch = null;
      return;
    }
    if (this.pan) {
      const moved = this.pan.moved;
      this.pan = null;
      if (!moved) this.select(-1);
      return;
    }
    if (s.drawing && s.ink) {
      const ink = s.ink;
      s.ink = null;
      if (ink.world.length >= 2) s.strokes.push({ t: ink.t, xy: ink.world });
      this.updateDrawButtons();
      this.redraw();
      return;
    }
    if (s.drag) {
      if (this.pending) this.applyDrag();
      this.endDrag();
    }
    void e;
  }

  /**
   * Ends a drag or pan without applying it: the model or the via-points it belongs to are being
   * replaced (a background fit arrived, a reset, an undo), so the pointer no longer holds one of
   * theirs. The pointer capture is released; the next press starts afresh.
   */
  cancelPointer() {
    const s = this.s;
    const d = s.drag;
    s.drag = null;
    this.pending = null;
    this.pan = null;
    this.pinch = null;
    if (d && d.pointerId !== undefined && this.canvas.hasPointerCapture?.(d.pointerId)) this.canvas.releasePointerCapture(d.pointerId);
    this.canvas.style.cursor = "default";
    this.dragsCancelled = (this.dragsCancelled || 0) + (d ? 1 : 0);
  }

  endDrag() {
    const s = this.s;
    const d = s.drag;
    s.drag = null;
    if (!d) return;
    const moved = s.via.tgt[d.index][0] !== d.start[0] || s.via.tgt[d.index][1] !== d.start[1];
    if (moved) {
      this.history.push(this.snapshot());
      this.commitResult();
    } else if (!s.timing && !this.timingTimer && s.result) {
      // A drag that came back to its start: the µs timing it stopped runs again.
      this.computeOthers({ timed: true });
    }
    this.updateButtons();
  }

  requestFrame() {
    if (this.frame) return;
    this.frame = requestAnimationFrame(() => {
      this.frame = 0;
      const t0 = performance.now();
      const dragging = this.s.drag && this.pending;
      // The canvas is drawn before the panels' DOM is written: its size is read while the
      // layout is still clean (reading it after a table write forces a layout per frame).
      if (dragging) this.applyDrag({ panels: false });
      this.redraw();
      if (dragging) {
        this.updatePanels();
        // The whole frame's work (WASM updates, panels, canvas), for the fps the tests report.
        const dt = performance.now() - t0;
        this.s.frameTimes.push(dt);
        if (this.s.frameTimes.length > 2000) this.s.frameTimes.shift();
        this.frameCost = this.frameCost === undefined ? dt : 0.8 * this.frameCost + 0.2 * dt;
      }
    });
  }

  /**
   * One live update: move the target via-point, read the new result, and compare every method
   * (the overlay and the metrics table). When a frame doing both would miss its budget
   * (FRAME_BUDGET_MS, by the running average of the recent frames), the comparison is made on
   * every other frame: the chosen method's curve, tube and panels follow each frame, the
   * overlay and the metrics one frame later. `panels`: also refresh the panels (the frame
   * loop refreshes them itself, after drawing the canvas).
   */
  applyDrag({ panels = true } = {}) {
    const s = this.s;
    const p = this.pending;
    this.pending = null;
    if (!p || !s.drag || !s.session) {
      if (p && s.drag) s.via.tgt[s.drag.index] = p;
      return;
    }
    const i = s.drag.index;
    s.via.tgt[i] = p;
    // No µs timing runs while dragging (its batches would take frames); the release times anew.
    if (this.timingTimer) {
      clearTimeout(this.timingTimer);
      this.timingTimer = 0;
      this.timingToken = (this.timingToken || 0) + 1;
    }
    const t0 = performance.now();
    // Live: the full result (curve, tube, pseudo via-points, knowledge, metrics) and every
    // method of the overlay are recomputed on each frame of the drag, not only on release.
    try {
      s.session.setTarget(i, p);
      const result = s.session.result();
      s.result = result;
      s.resultK = s.fit.k;
      s.traj = { t: result.t, x: result.x, cov: result.cov };
      this.measureViaErrors();
      if (s.viaError) {
        s.viaError = null;
        clearError("err-via");
      }
    } catch (e) {
      this.setViaError(e);
    }
    const alternate = this.frameCost !== undefined && this.frameCost > FRAME_BUDGET_MS;
    this.othersSkipped = alternate && !this.othersSkipped;
    if (!this.othersSkipped) this.computeOthers();
    if (panels) this.updatePanels();
    const dt = performance.now() - t0;
    s.lastDragMs = dt;
    s.dragTimes.push(dt);
    if (s.dragTimes.length > 2000) s.dragTimes.shift();
  }

  // ------------------------------------------------------------------ drawing demos
  setDrawing(on) {
    const s = this.s;
    s.drawing = on;
    $("hw-draw").setAttribute("aria-pressed", String(on));
    $("hw-draw").textContent = on ? "Stop drawing" : "Draw demos";
    $("hw-drawing-banner").hidden = !on;
    if (on) {
      s.selected = -1;
      if (!s.demos) s.bounds = [0, 0, 100, 100];
    }
    this.canvas.style.cursor = on ? "crosshair" : "default";
    this.updateDrawButtons();
    this.redraw();
  }

  updateDrawButtons() {
    const n = this.s.strokes.length;
    $("hw-drawn-count").textContent = String(n);
    $("hw-fit-drawn").disabled = n < 1;
    $("hw-clear-drawn").disabled = n < 1;
    $("hw-fit-drawn").textContent = n ? `Fit ${n} drawn` : "Fit drawn";
  }

  /** Turns the drawn strokes into a demonstration set (through the WASM importer) and fits it. */
  async fitDrawn() {
    const s = this.s;
    if (!s.strokes.length) return;
    let demos;
    try {
      demos = this.engine.demosFromStrokes(s.strokes);
    } catch (e) {
      showError("err-demos", `Drawn demos: ${messageOf(e)}`);
      this.publish();
      return false;
    }
    const n = s.strokes.length;
    const ok = await this.fitDemos(demos, { label: `${n} drawn demo${n > 1 ? "s" : ""}`, preset: { k: s.k, via: "ends" }, dtw: true });
    if (ok) {
      clearError("err-demos");
      $("hw-letter").value = "";
      // Not saved in the URL until the drawn demos are kept (IndexedDB) under their file name.
      s.origin = null;
      s.strokes = [];
      this.setDrawing(false);
      await saveFile(DRAWN_FILE, demos.bytes);
      if (s.demos === demos) s.origin = { file: DRAWN_FILE };
      this.publish();
    }
    return ok;
  }

  // ------------------------------------------------------------------ panels
  updateInfo() {
    const s = this.s;
    if (!s.fit) return;
    const d = s.demos;
    const n = d.demos.reduce((a, x) => a + x.t.length, 0);
    $("hw-source-info").textContent = `${s.sourceName}: ${d.demos.length} demos, ${n} samples${s.dtw ? ", DTW-aligned" : ""}`;
    $("hw-model-info").textContent = `K = ${s.fit.k}${s.k === "auto" ? " chosen by BIC" : ""} · ${s.fit.converged ? "EM converged" : "EM stopped at its iteration limit"} in ${s.fit.iterations} iterations`;
    this.updateButtons();
  }

  updateButtons() {
    $("hw-undo").disabled = !this.history.canUndo;
    $("hw-redo").disabled = !this.history.canRedo;
    $("hw-delete").disabled = this.s.selected < 0;
  }

  /** Every panel (BIC, β, metrics, knowledge, via-points, warnings): hw-panels.js. */
  updatePanels() {
    drawPanels(this);
  }

  // ------------------------------------------------------------------ render
  redraw() {
    const s = this.s;
    const c = this.canvas;
    const ctx = R.fitCanvas(c);
    R.clear(ctx, c);
    this.view = R.zoomView(c, R.makeView(c, s.bounds), this.zoom);
    const v = this.view;
    R.drawGrid(ctx, c, v);
    // While drawing new demos, only the ink is shown (the current letter would be in the way).
    if (s.drawing) {
      R.drawInk(ctx, s.strokes.map((st) => st.xy.map(([x, y]) => v.toScreen(x, y))), s.ink ? s.ink.screen : null);
      this.publish();
      return;
    }
    if (s.fit && s.demos) {
      if ($("show-demos").checked) R.drawDemos(ctx, v, s.demos.demos);
      if ($("show-ellipses").checked) R.drawEllipses(ctx, v, s.fit.gmm);
      if ($("show-target-ellipses").checked && s.result && s.result.gmm) R.drawEllipses(ctx, v, s.result.gmm, { target: true });
      if ($("show-source").checked) {
        if ($("show-tube").checked) R.drawTube(ctx, v, s.fit.repro.x, s.fit.repro.cov, "rgba(31,111,235,0.10)");
        R.drawSource(ctx, v, s.fit.repro.x);
        if (s.via) R.drawSourceVia(ctx, v, s.via.src);
      }
    }
    if (s.traj) {
      if ($("show-tube").checked && s.traj.cov) R.drawTube(ctx, v, s.traj.x, s.traj.cov);
      else if ($("show-tube").checked && s.result && s.result.cov) R.drawTube(ctx, v, s.result.x, s.result.cov);
      if (s.overlay) for (const o of s.others) R.drawTrajectory(ctx, v, o.x, R.methodColour(o.method), 1.5, [2, 3]);
      R.drawTrajectory(ctx, v, s.traj.x, R.methodColour(s.method, true), 3);
      R.drawStartArrow(ctx, v, s.traj.x, R.methodColour(s.method, true));
      if (s.result && s.result.pseudo) R.drawPseudo(ctx, v, s.result.pseudo);
    }
    if (s.via) {
      R.drawVia(ctx, v, s.via.tgt, { selected: s.selected, hover: s.hover, errorIndex: s.viaError ? s.viaError.index : -1 });
      if (s.viaError) {
        const i = s.viaError.index >= 0 ? s.viaError.index : 0;
        const p = s.via.tgt[i];
        const [px, py] = v.toScreen(p[0], p[1]);
        R.drawCallout(ctx, px, py, firstLine(oneBased(s.viaError.text)));
      }
    }
    if (s.overlay && s.others.length) R.drawMethodKey(ctx, c, [s.method, ...s.others.map((o) => o.method)]);
    this.publish();
  }

  /** Read-only state for tests and the console. */
  state() {
    const s = this.s;
    const v = this.view;
    const via = s.via;
    return {
      source: s.sourceName,
      loads: this.loads || 0,
      demoCount: s.demos ? s.demos.demos.length : 0,
      k: s.fit ? s.fit.k : null,
      kSetting: s.k,
      method: s.method,
      dtw: s.dtw,
      bic: s.fit ? (s.fit.bic || []).map((b) => ({ ...b })) : [],
      via: via ? { times: via.times ? [...via.times] : null, source: via.src.map((p) => [...p]), target: via.tgt.map((p) => [...p]) } : null,
      viaScreen: via && v ? via.tgt.map((p) => v.toScreen(p[0], p[1])) : [],
      selected: s.selected,
      dragging: !!s.drag,
      dragsCancelled: this.dragsCancelled || 0,
      zoom: { ...this.zoom },
      viaErrors: s.viaErrors ? [...s.viaErrors] : null,
      trajectory: s.traj ? { t: Array.from(s.traj.t), x: Array.from(s.traj.x) } : null,
      trajectoryScreen: s.traj && v ? Array.from({ length: s.traj.x.length / 2 }, (_, i) => v.toScreen(s.traj.x[2 * i], s.traj.x[2 * i + 1])) : [],
      knowledgeRows: s.result && s.result.knowledge ? s.result.knowledge.length : 0,
      knowledge: s.result && s.result.knowledge ? JSON.parse(JSON.stringify(s.result.knowledge)) : [],
      metrics: s.compare ? s.compare.map((c) => ({ method: c.method, ...c.metrics })) : [],
      overlay: s.others.map((o) => o.method),
      prompError: s.prompError ?? null,
      pseudoCount: s.result && s.result.pseudo ? s.result.pseudo.length / 2 : 0,
      warnings: s.result ? (s.result.warnings || []).length : 0,
      warningTexts: [...$("hw-warnings").querySelectorAll("li")].map((li) => li.textContent),
      // The core's warnings as it sends them (kind and 0-based fields), beside the page's words.
      warningsRaw: s.result ? (s.result.warnings || []).map((w) => (typeof w === "string" ? { message: w } : { ...w })) : [],
      sourceTrajectory: s.fit ? Array.from(s.fit.repro.x) : null,
      viaError: s.viaError ? oneBased(s.viaError.text) : null,
      drawing: s.drawing,
      strokes: s.strokes.length,
      canUndo: this.history.canUndo,
      canRedo: this.history.canRedo,
      dragTimesMs: [...s.dragTimes],
      frameTimesMs: [...s.frameTimes],
      panels: this.drawn ? { ...this.drawn } : null,
      modelWarning: s.modelWarning || null,
      lastExport: this.lastExport ? { ...this.lastExport } : null,
      timing: s.timing ? JSON.parse(JSON.stringify(s.timing)) : null,
    };
  }

  publish() {
    this.onState();
  }

  // ------------------------------------------------------------------ export
  exportAs(kind) {
    const s = this.s;
    clearError("err-export-hw");
    showNotes("note-export-hw", []);
    if ((kind === "urscript" || kind === "ros-json") && !this.engine.robotLoaded()) {
      // The joint path needs the robot module: load it, then export.
      this.engine.loadRobot().then(
        () => this.exportAs(kind),
        (e) => showError("err-export-hw", messageOf(e)),
      );
      return;
    }
    try {
      if (!s.traj || !s.result) throw new Error("Nothing to export yet: load a letter or demos first.");
      const base = (s.sourceName || "trajectory").replace(/[^A-Za-z0-9_-]+/g, "-");
      const traj = { t: s.result.t, x: s.result.x, dim: 2, cov: s.result.cov };
      if (kind === "traj-csv") download(`${base}-${s.method}.csv`, this.engine.trajectoryCsv(traj), "text/csv");
      else if (kind === "traj-json") download(`${base}-${s.method}.json`, this.engine.trajectoryJson(traj), "application/json");
      else if (kind === "model-json") download(`${base}-${s.method}-model.json`, s.session.modelJson(), "application/json");
      else {
        // The URScript form of the export control (a decimated movel program by default); the
        // ROS trajectory always has every sample.
        const options = kind === "urscript" ? urscriptOptions("hw") : {};
        const path = this.engine.writingPath(traj, { robot: "ur5", ...options });
        try {
          const text = this.engine.exportPath(path, kind);
          this.lastExport = { kind, lines: text.split("\n").length, options };
          if (kind === "urscript") download(`${base}-${s.method}.script`, text, "text/plain");
          else download(`${base}-${s.method}-joint-trajectory.json`, text, "application/json");
          showNotes("note-export-hw", this.engine.exportWarnings(path, kind));
        } finally {
          path.free?.();
        }
      }
    } catch (e) {
      showError("err-export-hw", messageOf(e));
    }
  }
}

/**
 * A warning about the chosen K, or null. BIC over one demonstration has no spread between
 * demos to weigh K by: it keeps adding components (K = 12 on one drawn stroke).
 */
function modelWarningFor(kSetting, demos, fit) {
  const out = [];
  if (kSetting === "auto" && demos.demos.length === 1) {
    out.push(`K = ${fit.k} was chosen by BIC from a single demonstration, which tends to pick too many components. Draw or load a few more demos, or choose K by hand.`);
  }
  const samples = demos.demos.reduce((a, d) => a + d.t.length, 0);
  if (samples < MIN_SAMPLES_PER_COMPONENT * fit.k) {
    const what = `${demos.demos.length} demonstration${demos.demos.length > 1 ? "s" : ""} of ${samples} sample${samples > 1 ? "s" : ""} in all`;
    out.push(`K = ${fit.k} components for ${what}: fewer than ${MIN_SAMPLES_PER_COMPONENT} samples per component, so most components rest on no data and the curve follows the fit's regularisation, not the demos. Choose K ≤ ${Math.max(1, Math.floor(samples / MIN_SAMPLES_PER_COMPONENT))} or load more samples.`);
  }
  return out.length ? out.join(" ") : null;
}

/** The median of numbers. */
function medianOf(xs) {
  const a = [...xs].sort((p, q) => p - q);
  const m = a.length >> 1;
  return a.length % 2 ? a[m] : (a[m - 1] + a[m]) / 2;
}

/** Resolves after the browser has painted (so a status line shows before a long WASM call). */
function nextPaint() {
  return new Promise((resolve) => requestAnimationFrame(() => setTimeout(resolve, 0)));
}

function firstLine(text) {
  const line = text.split("\n")[0];
  return line.length > 90 ? line.slice(0, 87) + "…" : line;
}

/**
 * The via-point an error names (the core counts from 0: "via-point 0 … and via-point 1"): the
 * selected one if it is named, else the first named, else −1.
 */
function viaIndexIn(text, count, selected) {
  const named = [...text.matchAll(/via-points?\s+#?(\d+)/gi)].map((m) => Number(m[1])).filter((i) => i >= 0 && i < count);
  if (!named.length) return -1;
  return named.includes(selected) ? selected : named[0];
}
