// Every error path of the JS API throws an `Error` carrying a clear message, and the module
// keeps working: each bad call is followed by a valid fit + reproduction that must succeed.
// A trapped module would instead throw `WebAssembly.RuntimeError` (checked explicitly).
import { test } from "node:test";
import assert from "node:assert/strict";
import { mkt, loadSet, allFinite, assertRejects, validCall } from "./helpers.mjs";

const letter = loadSet("data/letters/C.json");

/** `call` must throw a plain `Error` (not a trap) whose message matches `pattern`. */
function rejects(call, pattern) {
  assertRejects(call, pattern, validCall);
}

const enc = (s) => new TextEncoder().encode(s);
const two = (lengths, points, times, dt) => mkt.DemoSet.fromArrays("t", 2, Uint32Array.from(lengths), Float64Array.from(points), times && Float64Array.from(times), dt);

test("importDemos: bad bytes", () => {
  rejects(() => mkt.importDemos("x.json", new Uint8Array()), /x\.json: the file is empty/);
  rejects(() => mkt.importDemos("x.bin", Uint8Array.of(0, 159, 146, 150, 7)), /x\.bin: unknown format/);
  rejects(() => mkt.importDemos("x.json", enc('{"demos": [')), /x\.json: line 1, column \d+/);
  rejects(() => mkt.importDemos("x.json", enc('{"demos": [{"x": [[0, 0], [1, 1e999]]}]}')), /x\.json/);
  rejects(() => mkt.importDemos("x.json", enc('{"demos": [{"x": [[0], [1]]}]}')), /1 coordinates; MKT-GMM works on 2D/);
  rejects(() => mkt.importDemos("x.json", enc('{"demos": [{"x": [[0, 0]]}]}')), /demo 0 has 1 sample\(s\)/);
  rejects(() => mkt.importDemos("x.json", enc('{"demos": []}')), /no demonstrations/);
  rejects(() => mkt.importDemos("x.json", enc('{"demos": [{"t": [0, 0], "x": [[0, 0], [1, 1]]}]}')), /strictly increasing/);
  rejects(() => mkt.importDemos("x.json", enc('{"demos": [{"x": [[0, 0], [1, 1]]}], "extra": 1}')), /unknown field `extra`/);
  rejects(() => mkt.importDemos("x.mat", enc("MATLAB 5.0 MAT-file, garbage")), /x\.mat/);
  rejects(() => mkt.importDemos("x.csv", enc("t,x,y\n0,0,oops\n")), /x\.csv/);
  // A UR RTDE recording is told by its header and refused, pointing to the CLI.
  rejects(() => mkt.importDemos("rec.csv", enc("timestamp actual_TCP_pose_0 actual_TCP_pose_1 actual_TCP_pose_2\n0 0 0 0\n0.04 0 0 0\n")), /rec\.csv: a UR RTDE recording.*mkt fit/);
});

test("importDemos: random garbage never traps", () => {
  let seed = 12345;
  const rand = () => ((seed = (seed * 1103515245 + 12345) >>> 0) / 2 ** 32);
  const names = ["g.json", "g.csv", "g.mat", "g"];
  const prefixes = ["", "{", '{"demos": [{"x": [[', "MATLAB 5.0 MAT-file", "t,x,y\n"];
  for (let i = 0; i < 300; i++) {
    const bytes = new Uint8Array(Math.floor(rand() * 300));
    for (let j = 0; j < bytes.length; j++) bytes[j] = rand() < 0.5 ? 32 + Math.floor(rand() * 95) : Math.floor(rand() * 256);
    const prefix = enc(prefixes[i % prefixes.length]);
    const all = new Uint8Array(prefix.length + bytes.length);
    all.set(prefix);
    all.set(bytes, prefix.length);
    try {
      mkt.importDemos(names[i % names.length], all).free();
    } catch (e) {
      assert.ok(!(e instanceof WebAssembly.RuntimeError), `trapped on input ${i}: ${e}`);
      assert.ok(e instanceof Error && e.message.length > 0);
    }
  }
  validCall();
});

test("DemoSet.fromArrays: bad shapes and values", () => {
  for (const dim of [0, 1, 4]) {
    rejects(() => mkt.DemoSet.fromArrays("d", dim, Uint32Array.of(2), new Float64Array(2 * dim)), /dim is \d; MKT-GMM works on 2D/);
  }
  rejects(() => two([3], [0, 0, 1, 1]), /3 × 2 numbers \(row-major\), got 4/);
  rejects(() => two([2], [0, 0, NaN, 1]), /points: value NaN at index 2 \(row 1, column 0\)/);
  rejects(() => two([2], [0, 0, 1, Infinity]), /value Infinity at index 3/);
  rejects(() => two([2], [0, 0, 1, 1], [0]), /times needs one number per sample \(2\), got 1/);
  rejects(() => two([2], [0, 0, 1, 1], [0, NaN]), /t is NaN/);
  rejects(() => two([2], [0, 0, 1, 1], [1, 0]), /time 0 does not come after 1/);
  rejects(() => two([2, 0], [0, 0, 1, 1]), /demo 1 has 0 sample\(s\)/);
  rejects(() => two([], []), /no demonstrations/);
  rejects(() => two([2], [0, 0, 1, 1], undefined, 0), /dt is 0/);
  rejects(() => two([2], [0, 0, 1, 1], undefined, NaN), /dt is NaN/);
});

// `k` and `regularization` are read from the JS value by the bindings (read_k,
// read_regularization in src/wasm/model.rs), no longer by serde's untagged / adjacently tagged
// derives; what those accepted and said stays (each case below had this outcome on the package
// before, checked side by side with 140 values in all).
test("fit: `k` and `regularization` in every form serde-wasm-bindgen took", () => {
  const enc = (s) => new TextEncoder().encode(s);
  const small = { samples: 20, maxIterations: 2 };
  const kOf = (k) => {
    const model = mkt.fit(letter, { ...small, k });
    try {
      return model.fitReport().bic.map((s) => s.k);
    } finally {
      model.free();
    }
  };
  assert.deepEqual(kOf(3n), [3]);
  assert.deepEqual(kOf(enc("auto")).length > 1, true);
  assert.deepEqual(kOf(new Map([["min", 1], ["max", 3]])), [1, 2, 3]);
  assert.deepEqual(kOf(new Map([[enc("min"), 2], ["max", 3]])), [2, 3]);
  assert.deepEqual(kOf({ min: 1, max: 2, note: [1, { a: "x" }] }), [1, 2]);
  for (const k of [[1, 3], -1n, 2n ** 64n, new Set([1]), enc("AUTO"), { min: 1, max: 3, extra: new Set() }, { min: 1, max: 3, extra: 10n ** 30n },
    new Map([[0, 1], ["min", 1], ["max", 3]]), new Map([[enc("min"), 1], ["min", 1], ["max", 3]]), { min: 1n, max: 3.5 }, 2 ** 53, Object.create({ min: 1, max: 3 })]) {
    rejects(() => mkt.fit(letter, { ...small, k }), /^fit options: `k`: `k` must be a whole number ≥ 1, "auto" or \{min, max\} with 1 ≤ min ≤ max$/);
  }
  const regOf = (regularization) => {
    const model = mkt.fit(letter, { ...small, k: 2, regularization });
    try {
      return model.fitReport().em.regularization;
    } finally {
      model.free();
    }
  };
  assert.deepEqual(regOf({ kind: { relative: null }, value: 1 }), { kind: "relative", value: 1 });
  assert.deepEqual(regOf(Object.create({ kind: "absolute", value: 2 })), { kind: "absolute", value: 2 });
  assert.deepEqual(regOf({ kind: "absolute", value: 0.5, extra: 1 }), { kind: "absolute", value: 0.5 });
  const regRejects = (regularization, message) => rejects(() => mkt.fit(letter, { ...small, regularization }), new RegExp(`^fit options: \`regularization\`: ${message}$`));
  regRejects({ kind: "relative" }, "missing field `value`");
  regRejects({ value: 1 }, "missing field `kind`");
  regRejects(["relative", 1], "missing field `kind`");
  regRejects(new Map([["kind", "relative"], ["value", 1]]), "missing field `kind`");
  regRejects({ value: new Set() }, "expected any value, got a value of another kind");
  regRejects({ value: 10n ** 30n }, "Couldn't deserialize i64 or u64 from a BigInt outside i64::MIN\\.\\.u64::MAX bounds");
  regRejects({ kind: null, value: 1 }, "expected variant of enum Regularization, got null");
  regRejects({ kind: 1, value: 1 }, "expected variant of enum Regularization, got 1\\.0");
  regRejects({ kind: { relative: 1 }, value: 1 }, "expected unit, got 1\\.0");
  regRejects({ kind: ["relative"], value: 1 }, 'expected "relative" or "absolute", got the string "0"');
  regRejects({ kind: "relative", value: "x" }, "expected a number, got an object");
  regRejects(1, "expected adjacently tagged enum Regularization, got 1\\.0");
  regRejects("relative", "expected adjacently tagged enum Regularization, got a value of another kind");
});

test("fit: bad options", () => {
  rejects(() => mkt.fit(letter, 5), /fit options: expected an object, got number/);
  rejects(() => mkt.fit(letter, { kk: 3 }), /fit options: unknown field `kk`; the fields are k, init, seed/);
  rejects(() => mkt.fit(letter, [3]), /expected an object, got an array/);
  rejects(() => mkt.fit(letter, { k: 0 }), /K = 0/);
  for (const k of [-1, 2.5, "many", { min: 5 }, [3]]) rejects(() => mkt.fit(letter, { k }), /`k` must be a whole number/);
  rejects(() => mkt.fit(letter, { k: { min: 5, max: 2 } }), /auto range 5..=2 is empty/);
  rejects(() => mkt.fit(letter, { k: 1e9 }), /over the limit of 100 components/);
  rejects(() => mkt.fit(letter, { k: { min: 2, max: 1e6 } }), /over the limit of 100 components/);
  rejects(() => mkt.fit(letter, { samples: 1 }), /`samples`: 1 is outside 2..=1000000/);
  rejects(() => mkt.fit(letter, { samples: 1e6 }), /too large for the browser/);
  rejects(() => mkt.fit(letter, { tolerance: NaN }), /`tolerance`: NaN/);
  rejects(() => mkt.fit(letter, { maxIterations: 0 }), /`maxIterations`/); // camelCase, as given (was `max_iterations`)
  rejects(() => mkt.fit(letter, { regularization: { kind: "relative", value: -1 } }), /`regularization`: -1/);
  rejects(() => mkt.fit(letter, { regularization: { kind: "bogus", value: 1 } }), /^fit options: `regularization`: expected "relative" or "absolute", got the string "bogus"$/);
  // A value serde refuses is named by its field, in JavaScript's words (before: "fit options:
  // invalid type: floating point `2.5`, expected usize", no field).
  rejects(() => mkt.fit(letter, { samples: 2.5 }), /^fit options: `samples`: expected a whole number ≥ 0, got 2\.5$/);
  rejects(() => mkt.fit(letter, { k: 3, seed: -1 }), /^fit options: `seed`: /);
  rejects(() => mkt.fit(letter, { init: "random" }), /`init`: expected "time" or "kmeans", got the string "random"/);
  rejects(() => mkt.fit(letter, { seed: -1 }), /fit options/);
  rejects(() => mkt.fit(letter, { dtw: true, reference: 99 }), /demo 99 does not exist/);
  const tiny = two([5], [0, 0, 1, 1, 2, 0, 3, 1, 4, 0]);
  rejects(() => mkt.fit(tiny, { k: 10, samples: 5 }), /K = 10 is more than the 5 samples/);
  tiny.free();
});

test("Model: bad JSON, bad times, bad sizes", () => {
  rejects(() => mkt.Model.fromJson("garbage"), /model JSON, line 1, column 1/);
  const model = mkt.fit(letter, { k: 3, samples: 40 });
  const doc = JSON.parse(model.toJson());
  rejects(() => mkt.Model.fromJson(JSON.stringify({ ...doc, schema_version: 9 })), /schema version 9 is not supported/);
  const notPd = structuredClone(doc);
  notPd.gmm.covariances[0][0][0] = -1;
  rejects(() => mkt.Model.fromJson(JSON.stringify(notPd)), /covariance 0 is not symmetric positive definite/);
  const priors = structuredClone(doc);
  priors.gmm.priors[0] = 0.9;
  rejects(() => mkt.Model.fromJson(JSON.stringify(priors)), /priors sum to/);

  rejects(() => model.reproduce(Float64Array.of(0, NaN)), /times: value NaN at index 1/);
  rejects(() => model.reproduce(Float64Array.of(-Infinity)), /value -Infinity at index 0/);
  rejects(() => model.reproduce(Float64Array.of(1e300)), /time 1e300 is too far from the model's time range/);
  // The mean alone extrapolates linearly and may stay finite that far; if not, it says so.
  try {
    assert.ok(allFinite(model.mean(Float64Array.of(1e300))), "a finite mean, or an error");
  } catch (e) {
    assert.match(e.message, /time 1e300 is too far/);
  }
  rejects(() => model.reproduceEvenly(1), /samples is 1; use 2..=1000000/);
  rejects(() => model.reproduceEvenly(2e9), /samples is 2000000000/);
  rejects(() => model.meanInto(Float64Array.of(0, 1), new Float64Array(3)), /out holds 3 numbers; it must hold times.length × D = 2 × 2/);
  rejects(() => model.reproduce(new Float64Array(7_000_000)), /more than 67108864 numbers/);
  assert.equal(model.reproduce(new Float64Array()).n, 0);
  model.free();
});

test("using a freed handle throws, and the module keeps working", () => {
  const model = mkt.fit(letter, { k: 3, samples: 40 });
  model.free();
  rejects(() => model.reproduceEvenly(10), /null pointer|destroyed|freed/i);
  const set = loadSet("data/letters/W.json");
  set.free();
  rejects(() => mkt.fit(set), /null pointer|destroyed|freed/i);
});

test("options objects: of several bad fields, the first in the order of the options' field list is named, whatever the order given", () => {
  // The messages the package gave when each options type was read by a derived Deserialize
  // (before the bindings read them field by field, for size: docs/npm.md, Size now).
  const model = mkt.fit(letter, { k: 2 });
  const [t, x] = [Float64Array.of(0, 1), Float64Array.of(0, 0, 0.01, 0.01)];
  const cases = [
    [() => mkt.fit(letter, { samples: "a", k: "b" }), "invalid_options", 'fit options: `k`: `k` must be a whole number ≥ 1, "auto" or {min, max} with 1 ≤ min ≤ max'],
    [() => new mkt.Transfer(model, { method: 2, sourceVia: 1 }), "invalid_task", "Transfer task: `sourceVia`: expected an array, got 1"],
    [() => mkt.ur5Ik("ur5", mkt.ur5Fk("ur5", [0, -1, 1, 0, 1, 0]), { tcp: "a", q6: "b" }), "invalid_options", 'ur5Ik options: `q6`: expected a number, got the string "b"'],
    [() => mkt.ur5Path(t, x, "writing", { hover: "a", rate: "b" }), "invalid_options", 'ur5Path options: `rate`: `b` is neither "auto" nor a number'],
  ];
  for (const [call, code, message] of cases) {
    assert.throws(call, (e) => e.code === code && e.message === message, message);
    validCall();
  }
  model.free();
});
