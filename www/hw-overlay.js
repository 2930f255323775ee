// The methods on the handwriting view's task: every other method's curve for the overlay (drawn
// by hw-canvas.js) and every method's row in the metrics table (the engine's compareMethods,
// with promp when the demos are at hand), their µs timing, and the chosen method's help line.
// Methods of HandwritingView (handwriting.js mixes them in).

import { $, messageOf } from "./ui.js";

// The µs column: the median of this many timed batches, each of at least TIMING_BATCH_MS.
const TIMING_RUNS = 7;
const TIMING_BATCH_MS = 1;

/** The method overlay's methods of HandwritingView. */
export const overlayMethods = {
  /** The chosen method's help (its option's title), shown under the list for keyboard and touch users. */
  showMethodHelp() {
    const o = $("hw-method").selectedOptions[0];
    $("hw-method-help").textContent = o ? o.title : "";
  },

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
  },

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
  },
};

/** The median of numbers. */
function medianOf(xs) {
  const a = [...xs].sort((p, q) => p - q);
  const m = a.length >> 1;
  return a.length % 2 ? a[m] : (a[m - 1] + a[m]) / 2;
}
