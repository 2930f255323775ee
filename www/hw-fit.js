// Demonstrations in, a model out, for the handwriting view: a built-in letter (fetched ahead
// while the engine starts), a file's bytes, or strokes drawn on the canvas; the fit (K = auto in
// the fit worker), the refit on a K or DTW change (all or nothing), and the default via-points.
// Methods of HandwritingView (handwriting.js mixes them in).

import { saveFile } from "./persist.js";
import * as R from "./render2d.js";
import { $, clearError, messageOf, showError } from "./ui.js";

// Starting settings for the built-in letters (the user can change both): the number of
// components and where the via-points start. "junctions": start, the K−1 component junctions
// and end (paper Case 1: one component per segment); "ends": start and end only (Case 2).
const PRESETS = {
  W: { k: 4, via: "junctions" }, V: { k: 2, via: "junctions" }, L: { k: 2, via: "junctions" },
  Z: { k: 3, via: "junctions" }, M: { k: 4, via: "junctions" }, N: { k: 3, via: "junctions" },
  C: { k: 3, via: "ends" }, O: { k: 4, via: "ends" }, U: { k: 3, via: "ends" }, G: { k: 5, via: "ends" },
};
export const DEFAULT_PRESET = { k: "auto", via: "ends" };
// A component needs a few samples of its own: below this many per component, the fit is
// mostly its regularisation (a warning says so).
const MIN_SAMPLES_PER_COMPONENT = 5;
const SAMPLES = 200;
const DRAWN_FILE = "drawn-demos.json"; // drawn strokes are kept (IndexedDB) under this name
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

/** The loading and fitting methods of HandwritingView. */
export const fitMethods = {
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
  },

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
  },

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
  },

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
  },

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
  },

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
  },

  defaultVia(fit, style) {
    const times = this.engine.defaultViaTimes(fit, style);
    const src = this.engine.sourceAt(fit, times);
    return { times: [...times], src, tgt: src.map((p) => [...p]) };
  },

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
  },

  updateDrawButtons() {
    const n = this.s.strokes.length;
    $("hw-drawn-count").textContent = String(n);
    $("hw-fit-drawn").disabled = n < 1;
    $("hw-clear-drawn").disabled = n < 1;
    $("hw-fit-drawn").textContent = n ? `Fit ${n} drawn` : "Fit drawn";
  },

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
  },
};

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
