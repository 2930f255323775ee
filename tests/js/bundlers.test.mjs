// The package through four bundlers, from the packed tarball (tests/js/packed.mjs), in headless
// Chromium: each builds a tiny page with the package README's recipe (Bundlers) and runs a fit,
// a transfer (a moved via-point) and fitAsync (in the package's module Worker, which must come
// out of the build: fit-worker.js), then the same in a module Worker of the page's own. One
// install, four builds (Vite, webpack 5, esbuild, Rollup): a few seconds each. Skipped when the
// browser or the devDependencies (npm ci) are absent.
import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { copyFileSync, mkdirSync, writeFileSync } from "node:fs";
import { join } from "node:path";
import { root } from "./helpers.mjs";
import { installPacked } from "./packed.mjs";
import { launch, missing as missingOf, outcome, runStatic } from "./chromium.mjs";

const missing = missingOf(["vite", "webpack", "esbuild", "rollup", "@rollup/plugin-node-resolve", "playwright-core"]);
/** A module of the repository's devDependencies, by its path under node_modules/. */
const fromRoot = (path) => import(new URL(`node_modules/${path}`, root).href);

/** The app: init as the recipe says, fit two plain-array demos, move a via-point, fitAsync. */
const APP = `import init, { fit, fitAsync, Transfer } from "mkt-gmm";
export async function run(input) {
  await init(input);
  const demos = [0, 0.2].map((phase) => Array.from({ length: 60 }, (_, i) => [i / 6, Math.sin(i / 10 + phase)]));
  const model = fit(demos, { k: 3, samples: 50 });
  const src = model.reproduceEvenly(50).mean;
  const via = [[src[0], src[1]], [src[98], src[99]]];
  const transfer = new Transfer(model, { sourceVia: via, targetVia: [via[0], [via[1][0] + 1, via[1][1]]], samples: 50 });
  const moved = transfer.trajectory();
  const reached = Math.abs(moved[98] - via[1][0] - 1) < 1e-6;
  const inWorker = await fitAsync(demos, { k: 3, samples: 50 });
  const text = "K " + model.componentCount + ", transfer " + reached + ", fitAsync " + (inWorker.toJson() === model.toJson());
  [model, transfer, inWorker].forEach((h) => h.free());
  return text;
}
`;
const MAIN = (input) => `import { run } from "./app.js";
${input.imports ?? ""}
const out = document.getElementById("out");
run(${input.init}).then((page) => {
  const worker = new Worker(new URL("./worker.js", import.meta.url), { type: "module" });
  worker.onmessage = (e) => { out.textContent = "page: " + page + "; worker: " + e.data; };
  worker.onerror = (e) => { out.textContent = "worker error " + e.message; };
}, (e) => { out.textContent = "error " + e.code + " " + e.message; });
`;
// In a Worker of the page's own, fitAsync has no Worker of its own to start: it fits there.
const WORKER = (input) => `import { run } from "./app.js";
${input.imports ?? ""}
run(${input.workerInit ?? input.init}).then((text) => postMessage(text), (e) => postMessage("error " + e.message));
`;
const HTML = `<!doctype html><meta charset="utf-8"><pre id="out">…</pre><script type="module" src="./main.js"></script>\n`;
const EXPECTED = "page: K 3, transfer true, fitAsync true; worker: K 3, transfer true, fitAsync true";

let installed;
let browser;
before(async () => {
  if (missing) return;
  installed = installPacked("mkt-bundlers-");
  browser = await launch();
});
after(async () => {
  await browser?.close();
  installed?.remove();
});

/** A project dir in the installed project with the app, main.js and worker.js for `input`. */
function app(name, input) {
  const dir = join(installed.project, name);
  mkdirSync(dir);
  writeFileSync(join(dir, "app.js"), APP);
  writeFileSync(join(dir, "main.js"), MAIN(input));
  writeFileSync(join(dir, "worker.js"), WORKER(input));
  writeFileSync(join(dir, "index.html"), HTML);
  return dir;
}

async function check(dist) {
  const { text, errors } = await runStatic(browser, dist);
  assert.deepEqual(errors, []);
  assert.equal(text, EXPECTED);
}

const skip = missing && `missing ${missing}`;

test("Vite: no configuration but worker.format es; the package's fit-worker.js comes out of the build", { skip }, async () => {
  const dir = app("vite", { imports: `import wasmUrl from "mkt-gmm/mkt_gmm_bg.wasm?url";`, init: "{ module_or_path: wasmUrl }" });
  const { build } = await fromRoot("vite/dist/node/index.js");
  await build({ root: dir, logLevel: "silent", base: "./", build: { outDir: join(dir, "dist") }, worker: { format: "es" } });
  await check(join(dir, "dist"));
});

test("webpack 5: no configuration; `new URL(…, import.meta.url)` emits both the .wasm and fit-worker.js", { skip }, async () => {
  const dir = app("webpack", { init: "undefined" });
  const { default: webpack } = await fromRoot("webpack/lib/index.js");
  const stats = await new Promise((resolve, reject) =>
    webpack({ mode: "production", context: dir, entry: "./main.js", output: { path: join(dir, "dist"), filename: "main.js", publicPath: "/" } }, (e, s) => (e ? reject(e) : resolve(s))),
  );
  assert.ok(!stats.hasErrors(), stats.toString({ all: false, errors: true }));
  copyFileSync(join(dir, "index.html"), join(dir, "dist/index.html"));
  await check(join(dir, "dist"));
});

test("esbuild: the .wasm by the file loader, fit-worker.js as a second entry, its URL given to init", { skip }, async () => {
  const dir = app("esbuild", {
    imports: `import wasmUrl from "mkt-gmm/mkt_gmm_bg.wasm";`,
    init: `{ module_or_path: wasmUrl, workerUrl: new URL("./fit-worker.js", import.meta.url) }`,
  });
  const esbuild = await fromRoot("esbuild/lib/main.js");
  await esbuild.build({
    absWorkingDir: dir,
    entryPoints: ["main.js", "worker.js", { in: "mkt-gmm/fit-worker.js", out: "fit-worker" }],
    bundle: true,
    format: "esm",
    outdir: join(dir, "dist"),
    loader: { ".wasm": "file" },
    logLevel: "silent",
  });
  copyFileSync(join(dir, "index.html"), join(dir, "dist/index.html"));
  await check(join(dir, "dist"));
});

test("Rollup: node-resolve, fit-worker.js as a second input, the .wasm files copied next to the bundle", { skip }, async () => {
  const dir = app("rollup", { init: `{ workerUrl: new URL("./fit-worker.js", import.meta.url) }`, workerInit: "undefined" });
  const { rollup } = await fromRoot("rollup/dist/es/rollup.js");
  const { nodeResolve } = await fromRoot("@rollup/plugin-node-resolve/dist/es/index.js");
  const bundle = await rollup({ input: { main: join(dir, "main.js"), worker: join(dir, "worker.js"), "fit-worker": "mkt-gmm/fit-worker.js" }, plugins: [nodeResolve({ browser: true, rootDir: dir })], onwarn() {} });
  await bundle.write({ dir: join(dir, "dist"), format: "es" });
  await bundle.close();
  for (const f of ["mkt_gmm_bg.wasm", "mkt_gmm_robot_bg.wasm", "index.html"]) {
    copyFileSync(f.endsWith(".html") ? join(dir, f) : join(installed.project, "node_modules/mkt-gmm", f), join(dir, "dist", f));
  }
  await check(join(dir, "dist"));
});

test("Vite's dev server: the page fits, transfers and runs fitAsync as it is served (no optimizeDeps setting)", { skip }, async () => {
  const dir = app("vite-dev", { imports: `import wasmUrl from "mkt-gmm/mkt_gmm_bg.wasm?url";`, init: "{ module_or_path: wasmUrl }" });
  const { createServer: createViteServer } = await fromRoot("vite/dist/node/index.js");
  const server = await createViteServer({ root: dir, logLevel: "silent", server: { host: "127.0.0.1", port: 0, hmr: false }, worker: { format: "es" } });
  await server.listen();
  try {
    const { text, errors } = await outcome(browser, `${server.resolvedUrls.local[0]}index.html`);
    assert.deepEqual(errors, []);
    assert.equal(text, EXPECTED);
  } finally {
    await server.close();
  }
});
