// The package through the two bundlers adopters use most, in Chromium: a tiny app (the page
// fits plain-array demos, and a module Worker does the same) built with Vite and with esbuild
// against pkg/ installed as node_modules/mkt-gmm, served statically, run headless. The README's
// "Bundlers" section shows the same imports. Skipped when the browser or the devDependencies
// (npm ci) are absent.
import { test } from "node:test";
import assert from "node:assert/strict";
import { createServer } from "node:http";
import { existsSync, mkdtempSync, mkdirSync, readFileSync, rmSync, symlinkSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { extname, join, normalize } from "node:path";
import { fileURLToPath } from "node:url";
import { root } from "./helpers.mjs";

const CHROMIUM = process.env.CHROMIUM ?? "/usr/bin/chromium";
const missing = [CHROMIUM, ...["vite", "esbuild", "playwright-core"].map((p) => fileURLToPath(new URL(`node_modules/${p}`, root)))].find((p) => !existsSync(p));
const TYPES = { ".html": "text/html", ".js": "text/javascript", ".wasm": "application/wasm" };

/** The app: `init` with the bundler's URL of the .wasm, fit two plain-array demos, K = 3. */
const job = (wasmImport) => `import init, { fit, memoryBytes } from "mkt-gmm";
import wasmUrl from ${JSON.stringify(wasmImport)};
export async function run() {
  await init({ module_or_path: wasmUrl });
  const demos = [0, 0.2].map((phase) => Array.from({ length: 60 }, (_, i) => [i / 6, Math.sin(i / 10 + phase)]));
  const model = fit(demos, { k: 3, samples: 50 });
  const mean = model.reproduceEvenly(20).mean;
  const text = "K = " + model.componentCount + ", finite " + mean.every(Number.isFinite) + ", memory " + (memoryBytes() > 0);
  model.free();
  return text;
}
`;
const MAIN = `import { run } from "./job.js";
const out = document.getElementById("out");
run().then((page) => {
  const worker = new Worker(new URL("./worker.js", import.meta.url), { type: "module" });
  worker.onmessage = (e) => { out.textContent = "page: " + page + "; worker: " + e.data; };
  worker.onerror = (e) => { out.textContent = "worker error " + e.message; };
}, (e) => { out.textContent = "error " + e.message; });
`;
const WORKER = `import { run } from "./job.js";
run().then((text) => postMessage(text), (e) => postMessage("error " + e.message));
`;
const HTML = (script) => `<!doctype html><meta charset="utf-8"><pre id="out">…</pre><script type="module" src="${script}"></script>\n`;
const EXPECTED = "page: K = 3, finite true, memory true; worker: K = 3, finite true, memory true";

function project(wasmImport) {
  const dir = mkdtempSync(join(tmpdir(), "mkt-bundle-"));
  mkdirSync(join(dir, "node_modules"));
  symlinkSync(fileURLToPath(new URL("pkg/", root)), join(dir, "node_modules/mkt-gmm"), "dir");
  writeFileSync(join(dir, "job.js"), job(wasmImport));
  writeFileSync(join(dir, "main.js"), MAIN);
  writeFileSync(join(dir, "worker.js"), WORKER);
  return dir;
}

function serve(dir) {
  const server = createServer((req, res) => {
    const file = normalize(join(dir, decodeURIComponent(new URL(req.url, "http://x").pathname)));
    if (!file.startsWith(dir) || !existsSync(file)) return res.writeHead(404).end();
    res.writeHead(200, { "content-type": TYPES[extname(file)] ?? "application/octet-stream" }).end(readFileSync(file));
  });
  return new Promise((resolve) => server.listen(0, "127.0.0.1", () => resolve(server)));
}

async function runInChromium(dir) {
  const { chromium } = await import("playwright-core");
  const server = await serve(dir);
  const browser = await chromium.launch({ executablePath: CHROMIUM, args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking", "--disable-component-update", "--disable-sync"] });
  try {
    const page = await browser.newPage();
    const errors = [];
    page.on("pageerror", (e) => errors.push(e.message));
    page.on("response", (r) => r.status() >= 400 && errors.push(`${r.status()} ${r.url()}`));
    await page.goto(`http://127.0.0.1:${server.address().port}/index.html`);
    await page.waitForFunction(() => document.getElementById("out").textContent !== "…", null, { timeout: 60_000 });
    return { text: await page.textContent("#out"), errors };
  } finally {
    await browser.close();
    server.close();
  }
}

test("Vite: build, then the page and a module Worker fit in Chromium", { skip: missing && `missing ${missing}` }, async () => {
  const dir = project("mkt-gmm/mkt_gmm_bg.wasm?url");
  try {
    writeFileSync(join(dir, "index.html"), HTML("./main.js"));
    const { build } = await import("vite");
    await build({ root: dir, logLevel: "silent", base: "./", build: { outDir: join(dir, "dist") }, worker: { format: "es" } });
    const { text, errors } = await runInChromium(join(dir, "dist"));
    assert.deepEqual(errors, []);
    assert.equal(text, EXPECTED);
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
});

test("esbuild: bundle with the file loader for .wasm, then the page and a module Worker fit in Chromium", { skip: missing && `missing ${missing}` }, async () => {
  const dir = project("mkt-gmm/mkt_gmm_bg.wasm");
  try {
    const out = join(dir, "dist");
    const esbuild = await import("esbuild");
    await esbuild.build({
      absWorkingDir: dir,
      entryPoints: ["main.js", "worker.js"],
      bundle: true,
      format: "esm",
      outdir: out,
      loader: { ".wasm": "file" },
      logLevel: "silent",
    });
    writeFileSync(join(out, "index.html"), HTML("./main.js"));
    const { text, errors } = await runInChromium(out);
    assert.deepEqual(errors, []);
    assert.equal(text, EXPECTED);
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
});

test("fitAsync: the fit runs in the package's module Worker and gives the model fit() gives (Chromium, no bundler)", { skip: missing && `missing ${missing}` }, async () => {
  const dir = mkdtempSync(join(tmpdir(), "mkt-async-"));
  try {
    symlinkSync(fileURLToPath(new URL("pkg/", root)), join(dir, "pkg"), "dir");
    writeFileSync(
      join(dir, "index.html"),
      `<!doctype html><meta charset="utf-8"><pre id="out">…</pre><script type="module">
import init, { fit, fitAsync } from "./pkg/mkt_gmm.js";
await init();
const demos = [0, 0.2].map((phase) => Array.from({ length: 60 }, (_, i) => [i / 6, Math.sin(i / 10 + phase)]));
let ticks = 0;
const timer = setInterval(() => ticks++, 1);
const [a, b] = await Promise.all([fitAsync(demos, { k: "auto", samples: 100 }), fitAsync(demos, { k: 3, samples: 50 })]);
clearInterval(timer);
const same = (x, y) => x.toJson() === y.toJson();
document.getElementById("out").textContent = "same " + (same(a, fit(demos, { k: "auto", samples: 100 })) && same(b, fit(demos, { k: 3, samples: 50 }))) + ", K " + b.componentCount;
</script>\n`,
    );
    const { text, errors } = await runInChromium(dir);
    assert.deepEqual(errors, []);
    assert.equal(text, "same true, K 3");
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
});

test("fitAsync rejects (never hangs) when its Worker cannot start or the options cannot be sent (Chromium)", { skip: missing && `missing ${missing}` }, async () => {
  // The package without fit-worker.js, as a bundler that does not copy it serves it: a 404.
  const dir = mkdtempSync(join(tmpdir(), "mkt-async-"));
  try {
    mkdirSync(join(dir, "pkg"));
    for (const f of ["mkt_gmm.js", "mkt_gmm_raw.js", "mkt_gmm_robot_raw.js", "mkt_gmm_wrap.js", "mkt_gmm_bg.wasm"]) {
      symlinkSync(fileURLToPath(new URL(`pkg/${f}`, root)), join(dir, "pkg", f));
    }
    writeFileSync(
      join(dir, "index.html"),
      `<!doctype html><meta charset="utf-8"><pre id="out">…</pre><script type="module">
import init, { fitAsync } from "./pkg/mkt_gmm.js";
await init();
const demos = [0, 0.2].map((phase) => Array.from({ length: 60 }, (_, i) => [i / 6, Math.sin(i / 10 + phase)]));
const outcome = (p) => Promise.race([p.then(() => "resolved", (e) => e.code + ": " + e.message), new Promise((r) => setTimeout(() => r("pending"), 10000))]);
const unsendable = await outcome(fitAsync(demos, { k: 3, seed: () => 1 }));
const [a, b] = await Promise.all([outcome(fitAsync(demos, { k: 3 })), outcome(fitAsync(demos, { k: 2 }))]);
document.getElementById("out").textContent = [unsendable, a, b].join("\\n");
</script>\n`,
    );
    const { text, errors } = await runInChromium(dir);
    assert.deepEqual(errors.filter((e) => !e.includes("fit-worker.js")), []);
    const [unsendable, a, b] = text.split("\n");
    assert.match(unsendable, /^invalid_options: fitAsync: the options cannot be sent to the Worker/);
    for (const line of [a, b]) assert.match(line, /^worker_failed: fitAsync: the Worker \(fit-worker\.js next to the package's JS\) did not start/);
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
});
