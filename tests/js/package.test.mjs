// What an adopter of the npm package meets (issue 13): memory without free(), handle misuse,
// start-up errors, integer arguments, stable error codes, camelCase results, toJSON and
// Model.fromArrays, plain-array demonstrations.
import { test } from "node:test";
import assert from "node:assert/strict";
import { execFileSync } from "node:child_process";
import { readFileSync } from "node:fs";
import { fileURLToPath } from "node:url";
import { mkt, loadSet, root, validCall } from "./helpers.mjs";
// The wasm-bindgen modules under the package's wrapper (the same instances helpers.mjs loaded).
import * as raw from "../../pkg/mkt_gmm_raw.js";
import * as robotRaw from "../../pkg/mkt_gmm_robot_raw.js";

const model = mkt.fit(loadSet("data/letters/W.json"), { k: 4, samples: 100 });
const source = model.reproduceEvenly(200).mean;
const via = [0, 100, 199].map((i) => [source[2 * i], source[2 * i + 1]]);

/** The error `call` throws (a plain Error, not a trap), checked against `code` and `pattern`. */
function thrown(call, code, pattern) {
  let error;
  try {
    call();
  } catch (e) {
    error = e;
  }
  assert.ok(error instanceof Error && !(error instanceof WebAssembly.RuntimeError), `expected an Error, got ${error}`);
  assert.equal(error.code, code, `code of ${JSON.stringify(error.message)}`);
  assert.match(error.message, pattern);
  validCall();
  return error;
}

test("memory: 10 000 Transfers without free() keep the WASM memory ≤ 16 MB (gc every 100)", () => {
  const { before, after } = memoryLoop("transfer");
  assert.ok(before > 0 && before % 65536 === 0, `memoryBytes() = ${before} is not a whole number of 64 KiB pages`);
  assert.ok(after <= 16 * 1024 * 1024, `WASM memory grew from ${before} to ${after} bytes`);
});

test("memory: 10 000 Transfers of W (K = 8, 200 samples) forgotten in a synchronous loop stay within 100 MB: at most 10 000 B a handle", () => {
  // No gc(), no yield: every handle stays until the loop ends (the FinalizationRegistry's
  // callbacks run only when the code yields). WASM memory growth is deterministic for one
  // build and one loop. Issue 25's target: 10 KB a handle, 100 MB for 10 000. Before it:
  // 379 MB, about 38 KB a handle (the n × K activations kept by each); 24.2 KB with the
  // activations computed on each call. Now the activations, times and components are the
  // model's, shared by all its transfers (src/transfer/source_grid.rs), and the update's
  // buffers are made per call: 9.0 KB (tests/transfer_footprint.rs counts the same natively).
  const { before, after } = memoryLoop("sync");
  const perHandle = (after - before) / 10_000;
  console.log(`10 000 forgotten Transfers: WASM memory ${before} → ${after} B, ${(perHandle / 1024).toFixed(1)} KB a handle`);
  assert.ok(perHandle <= 10_000, `${perHandle} B a handle`);
  assert.ok(after - before <= 100e6, `${after - before} B for 10 000 handles`);
});

test("memory: 10 000 JointPaths without free() do not leak: no growth over the last 5 000 (gc every 100)", () => {
  // A JointPath holds its samples (about 200 B each; this 10 s path has 1256), so the garbage
  // waiting for the collector between two gc() calls is tens of MB: the bound is on growth.
  const { before, mid, after } = memoryLoop("path");
  assert.ok(after - mid <= 1024 * 1024, `WASM memory grew from ${mid} to ${after} bytes over the last 5 000 paths (from ${before} at the start)`);
  assert.ok(after <= 64 * 1024 * 1024, `WASM memory grew from ${before} to ${after} bytes`);
});

/** Runs tests/js/memory-loop.mjs with `kind` in a fresh `node --expose-gc`; its JSON. */
function memoryLoop(kind) {
  const script = fileURLToPath(new URL("tests/js/memory-loop.mjs", root));
  return JSON.parse(execFileSync(process.execPath, ["--expose-gc", script, kind], { encoding: "utf8" }));
}

test("memoryBytes() is the one memory both modules share: the robot module has none of its own", () => {
  assert.equal(typeof raw.memoryBytes, "function");
  assert.equal(robotRaw.memoryBytes, undefined, "the robot module's loader re-exports a memoryBytes of its own");
  const robot = new WebAssembly.Module(readFileSync(new URL("../../pkg/mkt_gmm_robot_bg.wasm", import.meta.url)));
  const memories = (list) => list.filter((e) => e.kind === "memory");
  assert.deepEqual(memories(WebAssembly.Module.exports(robot)), []);
  assert.deepEqual(memories(WebAssembly.Module.imports(robot)).map((i) => i.module), ["primary"]);
  assert.ok(raw.memoryBytes() > 0);
  assert.equal(mkt.memoryBytes(), raw.memoryBytes());
});

test("memoryBytes() is the size of the module's memory; results are plain data, not handles", () => {
  assert.equal(typeof mkt.memoryBytes(), "number");
  const t = new mkt.Transfer(model, { sourceVia: via, targetVia: via });
  const results = [t.result(), t.targetTrajectory(), t.warnings(), model.reproduceEvenly(5), model.fitReport(), mkt.compareMethods(model, { sourceVia: via, targetVia: via })];
  const visit = (v) => {
    if (v === null || typeof v !== "object" || ArrayBuffer.isView(v)) return;
    assert.equal(v.__wbg_ptr, undefined, "a result holds a handle");
    Object.values(v).forEach(visit);
  };
  results.forEach(visit);
  t.free();
});

test("arguments of the wrong kind are refused with code invalid_argument, naming the call (no trap, no TypeError)", () => {
  const bytes = new TextEncoder().encode("{}");
  const r = model.reproduceEvenly(20);
  const cases = [
    [() => mkt.Model.fromJson(123), /^Model\.fromJson: expected a string, got number/],
    [() => mkt.Model.fromJson({}), /^Model\.fromJson: expected a string, got an object/],
    [() => mkt.Model.fromJson(null), /^Model\.fromJson: expected a string, got null/],
    [() => mkt.importDemos(123, bytes), /^importDemos: expected a string, got number/],
    [() => mkt.importDemos("a.json", null), /^importDemos: expected an array or typed array, got null/],
    [() => mkt.DemoSet.fromArrays(5, 2, [2], [0, 0, 1, 1]), /^DemoSet\.fromArrays: expected a string, got number/],
    [() => mkt.ur5Robot(5), /^ur5Robot: expected a string, got number/],
    [() => mkt.ur5Fk(5, new Float64Array(6)), /^ur5Fk: expected a string, got number/],
    [() => mkt.ur5Fk("ur5", null), /^ur5Fk: expected an array or typed array, got null/],
    [() => mkt.ur5Path(r.t, r.mean, 5), /^ur5Path: expected a string, got number/],
    [() => mkt.fit(null), /^fit: expected a DemoSet, got null/],
    [() => new mkt.Transfer(null, { sourceVia: via, targetVia: via }), /^new Transfer: expected a Model, got null/],
  ];
  for (const [call, pattern] of cases) thrown(call, "invalid_argument", pattern);
});

test("an option set to undefined or null is an option not given; options are read as JS reads them", () => {
  // Before, `{ rate: undefined }` threw 'expected "auto" or a number', `{ tcp: undefined }`
  // "Reflect.get called on non-object" and `{ hover: null }` "invalid type: unit value, expected
  // f64": serde-wasm-bindgen handed undefined and null to the field.
  const r = model.reproduceEvenly(100);
  const scaled = r.mean.map((v) => v * 0.01);
  const plain = mkt.ur5Path(r.t, scaled, "writing");
  const nulls = [{ rate: null }, { tcp: null }, { hover: null, plane: null }, { addApproach: null, branch: null }];
  for (const options of [{ rate: undefined }, { tcp: undefined }, { taskPose: undefined }, { letterHeight: undefined, robot: undefined }, ...nulls]) {
    const path = mkt.ur5Path(r.t, scaled, "writing", options);
    assert.deepEqual(path.joints(), plain.joints(), JSON.stringify(Object.keys(options)));
    path.free();
  }
  const fitted = mkt.fit(loadSet("data/letters/W.json"), { k: 4, samples: 100, init: undefined });
  assert.equal(fitted.toJson(), model.toJson(), "fit options");
  fitted.free();
  const given = new mkt.Transfer(model, { sourceVia: via, targetVia: via, method: undefined, sourceViaTimes: undefined, samples: undefined });
  const plainTransfer = new mkt.Transfer(model, { sourceVia: via, targetVia: via });
  assert.deepEqual(given.trajectory().mean, plainTransfer.trajectory().mean, "Transfer task");
  given.free();
  plainTransfer.free();
  // Inherited fields and getters are read, as `options.k` reads them (before, they were
  // ignored without a word); a Map, whose entries are not fields, is refused.
  const inherited = mkt.fit(loadSet("data/letters/W.json"), Object.create({ k: 4, samples: 100 }));
  const getter = mkt.fit(loadSet("data/letters/W.json"), new (class { get k() { return 4; } get samples() { return 100; } })());
  assert.equal(inherited.toJson(), model.toJson(), "inherited fit options");
  assert.equal(getter.toJson(), model.toJson(), "fit options from getters");
  inherited.free();
  getter.free();
  const slow = mkt.ur5Path(r.t, scaled, "writing", Object.create({ duration: 40 }));
  const own = mkt.ur5Path(r.t, scaled, "writing", { duration: 40 });
  assert.ok(own.duration > plain.duration + 10, `the duration option takes effect: ${own.duration} vs ${plain.duration}`);
  assert.equal(slow.duration, own.duration, "an inherited duration");
  slow.free();
  own.free();
  plain.free();
  thrown(() => mkt.fit(loadSet("data/letters/W.json"), new Map([["k", 3]])), "invalid_options", /^fit options: expected a plain object, got a Map/);
  // The field a bad value sits in is named, in every options object.
  thrown(() => mkt.ur5Path(r.t, scaled, "writing", { hover: "high" }), "invalid_options", /^ur5Path options: `hover`: expected a number, got the string "high"$/);
  thrown(() => mkt.ur5Path(r.t, scaled, "writing", { tcp: { x: 0 } }), "invalid_options", /^ur5Path options: `tcp`: /);
  thrown(() => new mkt.Transfer(model, { sourceVia: via, targetVia: [[0, 0], [null, 1], [2, 2]] }), "invalid_task", /^Transfer task: `targetVia\[1\]\[0\]`: expected a number, got null$/);
  // A required field set to undefined is as missing as one left out.
  thrown(() => new mkt.Transfer(model, { sourceVia: via, targetVia: undefined }), "invalid_task", /3 source via-points but 0 target via-points/);
});

test("importDemos takes the file's bytes as a Uint8Array, an ArrayBuffer or another view of them", () => {
  const bytes = readFileSync(new URL("data/letters/C.json", root));
  const u8 = new Uint8Array(bytes);
  const want = mkt.importDemos("C.json", u8).toJson();
  for (const given of [u8.slice().buffer, new DataView(u8.slice().buffer), Buffer.from(u8)]) {
    const set = mkt.importDemos("C.json", given);
    assert.equal(set.toJson(), want, given.constructor.name);
    set.free();
  }
});

test("handles: use after free throws naming the class; a second free() is a no-op; using works", () => {
  const m = mkt.fit(loadSet("data/letters/C.json"), { k: 3, samples: 40 });
  m.free();
  m.free();
  thrown(() => m.reproduceEvenly(10), "freed", /^Model\.reproduceEvenly: this Model was freed/);
  thrown(() => m.componentCount, "freed", /Model\.componentCount: this Model was freed/);
  thrown(() => new mkt.Transfer(m, { sourceVia: via, targetVia: via }), "freed", /new Transfer: this Model was freed/);
  thrown(() => new mkt.Model(), "no_constructor", /Model has no constructor: make one with fit\(\), Model\.fromJson\(\) or Model\.fromArrays\(\)/);
  thrown(() => new mkt.DemoSet(), "no_constructor", /importDemos\(\)/);
  const t = new mkt.Transfer(model, { sourceVia: via, targetVia: via });
  t[Symbol.dispose]();
  thrown(() => t.trajectory(), "freed", /Transfer\.trajectory: this Transfer was freed/);
  assert.ok(new mkt.Transfer(model, { sourceVia: via, targetVia: via }) instanceof mkt.Transfer);
  assert.ok(model instanceof mkt.Model);
});

test("before init: every call throws saying to await init() (fresh process)", () => {
  const entry = new URL("pkg/mkt_gmm.js", root).href;
  const code = `import { fit, memoryBytes, Model } from ${JSON.stringify(entry)};
for (const call of [() => fit([]), () => memoryBytes(), () => Model.fromJson("{}")]) {
  try { call(); console.log("no error"); } catch (e) { console.log(JSON.stringify({ code: e.code, message: e.message })); }
}`;
  const lines = execFileSync(process.execPath, ["--input-type=module", "-e", code], { encoding: "utf8" }).trim().split("\n");
  assert.equal(lines.length, 3);
  for (const [line, name] of lines.map((l, i) => [l, ["fit", "memoryBytes", "Model.fromJson"][i]])) {
    const e = JSON.parse(line);
    assert.equal(e.code, "not_initialised");
    assert.match(e.message, new RegExp(`^mkt-gmm: ${name.replace(".", "\\.")} was called before .*await init\\(\\)`));
  }
});

test("integers: negative, fractional and non-number counts and indices are refused by name", () => {
  const t = new mkt.Transfer(model, { sourceVia: via, targetVia: via });
  thrown(() => t.setTarget(-1, Float64Array.of(0, 0)), "invalid_argument", /^Transfer\.setTarget: index is -1; give a whole number ≥ 0$/);
  thrown(() => t.setTarget(1.5, Float64Array.of(0, 0)), "invalid_argument", /index is 1\.5/);
  thrown(() => model.reproduceEvenly(2.7), "invalid_argument", /^Model\.reproduceEvenly: samples is 2\.7; give a whole number/);
  thrown(() => model.reproduceEvenly("10"), "invalid_argument", /^Model\.reproduceEvenly: samples is string; give a whole number/);
  thrown(() => t.trajectoryInto([]), "invalid_argument", /^Transfer\.trajectoryInto: out is an array; give a Float64Array/);
  thrown(() => model.meanInto(Float64Array.of(1), [0, 0]), "invalid_argument", /^Model\.meanInto: out is an array; give a Float64Array/);
  thrown(() => loadSet("data/letters/C.json").points(-2), "invalid_argument", /DemoSet\.points: index is -2/);
  thrown(() => mkt.trajectoryCsv(Float64Array.of(0), Float64Array.of(0, 0), 2.5), "invalid_argument", /trajectoryCsv: dim is 2\.5/);
  const points = [0, 0, 1, 1, 2, 2];
  for (const [lengths, shown] of [[[1.5, 1.5], "1.5"], [["3"], "string"], [[2 ** 32 + 3], "4294967299"], [[-1, 4], "-1"]]) {
    thrown(() => mkt.DemoSet.fromArrays("x", 2, lengths, points), "invalid_argument", new RegExp(`^DemoSet\\.fromArrays: lengths\\[0\\] is ${shown.replace(".", "\\.")}; give whole numbers of samples`));
  }
  mkt.DemoSet.fromArrays("x", 2, [3], points).free();
  mkt.DemoSet.fromArrays("x", 2, Uint32Array.of(3), points).free();
  t.free();
});

test("every error has a stable code derived from the core's error kinds", () => {
  thrown(() => new mkt.Transfer(model, { sourceVia: [via[0]], targetVia: [via[0]] }), "invalid_task", /give at least two/);
  // An empty segment is split now (src/transfer/split.rs), so a time outside the range stands in.
  thrown(() => new mkt.Transfer(model, { sourceVia: via, targetVia: via, sourceViaTimes: [0, 99, 5000] }), "invalid_task", /lies outside the model's time range/);
  thrown(() => mkt.fit(loadSet("data/letters/C.json"), { k: 3, colour: 1 }), "invalid_options", /unknown field `colour`/);
  thrown(() => mkt.importDemos("x.json", new TextEncoder().encode("{")), "invalid_file", /x\.json/);
  thrown(() => mkt.Model.fromJson("{"), "invalid_model", /line 1/);
  thrown(() => new mkt.Transfer(model, { sourceVia: via, targetVia: [via[0], [1, 2, 3], via[2]] }), "invalid_task", /^task: targetVia\[1\] has 3 coordinates/);
});

test("results are camelCase everywhere; timeMs comes from a sub-millisecond clock", () => {
  const t = new mkt.Transfer(model, { sourceVia: via, targetVia: via });
  const snake = [];
  const visit = (v, path) => {
    if (v === null || typeof v !== "object" || ArrayBuffer.isView(v)) return;
    for (const [key, value] of Object.entries(v)) {
      if (key.includes("_")) snake.push(`${path}.${key}`);
      visit(value, `${path}.${key}`);
    }
  };
  const rows = mkt.compareMethods(model, { sourceVia: via, targetVia: via });
  visit(t.result(), "result()");
  visit(rows, "compareMethods()");
  assert.deepEqual(snake, []);
  assert.ok(t.result().target.pseudoVia && "viaErrorMax" in t.result().metrics);
  const times = rows.map((r) => r.metrics.timeMs);
  assert.ok(times.every((ms) => ms >= 0) && times.some((ms) => !Number.isInteger(ms)), `timeMs ${times}`);
  t.free();
});

test("toJSON gives the data; Model.fromArrays(toJSON parts) reproduces the model", () => {
  const data = JSON.parse(JSON.stringify(model));
  assert.deepEqual(Object.keys(data).sort(), ["alignment", "covariances", "dim", "fitReport", "means", "priors", "timeRange"]);
  assert.equal(data.priors.length, 4);
  const copy = mkt.Model.fromArrays(data.priors, data.means, data.covariances, data.timeRange);
  assert.deepEqual(copy.reproduceEvenly(50).mean, model.reproduceEvenly(50).mean);
  const defaultRange = mkt.Model.fromArrays(data.priors, data.means, data.covariances).timeRange();
  assert.ok(defaultRange[0] < data.means[0][0] && defaultRange[1] > data.means[3][0]);
  thrown(() => mkt.Model.fromArrays([1], [[0, 0]], [[[1, 0], [0, 1]]]), "invalid_model", /2D or 3D/);
  thrown(() => mkt.Model.fromArrays("x", [], []), "invalid_model", /priors must be an array of K numbers/);
  const set = loadSet("data/letters/C.json");
  const doc = JSON.parse(JSON.stringify(set));
  assert.equal(doc.demos.length, set.demoCount);
  copy.free();
  set.free();
});

test("fit takes plain number[][][] demonstrations, as a DemoSet of the same points", () => {
  const set = loadSet("data/letters/C.json");
  const demos = Array.from({ length: set.demoCount }, (_, i) => {
    const p = set.points(i);
    return Array.from({ length: p.length / 2 }, (_, j) => [p[2 * j], p[2 * j + 1]]);
  });
  const lengths = Uint32Array.from(demos.map((d) => d.length));
  const evenly = mkt.DemoSet.fromArrays("demos", 2, lengths, Float64Array.from(demos.flat(2)));
  const a = mkt.fit(demos, { k: 3, samples: 50 });
  const b = mkt.fit(evenly, { k: 3, samples: 50 });
  assert.deepEqual(a.means(), b.means());
  thrown(() => mkt.fit([[[0, 0], [1]]]), "invalid_demos", /^fit: demos\[0\]\[1\] is not a point of 2 numbers/);
  [a, b, set, evenly].forEach((h) => h.free());
});

test("the npm README (npm/README.md) shows the repository README's Node example verbatim", async () => {
  const { readmeExample } = await import("./readme.mjs");
  const npmReadme = readFileSync(new URL("npm/README.md", root), "utf8");
  assert.ok(npmReadme.includes("```js\n" + readmeExample("js") + "```"), "the Node examples differ");
  assert.ok(readFileSync(new URL("pkg/README.md", root), "utf8") === npmReadme, "pkg/README.md is not npm/README.md: rebuild");
});

test("fitAsync without Worker (Node) resolves to the model fit() gives, and rejects as fit throws", async () => {
  const set = loadSet("data/letters/C.json");
  const a = await mkt.fitAsync(set, { k: 3, samples: 40 });
  const b = mkt.fit(set, { k: 3, samples: 40 });
  assert.equal(a.toJson(), b.toJson());
  await assert.rejects(mkt.fitAsync(set, { k: 0 }), (e) => e.code === "invalid_options");
  [a, b, set].forEach((h) => h.free());
});
