// The handwriting view: demonstrations → model → via-points → transferred trajectory.
// Every number shown comes from the engine (WASM). This file is the coordinator: the view's
// state, its controls, the transfer session and what it shows, the export, and the state the
// tests read. The rest are methods of the same class, one module per responsibility, mixed in
// below:
//
//   hw-fit.js      demonstrations in (letter, file, drawn strokes), the fit and the refit
//   hw-edits.js    via-point edits, undo and redo
//   hw-drag.js     pointer and keyboard: the live drag, pan, pinch, ink
//   hw-canvas.js   the canvas drawing, zoom and fit-to-view
//   hw-overlay.js  the other methods on the same task (overlay, metrics rows, µs timing)
//   hw-persist.js  what a link or a reload keeps and restores (with persist.js)
//   hw-panels.js   the panels beside the canvas (BIC, β, metrics, knowledge, warnings)

import { History } from "./history.js";
import { canvasMethods } from "./hw-canvas.js";
import { dragMethods } from "./hw-drag.js";
import { editMethods } from "./hw-edits.js";
import { fitMethods } from "./hw-fit.js";
import { overlayMethods } from "./hw-overlay.js";
import { drawPanels } from "./hw-panels.js";
import { persistMethods } from "./hw-persist.js";
import { $, clearError, download, fillSelect, messageOf, oneBased, showError, showNotes, urscriptOptions, wireUrscriptControl } from "./ui.js";

export { prefetchLetter } from "./hw-fit.js";

export const LETTERS = ["A", "B", "C", "D", "E", "F", "G", "H", "I", "K", "L", "M", "O", "Q", "T", "U", "V", "W", "X", "Z"];
/** The fixed K values the K list offers (besides auto); a link's K outside them is clamped. */
export const K_CHOICES = Array.from({ length: 12 }, (_, i) => i + 1);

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

// One class, its methods grouped by responsibility in the modules above.
Object.assign(HandwritingView.prototype, fitMethods, editMethods, dragMethods, canvasMethods, overlayMethods, persistMethods);

/** Resolves after the browser has painted (so a status line shows before a long WASM call). */
function nextPaint() {
  return new Promise((resolve) => requestAnimationFrame(() => setTimeout(resolve, 0)));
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
