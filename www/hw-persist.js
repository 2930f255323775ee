// What the handwriting view keeps and brings back: the state a link or a reload needs
// (persistState, encoded in the URL by persist.js), the method and via-points it restores, and
// the user's files, kept in IndexedDB (persist.js) so a reload can open them again. Methods of
// HandwritingView (handwriting.js mixes them in).

import { DEFAULT_PRESET } from "./hw-fit.js";
import { loadFile, saveFile } from "./persist.js";
import { $ } from "./ui.js";

/** The persistence methods of HandwritingView. */
export const persistMethods = {
  /** A user's file: fitted, and kept (persist.js, IndexedDB) so a reload can open it again. */
  async loadFile(file) {
    const bytes = new Uint8Array(await file.arrayBuffer());
    return this.loadFileBytes(file.name, bytes, { keep: true });
  },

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
  },

  /** Opens the file kept under `name` (IndexedDB); false if it is not kept. */
  async loadKeptFile(name, options) {
    const bytes = await loadFile(name);
    return bytes ? this.loadFileBytes(name, bytes, options) : false;
  },

  /** Chooses the transfer method (a value of the #hw-method list); unknown names are ignored. */
  setMethod(method) {
    const select = $("hw-method");
    if (![...select.options].some((o) => o.value === method) || method === this.s.method) return;
    select.value = method;
    this.s.method = method;
    this.showMethodHelp();
    if (this.s.fit) this.rebuildSession();
  },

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
  },

  /** What a link or a reload needs to come back here (persist.js encodes it). */
  persistState() {
    const s = this.s;
    if (!s.fit) return null;
    if (!s.origin) return { busy: true }; // demos being kept: nothing to write yet
    const via = s.via && s.via.times ? { times: [...s.via.times], target: s.via.tgt.map((p) => [...p]) } : null;
    return { ...s.origin, k: s.k, method: s.method, dtw: s.dtw, via, dragging: !!s.drag };
  },
};
