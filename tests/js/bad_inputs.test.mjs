// The bad-input catalogue (tests/bad_inputs/catalogue.json, see the README beside it) against
// the WASM package: each case's input goes through the JS API named by its `wasm` field and
// must throw a plain `Error` whose message holds the case's `expect` text (or `wasm_expect`),
// never a `WebAssembly.RuntimeError`; a valid fit + reproduction right after each case must
// succeed, proving the module did not trap. No case is skipped: a binding missing from the
// build fails its cases.
import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { mkt, root, loadSet, allFinite, assertRejects, validCall } from "./helpers.mjs";

const catalogue = JSON.parse(readFileSync(new URL("tests/bad_inputs/catalogue.json", root), "utf8"));
const enc = (s) => new TextEncoder().encode(s);

// The shared valid inputs, as the CLI runner makes them: letter C, K = 3, 100 samples per demo,
// and its reproduction at 200 samples.
const letter = loadSet("data/letters/C.json");
const model = mkt.fit(letter, { k: 3, samples: 100 });
const trajectory = model.reproduceEvenly(200);

/** The bytes of one of the case's files, built as the CLI runner writes them. */
function fileBytes(spec) {
  if ("text" in spec) return enc(spec.text);
  if ("json" in spec) return enc(JSON.stringify(spec.json));
  if ("copy" in spec) return new Uint8Array(readFileSync(new URL(`tests/bad_inputs/files/${spec.copy}`, root)));
  if ("hex" in spec) return Uint8Array.from(spec.hex.match(/../g).map((h) => parseInt(h, 16)));
  if ("size" in spec) return new Uint8Array(spec.size);
  throw new Error(`unknown file spec ${JSON.stringify(spec)}`);
}

const bytesOf = (c, name) => fileBytes(c.files[name]);
const textOf = (c, name) => new TextDecoder().decode(bytesOf(c, name));

/** Which binding a call needs (a case fails when its binding is not in this build). */
const needs = {
  importDemos: () => mkt.importDemos,
  concat: () => mkt.DemoSet?.prototype.concat,
  fit: () => mkt.fit,
  "Model.fromJson": () => mkt.Model?.fromJson,
  reproduceEvenly: () => mkt.Model?.prototype.reproduceEvenly,
  "Transfer.fromTaskJson": () => mkt.Transfer?.fromTaskJson,
  ur5Path: () => mkt.ur5Path,
  ur5Ik: () => mkt.ur5Ik,
};

/** Runs the case's call; whatever it returns is freed. */
function call(c) {
  const w = c.wasm;
  const free = (v) => v?.free?.();
  switch (w.call) {
    case "importDemos":
      return free(mkt.importDemos(w.file, bytesOf(c, w.file)));
    case "concat": {
      const [a, b] = w.files.map((f) => mkt.importDemos(f, bytesOf(c, f)));
      try {
        return free(a.concat(b));
      } finally {
        a.free();
        b.free();
      }
    }
    case "fit": {
      const set = w.file ? mkt.importDemos(w.file, bytesOf(c, w.file)) : letter;
      try {
        return free(mkt.fit(set, w.options));
      } finally {
        if (set !== letter) set.free();
      }
    }
    case "Model.fromJson":
      return free(mkt.Model.fromJson(textOf(c, w.file)));
    case "reproduceEvenly":
      return model.reproduceEvenly(w.samples);
    case "Transfer.fromTaskJson": {
      const transfer = mkt.Transfer.fromTaskJson(model, textOf(c, w.file));
      try {
        const x = transfer.trajectory();
        assert.ok(allFinite(x), "a transfer that succeeds has a finite trajectory");
        return x;
      } finally {
        transfer.free();
      }
    }
    case "ur5Path": {
      const [t, x] =
        w.file === "{traj}"
          ? [trajectory.t, trajectory.mean]
          : (() => {
              const doc = JSON.parse(textOf(c, w.file));
              return [Float64Array.from(doc.t), Float64Array.from(doc.x.flat())];
            })();
      return free(mkt.ur5Path(t, x, w.task, w.options));
    }
    case "ur5Ik":
      return mkt.ur5Ik("ur5", Float64Array.from(w.pose));
    default:
      throw new Error(`unknown call ${w.call}`);
  }
}

const cases = catalogue.cases.filter((c) => c.wasm);

test("the catalogue has a WASM call for every case that is not CLI-only", () => {
  for (const c of catalogue.cases) assert.ok(c.wasm || c.wasm_note, `${c.id}: no wasm call and no wasm_note`);
  for (const c of cases) assert.ok(c.wasm.call in needs, `${c.id}: unknown call ${c.wasm.call}`);
  assert.ok(cases.filter((c) => !c.outcome).length >= 40, "at least 40 error cases reach the WASM API");
});

for (const c of cases) {
  test(`${c.id}: ${c.what}`, () => {
    assert.equal(typeof needs[c.wasm.call]?.(), "function", `the binding for ${c.wasm.call} is not in this build`);
    if (c.outcome === "ok") {
      call(c);
      validCall();
      return;
    }
    const error = assertRejects(() => call(c), c.wasm_expect ?? c.expect, validCall);
    assert.ok(!error.message.includes("\n"), "the message is one line");
  });
}
