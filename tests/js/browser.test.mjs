// The README's browser example, verbatim, in headless Chromium: the package loads as a plain ES
// module (no bundler), fetches its .wasm, imports the letter W, fits it and moves a via-point.
// A small static server serves the repository root, plus the README's HTML at /example.html.
// Needs Debian's chromium (scripts/setup.sh installs it) and npm's playwright-core; skipped
// with a note when the browser is absent.
import { test } from "node:test";
import assert from "node:assert/strict";
import { createServer } from "node:http";
import { existsSync, readFileSync } from "node:fs";
import { join, extname, normalize } from "node:path";
import { fileURLToPath } from "node:url";
import { root } from "./helpers.mjs";
import { readmeExample } from "./readme.mjs";

const CHROMIUM = process.env.CHROMIUM ?? "/usr/bin/chromium";
const TYPES = { ".html": "text/html", ".js": "text/javascript", ".mjs": "text/javascript", ".wasm": "application/wasm", ".json": "application/json" };

function serve(rootPath, html) {
  const server = createServer((req, res) => {
    const path = decodeURIComponent(new URL(req.url, "http://x").pathname);
    if (path === "/example.html") {
      res.writeHead(200, { "content-type": TYPES[".html"] }).end(html);
      return;
    }
    const file = normalize(join(rootPath, path));
    if (!file.startsWith(rootPath) || !existsSync(file)) {
      res.writeHead(404).end();
      return;
    }
    res.writeHead(200, { "content-type": TYPES[extname(file)] ?? "application/octet-stream" }).end(readFileSync(file));
  });
  return new Promise((resolve) => server.listen(0, "127.0.0.1", () => resolve(server)));
}

test("the README's browser example runs in headless Chromium", { skip: !existsSync(CHROMIUM) && `no browser at ${CHROMIUM}` }, async () => {
  const { chromium } = await import("playwright-core");
  const server = await serve(fileURLToPath(root), readmeExample("html"));
  const browser = await chromium.launch({
    executablePath: CHROMIUM,
    // playwright gives every launch a fresh temporary profile (it refuses --user-data-dir here).
    args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking", "--disable-component-update", "--disable-sync"],
  });
  try {
    const page = await browser.newPage();
    const errors = [];
    page.on("pageerror", (e) => errors.push(e.message));
    await page.goto(`http://127.0.0.1:${server.address().port}/example.html`);
    await page.waitForFunction(() => document.getElementById("out").textContent.startsWith("K ="), null, { timeout: 120_000 });
    const text = await page.textContent("#out");
    assert.deepEqual(errors, []);
    const match = text.match(/^K = \d+; via-point error (\d+\.\d{4})$/);
    assert.ok(match, text);
    assert.ok(Number(match[1]) < 0.5, text); // the W spans about 20 units
  } finally {
    await browser.close();
    server.close();
  }
});
