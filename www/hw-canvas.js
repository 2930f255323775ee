// The handwriting view's canvas: the demos, the model's ellipses, the source and transferred
// curves with their tubes, the via-points (and a callout on the one an error names), under the
// user's zoom and pan. Methods of HandwritingView (handwriting.js mixes them in); drawing calls
// only, every number comes from the engine.

import * as R from "./render2d.js";
import { $, oneBased } from "./ui.js";

/** The canvas methods of HandwritingView. */
export const canvasMethods = {
  /** Zooms by `factor` about canvas point (px, py) (default: the centre). */
  zoomBy(factor, px = this.canvas.clientWidth / 2, py = this.canvas.clientHeight / 2) {
    this.zoom = R.zoomAbout(this.canvas, this.zoom, factor, px, py);
    this.redraw();
  },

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
  },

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
  },
};

export function firstLine(text) {
  const line = text.split("\n")[0];
  return line.length > 90 ? line.slice(0, 87) + "…" : line;
}
