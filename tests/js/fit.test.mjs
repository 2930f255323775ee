// Fit and GMR through the JS API: the shapes documented in the .d.ts, and the invariants of
// GMR (β rows sum to 1, covariances symmetric with a positive diagonal, mean = reproduce).
import { test } from "node:test";
import assert from "node:assert/strict";
import { mkt, loadSet, dataBytes, allFinite } from "./helpers.mjs";

test("importDemos reads the letter W as a 2D set of 200-sample demos", () => {
  const set = loadSet("data/letters/W.json");
  assert.equal(set.dim, 2);
  assert.ok(set.demoCount >= 10, `${set.demoCount} demos`);
  assert.deepEqual([...set.sampleCounts()], new Array(set.demoCount).fill(200));
  const p = set.points(0);
  assert.equal(p.length, 200 * 2);
  assert.deepEqual([...set.times(0).slice(0, 3)], [0, 1, 2]); // PbDlib letters: t = sample index
  set.free();
});

test("fit with auto K chooses the K of least effective BIC and reports every K tried", () => {
  const set = loadSet("data/letters/W.json");
  const model = mkt.fit(set, { k: "auto" });
  const report = model.fitReport();
  // Every K from 2 up to where the search stopped (docs/auto-k.md: after 3 K in a row clearly
  // worse than the best; on W that is before the top of the range, 15).
  const ks = report.bic.map((s) => s.k);
  assert.deepEqual(ks, Array.from({ length: ks.length }, (_, i) => i + 2));
  assert.ok(ks.length >= 4 && ks.at(-1) < 15, `K tried: ${ks}`);
  // `auto` minimises the BIC with the effective sample count (the core's select_k), reported
  // as effectiveBic (the plain BIC's minimum may be another K).
  const best = report.bic.reduce((a, b) => (b.effectiveBic < a.effectiveBic ? b : a));
  assert.equal(report.k, best.k);
  assert.ok(report.bic.every((s) => Number.isFinite(s.effectiveBic)));
  assert.equal(model.componentCount, best.k);
  assert.ok(report.bic.every((s) => Number.isFinite(s.bic) && Number.isFinite(s.logLikelihood)));
  const priors = model.priors();
  assert.equal(priors.length, model.componentCount);
  assert.ok(Math.abs(priors.reduce((a, b) => a + b, 0) - 1) < 1e-9);
  const means = model.means();
  assert.equal(means.length, model.componentCount * 3);
  for (let k = 1; k < model.componentCount; k++) assert.ok(means[k * 3] >= means[(k - 1) * 3], "sorted by time mean");
  assert.equal(model.covariances().length, model.componentCount * 9);
  model.free();
  set.free();
});

test("GMR reproduction: documented shapes and invariants", () => {
  const set = loadSet("data/letters/W.json");
  const model = mkt.fit(set, { k: 6 });
  const [t0, t1] = model.timeRange();
  assert.equal(t0, 0);
  assert.ok(Math.abs(t1 - 199) < 1e-9, `T = ${t1}`); // mean duration of 200-sample demos
  const n = 50;
  const times = Float64Array.from({ length: n }, (_, i) => t0 + ((t1 - t0) * i) / (n - 1));
  const r = model.reproduce(times);
  const [D, K] = [2, 6];
  assert.equal(r.n, n);
  assert.equal(r.dim, D);
  assert.equal(r.k, K);
  assert.ok(r.mean instanceof Float64Array);
  assert.equal(r.mean.length, n * D);
  assert.equal(r.covariance.length, n * D * D);
  assert.equal(r.beta.length, n * K);
  assert.ok(allFinite(r.mean) && allFinite(r.covariance) && allFinite(r.beta));
  for (let i = 0; i < n; i++) {
    const row = r.beta.subarray(i * K, (i + 1) * K);
    assert.ok(Math.abs(row.reduce((a, b) => a + b, 0) - 1) < 1e-12);
    const c = r.covariance.subarray(i * D * D, (i + 1) * D * D);
    assert.equal(c[1], c[2], "symmetric");
    assert.ok(c[0] > 0 && c[3] > 0 && c[0] * c[3] - c[1] * c[2] > 0, "positive definite");
  }
  // The cheap paths give the same mean.
  assert.deepEqual(model.mean(times), r.mean);
  const out = new Float64Array(n * D);
  model.meanInto(times, out);
  assert.deepEqual(out, r.mean);
  const even = model.reproduceEvenly(n);
  for (let i = 0; i < n * D; i++) assert.ok(Math.abs(even.mean[i] - r.mean[i]) <= 1e-9 * Math.abs(r.mean[i]) + 1e-12);
  // The reproduction follows the demos: at the start it sits near the demos' mean start point.
  let [sx, sy] = [0, 0];
  for (let d = 0; d < set.demoCount; d++) {
    const p = set.points(d);
    sx += p[0] / set.demoCount;
    sy += p[1] / set.demoCount;
  }
  const spread = Math.sqrt(r.covariance[0] + r.covariance[3]);
  assert.ok(Math.hypot(r.mean[0] - sx, r.mean[1] - sy) < 3 * spread + 0.5, "starts near the demos");
  model.free();
  set.free();
});

test("model JSON round trip gives the same model and the same reproduction", () => {
  const set = loadSet("data/pick-place/3D-pick-box.json");
  const model = mkt.fit(set, { k: 4, init: "kmeans", seed: 7 });
  assert.equal(model.dim, 3);
  const text = model.toJson();
  const again = mkt.Model.fromJson(text);
  assert.equal(again.toJson(), text);
  assert.deepEqual(again.reproduceEvenly(30), model.reproduceEvenly(30));
  assert.equal(JSON.parse(text).fit.k, 4);
  again.free();
  model.free();
  set.free();
});

test("kmeans initialisation is deterministic for a given seed", () => {
  const set = loadSet("data/letters/C.json");
  const a = mkt.fit(set, { k: 5, init: "kmeans", seed: 3 });
  const b = mkt.fit(set, { k: 5, init: "kmeans", seed: 3 });
  assert.equal(a.toJson(), b.toJson());
  a.free();
  b.free();
  set.free();
});

test("DemoSet.fromArrays builds the same set as importDemos, and toJson reads back", () => {
  const set = loadSet("data/letters/L.json");
  const lengths = Uint32Array.from(set.sampleCounts());
  const total = lengths.reduce((a, b) => a + b, 0);
  const points = new Float64Array(total * 2);
  const times = new Float64Array(total);
  let at = 0;
  for (let d = 0; d < set.demoCount; d++) {
    points.set(set.points(d), at * 2);
    times.set(set.times(d), at);
    at += lengths[d];
  }
  const built = mkt.DemoSet.fromArrays("L", 2, lengths, points, times);
  const fromJson = mkt.importDemos("again.json", new TextEncoder().encode(set.toJson()));
  for (const other of [built, fromJson]) {
    assert.equal(other.demoCount, set.demoCount);
    assert.deepEqual(other.points(3), set.points(3));
    assert.deepEqual(other.times(3), set.times(3));
  }
  const m1 = mkt.fit(set, { k: 4 });
  const m2 = mkt.fit(built, { k: 4 });
  assert.deepEqual(m1.means(), m2.means());
  for (const h of [m1, m2, built, fromJson, set]) h.free();
  // No times: sample i sits at i·dt.
  const s = mkt.DemoSet.fromArrays("dt", 2, Uint32Array.of(3), Float64Array.of(0, 0, 1, 1, 2, 0), undefined, 0.5);
  assert.deepEqual([...s.times(0)], [0, 0.5, 1]);
  assert.equal(s.dt, 0.5);
  s.free();
});

test("version() is the crate version", () => {
  const cargo = new TextDecoder().decode(dataBytes("Cargo.toml"));
  assert.equal(mkt.version(), cargo.match(/^version = "(.*)"$/m)[1]);
});

test("every FitOptions field is read; the defaults are those of `mkt fit`", () => {
  const set = loadSet("data/letters/V.json");
  const defaults = {
    k: 4,
    init: "time",
    seed: 0,
    samples: 200,
    dtw: false,
    reference: undefined,
    tolerance: 1e-8,
    maxIterations: 500,
    regularization: { kind: "relative", value: 1e-4 },
  };
  const a = mkt.fit(set, defaults);
  const b = mkt.fit(set, { k: 4 });
  assert.equal(a.toJson(), b.toJson());
  // Each option changes the fit (so none is silently ignored).
  const changed = [{ init: "kmeans" }, { samples: 100 }, { dtw: true }, { tolerance: 1e-3 }, { maxIterations: 2 }, { regularization: { kind: "absolute", value: 1 } }];
  for (const change of changed) {
    const c = mkt.fit(set, { ...defaults, ...change });
    assert.notEqual(c.toJson(), b.toJson(), JSON.stringify(change));
    c.free();
  }
  const s1 = mkt.fit(set, { k: 4, init: "kmeans", seed: 1 });
  const s2 = mkt.fit(set, { k: 4, init: "kmeans", seed: 2 });
  assert.notEqual(s1.toJson(), s2.toJson(), "seed");
  for (const h of [a, b, s1, s2, set]) h.free();
});

test("DemoSet.concat joins one-demo CSV files into one set", () => {
  const csv = (shift) => new TextEncoder().encode("t,x,y\n" + [0, 1, 2, 3].map((i) => `${i},${i + shift},${i * i}`).join("\n") + "\n");
  const a = mkt.importDemos("a.csv", csv(0));
  const b = mkt.importDemos("b.csv", csv(0.5));
  const ab = a.concat(b);
  assert.equal(ab.demoCount, 2);
  assert.deepEqual([...ab.points(1).slice(0, 2)], [0.5, 0]);
  const three = loadSet("data/pick-place/3D-pick-box.json");
  assert.throws(() => ab.concat(three), /every demo must have the same dimension/);
  for (const h of [a, b, ab, three]) h.free();
});
