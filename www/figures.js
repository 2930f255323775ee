// The "paper figures" menu: each entry sets up one of the paper's experiments (Ye et al. 2026)
// in one click, with a line saying what the figure shows. The paper publishes no via-point
// coordinates for its target tasks (they were captured with a Kinect or OptiTrack), so the
// targets here are made from the source via-points by the moves each figure describes: the
// same kind of task, not the paper's numbers.

/** Bounding box of points: {cx, cy, w, h}. */
function box(points) {
  const xs = points.map((p) => p[0]), ys = points.map((p) => p[1]);
  const x0 = Math.min(...xs), x1 = Math.max(...xs), y0 = Math.min(...ys), y1 = Math.max(...ys);
  return { cx: (x0 + x1) / 2, cy: (y0 + y1) / 2, w: x1 - x0 || 1, h: y1 - y0 || 1 };
}

const scaledAbout = (points, [ox, oy], sx, sy = sx) => points.map(([x, y]) => [ox + (x - ox) * sx, oy + (y - oy) * sy]);

/**
 * Each figure: `view` ("hw" or "pp"), for "hw" the letter, K, method and via-point style
 * (junctions: paper Case 1; ends: Case 2), optionally `keep(n)` → the indices of the default
 * via-points to keep, and `targets(src)` → the target via-points.
 */
export const FIGURES = [
  {
    id: "fig3-v",
    label: "Fig. 3 · V, Case 1",
    text: "Fig. 3, Case 1: V with K = 2 and a via-point at each corner: exactly one component between two via-points. Here the bottom corner is moved right.",
    view: "hw", letter: "V", k: 2, method: "mkt", via: "junctions",
    targets: (src) => { const b = box(src); return src.map(([x, y], i) => (i === 1 ? [x + 0.25 * b.w, y] : [x, y])); },
  },
  {
    id: "fig3-d",
    label: "Fig. 3 · D, Cases 1 and 2 mixed",
    text: "Fig. 3, mixed: D with K = 4 and via-points at its start, its first junction and its end: the first segment holds one component (Case 1), the second three (Case 2, pseudo via-points ◇). Here the D is made 30 % wider.",
    view: "hw", letter: "D", k: 4, method: "mkt", via: "junctions", keep: (n) => [0, 1, n - 1],
    targets: (src) => { const b = box(src); return scaledAbout(src, [src[0][0], b.cy], 1.3, 1); },
  },
  {
    id: "fig12-1",
    label: "Fig. 12 · W, target 1 (wider)",
    text: "Fig. 12, Case 1: W learnt with K = 4, its five via-points moved to a new task (here: 35 % wider); the target GMM keeps the source's shape statistics (Table 4), A_k of Table 5 scales each component.",
    view: "hw", letter: "W", k: 4, method: "mkt", via: "junctions",
    targets: (src) => { const b = box(src); return scaledAbout(src, [b.cx, b.cy], 1.35, 1); },
  },
  {
    id: "fig12-2",
    label: "Fig. 12 · W, target 2 (middle lowered)",
    text: "Fig. 12, Case 1: the middle peak of the W pulled down; each segment between two via-points is one component, scaled by its own A_k.",
    view: "hw", letter: "W", k: 4, method: "mkt", via: "junctions",
    targets: (src) => { const b = box(src); return src.map(([x, y], i) => (i === 2 ? [x, y - 0.35 * b.h] : [x, y])); },
  },
  {
    id: "fig12-3",
    label: "Fig. 12 · W, target 3 (ends moved)",
    text: "Fig. 12, Case 1: the start moved out and the end raised; the transfer keeps the transitions between components smooth.",
    view: "hw", letter: "W", k: 4, method: "mkt", via: "junctions",
    targets: (src) => {
      const b = box(src), n = src.length;
      return src.map(([x, y], i) => (i === 0 ? [x - 0.2 * b.w, y] : i === n - 1 ? [x, y + 0.3 * b.h] : [x, y]));
    },
  },
  {
    id: "fig14-1",
    label: "Fig. 14 · C, scaled",
    text: "Fig. 14, Case 2: C learnt with K = 3 has via-points only at its ends; pseudo via-points (◇) turn it into Case 1. Here the end is moved so the C is 1.5× larger, drawn by mkt-similarity (a rotation and uniform scale): 1.5× as wide and as tall. The paper's per-axis mkt makes this C 1.5× taller but hardly wider (choose mkt to compare).",
    // mkt-similarity, not mkt: the paper's per-axis scaling (Eq. 5) takes this task to 1.01× the
    // width and 1.50× the height (tests/browser/app3.test.mjs, 4); the line says what is drawn.
    view: "hw", letter: "C", k: 3, method: "mkt-similarity", via: "ends",
    targets: (src) => scaledAbout(src, src[0], 1.5),
  },
  {
    id: "fig14-2",
    label: "Fig. 14 · C, start and end swapped",
    text: "Fig. 14, Case 2: start and end swapped; the affine map A turns the whole C over, the pseudo via-points follow.",
    view: "hw", letter: "C", k: 3, method: "mkt", via: "ends",
    targets: (src) => [src[1].slice(), src[0].slice()],
  },
  {
    id: "fig14-3",
    label: "Fig. 14 · C, end moved down",
    text: "Fig. 14, Case 2: only the end moves (down and out); the shape between stays a C.",
    view: "hw", letter: "C", k: 3, method: "mkt", via: "ends",
    targets: (src) => { const b = box(src); return [src[0].slice(), [src[1][0] + 0.2 * b.w, src[1][1] - 0.4 * b.h]]; },
  },
  {
    id: "fig19",
    label: "Figs. 18–19 · pick-and-place pairs",
    text: "Figs. 18–19: one 3D demonstration (pick → place) transferred to every pick → place pair; each keeps the source's lift, carry and descent.",
    view: "pp",
  },
];

export const figureById = (id) => FIGURES.find((f) => f.id === id) || null;
