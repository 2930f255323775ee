// Issue 25: the package exports its error codes as the union `MktErrorCode` (scripts/pkg-json.mjs
// writes it into mkt_gmm.d.ts). Checked both ways against the sources that set a `code`: every
// code set somewhere is in the union, and every code of the union is set somewhere.
import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync, readdirSync } from "node:fs";
import { root } from "./helpers.mjs";

const read = (relative) => readFileSync(new URL(relative, root), "utf8");
const sources = [
  ...readdirSync(new URL("src/wasm/", root)).filter((f) => f.endsWith(".rs")).map((f) => `src/wasm/${f}`),
  ...readdirSync(new URL("npm/", root)).filter((f) => f.endsWith(".js")).map((f) => `npm/${f}`),
  "scripts/pkg-json.mjs",
];
const PATTERNS = [
  /(?:codedError|with_code|recoded|options_as)\(\s*"([a-z_]+)"/g, // the helpers that make a coded error
  /(?:Error|Reason)(?:::|\()[^\n]*=> "([a-z_]+)",?$/gm, // the arms of error_code / infeasible_code (src/wasm/mod.rs)
  /\.code = "([a-z_]+)"/g, // the glue's checks (scripts/pkg-json.mjs)
  /code \?\? "([a-z_]+)"/g, // fit-job.js
];

test("MktErrorCode lists exactly the codes the sources set", () => {
  const set = new Set();
  for (const file of sources) for (const pattern of PATTERNS) for (const m of read(file).matchAll(pattern)) set.add(m[1]);
  const union = read("pkg/mkt_gmm.d.ts").match(/export type MktErrorCode =([^;]*);/);
  assert.ok(union, "pkg/mkt_gmm.d.ts has no MktErrorCode (rebuild the package)");
  const declared = new Set([...union[1].matchAll(/"([a-z_]+)"/g)].map((m) => m[1]));
  assert.ok(set.size >= 20, `only ${set.size} codes found in the sources: the patterns missed them`);
  assert.deepEqual([...set].filter((c) => !declared.has(c)).sort(), [], "codes set in the sources but not in MktErrorCode");
  assert.deepEqual([...declared].filter((c) => !set.has(c)).sort(), [], "codes of MktErrorCode that no source sets");
  assert.ok(read("npm/README.md").includes("MktErrorCode"), "the package README names the union");
});
