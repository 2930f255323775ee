// fitAsync in Chromium without a bundler (pkg/ served as it is): the fit runs in the package's
// module Worker (which receives the compiled module from the page) and gives fit()'s model; a
// Worker that cannot start (fit-worker.js missing: a 404) or options that cannot be sent
// reject, never hang. (Moved here from bundlers.test.mjs, which now builds from the tarball.)
import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { mkdirSync, mkdtempSync, rmSync, symlinkSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { fileURLToPath } from "node:url";
import { root } from "./helpers.mjs";
import { launch, missing as missingOf, runStatic } from "./chromium.mjs";

const missing = missingOf(["playwright-core"]);
const skip = missing && `missing ${missing}`;
let browser;
before(async () => {
  if (!missing) browser = await launch();
});
after(() => browser?.close());

const DEMOS = "const demos = [0, 0.2].map((phase) => Array.from({ length: 60 }, (_, i) => [i / 6, Math.sin(i / 10 + phase)]));";

/** A directory with `files` of pkg/ linked into pkg/ and index.html running `script`; the page's outcome. */
async function page(files, script) {
  const dir = mkdtempSync(join(tmpdir(), "mkt-async-"));
  try {
    mkdirSync(join(dir, "pkg"));
    for (const f of files) symlinkSync(fileURLToPath(new URL(`pkg/${f}`, root)), join(dir, "pkg", f));
    writeFileSync(join(dir, "index.html"), `<!doctype html><meta charset="utf-8"><pre id="out">…</pre><script type="module">\n${script}\n</script>\n`);
    return await runStatic(browser, dir);
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
}

const ENTRY = ["mkt_gmm.js", "mkt_gmm_raw.js", "mkt_gmm_robot_raw.js", "mkt_gmm_wrap.js", "mkt_gmm_bg.wasm"];

test("fitAsync in the package's module Worker gives fit()'s models", { skip }, async () => {
  const { text, errors } = await page(
    [...ENTRY, "fit-job.js", "fit-worker.js"],
    `import init, { fit, fitAsync } from "./pkg/mkt_gmm.js";
await init();
${DEMOS}
const [a, b] = await Promise.all([fitAsync(demos, { k: "auto", samples: 100 }), fitAsync(demos, { k: 3, samples: 50 })]);
const same = (x, y) => x.toJson() === y.toJson();
document.getElementById("out").textContent = "same " + (same(a, fit(demos, { k: "auto", samples: 100 })) && same(b, fit(demos, { k: 3, samples: 50 }))) + ", K " + b.componentCount;`,
  );
  assert.deepEqual(errors, []);
  assert.equal(text, "same true, K 3");
});

test("fitAsync rejects (never hangs) when its Worker cannot start or the options cannot be sent", { skip }, async () => {
  // The package without fit-worker.js, as a bundler that does not copy it serves it: a 404.
  const { text, errors } = await page(
    ENTRY,
    `import init, { fitAsync } from "./pkg/mkt_gmm.js";
await init();
${DEMOS}
const outcome = (p) => Promise.race([p.then(() => "resolved", (e) => e.code + ": " + e.message), new Promise((r) => setTimeout(() => r("pending"), 10000))]);
const unsendable = await outcome(fitAsync(demos, { k: 3, seed: () => 1 }));
const [a, b] = await Promise.all([outcome(fitAsync(demos, { k: 3 })), outcome(fitAsync(demos, { k: 2 }))]);
document.getElementById("out").textContent = [unsendable, a, b].join("\\n");`,
  );
  assert.deepEqual(errors.filter((e) => !e.includes("fit-worker.js")), []);
  const [unsendable, a, b] = text.split("\n");
  assert.match(unsendable, /^invalid_options: fitAsync: the options cannot be sent to the Worker/);
  for (const line of [a, b]) assert.match(line, /^worker_failed: fitAsync: the Worker \(fit-worker\.js next to the package's JS\) did not start/);
});
