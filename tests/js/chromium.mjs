// Headless Chromium for the package's browser tests (tests/js/bundlers.test.mjs,
// tests/js/fit-async-browser.test.mjs): the browser, with the flags this closed network needs
// (/work/shared/TOOLCHAIN.md), and a page served statically from a directory and run until
// its `#out` element says something.
import { createServer } from "node:http";
import { existsSync, readFileSync } from "node:fs";
import { extname, join, normalize } from "node:path";
import { fileURLToPath } from "node:url";
import { root } from "./helpers.mjs";

export const CHROMIUM = process.env.CHROMIUM ?? "/usr/bin/chromium";
const TYPES = { ".html": "text/html", ".js": "text/javascript", ".wasm": "application/wasm" };

/** The first of Chromium and the devDependencies `packages` that is missing, if any. */
export const missing = (packages) => [CHROMIUM, ...packages.map((p) => fileURLToPath(new URL(`node_modules/${p}`, root)))].find((p) => !existsSync(p));

export async function launch() {
  const { chromium } = await import("playwright-core");
  return chromium.launch({ executablePath: CHROMIUM, args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking", "--disable-component-update", "--disable-sync"] });
}

/** Opens `url` in a new page until `#out` changes from "…"; its text and the page's errors (and 4xx/5xx responses). */
export async function outcome(browser, url) {
  const page = await browser.newPage();
  try {
    const errors = [];
    page.on("pageerror", (e) => errors.push(e.message));
    page.on("response", (r) => r.status() >= 400 && errors.push(`${r.status()} ${r.url()}`));
    await page.goto(url);
    await page.waitForFunction(() => document.getElementById("out").textContent !== "…", null, { timeout: 60_000 });
    return { text: await page.textContent("#out"), errors };
  } finally {
    await page.close();
  }
}

/** Serves `dir` on 127.0.0.1 and runs its index.html in `browser` ({@link outcome}). */
export async function runStatic(browser, dir) {
  const server = createServer((req, res) => {
    const file = normalize(join(dir, decodeURIComponent(new URL(req.url, "http://x").pathname)));
    if (!file.startsWith(dir) || !existsSync(file)) return res.writeHead(404).end();
    res.writeHead(200, { "content-type": TYPES[extname(file)] ?? "application/octet-stream" }).end(readFileSync(file));
  });
  await new Promise((resolve) => server.listen(0, "127.0.0.1", resolve));
  try {
    return await outcome(browser, `http://127.0.0.1:${server.address().port}/index.html`);
  } finally {
    server.close();
  }
}
