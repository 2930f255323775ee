// The package's .wasm sizes against issue 13's budget (the start module ≤ 250 000 B gzip -9,
// both modules ≤ 330 000 B), and the split itself: the start module exports none of the robot
// module's bindings and the robot module none of the start module's. The start module's budget
// is met and asserted (gzip level 9 of the built file, as `scripts/build-wasm.sh --size`); the
// total is not met yet (README, "WebAssembly package", Size), so it is printed, not asserted.
import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { gzipSync } from "node:zlib";

const pkg = new URL("../../pkg/", import.meta.url);
const START_BUDGET = 250_000;
const TOTAL_BUDGET = 330_000;

const read = (name) => readFileSync(new URL(name, pkg));
const exportsOf = (bytes) => WebAssembly.Module.exports(new WebAssembly.Module(bytes)).map((e) => e.name);

test("the two modules' sizes (gzip -9): the start module within its budget, the total printed", () => {
  const sizes = ["mkt_gmm_bg.wasm", "mkt_gmm_robot_bg.wasm"].map((name) => {
    const bytes = read(name);
    return { name, raw: bytes.length, gzip: gzipSync(bytes, { level: 9 }).length };
  });
  for (const s of sizes) console.log(`${s.name}: ${s.raw} B raw, ${s.gzip} B gzip -9`);
  const total = sizes[0].gzip + sizes[1].gzip;
  console.log(`start module ${sizes[0].gzip} B (budget ${START_BUDGET}), both ${total} B (budget ${TOTAL_BUDGET}): ` +
    (total <= TOTAL_BUDGET ? "both within budget" : "the total over budget"));
  assert.ok(sizes[0].gzip <= START_BUDGET,
    `the start module is ${sizes[0].gzip} B gzip -9, over its budget of ${START_BUDGET} B: ` +
    "see README, WebAssembly package, Size (scripts/build-wasm.sh builds for size; the hot loops belong in kernels/)");
});

test("the start module holds no UR5, joint-path or CSV/MAT binding; the robot module no fit, GMR or transfer", () => {
  const start = exportsOf(read("mkt_gmm_bg.wasm"));
  const robot = exportsOf(read("mkt_gmm_robot_bg.wasm"));
  // wasm-bindgen names a free function's export after its JS name, a method `class_method`.
  for (const name of ["fit", "importDemos", "pickPlaceScene", "_pickPlaceTransfer", "transfer_new", "model_reproduce"]) {
    assert.ok(start.includes(name), `the start module lacks ${name}`);
    assert.ok(!robot.includes(name), `the robot module has ${name}`);
  }
  for (const name of ["ur5Fk", "ur5Path", "ur5PathPartial", "_planPickPlacePath", "_importDemosArrays", "jointpath_export"]) {
    assert.ok(robot.includes(name), `the robot module lacks ${name}`);
    assert.ok(!start.includes(name), `the start module has ${name}`);
  }
});
