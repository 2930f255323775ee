// Drawing of the handwriting view: pure functions of (ctx, view, arrays, style).
// Arrays are row-major Float64Array: a trajectory of n samples in D = 2 is [x0, y0, x1, y1, ...];
// a 2×2 covariance per sample is [sxx, sxy, syx, syy]. Only geometry for drawing happens here
// (screen mapping, ellipse axes of a 2×2 covariance, a tube outline); no model computation.

export const COMPONENT_COLOURS = [
  "#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2",
  "#17becf", "#bcbd22", "#7f7f7f", "#d62728", "#393b79", "#637939",
  "#8c6d31", "#843c39", "#7b4173", "#3182bd",
];
/** The transferred (target) curve of the chosen method, its via-points and the legend's "target". */
export const TARGET_COLOUR = "#d62d20";
/**
 * The overlay's colour for each other method: the one table the canvas, the key and the
 * legend read (methodColour). None is red: red is the chosen method's curve, whichever it is.
 */
export const METHOD_COLOURS = {
  auto: "#4d7c0f",
  mkt: "#8c564b",
  "mkt-similarity": "#e07b00",
  direct: "#6b7785",
  affine: "#2a9d8f",
  promp: "#8a4fd1",
  kmp: "#c2185b",
};
const OTHER_METHOD = "#444c56";

/** The colour `method` is drawn in: TARGET_COLOUR when it is the chosen one (`main`), else its overlay colour. */
export function methodColour(method, main = false) {
  return main ? TARGET_COLOUR : METHOD_COLOURS[method] || OTHER_METHOD;
}
const DEMO = "rgba(120,130,142,0.45)";
const SOURCE = "#1f6feb";
const TUBE = "rgba(214,45,32,0.13)";
const PSEUDO = "#7a3fc4";

export function componentColour(k) {
  return COMPONENT_COLOURS[k % COMPONENT_COLOURS.length];
}

/** Resizes the canvas backing store to its CSS size × devicePixelRatio; returns the context. */
export function fitCanvas(canvas) {
  const dpr = window.devicePixelRatio || 1;
  const w = Math.max(1, Math.round(canvas.clientWidth * dpr));
  const h = Math.max(1, Math.round(canvas.clientHeight * dpr));
  if (canvas.width !== w || canvas.height !== h) {
    canvas.width = w;
    canvas.height = h;
  }
  const ctx = canvas.getContext("2d");
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  return ctx;
}

/**
 * A world → CSS-pixel mapping with y up and equal scale on both axes, fitting `bounds`
 * ([xmin, ymin, xmax, ymax]) into the canvas with a margin.
 */
export function makeView(canvas, bounds, margin = 0.12) {
  const w = canvas.clientWidth;
  const h = canvas.clientHeight;
  let [x0, y0, x1, y1] = bounds;
  if (!(x1 > x0)) { x0 -= 1; x1 += 1; }
  if (!(y1 > y0)) { y0 -= 1; y1 += 1; }
  const pad = 24;
  const sx = (w - 2 * pad) / ((x1 - x0) * (1 + 2 * margin));
  const sy = (h - 2 * pad) / ((y1 - y0) * (1 + 2 * margin));
  const s = Math.max(1e-9, Math.min(sx, sy));
  const cx = (x0 + x1) / 2;
  const cy = (y0 + y1) / 2;
  return {
    scale: s,
    toScreen: (x, y) => [w / 2 + (x - cx) * s, h / 2 - (y - cy) * s],
    toWorld: (px, py) => [cx + (px - w / 2) / s, cy - (py - h / 2) / s],
  };
}

/**
 * `view` zoomed by `zoom.z` about the canvas centre and shifted by (zoom.px, zoom.py) CSS
 * pixels: the user's zoom and pan on top of the fitted view.
 */
export function zoomView(canvas, view, zoom) {
  const cx = canvas.clientWidth / 2, cy = canvas.clientHeight / 2;
  const { z, px, py } = zoom;
  return {
    scale: view.scale * z,
    toScreen: (x, y) => {
      const [a, b] = view.toScreen(x, y);
      return [cx + (a - cx) * z + px, cy + (b - cy) * z + py];
    },
    toWorld: (sx, sy) => view.toWorld(cx + (sx - px - cx) / z, cy + (sy - py - cy) / z),
  };
}

/** The zoom that scales by `factor` keeping screen point (sx, sy) fixed. */
export function zoomAbout(canvas, zoom, factor, sx, sy) {
  const cx = canvas.clientWidth / 2, cy = canvas.clientHeight / 2;
  const z = Math.min(40, Math.max(0.1, zoom.z * factor));
  const f = z / zoom.z;
  return { z, px: sx - cx - (sx - cx - zoom.px) * f, py: sy - cy - (sy - cy - zoom.py) * f };
}

/** [xmin, ymin, xmax, ymax] of interleaved 2D points in any number of arrays. */
export function boundsOf(arrays) {
  let b = [Infinity, Infinity, -Infinity, -Infinity];
  for (const a of arrays) {
    for (let i = 0; i + 1 < a.length; i += 2) {
      const x = a[i], y = a[i + 1];
      if (!Number.isFinite(x) || !Number.isFinite(y)) continue;
      if (x < b[0]) b[0] = x;
      if (y < b[1]) b[1] = y;
      if (x > b[2]) b[2] = x;
      if (y > b[3]) b[3] = y;
    }
  }
  if (!Number.isFinite(b[0])) b = [0, 0, 1, 1];
  return b;
}

export function clear(ctx, canvas) {
  ctx.clearRect(0, 0, canvas.clientWidth, canvas.clientHeight);
}

export function drawGrid(ctx, canvas, view) {
  const w = canvas.clientWidth, h = canvas.clientHeight;
  const [wx0, wy1] = view.toWorld(0, 0);
  const [wx1, wy0] = view.toWorld(w, h);
  const raw = (wx1 - wx0) / 8;
  const step = 10 ** Math.floor(Math.log10(raw));
  const nice = [1, 2, 5, 10].map((m) => m * step).find((s) => s >= raw) || step * 10;
  ctx.save();
  ctx.strokeStyle = "#eef1f4";
  ctx.lineWidth = 1;
  ctx.beginPath();
  for (let x = Math.ceil(wx0 / nice) * nice; x <= wx1; x += nice) {
    const [px] = view.toScreen(x, 0);
    ctx.moveTo(Math.round(px) + 0.5, 0);
    ctx.lineTo(Math.round(px) + 0.5, h);
  }
  for (let y = Math.ceil(wy0 / nice) * nice; y <= wy1; y += nice) {
    const [, py] = view.toScreen(0, y);
    ctx.moveTo(0, Math.round(py) + 0.5);
    ctx.lineTo(w, Math.round(py) + 0.5);
  }
  ctx.stroke();
  ctx.restore();
}

export function polyline(ctx, view, xy, stride = 2) {
  ctx.beginPath();
  for (let i = 0; i + 1 < xy.length; i += stride) {
    const [px, py] = view.toScreen(xy[i], xy[i + 1]);
    if (i === 0) ctx.moveTo(px, py);
    else ctx.lineTo(px, py);
  }
}

export function drawDemos(ctx, view, demos) {
  ctx.save();
  ctx.strokeStyle = DEMO;
  ctx.lineWidth = 1.2;
  for (const d of demos) {
    polyline(ctx, view, d.x);
    ctx.stroke();
  }
  ctx.restore();
}

/** Principal axes of a symmetric 2×2 [a b; b c]: [l1, l2, angle of the first axis]. */
function axes2(a, b, c) {
  const tr = (a + c) / 2;
  const det = Math.sqrt(Math.max(0, ((a - c) / 2) ** 2 + b * b));
  const l1 = Math.max(0, tr + det);
  const l2 = Math.max(0, tr - det);
  const angle = 0.5 * Math.atan2(2 * b, a - c);
  return [l1, l2, angle];
}

function ellipsePath(ctx, view, cx, cy, a, b, c, n) {
  const [l1, l2, th] = axes2(a, b, c);
  const r1 = n * Math.sqrt(l1), r2 = n * Math.sqrt(l2);
  const [px, py] = view.toScreen(cx, cy);
  ctx.beginPath();
  // Screen y points down: the world angle θ becomes −θ.
  ctx.ellipse(px, py, Math.max(0.5, r1 * view.scale), Math.max(0.5, r2 * view.scale), -th, 0, 2 * Math.PI);
}

/**
 * GMM components' 1σ and 2σ ellipses in (x, y). `gmm.means[k]` is [t, x, y], `gmm.covariances[k]`
 * the 3×3 rows over (t, x, y).
 */
/**
 * The 1σ (filled) and 2σ (dashed) ellipses of each component's spatial block. `target`: the
 * transferred model's ellipses instead, 1σ only, thick and long-dashed (paper Figs. 12 and 18).
 */
export function drawEllipses(ctx, view, gmm, { target = false } = {}) {
  ctx.save();
  for (let k = 0; k < gmm.means.length; k++) {
    const m = gmm.means[k], S = gmm.covariances[k];
    const col = componentColour(k);
    ctx.strokeStyle = col;
    if (target) {
      ctx.lineWidth = 2.2;
      ctx.setLineDash([7, 4]);
      ellipsePath(ctx, view, m[1], m[2], S[1][1], S[1][2], S[2][2], 1);
      ctx.stroke();
      ctx.setLineDash([]);
      continue;
    }
    ctx.fillStyle = col + "1c";
    ctx.lineWidth = 1.4;
    ellipsePath(ctx, view, m[1], m[2], S[1][1], S[1][2], S[2][2], 1);
    ctx.fill();
    ctx.stroke();
    ctx.setLineDash([4, 4]);
    ctx.lineWidth = 1;
    ellipsePath(ctx, view, m[1], m[2], S[1][1], S[1][2], S[2][2], 2);
    ctx.stroke();
    ctx.setLineDash([]);
    const [px, py] = view.toScreen(m[1], m[2]);
    ctx.fillStyle = col;
    ctx.font = "11px system-ui, sans-serif";
    ctx.fillText(String(k + 1), px + 3, py - 3);
  }
  ctx.restore();
}

/**
 * The ±1σ tube around a 2D trajectory `x` (n×2) with per-sample covariances `cov` (n×2×2):
 * each side is offset along the local normal by sqrt(nᵀ Σ n).
 */
export function drawTube(ctx, view, x, cov, fill = TUBE) {
  const n = x.length / 2;
  if (n < 2 || !cov || cov.length < n * 4) return;
  const left = [], right = [];
  for (let i = 0; i < n; i++) {
    const a = Math.max(0, i - 1), b = Math.min(n - 1, i + 1);
    let tx = x[2 * b] - x[2 * a], ty = x[2 * b + 1] - x[2 * a + 1];
    const len = Math.hypot(tx, ty) || 1;
    tx /= len; ty /= len;
    const nx = -ty, ny = tx;
    const s = cov.subarray(4 * i, 4 * i + 4);
    const v = nx * nx * s[0] + nx * ny * (s[1] + s[2]) + ny * ny * s[3];
    const r = Math.sqrt(Math.max(0, v));
    left.push(view.toScreen(x[2 * i] + r * nx, x[2 * i + 1] + r * ny));
    right.push(view.toScreen(x[2 * i] - r * nx, x[2 * i + 1] - r * ny));
  }
  ctx.save();
  ctx.fillStyle = fill;
  ctx.beginPath();
  left.forEach(([px, py], i) => (i ? ctx.lineTo(px, py) : ctx.moveTo(px, py)));
  for (let i = right.length - 1; i >= 0; i--) ctx.lineTo(right[i][0], right[i][1]);
  ctx.closePath();
  ctx.fill();
  ctx.restore();
}

export function drawTrajectory(ctx, view, x, colour, width = 2, dash = null) {
  ctx.save();
  ctx.strokeStyle = colour;
  ctx.lineWidth = width;
  ctx.lineJoin = "round";
  ctx.lineCap = "round";
  if (dash) ctx.setLineDash(dash);
  polyline(ctx, view, x);
  ctx.stroke();
  ctx.restore();
}

export function drawSource(ctx, view, x) {
  drawTrajectory(ctx, view, x, SOURCE, 1.6, [6, 4]);
}

/** A small arrow at the start of a trajectory, showing the writing direction. */
export function drawStartArrow(ctx, view, x, colour) {
  if (x.length < 8) return;
  const [ax, ay] = view.toScreen(x[0], x[1]);
  const j = Math.min(x.length / 2 - 1, 6);
  const [bx, by] = view.toScreen(x[2 * j], x[2 * j + 1]);
  const ang = Math.atan2(by - ay, bx - ax);
  ctx.save();
  ctx.fillStyle = colour;
  ctx.translate(bx, by);
  ctx.rotate(ang);
  ctx.beginPath();
  ctx.moveTo(6, 0);
  ctx.lineTo(-5, -5);
  ctx.lineTo(-5, 5);
  ctx.closePath();
  ctx.fill();
  ctx.restore();
}

/** Real via-points: filled discs; the selected one ringed; one in error drawn with a cross. */
/** The target via-points, numbered from 1 (the numbers of the via-point table). */
export function drawVia(ctx, view, points, { selected = -1, hover = -1, errorIndex = -1, colour = TARGET_COLOUR } = {}) {
  ctx.save();
  for (let i = 0; i < points.length; i++) {
    const [px, py] = view.toScreen(points[i][0], points[i][1]);
    const r = i === hover || i === selected ? 8 : 6.5;
    ctx.font = "bold 12px system-ui, sans-serif";
    ctx.lineWidth = 3;
    ctx.strokeStyle = "#fff";
    ctx.strokeText(String(i + 1), px + r + 3, py - r);
    ctx.fillStyle = "#7a1a12";
    ctx.fillText(String(i + 1), px + r + 3, py - r);
    ctx.beginPath();
    ctx.arc(px, py, r, 0, 2 * Math.PI);
    ctx.fillStyle = i === errorIndex ? "#b42318" : colour;
    ctx.fill();
    ctx.lineWidth = 2;
    ctx.strokeStyle = "#fff";
    ctx.stroke();
    if (i === selected) {
      ctx.beginPath();
      ctx.arc(px, py, r + 4, 0, 2 * Math.PI);
      ctx.strokeStyle = "#111";
      ctx.lineWidth = 1.5;
      ctx.stroke();
    }
    if (i === errorIndex) {
      ctx.strokeStyle = "#fff";
      ctx.lineWidth = 2;
      ctx.beginPath();
      ctx.moveTo(px - 3, py - 3); ctx.lineTo(px + 3, py + 3);
      ctx.moveTo(px + 3, py - 3); ctx.lineTo(px - 3, py + 3);
      ctx.stroke();
    }
  }
  ctx.restore();
}

/** Source via-points: small hollow circles on the source reproduction. */
export function drawSourceVia(ctx, view, points) {
  ctx.save();
  ctx.strokeStyle = SOURCE;
  ctx.lineWidth = 1.3;
  for (const p of points) {
    const [px, py] = view.toScreen(p[0], p[1]);
    ctx.beginPath();
    ctx.arc(px, py, 4, 0, 2 * Math.PI);
    ctx.stroke();
  }
  ctx.restore();
}

/** Pseudo via-points (Case 2): hollow diamonds, not draggable. `xy` interleaved n×2. */
export function drawPseudo(ctx, view, xy) {
  ctx.save();
  ctx.strokeStyle = PSEUDO;
  ctx.fillStyle = "#fff";
  ctx.lineWidth = 2;
  for (let i = 0; i + 1 < xy.length; i += 2) {
    const [px, py] = view.toScreen(xy[i], xy[i + 1]);
    ctx.beginPath();
    ctx.moveTo(px, py - 5.5); ctx.lineTo(px + 5.5, py); ctx.lineTo(px, py + 5.5); ctx.lineTo(px - 5.5, py);
    ctx.closePath();
    ctx.fill();
    ctx.stroke();
  }
  ctx.restore();
}

/** Strokes being drawn (CSS-pixel coordinates already). */
export function drawInk(ctx, strokes, current) {
  ctx.save();
  ctx.lineWidth = 2.5;
  ctx.lineCap = "round";
  ctx.lineJoin = "round";
  const all = current ? [...strokes, current] : strokes;
  all.forEach((s, j) => {
    ctx.strokeStyle = j === strokes.length ? "#111" : componentColour(j);
    ctx.beginPath();
    s.forEach(([px, py], i) => (i ? ctx.lineTo(px, py) : ctx.moveTo(px, py)));
    ctx.stroke();
  });
  ctx.restore();
}

/** A label in a white box near a screen point (used for errors next to a via-point). */
export function drawCallout(ctx, px, py, text, colour = "#b42318") {
  ctx.save();
  ctx.font = "12px system-ui, sans-serif";
  const maxW = Math.min(340, ctx.canvas.clientWidth - 16);
  if (ctx.measureText(text).width + 12 > maxW) {
    let body = text;
    while (body.length > 4 && ctx.measureText(body + "…").width + 12 > maxW) body = body.slice(0, -1);
    text = body.trimEnd() + "…";
  }
  const w = Math.min(maxW, ctx.measureText(text).width + 12);
  const x = Math.min(Math.max(4, px + 12), ctx.canvas.clientWidth - w - 4);
  const y = Math.max(4, py - 30);
  ctx.fillStyle = "rgba(255,255,255,0.95)";
  ctx.strokeStyle = colour;
  ctx.lineWidth = 1;
  ctx.fillRect(x, y, w, 20);
  ctx.strokeRect(x + 0.5, y + 0.5, w - 1, 19);
  ctx.fillStyle = colour;
  ctx.fillText(text, x + 6, y + 14);
  ctx.restore();
}

/**
 * The overlay's key in the canvas's lower-left corner: the chosen method first (a thick bar in
 * TARGET_COLOUR, as its curve), then each overlaid method in its colour. Solid bars (the curves
 * are dashed) so the colour reads at a glance; colours from methodColour only.
 */
export function drawMethodKey(ctx, canvas, methods) {
  ctx.save();
  ctx.font = "11px system-ui, sans-serif";
  const rowH = 15;
  const width = 40 + Math.max(...methods.map((m) => ctx.measureText(m).width));
  const top = canvas.clientHeight - 8 - rowH * methods.length;
  ctx.fillStyle = "rgba(255,255,255,0.9)";
  ctx.fillRect(4, top - 2, width, rowH * methods.length + 4);
  methods.forEach((m, i) => {
    const y = top + rowH * i;
    ctx.fillStyle = methodColour(m, i === 0);
    ctx.fillRect(10, y + 5, 20, i === 0 ? 4 : 3);
    ctx.fillStyle = "#333";
    ctx.fillText(i === 0 ? `${m} (chosen)` : m, 35, y + 11);
  });
  ctx.restore();
}

/** Where drawMethodKey puts row `i`'s bar (CSS px), for tests reading the key's colours. */
export function methodKeyBar(canvas, count, i) {
  const top = canvas.clientHeight - 8 - 15 * count;
  return [20, top + 15 * i + 6.5];
}
