// Shared set-up of the JS tests: loads the built package pkg/ (run scripts/build-wasm.sh
// first) synchronously, as a Node 20 user would, and reads the built-in data files.
import { readFileSync, existsSync, readdirSync } from "node:fs";
import assert from "node:assert/strict";

export const root = new URL("../../", import.meta.url);
const pkgUrl = new URL("pkg/", root);
const wasmUrl = new URL("mkt_gmm_bg.wasm", pkgUrl);
if (!existsSync(wasmUrl)) {
  throw new Error("pkg/mkt_gmm_bg.wasm is missing: build the package first (scripts/build-wasm.sh)");
}

export const mkt = await import(new URL("mkt_gmm.js", pkgUrl));
mkt.initSync({ module: readFileSync(wasmUrl) });
// The robot module (UR5, joint paths, CSV/MAT import), as a page loads it on first use.
mkt.loadRobotSync({ module: readFileSync(new URL("mkt_gmm_robot_bg.wasm", pkgUrl)) });

/** The bytes of a file under the repository root, e.g. `data/letters/W.json`. */
export function dataBytes(relative) {
  return new Uint8Array(readFileSync(new URL(relative, root)));
}

/** Every built-in data set: the letters and the 3D pick-and-place sets. */
export const builtInSets = ["data/letters", "data/pick-place"].flatMap((dir) =>
  readdirSync(new URL(dir, root))
    .filter((f) => f.endsWith(".json"))
    .sort()
    .map((f) => `${dir}/${f}`),
);

/** Imports a built-in set (the caller frees it). */
export function loadSet(relative) {
  return mkt.importDemos(relative.split("/").pop(), dataBytes(relative));
}

/** Asserts that every value of a typed or plain array is finite. */
export function allFinite(values) {
  for (let i = 0; i < values.length; i++) {
    if (!Number.isFinite(values[i])) return false;
  }
  return true;
}

/**
 * Asserts that `call` throws a plain JS `Error` (not a `WebAssembly.RuntimeError`: the module
 * did not trap) whose message matches `pattern` (a RegExp, or a string it must contain), then
 * runs `validCall` to show that the module still works after the error. Returns the error.
 */
export function assertRejects(call, pattern, validCall) {
  let error;
  try {
    call();
  } catch (e) {
    error = e;
  }
  assert.ok(error, `expected an error matching ${pattern}`);
  assert.ok(!(error instanceof WebAssembly.RuntimeError), `the module trapped: ${error}`);
  assert.ok(error instanceof Error, `not an Error: ${error}`);
  if (typeof pattern === "string") {
    assert.ok(error.message.includes(pattern), `message ${JSON.stringify(error.message)} lacks ${JSON.stringify(pattern)}`);
  } else {
    assert.match(error.message, pattern);
  }
  validCall();
  return error;
}

const letterC = loadSet("data/letters/C.json");

/** A valid call to make after an error: fit the letter C (K = 3), reproduce it, check the result. */
export function validCall() {
  const model = mkt.fit(letterC, { k: 3, samples: 40 });
  const r = model.reproduceEvenly(20);
  assert.equal(r.mean.length, 40);
  assert.ok(allFinite(r.mean) && allFinite(r.covariance) && allFinite(r.beta));
  model.free();
}
