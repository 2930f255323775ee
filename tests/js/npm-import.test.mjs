// The package as a user gets it: `npm pack` pkg/, `npm install` the tarball into a fresh
// temporary project (offline: the package has no dependencies), then Node ESM scripts there
// (the README's Node example verbatim, and one that prints what is checked) import `mkt-gmm`
// by name, initialise it from the installed .wasm, fit the built-in letter W, move one
// via-point and read back the trajectory through it. Also checks the tarball's file list and its package.json fields.
import { test } from "node:test";
import assert from "node:assert/strict";
import { execFileSync } from "node:child_process";
import { mkdtempSync, mkdirSync, writeFileSync, readFileSync, rmSync, copyFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { fileURLToPath } from "node:url";
import { root } from "./helpers.mjs";
import { readmeExample } from "./readme.mjs";

const npm = (args, cwd) => execFileSync("npm", [...args, "--no-audit", "--no-fund", "--loglevel=error"], { cwd, encoding: "utf8" });

test("npm pack → npm install → import 'mkt-gmm' from Node ESM → fit W, move a via-point", () => {
  const dir = mkdtempSync(join(tmpdir(), "mkt-npm-"));
  try {
    const packed = JSON.parse(npm(["pack", fileURLToPath(new URL("pkg/", root)), "--json", "--pack-destination", dir], dir))[0];
    const files = packed.files.map((f) => f.path).sort();
    // Exactly the package's files: entries, bindings, types, both .wasm modules, the npm README, licences.
    const expected = ["LICENSE-APACHE", "LICENSE-MIT", "README.md", "fit-job.js", "fit-worker-node.js", "fit-worker.js", "mkt_gmm.d.ts", "mkt_gmm.js", "mkt_gmm_bg.wasm", "mkt_gmm_bg.wasm.d.ts",
      "mkt_gmm_raw.d.ts", "mkt_gmm_raw.js", "mkt_gmm_robot_bg.wasm", "mkt_gmm_robot_raw.d.ts", "mkt_gmm_robot_raw.js",
      "mkt_gmm_wrap.js", "node.d.ts", "node.js", "package.json", "wasm-url.d.ts"];
    assert.deepEqual(files, expected);
    const readme = packed.files.find((f) => f.path === "README.md");
    assert.ok(readme.size < 20_000, `the package README is ${readme.size} bytes: the repository README was packed`);

    const project = join(dir, "project");
    mkdirSync(project);
    writeFileSync(join(project, "package.json"), JSON.stringify({ name: "user", private: true, type: "module" }));
    npm(["install", "--offline", join(dir, packed.filename)], project);

    const meta = JSON.parse(readFileSync(join(project, "node_modules/mkt-gmm/package.json"), "utf8"));
    assert.equal(meta.name, "mkt-gmm");
    assert.equal(meta.license, "MIT OR Apache-2.0");
    assert.ok(meta.description && meta.repository?.url && meta.types === "mkt_gmm.d.ts");
    const entryTypes = readFileSync(join(project, "node_modules/mkt-gmm", meta.types), "utf8");
    assert.ok(entryTypes.includes('} from "./mkt_gmm_raw.js"'));
    assert.ok(/^ {2}ur5Path,$/m.test(entryTypes) && /^ {2}fit,$/m.test(entryTypes) && !entryTypes.includes("_pickPlaceTransfer"));
    assert.ok(readFileSync(join(project, "node_modules/mkt-gmm/mkt_gmm_raw.d.ts"), "utf8").includes("export function fit("));
    // The "node" condition loads the .wasm itself: no init call needed.
    // It loads the robot module too: ur5Fk works without loadRobot().
    writeFileSync(
      join(project, "bare.mjs"),
      `import init, { fit, memoryBytes, ur5Fk, robotLoaded } from "mkt-gmm";\nawait init();\nconsole.log(typeof fit, memoryBytes() > 0, robotLoaded(), ur5Fk("ur5", [0, 0, 0, 0, 0, 0]).length);\n`,
    );
    assert.equal(execFileSync("node", ["bare.mjs"], { cwd: project, encoding: "utf8" }), "function true true 16\n");

    mkdirSync(join(project, "data/letters"), { recursive: true });
    copyFileSync(fileURLToPath(new URL("data/letters/W.json", root)), join(project, "data/letters/W.json"));
    // The README's Node example, verbatim.
    writeFileSync(join(project, "readme.mjs"), readmeExample("js"));
    const printed = execFileSync("node", ["readme.mjs"], { cwd: project, encoding: "utf8" });
    assert.match(printed, /^[\d.e-]+ Float64Array\(2\) \[/, printed);
    // The same steps, printing what is checked below.
    writeFileSync(
      join(project, "main.mjs"),
      `import { readFileSync } from "node:fs";
import init, { importDemos, fit, Transfer } from "mkt-gmm";
await init({ module_or_path: readFileSync(new URL(import.meta.resolve("mkt-gmm/mkt_gmm_bg.wasm"))) });
const model = fit(importDemos("W.json", readFileSync("data/letters/W.json")), { k: "auto" });
const src = model.reproduceEvenly(200).mean;
const via = [0, 100, 199].map((i) => [src[2 * i], src[2 * i + 1]]);
const transfer = new Transfer(model, { sourceVia: via, targetVia: via });
const moved = [via[1][0] + 2, via[1][1] + 3];
transfer.setTarget(1, Float64Array.from(moved));
const path = transfer.trajectory();
const times = transfer.times(), tm = transfer.viaTimes()[1];
const i = times.reduce((b, t, j) => (Math.abs(t - tm) < Math.abs(times[b] - tm) ? j : b), 0);
console.log(JSON.stringify({ k: model.componentCount, n: transfer.sampleCount, moved, at: [path[2 * i], path[2 * i + 1]],
  error: transfer.result().metrics.viaErrorMax, finite: path.every(Number.isFinite) }));
`,
    );
    const out = JSON.parse(execFileSync("node", ["main.mjs"], { cwd: project, encoding: "utf8" }));
    assert.ok(out.k >= 2 && out.k <= 15, `K = ${out.k}`);
    assert.equal(out.n, 200);
    assert.ok(out.finite);
    // The trajectory passes through the moved via-point (the W spans about 20 units).
    assert.ok(Math.hypot(out.at[0] - out.moved[0], out.at[1] - out.moved[1]) < 0.5, JSON.stringify(out));
    assert.ok(out.error < 0.5, JSON.stringify(out));
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
});
