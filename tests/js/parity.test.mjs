// Native/WASM parity: the same inputs give the same outputs within a relative 1e-9.
//
// The native reference is the `mkt` CLI itself (no extra reference code): for every built-in
// set (the 20 letters and the two 3D pick-and-place sets) it runs
//   mkt fit --demos <set> --k 6 --out model.json     (time init, 200 samples: the defaults)
//   mkt reproduce --model model.json --samples 200 --out trajectory.json
// into a temporary directory, and this test does the same through the WASM package
// (importDemos, fit with { k: 6 }, reproduceEvenly(200)) and compares every number: the EM
// iteration count, the BIC, the priors, means and covariances, and the reproduction's t, mean,
// covariance and β. On the letter W and on 3D-pick-box it also compares `--k auto` (BIC over
// K = 2..=15: the chosen K and the BIC of every K); auto on all 22 sets would take minutes.
//
// Tolerance, element by element: |wasm − native| ≤ 1e-9·max(|wasm|, |native|) + 1e-12·s, where
// s is the largest magnitude of that quantity (the floor only matters for values that are ~0,
// e.g. β far from a component; `exp`/`ln` may differ in the last ulp between glibc and the
// wasm32 libm).
//
// Transfer: on the letter W and on 3D-pick-box (the CLI's K = 6 models, loaded into WASM with
// Model.fromJson), a task with the start, the middle and the end of the source reproduction,
// the middle one moved, through `mkt transfer --model --task` and Transfer.fromTaskJson for
// each of the four methods: every number of result.json agrees (except metrics.time_ms, a
// clock reading), and so do every key and string.
//
// The CLI binary is $MKT_BIN when set (scripts/test-wasm.sh builds it once), otherwise this
// test builds it with `cargo build --profile test --bin mkt` (opt-level 1: EM is 15× faster
// than at opt-level 0).
import { test } from "node:test";
import assert from "node:assert/strict";
import { execFileSync } from "node:child_process";
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { fileURLToPath } from "node:url";
import { mkt, root, builtInSets, loadSet } from "./helpers.mjs";

const REL = 1e-9;
const FLOOR = 1e-12;
const rootPath = fileURLToPath(root);

function nativeBinary() {
  if (process.env.MKT_BIN) return process.env.MKT_BIN;
  execFileSync("cargo", ["build", "--quiet", "--profile", "test", "--bin", "mkt"], { cwd: rootPath, stdio: ["ignore", "ignore", "inherit"] });
  const meta = JSON.parse(execFileSync("cargo", ["metadata", "--format-version", "1", "--no-deps"], { cwd: rootPath }));
  return join(meta.target_directory, "debug", "mkt");
}

function assertClose(what, wasm, native) {
  const w = Array.from(wasm).flat(3);
  const n = Array.from(native).flat(3);
  assert.equal(w.length, n.length, `${what}: ${w.length} values vs ${n.length}`);
  const scale = n.reduce((m, v) => Math.max(m, Math.abs(v)), 0);
  for (let i = 0; i < n.length; i++) {
    const tol = REL * Math.max(Math.abs(w[i]), Math.abs(n[i])) + FLOOR * scale;
    if (!(Math.abs(w[i] - n[i]) <= tol)) {
      assert.fail(`${what}[${i}]: wasm ${w[i]} vs native ${n[i]} (difference ${Math.abs(w[i] - n[i])}, tolerance ${tol})`);
    }
  }
}

const bin = nativeBinary();
const dir = mkdtempSync(join(tmpdir(), "mkt-parity-"));
process.on("exit", () => rmSync(dir, { recursive: true, force: true }));

const cases = [
  ...builtInSets.map((set) => ({ set, k: "6" })),
  { set: "data/letters/W.json", k: "auto" },
  { set: "data/pick-place/3D-pick-box.json", k: "auto" },
];

for (const { set: relative, k } of cases) {
  test(`native CLI and WASM agree on ${relative}, K = ${k}`, () => {
    const stem = relative.split("/").pop().replace(/\.json$/, "") + `-k${k}`;
    const modelPath = join(dir, `${stem}.model.json`);
    const trajPath = join(dir, `${stem}.trajectory.json`);
    const quiet = { cwd: rootPath, stdio: ["ignore", "ignore", "pipe"] };
    execFileSync(bin, ["fit", "--demos", join(rootPath, relative), "--k", k, "--out", modelPath], quiet);
    execFileSync(bin, ["reproduce", "--model", modelPath, "--samples", "200", "--out", trajPath], quiet);
    const native = JSON.parse(readFileSync(modelPath, "utf8"));
    const nativeTraj = JSON.parse(readFileSync(trajPath, "utf8"));

    const set = loadSet(relative);
    const model = mkt.fit(set, { k: k === "auto" ? "auto" : Number(k) });
    const wasm = JSON.parse(model.toJson());
    assert.equal(wasm.fit.k, native.fit.k, "chosen K");
    assert.equal(wasm.fit.iterations, native.fit.iterations, "EM iterations");
    assert.deepEqual(
      wasm.fit.bic.map((s) => s.k),
      native.fit.bic.map((s) => s.k),
    );
    assertClose("bic", wasm.fit.bic.map((s) => s.bic), native.fit.bic.map((s) => s.bic));
    assertClose("log_likelihood", [wasm.fit.log_likelihood], [native.fit.log_likelihood]);
    assertClose("time_range", wasm.time_range, native.time_range);
    assertClose("priors", wasm.gmm.priors, native.gmm.priors);
    assertClose("means", wasm.gmm.means, native.gmm.means);
    assertClose("covariances", wasm.gmm.covariances, native.gmm.covariances);

    const r = model.reproduceEvenly(200);
    assertClose("t", r.t, nativeTraj.t);
    assertClose("mean", r.mean, nativeTraj.x);
    assertClose("covariance", r.covariance, nativeTraj.covariance);
    assertClose("beta", r.beta, nativeTraj.beta);
    model.free();
    set.free();
  });
}

/** Every leaf of a JSON tree as [path, value], in document order. */
function leaves(value, path = "", out = []) {
  if (Array.isArray(value)) value.forEach((v, i) => leaves(v, `${path}[${i}]`, out));
  else if (value !== null && typeof value === "object") for (const [k, v] of Object.entries(value)) leaves(v, `${path}.${k}`, out);
  else out.push([path, value]);
  return out;
}

for (const relative of ["data/letters/W.json", "data/pick-place/3D-pick-box.json"]) {
  for (const method of ["auto", "mkt", "mkt-similarity", "direct", "affine"]) {
    test(`native CLI and WASM transfers agree on ${relative}, method ${method}`, () => {
      const stem = relative.split("/").pop().replace(/\.json$/, "");
      const modelPath = join(dir, `${stem}-k6.model.json`);
      const quiet = { cwd: rootPath, stdio: ["ignore", "ignore", "pipe"] };
      execFileSync(bin, ["fit", "--demos", join(rootPath, relative), "--k", "6", "--out", modelPath], quiet);
      const model = mkt.Model.fromJson(readFileSync(modelPath, "utf8"));
      const src = model.reproduceEvenly(200);
      const D = model.dim;
      const at = (i, shift = 0) => Array.from(src.mean.slice(i * D, (i + 1) * D), (v) => v + shift);
      const task = JSON.stringify({ method, samples: 150, source_via: [at(0), at(100), at(199)], target_via: [at(0), at(100, 0.5), at(199)] });
      const taskPath = join(dir, `${stem}-${method}.task.json`);
      const resultPath = join(dir, `${stem}-${method}.result.json`);
      writeFileSync(taskPath, task);
      execFileSync(bin, ["transfer", "--model", modelPath, "--task", taskPath, "--out", resultPath], quiet);
      const native = leaves(JSON.parse(readFileSync(resultPath, "utf8")));
      const transfer = mkt.Transfer.fromTaskJson(model, task);
      const wasm = leaves(JSON.parse(transfer.resultJson()));
      assert.deepEqual(wasm.map(([p]) => p), native.map(([p]) => p), "same keys and array lengths");
      const numbers = native.filter(([p, v]) => typeof v === "number" && p !== ".metrics.time_ms");
      const wasmNumbers = wasm.filter(([p, v]) => typeof v === "number" && p !== ".metrics.time_ms");
      assert.deepEqual(wasm.filter(([, v]) => typeof v !== "number"), native.filter(([, v]) => typeof v !== "number"));
      assertClose(`${method} result.json`, wasmNumbers.map(([, v]) => v), numbers.map(([, v]) => v));
      transfer.free();
      model.free();
    });
  }
}
