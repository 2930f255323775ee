// The handwriting view's pointer and keyboard: dragging a via-point (one live update per
// animation frame), adding one on the transferred curve, panning and pinch-zooming, drawing ink
// strokes, and the keys (Tab through the via-points, arrows to move one, Insert, Delete, undo
// and redo). Methods of HandwritingView (handwriting.js mixes them in).

import * as R from "./render2d.js";
import { clearError } from "./ui.js";

// A drag frame's work above this (ms, running average) compares the other methods on every other frame.
const FRAME_BUDGET_MS = 12;
const HIT_VIA_PX = 13;
const HIT_LINE_PX = 9;
const HIT_VIA_TOUCH_PX = 22; // a 44 px target under a finger
const KEY_STEP_PX = 4; // an arrow key moves the selected via-point this far on screen
const KEY_STEP_LARGE_PX = 40; // with Shift

/** The pointer and keyboard methods of HandwritingView. */
export const dragMethods = {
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
  },

  pointerPos(e) {
    const r = this.canvas.getBoundingClientRect();
    return [e.clientX - r.left, e.clientY - r.top];
  },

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
  },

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
  },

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
  },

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
  },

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
  },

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
  },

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
  },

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
  },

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
  },
};
