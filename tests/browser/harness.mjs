// Test harness: the app server on a free port, Debian's Chromium through playwright-core with a
// fresh profile, console-error capture, and a non-blank check for screenshots.
import { spawn } from "node:child_process";
import { mkdtemp, rm, mkdir } from "node:fs/promises";
import { tmpdir } from "node:os";
import { join, dirname } from "node:path";
import { fileURLToPath } from "node:url";
import { chromium } from "playwright-core";

export const ROOT = join(dirname(fileURLToPath(import.meta.url)), "..", "..");
export const ARTIFACTS = join(ROOT, "test-artifacts");
const CHROMIUM = process.env.CHROMIUM || "/usr/bin/chromium";
const ARGS = [
  "--headless",
  "--no-sandbox",
  "--disable-gpu",
  "--disable-quic",
  "--no-first-run",
  "--disable-background-networking",
  "--disable-component-update",
  "--disable-sync",
];

/** Starts scripts/serve.mjs on a free port; resolves to {url, stop()}. */
export function startServer() {
  return new Promise((resolve, reject) => {
    const child = spawn(process.execPath, [join(ROOT, "scripts", "serve.mjs")], {
      env: { ...process.env, PORT: "0" },
      stdio: ["ignore", "pipe", "pipe"],
    });
    let out = "";
    let err = "";
    const timer = setTimeout(() => reject(new Error(`server did not start in 10 s: ${out}${err}`)), 10_000);
    child.stdout.on("data", (d) => {
      out += d;
      const m = /serving (http:\/\/localhost:\d+\/)/.exec(out);
      if (m) {
        clearTimeout(timer);
        resolve({
          url: m[1],
          stop: () =>
            new Promise((done) => {
              if (child.exitCode !== null) return done();
              child.once("exit", () => done());
              child.kill("SIGTERM");
            }),
        });
      }
    });
    child.stderr.on("data", (d) => (err += d));
    child.once("exit", (code) => {
      clearTimeout(timer);
      reject(new Error(`server exited with ${code}: ${err}`));
    });
  });
}

/** A phone's screen for `launch`: 390 × 844 CSS pixels at 2×, touch. */
export const PHONE = { viewport: { width: 390, height: 844 }, deviceScaleFactor: 2, isMobile: true, hasTouch: true };

/** Chromium with a fresh user-data-dir; resolves to {context, close()}. */
export async function launch({ viewport = { width: 1280, height: 800 }, deviceScaleFactor = 1, isMobile = false, hasTouch = false } = {}) {
  const profile = await mkdtemp(join(tmpdir(), "mkt-chromium-"));
  const downloads = await mkdtemp(join(tmpdir(), "mkt-downloads-"));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: CHROMIUM,
    headless: true,
    args: ARGS,
    viewport,
    deviceScaleFactor,
    isMobile,
    hasTouch,
    acceptDownloads: true,
    downloadsPath: downloads,
    offline: false,
  });
  return {
    context,
    close: async () => {
      await context.close();
      await rm(profile, { recursive: true, force: true });
      await rm(downloads, { recursive: true, force: true });
    },
  };
}

/** Opens `url` and records console errors, page errors and failed requests in `problems`. */
export async function openPage(context, url) {
  const page = await context.newPage();
  const problems = [];
  page.on("console", (m) => {
    if (m.type() === "error" || m.type() === "warning") problems.push(`console.${m.type()}: ${m.text()}`);
  });
  page.on("pageerror", (e) => problems.push(`page error: ${e.message}`));
  page.on("requestfailed", (r) => problems.push(`request failed: ${r.url()} ${r.failure()?.errorText}`));
  page.on("response", (r) => {
    if (r.status() >= 400) problems.push(`HTTP ${r.status()}: ${r.url()}`);
  });
  await page.goto(url);
  return { page, problems };
}

export async function waitReady(page, timeout = 30_000) {
  await page.waitForFunction(() => window.mktState && (window.mktState.ready || window.mktState.error), null, { timeout });
  const err = await page.evaluate(() => window.mktState.error);
  if (err) throw new Error(`the app did not start: ${err}`);
}

/**
 * The app as a test file's `before` opens it: the server on a free port, a fresh Chromium, the
 * page at `hash` (e.g. "#pp") with its problems recorded, ready; with `pickPlace`, at "#pp" once
 * a joint path is planned. Resolves to {server, browser, page, problems, close()}; `close`, for
 * the file's `after`, stops both. If a step fails, what was started is stopped.
 */
export async function openApp({ hash = "", pickPlace = false } = {}) {
  const server = await startServer();
  let browser;
  try {
    browser = await launch();
    const { page, problems } = await openPage(browser.context, `${server.url}${pickPlace ? "#pp" : hash}`);
    await waitReady(page);
    if (pickPlace) {
      await page.waitForFunction(() => window.mktState.view === "pp" && window.mktState.pickPlace.pathSamples > 0, null, { timeout: 30_000 });
    }
    const close = async () => {
      await browser.close();
      await server.stop();
    };
    return { server, browser, page, problems, close };
  } catch (e) {
    await browser?.close();
    await server.stop();
    throw e;
  }
}

/** The text of the page's element `id` (an error or note box), or null while it is hidden. */
export const visibleText = (page, id) =>
  page.evaluate((i) => {
    const e = document.getElementById(i);
    return e.hidden ? null : e.textContent;
  }, id);

/** The texts of the pick-and-place error boxes that are shown (none when all is well). */
export const shownPickPlaceErrors = (page) =>
  page.evaluate(() =>
    ["err-pp-task", "err-pp-loc", "err-pp-path"].map((id) => document.getElementById(id)).filter((e) => !e.hidden).map((e) => `${e.id}: ${e.textContent}`),
  );

/**
 * `reduce(data, arg)` run in the page over the RGBA pixels of canvas `id`, read from a copy (so
 * the page's own canvas never becomes a readback canvas).
 */
export async function withCanvasPixels(page, id, reduce, arg) {
  const pixels = await page.evaluateHandle((i) => {
    const src = document.getElementById(i);
    const c = document.createElement("canvas");
    c.width = src.width;
    c.height = src.height;
    const ctx = c.getContext("2d", { willReadFrequently: true });
    ctx.drawImage(src, 0, 0);
    return ctx.getImageData(0, 0, c.width, c.height).data;
  }, id);
  try {
    return await pixels.evaluate(reduce, arg);
  } finally {
    await pixels.dispose();
  }
}

/** The number of distinct colours on canvas `id`. */
export const canvasColours = (page, id) =>
  withCanvasPixels(page, id, (d) => {
    const seen = new Set();
    for (let k = 0; k < d.length; k += 4) seen.add((d[k] << 24) | (d[k + 1] << 16) | (d[k + 2] << 8) | d[k + 3]);
    return seen.size;
  });

export const state = (page) => page.evaluate(() => JSON.parse(JSON.stringify(window.mktState)));

/**
 * Saves a screenshot under test-artifacts/ and returns the number of distinct colours in it,
 * counted by decoding the PNG in the browser (no image library needed in Node).
 */
export async function screenshotColours(page, name, context) {
  await mkdir(ARTIFACTS, { recursive: true });
  const path = join(ARTIFACTS, name);
  const png = await page.screenshot({ path });
  const probe = await context.newPage();
  const colours = await probe.evaluate(async (b64) => {
    const img = new Image();
    img.src = `data:image/png;base64,${b64}`;
    await img.decode();
    const c = document.createElement("canvas");
    c.width = img.width;
    c.height = img.height;
    const ctx = c.getContext("2d");
    ctx.drawImage(img, 0, 0);
    const d = ctx.getImageData(0, 0, c.width, c.height).data;
    const seen = new Set();
    for (let i = 0; i < d.length; i += 4) seen.add((d[i] << 16) | (d[i + 1] << 8) | d[i + 2]);
    return seen.size;
  }, png.toString("base64"));
  await probe.close();
  return { path, colours };
}

/** Median of numbers. */
export function median(xs) {
  const a = [...xs].sort((p, q) => p - q);
  if (!a.length) return NaN;
  const m = a.length >> 1;
  return a.length % 2 ? a[m] : (a[m - 1] + a[m]) / 2;
}

/** Smallest distance from point p to the interleaved 2D/3D polyline samples of x. */
export function nearestSampleDistance(x, p, dim = 2) {
  let best = Infinity;
  for (let i = 0; i + dim - 1 < x.length; i += dim) {
    let s = 0;
    for (let j = 0; j < dim; j++) s += (x[i + j] - p[j]) ** 2;
    best = Math.min(best, Math.sqrt(s));
  }
  return best;
}

/** Bounding-box diagonal of interleaved points. */
export function diagonal(x, dim = 2) {
  const lo = Array(dim).fill(Infinity), hi = Array(dim).fill(-Infinity);
  for (let i = 0; i + dim - 1 < x.length; i += dim) {
    for (let j = 0; j < dim; j++) {
      lo[j] = Math.min(lo[j], x[i + j]);
      hi[j] = Math.max(hi[j], x[i + j]);
    }
  }
  return Math.hypot(...lo.map((l, j) => hi[j] - l));
}

/** Loads a built-in letter afresh (even if it is the one shown) and waits for its fit. */
export async function chooseLetter(page, letter) {
  const before = await page.evaluate(() => window.mktState.handwriting.loads);
  await page.selectOption("#hw-letter", letter);
  await page.waitForFunction(([l, n]) => window.mktState.handwriting.loads > n && window.mktState.handwriting.source === `letter ${l}`, [letter, before]);
}

/** Chooses a 3D set and a robot in the pick-and-place view and waits for the first path of both. */
export async function choosePickPlace(page, dataset, robot) {
  await page.selectOption("#pp-robot", robot);
  await page.selectOption("#pp-dataset", dataset);
  await page.waitForFunction(
    ([d, r]) => { const s = window.mktState.pickPlace; return s.loaded && s.dataset === d && s.robot === r && s.pathSamples > 0; },
    [dataset, robot],
    { timeout: 30_000 },
  );
}

/**
 * Chooses K in the list and waits until the fit is over: used (the model line reads "K = …")
 * or refused (the model's error box shows). Resolves to the error text or null.
 */
export async function chooseK(page, k) {
  await page.selectOption("#hw-k", String(k));
  await page.waitForFunction(() => /^K = /.test(document.getElementById("hw-model-info").textContent), null, { timeout: 60_000 });
  return page.evaluate(() => { const e = document.getElementById("err-model"); return e.hidden ? null : e.textContent; });
}

/** A seeded pseudo-random generator (mulberry32): the same places on every run. */
export function seeded(seed) {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

/** Runs axe-core (npm devDependency) in the page; resolves to its violations of `tags`. */
export async function axeViolations(page, { tags = ["wcag2a", "wcag2aa"], include } = {}) {
  await page.addScriptTag({ path: join(ROOT, "node_modules", "axe-core", "axe.min.js") });
  return page.evaluate(
    async ([t, inc]) => {
      const r = await window.axe.run(inc ? { include: [inc] } : document, { runOnly: { type: "tag", values: t }, resultTypes: ["violations"] });
      return r.violations.map((v) => ({ id: v.id, help: v.help, nodes: v.nodes.map((n) => `${n.target.join(" ")}: ${n.failureSummary.split("\n").slice(1).join(" ").trim()}`) }));
    },
    [tags, include || null],
  );
}
