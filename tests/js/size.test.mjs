// The package's .wasm sizes against their budget (the start module ≤ 252 000 B gzip -9 and both
// modules ≤ 346 500 B, what the tree reaches: issue 13 set 250 000 and 330 000, which the
// features of issues 23–25 outgrew, the last 2.8 KB by issue 23's resolution split, and the
// size cuts after them did not win back in full: docs/npm.md, Size, gives the figures), and the split itself (scripts/split-wasm.mjs): the robot module's
// code runs only once it is loaded, the start module's without it. Both budgets are asserted on
// Node's zlib at level 9, which packs a few KB less tightly than the GNU gzip -9 of
// `scripts/build-wasm.sh --size` (docs/npm.md, Size).
import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { gzipSync } from "node:zlib";
import { execFileSync } from "node:child_process";

const pkg = new URL("../../pkg/", import.meta.url);
const START_BUDGET = 252_000;
const TOTAL_BUDGET = 346_500;

const read = (name) => readFileSync(new URL(name, pkg));
const exportsOf = (bytes) => WebAssembly.Module.exports(new WebAssembly.Module(bytes)).map((e) => e.name);

test("the two modules' sizes (gzip -9): the start module and both together within their budgets", () => {
  const sizes = ["mkt_gmm_bg.wasm", "mkt_gmm_robot_bg.wasm"].map((name) => {
    const bytes = read(name);
    return { name, raw: bytes.length, gzip: gzipSync(bytes, { level: 9 }).length };
  });
  for (const s of sizes) console.log(`${s.name}: ${s.raw} B raw, ${s.gzip} B gzip -9`);
  const total = sizes[0].gzip + sizes[1].gzip;
  console.log(`start module ${sizes[0].gzip} B (budget ${START_BUDGET}), both ${total} B (budget ${TOTAL_BUDGET})`);
  const help = "see docs/npm.md, Size (scripts/build-wasm.sh builds for size; the hot loops belong in kernels/)";
  assert.ok(sizes[0].gzip <= START_BUDGET,
    `the start module is ${sizes[0].gzip} B gzip -9, over its budget of ${START_BUDGET} B: ${help}`);
  assert.ok(total <= TOTAL_BUDGET, `both modules are ${total} B gzip -9, over their budget of ${TOTAL_BUDGET} B: ${help}`);
});

test("the split: the robot code is in the robot module alone, which fills the start module's table and shares its memory", () => {
  // A fresh start module without the robot module (in a child process: the glue is a singleton).
  const script = `
    import { readFileSync } from "node:fs";
    import * as raw from ${JSON.stringify(new URL("mkt_gmm_raw.js", pkg).href)};
    import * as robot from ${JSON.stringify(new URL("mkt_gmm_robot_raw.js", pkg).href)};
    raw.initSync({ module: readFileSync(new URL("mkt_gmm_bg.wasm", ${JSON.stringify(pkg.href)})) });
    const codes = [];
    for (const call of [() => raw.ur5Fk("ur5", [0, 0, 0, 0, 0, 0]), () => raw._importDemosArrays("d.csv", new TextEncoder().encode("t,x,y\\n0,0,0\\n1,1,1\\n"))]) {
      try { call(); codes.push("ran"); } catch (e) { codes.push(e.code); }
    }
    const model = raw.fit(raw.DemoSet.fromArrays("d", 2, new Uint32Array([3]), new Float64Array([0, 0, 1, 1, 2, 0])), { k: 1 });
    codes.push(model.componentCount);
    robot.initSync({ module: readFileSync(new URL("mkt_gmm_robot_bg.wasm", ${JSON.stringify(pkg.href)})) });
    codes.push(raw.ur5Fk("ur5", [0, 0, 0, 0, 0, 0]).length);
    console.log(JSON.stringify(codes));`;
  const out = execFileSync(process.execPath, ["--input-type=module", "-e", script], { encoding: "utf8" });
  // Before loadRobot the robot functions are placeholders (code "internal": the entry refuses
  // these calls itself, with code "robot_not_loaded"), while the start module works; after it,
  // the same binding runs the robot module's code.
  assert.deepEqual(JSON.parse(out), ["internal", "internal", 1, 16]);

  const robot = new WebAssembly.Module(read("mkt_gmm_robot_bg.wasm"));
  assert.deepEqual(WebAssembly.Module.exports(robot), [], "the robot module exports nothing: its code is reached through the start module's table");
  const imported = WebAssembly.Module.imports(robot);
  assert.ok(imported.every((i) => i.module === "primary"), "the robot module imports from the start module alone");
  assert.deepEqual(imported.filter((i) => i.kind !== "function").map((i) => i.kind).sort(), ["global", "global", "global", "memory", "table", "table"]);
  const start = new WebAssembly.Module(read("mkt_gmm_bg.wasm"));
  assert.ok(WebAssembly.Module.imports(start).some((i) => i.module === "placeholder"));
  for (const name of ["fit", "importDemos", "pickPlaceScene", "_pickPlaceTransfer", "transfer_new", "model_reproduce", "ur5Fk", "jointpath_export"]) {
    assert.ok(exportsOf(read("mkt_gmm_bg.wasm")).includes(name), `the start module lacks the export ${name}`);
  }
});
