// The handwriting view's edits of the via-points: select, move by a key step, add (on the
// curve, or between two by key), delete, reset, and undo / redo through the history (a change
// of K is one entry, holding that K). Methods of HandwritingView (handwriting.js mixes them
// in).

import { firstLine } from "./hw-canvas.js";
import { $, fmt, oneBased, showError } from "./ui.js";

/** The via-point edit methods of HandwritingView. */
export const editMethods = {
  /** Selects via-point `i` (−1: none) and says which one it is to a screen reader. */
  select(i) {
    const s = this.s;
    s.selected = i;
    this.updateButtons();
    this.redraw();
    this.announce();
  },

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
  },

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
  },

  snapshot() {
    const v = this.s.via;
    return v ? { k: this.s.k, times: v.times ? [...v.times] : null, src: v.src.map((p) => [...p]), tgt: v.tgt.map((p) => [...p]), selected: this.s.selected } : null;
  },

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
  },

  undo() {
    return this.restore(this.history.undo());
  },

  redo() {
    return this.restore(this.history.redo());
  },

  resetTargets() {
    const s = this.s;
    if (!s.fit) return;
    this.cancelPointer();
    s.via = this.defaultVia(s.fit, s.viaStyle);
    s.selected = -1;
    this.history.push(this.snapshot());
    this.rebuildSession();
  },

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
  },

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
  },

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
  },
};
