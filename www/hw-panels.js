// The handwriting view's panels beside the canvas: the BIC curve, the activations β_k(t), the
// metrics of every method, the motion knowledge (paper Tables 3–5), the via-points and the
// warnings. Pure drawing of the view's state; every number comes from the engine.

import * as R from "./render2d.js";
import { $, fillTable, fmt, linePlot, oneBased, swatch, warningsList } from "./ui.js";

// The motion-knowledge table's headers, each with its meaning (paper §3, Tables 3–5).
const KNOWLEDGE_HEADS = [
  '<abbr title="Gaussian component k (its colour on the canvas and in the β plot)">k</abbr>',
  '<abbr title="Segment between two via-points that holds this component, and its case. C1 (Case 1): a via-point at each end of the component, which is scaled straight onto them. C2 (Case 2): several components between two via-points; pseudo via-points (◇) are placed at the junctions first, which turns it into Case 1.">seg.</abbr>',
  '<abbr title="η: correlation of x and y inside the component (Pearson, −1…1). Positive: x and y grow together; negative: one grows as the other falls. Kept by the transfer.">η</abbr>',
  '<abbr title="λ^f (forward): where the via-point at the component\'s start lies, in standard deviations of the component along x and y. |λ| ≤ 1: inside its 1σ ellipse. Kept by the transfer, it fixes the curve\'s shape at the via-point.">λ<sup>f</sup> x, y</abbr>',
  '<abbr title="λ^b (backward): the same for the via-point at the component\'s end.">λ<sup>b</sup> x, y</abbr>',
  '<abbr title="A_k: the affine map taking the source component to the target one (paper Table 5); its diagonal is the scaling along x and y (1: unchanged).">A<sub>k</sub> diag</abbr>',
];
const METRIC_HEADS = [
  "method",
  '<abbr title="Mean distance from each target via-point to the trajectory">via err<br>mean</abbr>',
  '<abbr title="Largest distance from a target via-point to the trajectory">via err<br>max</abbr>',
  '<abbr title="How far the shape moved from the source reproduction, after aligning them">shape<br>dist.</abbr>',
  '<abbr title="Mean squared third derivative: lower is smoother">jerk</abbr>',
  '<abbr title="Microseconds per transfer, measured here: the median of 7 batches of repeats (performance.now()), taken once the task has stayed unchanged a moment (promp, kmp: their one call in the comparison, which for promp includes learning it from the demos)">µs</abbr>',
];

/**
 * Draws every panel of the handwriting view `view` (a HandwritingView) from its state: the BIC
 * curve (once per model), β_k(t) of the transferred mixture with the junction and via-point
 * times, the metrics of every method, the motion knowledge, the via-points and the warnings,
 * then records what each was drawn from (`view.drawn`, read by the browser tests).
 */
export function drawPanels(view) {
  const s = view.s;
  const fit = s.fit;
  if (!fit) return;
  // BIC curve.
  // `auto` minimises the BIC with the effective sample count (the core's select_k); plain
  // BIC is drawn too, dashed, when the package reports both.
  const bic = fit.bic || [];
  const eff = (b) => b.effectiveBic;
  const hasEff = bic.length > 0 && bic.every((b) => Number.isFinite(eff(b)));
  const bicKey = `${fit.k}:${bic.map((b) => b.k).join(",")}:${canvasKey($("hw-bic"))}`;
  const bicSame = view.bicDrawn === bicKey && view.bicFit === fit;
  view.bicDrawn = bicKey;
  view.bicFit = fit;
  // The BIC curve depends on the model only: not drawn again on every drag frame.
  if (bic.length >= 2 && !bicSame) {
    const crit = (b) => (hasEff ? eff(b) : b.bic);
    linePlot($("hw-bic"), {
      series: [{ x: bic.map((b) => b.k), y: bic.map(crit), colour: "#1f6feb" }],
      points: bic.map((b) => ({ x: b.k, y: crit(b), colour: b.k === fit.k ? R.TARGET_COLOUR : "#1f6feb", r: b.k === fit.k ? 4.5 : 2.5 })),
      xLabel: hasEff ? "K (effective-sample BIC; ● chosen)" : "K (plain BIC; ● chosen by the core)",
      xInteger: true,
    });
  }
  if (bic.length < 2 && !bicSame) {
    const c = $("hw-bic");
    const ctx = R.fitCanvas(c);
    ctx.clearRect(0, 0, c.clientWidth, c.clientHeight);
    ctx.fillStyle = "#6b7580";
    ctx.font = "12px system-ui, sans-serif";
    ctx.textAlign = "center";
    ctx.fillText(`K = ${fit.k} is fixed: choose K = auto for the BIC curve`, c.clientWidth / 2, c.clientHeight / 2);
  }
  // β_k(t) with the junction times.
  const r = s.result;
  const beta = r && r.beta ? r.beta : fit.repro.beta;
  const t = r && r.beta ? r.t : fit.repro.t;
  // The result's own component count: a via-point in a segment without a component splits
  // one (a `component_split` warning), and via-points closer in time than a component is wide
  // refine it into narrower pieces (`component_refined`), so the target mixture can have more
  // than the model's K.
  const K = t.length ? Math.round(beta.length / t.length) : fit.k;
  const series = [];
  for (let k = 0; k < K; k++) {
    const y = new Array(t.length);
    for (let i = 0; i < t.length; i++) y[i] = beta[i * K + k];
    series.push({ x: Array.from(t), y, colour: R.componentColour(k) });
  }
  const marks = (r && r.junctionTimes ? r.junctionTimes : fit.junctionTimes || []).map((x) => ({ x, colour: "#555", dash: [3, 3] }));
  const viaMarks = (s.via && s.via.times ? s.via.times : []).map((x) => ({ x, colour: "rgba(214,45,32,.55)" }));
  linePlot($("hw-beta"), { series, marks: [...viaMarks, ...marks], yRange: [0, 1.02], xLabel: "t" });
  // Metrics for every method.
  const rows = (s.compare || (r ? [{ method: s.method, metrics: r.metrics }] : [])).map((c) => [
    c.method,
    sig(c.metrics?.viaErrorMean),
    sig(c.metrics?.viaErrorMax),
    sig(c.metrics?.shapeDistance),
    sig(c.metrics?.jerk),
    !s.timing ? "…" : Number.isFinite(s.timing[c.method]?.median) ? fmt(s.timing[c.method].median, 0) : "–",
  ]);
  const cur = rows.findIndex((row) => row[0] === s.method);
  fillTable($("hw-metrics"), METRIC_HEADS, rows, { currentRow: cur });
  // Motion knowledge (paper Tables 3–5).
  const kn = r && r.knowledge ? r.knowledge : [];
  fillTable(
    $("hw-knowledge"),
    KNOWLEDGE_HEADS,
    kn.map((q, k) => [
      { html: `${swatch(q.component ?? k)}${(q.component ?? k) + 1}` },
      q.segment !== undefined ? `${q.segment + 1} · ${caseName(q.case)}` : "–",
      Array.isArray(q.eta) ? q.eta.map((v) => fmt(v, 2)).join(", ") : fmt(q.eta),
      pair(q.lambdaF),
      pair(q.lambdaB),
      q.a ? pair(diagOf(q.a)) : "–",
    ]),
  );
  // Via-points, numbered as on the canvas, each with its own error.
  const via = s.via && s.via.times ? s.via : null;
  fillTable(
    $("hw-via"),
    ["#", "t", "x, y", '<abbr title="Distance from the via-point to the transferred curve at its time">error</abbr>'],
    via ? via.tgt.map((p, i) => [String(i + 1), fmt(via.times[i], 1), pair(p), s.viaErrors && !s.viaError ? sig(s.viaErrors[i]) : "–"]) : [],
    { currentRow: s.selected },
  );
  const warns = (r && r.warnings) || [];
  // The core counts via-points, segments and components from 0; the page from 1.
  const texts = warns.map((w) => oneBased(typeof w === "string" ? w : w.message || JSON.stringify(w)));
  if (s.modelWarning) texts.unshift(s.modelWarning);
  warningsList($("hw-warnings"), texts);
  // What each panel was drawn from (window.mktState.handwriting.panels): the browser tests
  // check they all describe the same model.
  const splitWarnings = warns.filter((w) => w && (w.kind === "component_split" || w.kind === "component_refined"));
  view.drawn = {
    fitK: fit.k,
    betaComponents: K,
    betaTimeEnd: t.length ? t[t.length - 1] : null,
    knowledgeRows: kn.length,
    // A via-point in a segment without a component splits one (a `component_split` warning
    // each, with the pieces it became: 5 for the quadrature split, 2 for the pair), and a
    // segment shorter than a component is wide refines it (`component_refined`, 21 pieces):
    // the knowledge table then lists the split mixture, K + the components the splits added.
    splits: splitWarnings.length,
    splitComponents: splitWarnings.reduce((n, w) => n + (w.pieces || 2) - 1, 0),
    resultK: r ? s.resultK : null,
    trajectoryTimeEnd: s.traj && s.traj.t.length ? s.traj.t[s.traj.t.length - 1] : null,
    metricsMethods: rows.map((row) => row[0]),
  };
  $("hw-beta").setAttribute("aria-label", `Activations β of the ${K} components over time t (${fmt(t[0], 1)} to ${fmt(t[t.length - 1], 1)}); dashed lines at the junction times, red lines at the via-point times`);
  $("hw-bic").setAttribute(
    "aria-label",
    bic.length >= 2 ? `BIC over K = ${bic[0].k} to ${bic[bic.length - 1].k}; K = ${fit.k} chosen (least BIC)` : `BIC: K = ${fit.k} is fixed; choose K = auto for the BIC curve`,
  );
  view.publish();
}

/** A plot canvas's CSS size, as a key: a plot drawn at another size is drawn again. */
function canvasKey(c) {
  return `${c.clientWidth}x${c.clientHeight}`;
}

/** The core's `Case` (serialised as 1 / 2; "One" / "Two" also read) as the paper's Case 1 / Case 2: "C1" / "C2". */
function caseName(c) {
  return { One: "C1", Two: "C2", 1: "C1", 2: "C2" }[c] || String(c ?? "");
}

function pair(v) {
  if (!v) return "–";
  return Array.from(v).map((x) => fmt(x, 2)).join(", ");
}

/** Two significant digits, compact (metrics span 1e-15 to 1e3). */
function sig(v) {
  if (v === null || v === undefined || !Number.isFinite(v)) return "–";
  const a = Math.abs(v);
  if (a < 5e-13) return "0";
  if (a < 0.01 || a >= 1e4) return v.toExponential(1).replace("e-", "e−");
  return v.toPrecision(2);
}

function diagOf(a) {
  // A_k over (t, x, y): its spatial diagonal, [γ_x, γ_y]. Accepts rows or a flat row-major array.
  if (Array.isArray(a[0])) return a.slice(1).map((row, i) => row[i + 1]);
  const n = Math.round(Math.sqrt(a.length));
  return Array.from({ length: n - 1 }, (_, i) => a[(i + 1) * n + i + 1]);
}
