// Issue 25: the adopter's checks, against the packed tarball installed in a fresh project
// (tests/js/packed.mjs): TypeScript in a plain browser project, Node's event loop during
// fitAsync, JSON output, options read with getters, enum strings, error codes and messages in
// JavaScript's words, failed loads, require(). Each case here failed before issue 25's change.
import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { execFileSync } from "node:child_process";
import { copyFileSync, existsSync, mkdirSync, readFileSync, writeFileSync } from "node:fs";
import { join } from "node:path";
import { fileURLToPath } from "node:url";
import { root } from "./helpers.mjs";
import { installPacked } from "./packed.mjs";

const tsc = fileURLToPath(new URL("node_modules/.bin/tsc", root));
let installed;
before(() => {
  installed = installPacked("mkt-adopter-");
  mkdirSync(join(installed.project, "data/letters"), { recursive: true });
  for (const f of ["W.json", "C.json"]) copyFileSync(fileURLToPath(new URL(`data/letters/${f}`, root)), join(installed.project, "data/letters", f));
});
after(() => installed?.remove());

/** Runs an ES module script in the installed project; its stdout parsed as JSON. */
function run(name, code) {
  writeFileSync(join(installed.project, name), code);
  return JSON.parse(execFileSync(process.execPath, [name], { cwd: installed.project, encoding: "utf8" }));
}

test("TypeScript: the types compile in a plain browser project (lib es2022 + dom, skipLibCheck off, strict) and refuse what is wrong", { skip: !existsSync(tsc) && "npm ci first (typescript)" }, () => {
  // Before: 5 × TS2550 on Symbol.dispose, and `row.trajectory.covariance` of the ProMP row compiled.
  const project = installed.project;
  writeFileSync(
    join(project, "tsconfig.json"),
    JSON.stringify({ compilerOptions: { strict: true, noEmit: true, target: "ES2022", module: "ESNext", moduleResolution: "Bundler", lib: ["es2022", "dom"], types: [], skipLibCheck: false }, files: ["app.ts"] }),
  );
  writeFileSync(
    join(project, "app.ts"),
    `import init, { fit, Transfer, compareMethodsWithDemos, importDemos, fitAsync, initialized, ur5Fk, type MktError, type MktErrorCode, type MethodComparison, type ModelData } from "mkt-gmm";
import wasmUrl from "mkt-gmm/mkt_gmm_bg.wasm";
await init({ module_or_path: wasmUrl, workerUrl: new URL("./fit-worker.js", import.meta.url) });
const ready: boolean = initialized();
const demos = importDemos("W.json", new Uint8Array());
const model = fit(demos, { k: "auto", init: "kmeans" });
model[Symbol.dispose]();
const t = new Transfer(model, { sourceVia: [[0, 0], [1, 1]], targetVia: [[0, 0], [1, 2]], method: "mkt" });
t[Symbol.dispose]();
const rows: MethodComparison[] = compareMethodsWithDemos(model, { sourceVia: [[0, 0], [1, 1]], targetVia: [[0, 0], [1, 2]] }, demos);
for (const row of rows) {
  if (row.method !== "promp" && row.method !== "kmp") console.log(row.trajectory.covariance.length, row.trajectory.beta.length);
  console.log(row.trajectory.mean.length, JSON.stringify(row.toJSON().trajectory.t));
  // @ts-expect-error the baselines' rows (kmp, promp) have no covariance: narrow on row.method first
  console.log(row.trajectory.covariance.length);
}
const data: ModelData = model.toJSON();
const again = (await import("mkt-gmm")).Model.fromJSON(data);
const report = again.fitReport();
if (report) console.log(report.em.maxIterations, report.effectiveSamples);
try { fit(demos); } catch (e) { const code: MktErrorCode = (e as MktError).code; console.log(code === "invalid_options", ready); }
const known: MktErrorCode = "load_failed";
// @ts-expect-error not a code
const unknown: MktErrorCode = "boom";
// @ts-expect-error enum strings are lowercase, as the module reads them
fit(demos, { k: "AUTO" });
// @ts-expect-error
fit(demos, { init: "KMEANS" });
// @ts-expect-error
new Transfer(model, { sourceVia: [], targetVia: [], method: "MKT" });
// @ts-expect-error
ur5Fk("UR5", [0, 0, 0, 0, 0, 0]);
void fitAsync(demos, { k: 3 }).then((m) => m.free());
console.log(known, unknown);
`,
  );
  try {
    execFileSync(tsc, ["-p", project], { encoding: "utf8" });
  } catch (e) {
    assert.fail(`tsc reported errors:\n${e.stdout}`);
  }
});

test("Node: fitAsync runs in worker_threads: a 1 ms timer keeps firing while four fitAsync(W, { k: 'auto' }) run, and the models are fit()'s", () => {
  // Before: the fits ran on the main thread, one after the other; the timer fired once.
  const out = run(
    "timers.mjs",
    `import { readFileSync } from "node:fs";
import { importDemos, fit, fitAsync } from "mkt-gmm";
const set = importDemos("W.json", readFileSync("data/letters/W.json"));
let ticks = 0;
const timer = setInterval(() => ticks++, 1);
const start = performance.now();
const models = await Promise.all([0, 1, 2, 3].map(() => fitAsync(set, { k: "auto" })));
const ms = performance.now() - start;
clearInterval(timer);
const same = models.every((m) => m.toJson() === fit(set, { k: "auto" }).toJson());
console.log(JSON.stringify({ ticks, ms, same, k: models[0].componentCount }));
`,
  );
  console.log(`four fitAsync(W, { k: "auto" }): ${out.ms.toFixed(0)} ms, the 1 ms timer fired ${out.ticks} times`);
  assert.ok(out.same, "fitAsync gives the model fit() gives");
  // A timer the main thread serves between the Workers' answers fires many times; one that
  // waits for four fits on the main thread fires about once.
  assert.ok(out.ticks >= 20, `the timer fired ${out.ticks} times in ${out.ms} ms`);
});

test("JSON: Trajectory and compareMethods rows stringify as plain arrays; Model.fromJSON(model.toJSON()) gives the same model, fit report and all", () => {
  const out = run(
    "json.mjs",
    `import { readFileSync } from "node:fs";
import { importDemos, fit, Model, compareMethodsWithDemos } from "mkt-gmm";
const set = importDemos("W.json", readFileSync("data/letters/W.json"));
const model = fit(set, { k: "auto", init: "kmeans", seed: 7, samples: 150 });
const r = model.reproduceEvenly(4);
const traj = JSON.parse(JSON.stringify(r));
const src = model.reproduceEvenly(200).mean;
const via = [0, 100, 199].map((i) => [src[2 * i], src[2 * i + 1]]);
const rows = JSON.parse(JSON.stringify(compareMethodsWithDemos(model, { sourceVia: via, targetVia: via }, set)));
const back = Model.fromJSON(JSON.parse(JSON.stringify(model)));
const keys = Object.keys(r).sort();
console.log(JSON.stringify({ traj, keys, rows: rows.map((row) => [row.method, Array.isArray(row.trajectory.t), Array.isArray(row.trajectory.mean), row.trajectory.t.length]),
  same: back.toJson() === model.toJson(), report: JSON.stringify(back.fitReport()) === JSON.stringify(model.fitReport()), hasReport: model.fitReport() !== undefined }));
`,
  );
  assert.deepEqual(Object.keys(out.traj).sort(), ["beta", "covariance", "dim", "k", "mean", "n", "t"]);
  for (const key of ["t", "mean", "covariance", "beta"]) assert.ok(Array.isArray(out.traj[key]), `${key} is ${JSON.stringify(out.traj[key]).slice(0, 40)}`);
  assert.equal(out.traj.t.length, 4);
  assert.deepEqual(out.keys, ["beta", "covariance", "dim", "k", "mean", "n", "t"], "toJSON is not an enumerable key");
  assert.equal(out.rows.length, 7); // the five mixture methods, kmp and promp
  for (const row of out.rows) assert.deepEqual(row.slice(1), [true, true, 200], row[0]);
  assert.ok(out.hasReport);
  assert.ok(out.same, "Model.fromJSON(toJSON()) gives the model JSON document of the original (mixture, alignment, fit report)");
  assert.ok(out.report, "the fit report survives");
});

test("options: an exception a getter throws propagates, from fit, fitAsync, new Transfer and ur5Path", () => {
  // Before: fit(demos, { get k() { throw … } }) returned a K = 4 model.
  const out = run(
    "getters.mjs",
    `import { readFileSync } from "node:fs";
import { importDemos, fit, fitAsync, Transfer, ur5Path } from "mkt-gmm";
const set = importDemos("C.json", readFileSync("data/letters/C.json"));
const boom = new Error("boom");
const outcome = (f) => { try { f(); return "returned"; } catch (e) { return e === boom ? "boom" : "other: " + e.message; } };
const model = fit(set, { k: 3 });
const r = model.reproduceEvenly(50);
const via = [[r.mean[0], r.mean[1]], [r.mean[98], r.mean[99]]];
const results = [
  outcome(() => fit(set, { get k() { throw boom; } })),
  outcome(() => fit(set, new (class { get samples() { throw boom; } })())),
  outcome(() => new Transfer(model, { sourceVia: via, get targetVia() { throw boom; } })),
  outcome(() => ur5Path(r.t, r.mean.map((v) => v * 0.01), "writing", { get rate() { throw boom; } })),
  await fitAsync(set, { get k() { throw boom; } }).then(() => "resolved", (e) => (e === boom ? "boom" : "other: " + e.message)),
];
console.log(JSON.stringify(results));
`,
  );
  assert.deepEqual(out, ["boom", "boom", "boom", "boom", "boom"]);
});

/** The codes of the installed package's `MktErrorCode` union. */
function declaredCodes() {
  const types = readFileSync(join(installed.project, "node_modules/mkt-gmm/mkt_gmm.d.ts"), "utf8");
  const union = types.match(/export type MktErrorCode =([^;]*);/);
  assert.ok(union, "mkt_gmm.d.ts exports no MktErrorCode");
  return [...union[1].matchAll(/"([a-z_]+)"/g)].map((m) => m[1]);
}

test("errors: enum strings are case-sensitive everywhere; every mistake is an Error with a code of MktErrorCode, one code per kind, and a message in JavaScript's words", () => {
  const out = run(
    "errors.mjs",
    `import { readFileSync } from "node:fs";
import { importDemos, fit, Transfer, ur5Fk, ur5Path, ur5Robot, compareMethods, Model } from "mkt-gmm";
const set = importDemos("C.json", readFileSync("data/letters/C.json"));
const model = fit(set, { k: 3, samples: 50 });
const r = model.reproduceEvenly(50);
const via = [[r.mean[0], r.mean[1]], [r.mean[50], r.mean[51]], [r.mean[98], r.mean[99]]];
const q = [0, -1.57, 1.57, -1.57, -1.57, 0];
const scaled = r.mean.map((v) => v * 0.01);
const calls = {
  kUpper: () => fit(set, { k: "AUTO" }),
  initUpper: () => fit(set, { init: "KMEANS" }),
  methodUpper: () => new Transfer(model, { sourceVia: via, targetVia: via, method: "MKT" }),
  retimeUpper: () => new Transfer(model, { sourceVia: via, targetVia: via, retime: "Arc-Length" }),
  robotUpper: () => ur5Fk("UR5", q),
  robotInfoUpper: () => ur5Robot("UR5e"),
  taskUpper: () => ur5Path(r.t, scaled, "Writing"),
  rateUpper: () => ur5Path(r.t, scaled, "writing", { rate: "AUTO" }),
  robotOptionUpper: () => ur5Path(r.t, scaled, "writing", { robot: "UR5" }),
  sourceViaNumbers: () => new Transfer(model, { sourceVia: [1, 2], targetVia: via }),
  targetViaNull: () => new Transfer(model, { sourceVia: via, targetVia: [via[0], [null, 1], via[2]] }),
  samplesFraction: () => fit(set, { samples: 2.5 }),
  seedNegative: () => fit(set, { seed: -1 }),
  hoverString: () => ur5Path(r.t, scaled, "writing", { hover: "high" }),
  tcpObject: () => ur5Path(r.t, scaled, "writing", { tcp: { x: 0 } }),
  regularizationKind: () => fit(set, { regularization: { kind: "bogus", value: 1 } }),
  covariancesFlat: () => Model.fromArrays([1], [[0, 0, 0]], [[1, 0, 0], [0, 1, 0], [0, 0, 1]]),
  transferSamples0: () => new Transfer(model, { sourceVia: via, targetVia: via, samples: 0 }),
  transferSamples1e9: () => new Transfer(model, { sourceVia: via, targetVia: via, samples: 1e9 }),
  compareSamples1e9: () => compareMethods(model, { sourceVia: via, targetVia: via, samples: 1e9 }),
  k0: () => fit(set, { k: 0 }),
  k1000: () => fit(set, { k: 1000 }),
  fitSamples1: () => fit(set, { samples: 1 }),
  fitSamples1e6: () => fit(set, { samples: 1e6 }),
};
const lower = [() => fit(set, { k: "auto", init: "kmeans", samples: 50 }).free(), () => ur5Fk("ur5", q), () => ur5Robot("ur5e"), () => ur5Path(r.t, scaled, "writing", { rate: "auto", robot: "ur5" }).free(),
  () => new Transfer(model, { sourceVia: via, targetVia: via, method: "mkt", retime: "arc-length" }).free()];
lower.forEach((f) => f());
const out = {};
for (const [name, call] of Object.entries(calls)) {
  try { call(); out[name] = null; } catch (e) { out[name] = { error: e instanceof Error && !(e instanceof WebAssembly.RuntimeError), code: e.code, message: e.message }; }
}
console.log(JSON.stringify(out));
`,
  );
  assert.deepEqual(Object.keys(out).filter((name) => !out[name]), [], "accepted");
  for (const [name, e] of Object.entries(out)) {
    assert.ok(e.error, `${name}: not an Error`);
    // No Rust, serde or wasm-bindgen terms.
    assert.doesNotMatch(e.message, /Reflect\.get|JsValue|\b[ui](8|16|32|64|size)\b|\bf(32|64)\b|invalid type:|unit value|a sequence|floating point|serde/, `${name}: ${e.message}`);
  }
  const message = (name) => out[name].message;
  assert.match(message("sourceViaNumbers"), /^Transfer task: `sourceVia\[0\]`: expected an array, got 1$/);
  assert.match(message("targetViaNull"), /^Transfer task: `targetVia\[1\]\[0\]`: expected a number, got null$/);
  assert.match(message("samplesFraction"), /^fit options: `samples`: expected a whole number ≥ 0, got 2\.5$/);
  assert.match(message("seedNegative"), /^fit options: `seed`: expected a whole number ≥ 0, got -1$/);
  assert.match(message("hoverString"), /`hover`: expected a number, got the string "high"$/);
  assert.match(message("initUpper"), /`init`: expected "time" or "kmeans", got the string "KMEANS"$/);
  assert.match(message("regularizationKind"), /`regularization`: expected "relative" or "absolute", got the string "bogus"$/);
  assert.match(message("covariancesFlat"), /covariances/);
  // One code per kind of mistake: both ends of a range, and a size limit, get the same code.
  assert.equal(out.transferSamples0.code, out.transferSamples1e9.code);
  assert.equal(out.transferSamples1e9.code, out.compareSamples1e9.code);
  assert.equal(out.transferSamples0.code, "invalid_task");
  assert.equal(out.k0.code, out.k1000.code);
  assert.equal(out.fitSamples1.code, out.fitSamples1e6.code);
  assert.equal(out.k0.code, "invalid_options");
  assert.equal(out.sourceViaNumbers.code, "invalid_task");
  for (const name of ["kUpper", "initUpper", "rateUpper", "robotOptionUpper"]) assert.equal(out[name].code, "invalid_options", name);
  const codes = new Set(declaredCodes());
  for (const [name, e] of Object.entries(out)) assert.ok(codes.has(e.code), `${name}: code ${e.code} is not in MktErrorCode`);
});

test("loading: a failed init() or loadRobot() rejects with code load_failed; initialized() tells whether init ran", () => {
  // Before: the fetch's TypeError or the CompileError, with no code; there was no initialized().
  const out = run(
    "load.mjs",
    `import { readFileSync } from "node:fs";
// The browser entry (the package's default export condition), which loads nothing by itself.
const { default: init, initSync, initialized, loadRobot } = await import(new URL("./node_modules/mkt-gmm/mkt_gmm.js", import.meta.url));
const codeOf = (p) => p.then(() => "resolved", (e) => e.code + " " + (e instanceof Error));
const before = initialized();
const results = [
  await codeOf(init({ module_or_path: "http://127.0.0.1:9/mkt_gmm_bg.wasm" })),
  await codeOf(init({ module_or_path: new Uint8Array([0, 1, 2, 3]) })),
];
const stillNot = initialized();
initSync({ module: readFileSync(new URL(import.meta.resolve("mkt-gmm/mkt_gmm_bg.wasm"))) });
results.push(await codeOf(loadRobot({ module_or_path: new Uint8Array([0, 1, 2, 3]) })));
results.push(await codeOf(loadRobot({ module_or_path: "http://127.0.0.1:9/mkt_gmm_robot_bg.wasm" })));
console.log(JSON.stringify({ before, stillNot, after: initialized(), results }));
`,
  );
  assert.deepEqual(out, { before: false, stillNot: false, after: true, results: Array(4).fill("load_failed true") });
});

test("require('mkt-gmm') works on this Node (engines: >= 20.19, the first 20 with require() of ES modules)", () => {
  const meta = JSON.parse(readFileSync(join(installed.project, "node_modules/mkt-gmm/package.json"), "utf8"));
  assert.equal(meta.engines.node, ">=20.19");
  writeFileSync(join(installed.project, "req.cjs"), `const { fit, version, initialized } = require("mkt-gmm");\nconsole.log(JSON.stringify([typeof fit, version(), initialized()]));\n`);
  const out = JSON.parse(execFileSync(process.execPath, ["req.cjs"], { cwd: installed.project, encoding: "utf8" }));
  assert.deepEqual(out, ["function", JSON.parse(readFileSync(new URL("pkg/package.json", root), "utf8")).version, true]);
});
