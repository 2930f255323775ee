// The browser app in real headless Chromium (Debian's /usr/bin/chromium via playwright-core).
// The server starts on a free port before the tests and stops after them.
//
//   node --test tests/browser/     (needs pkg/ built: scripts/build-wasm.sh)
//
// Parts of the app whose bindings are missing from a WASM build (www/engine.js reports `caps`) are
// skipped with a note saying which binding is missing; they run as soon as it is built.
import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { readFile, copyFile, mkdir } from "node:fs/promises";
import { join } from "node:path";
import { openApp, launch, PHONE, openPage, waitReady, state, screenshotColours, visibleText, canvasColours as canvasColoursOf, withCanvasPixels, median, nearestSampleDistance, diagonal, ROOT } from "./harness.mjs";

let server, browser, page, problems, close, caps;

before(async () => {
  ({ server, browser, page, problems, close } = await openApp());
  caps = (await state(page)).caps;
  console.log(`# WASM bindings in this build: ${JSON.stringify(caps)}`);
});

after(() => close?.());

const hw = async () => (await state(page)).handwriting;
const pp = async () => (await state(page)).pickPlace;
const skipUnless = (t, cap, what) => {
  if (caps[cap]) return false;
  t.skip(`needs the ${what} bindings, not in this WASM build`);
  return true;
};
/** The file names of the .wasm files the page (not its workers) has fetched. */
const wasmFetched = () =>
  page.evaluate(() => performance.getEntriesByType("resource").map((e) => e.name.split("/").pop()).filter((n) => n.endsWith(".wasm")));
const visibleError = (id) => visibleText(page, id);

const canvasColours = (id) => canvasColoursOf(page, id);

/** Copies a screenshot to docs/ for the README when UPDATE_SCREENSHOTS=1. */
async function updateDocs(path, name) {
  if (process.env.UPDATE_SCREENSHOTS !== "1") return;
  await mkdir(join(ROOT, "docs"), { recursive: true });
  await copyFile(path, join(ROOT, "docs", name));
}

/**
 * Opens `url` in a fresh phone-sized browser (390×844, touch), waits for the app (and for
 * `ready(page)` if given), and checks the screenshot `name` is not blank, the page does not
 * scroll sideways, and nothing went to the console.
 */
async function checkOnPhone(url, name, ready = async () => {}) {
  const phone = await launch(PHONE);
  try {
    const { page: p, problems: pr } = await openPage(phone.context, url);
    await waitReady(p);
    await ready(p);
    const s = await screenshotColours(p, name, phone.context);
    console.log(`# ${s.path}: ${s.colours} distinct colours`);
    assert.ok(s.colours > 200);
    const overflow = await p.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
    assert.ok(overflow <= 0, `no horizontal scrolling on a phone (overflow ${overflow}px)`);
    assert.deepEqual(pr, []);
  } finally {
    await phone.close();
  }
}

/** Loads a built-in letter afresh (even if it is the one shown) and waits for its fit. */
async function chooseLetter(letter) {
  const before = (await hw()).loads;
  await page.selectOption("#hw-letter", letter);
  await page.waitForFunction(([l, n]) => window.mktState.handwriting.loads > n && window.mktState.handwriting.source === `letter ${l}`, [letter, before]);
}

test("the page loads fast, with no console errors, and shows the letter W fitted", async () => {
  const s = await state(page);
  console.log(`# page ready in ${s.loadMs.toFixed(0)} ms (WASM init, fetch of W.json, EM with K = 4)`);
  assert.equal(s.view, "hw");
  assert.equal(s.handwriting.source, "letter W");
  assert.equal(s.handwriting.k, 4);
  assert.ok(s.handwriting.demoCount >= 10, `W has 10-16 demos, got ${s.handwriting.demoCount}`);
  assert.deepEqual(problems, []);
  assert.ok((await canvasColours("hw-canvas")) > 50, "the handwriting canvas is drawn");
  assert.ok((await canvasColours("hw-beta")) > 10, "the β plot is drawn");
  // It started with the package's start module only: the robot module waits for pick and place.
  const wasm = await wasmFetched();
  assert.ok(wasm.includes("mkt_gmm_bg.wasm"), JSON.stringify(wasm));
  assert.ok(!wasm.includes("mkt_gmm_robot_bg.wasm"), `the robot module was loaded at start: ${JSON.stringify(wasm)}`);
});

test("a built-in letter is fitted and drawn, with its demos, model and via-points", async () => {
  await chooseLetter("C");
  const s = await hw();
  assert.equal(s.k, 3, "preset K for C");
  assert.equal(s.via.target.length, 2, "C starts with start and end only (Case 2)");
  for (const p of s.via.target) assert.ok(p.every(Number.isFinite));
  assert.ok((await canvasColours("hw-canvas")) > 50);
  await chooseLetter("W");
  assert.deepEqual(problems, []);
});

test("dragging a via-point moves the trajectory through its new position", async (t) => {
  if (skipUnless(t, "transfer", "TransferSession")) return;
  await chooseLetter("W");
  const before = await hw();
  const i = Math.floor(before.via.target.length / 2);
  const [sx, sy] = before.viaScreen[i];
  const box = await page.locator("#hw-canvas").boundingBox();
  await page.mouse.move(box.x + sx, box.y + sy);
  await page.mouse.down();
  for (let k = 1; k <= 20; k++) await page.mouse.move(box.x + sx + 2 * k, box.y + sy - 3 * k);
  await page.mouse.up();
  const after_ = await hw();
  const moved = after_.via.target[i];
  assert.notDeepEqual(moved, before.via.target[i], "the via-point moved");
  const d = nearestSampleDistance(after_.trajectory.x, moved);
  const diag = diagonal(after_.trajectory.x);
  assert.ok(d < 0.02 * diag, `trajectory passes within ${d.toFixed(3)} of the moved via-point (2 % of ${diag.toFixed(2)} allowed)`);
  assert.ok(after_.canUndo);
  await page.click("#hw-undo");
  assert.deepEqual((await hw()).via.target[i], before.via.target[i], "undo puts it back");
  await page.click("#hw-redo");
  assert.deepEqual((await hw()).via.target[i], moved, "redo moves it again");
});

test("a click on the trajectory adds a via-point; Delete removes the selected one", async (t) => {
  if (skipUnless(t, "transfer", "TransferSession")) return;
  await chooseLetter("W");
  const s = await hw();
  const n = s.via.target.length;
  // A trajectory sample a quarter of the way between the first two via-points.
  const j = s.trajectory.t.findIndex((tt) => tt > s.via.times[0] + (s.via.times[1] - s.via.times[0]) / 4);
  const [px, py] = s.trajectoryScreen[j];
  const box = await page.locator("#hw-canvas").boundingBox();
  await page.mouse.click(box.x + px, box.y + py);
  const added = await hw();
  assert.equal(added.via.target.length, n + 1);
  assert.ok(added.selected >= 0);
  // A quarter of the way into W's first stroke, the new segment [start, new] holds no component
  // (component 1's time mean lies mid-stroke): the core refuses it, the page says so beside the
  // via-point and keeps the last valid trajectory.
  const err = await visibleError("err-via");
  if (added.viaError) {
    assert.ok(err && err.length > 10, "the error is shown in words");
    assert.deepEqual(added.trajectory.x, s.trajectory.x, "the previous trajectory stays on screen");
  }
  t.diagnostic(`adding gave: ${added.viaError || "a valid task"}`);
  await page.keyboard.press("Delete");
  const back = await hw();
  assert.equal(back.via.target.length, n);
  assert.equal(back.viaError, null, "deleting the via-point recovers");
  assert.equal(await visibleError("err-via"), null);
});

test("a via-point in the middle of a component is accepted once it splits no segment empty", async (t) => {
  if (skipUnless(t, "transfer", "TransferSession")) return;
  await chooseLetter("C");
  const s = await hw();
  assert.equal(s.via.target.length, 2);
  // C: one Case-2 segment of 3 components; a via-point at mid-time leaves components on both sides.
  const j = Math.floor(s.trajectory.t.length / 2);
  const [px, py] = s.trajectoryScreen[j];
  const box = await page.locator("#hw-canvas").boundingBox();
  await page.mouse.click(box.x + px, box.y + py);
  const a = await hw();
  assert.equal(a.via.target.length, 3);
  assert.equal(a.viaError, null, a.viaError || "");
  const d = nearestSampleDistance(a.trajectory.x, a.via.target[1]);
  assert.ok(d < 0.02 * diagonal(a.trajectory.x), "the trajectory passes through the new via-point");
  await page.click("#hw-undo");
  assert.equal((await hw()).via.target.length, 2, "undo removes it");
  await chooseLetter("W");
});

test("switching the method and K refits and redraws", async (t) => {
  await chooseLetter("W");
  const fitted = () => page.waitForFunction(() => /^K = /.test(document.getElementById("hw-model-info").textContent), null, { timeout: 60_000 });
  await page.selectOption("#hw-k", "auto");
  await page.waitForFunction(() => window.mktState.handwriting.kSetting === "auto");
  await fitted();
  let s = await hw();
  assert.ok(s.bic.length > 3, "auto K shows the BIC curve over several K");
  assert.ok(s.bic.some((b) => b.k === s.k), "the chosen K is one of those tried");
  if (s.bic.every((b) => Number.isFinite(b.effectiveBic))) {
    const best = s.bic.reduce((a, b) => (b.effectiveBic < a.effectiveBic ? b : a));
    assert.equal(s.k, best.k, "auto picks the K of least effective-sample BIC, as plotted");
  } else {
    t.diagnostic("fitReport has no effectiveBic yet: the plot shows plain BIC with the core's choice marked");
  }
  await page.selectOption("#hw-k", "6");
  await fitted();
  s = await hw();
  assert.equal(s.k, 6);
  await page.selectOption("#hw-k", "4");
  await fitted();
  if (!caps.transfer) {
    t.diagnostic("method switching needs the TransferSession binding; K switching checked");
    return;
  }
  for (const m of ["mkt-similarity", "direct", "affine", "mkt", "auto"]) {
    await page.selectOption("#hw-method", m);
    s = await hw();
    assert.equal(s.method, m);
    assert.ok(s.trajectory && s.trajectory.x.every(Number.isFinite), `${m} gives a trajectory`);
  }
  if (caps.compare) {
    await page.check("#hw-overlay");
    s = await hw();
    assert.equal(s.overlay.length, 6, "the other four methods and the ProMP and KMP baselines are overlaid");
    assert.equal(s.metrics.length, 7, "metrics for each method and for promp and kmp");
    await page.uncheck("#hw-overlay");
  }
});

/** Pixels of the handwriting canvas within `tol` (per channel) of the colour `hex`. */
function pixelsOf(hex, tol = 8) {
  const want = [1, 3, 5].map((i) => parseInt(hex.slice(i, i + 2), 16));
  return withCanvasPixels(page, "hw-canvas", (d, [w, t]) => {
    let n = 0;
    for (let k = 0; k < d.length; k += 4) if (Math.abs(d[k] - w[0]) <= t && Math.abs(d[k + 1] - w[1]) <= t && Math.abs(d[k + 2] - w[2]) <= t) n++;
    return n;
  }, [want, tol]);
}

test("the method overlay and the metrics table include the ProMP baseline (promp), in its colour; it is not a selectable method", async (t) => {
  if (skipUnless(t, "compare", "compareMethods")) return;
  await chooseLetter("W");
  const options = await page.evaluate(() => [...document.getElementById("hw-method").options].map((o) => o.value));
  assert.ok(!options.includes("promp"), `promp is not in the method list (${options})`);
  assert.match(await page.getAttribute("#hw-method", "title"), /promp/, "the method tooltip says where promp is shown");
  const PROMP = "#8a4fd1"; // www/render2d.js METHOD_COLOURS.promp
  const without = await pixelsOf(PROMP);
  await page.check("#hw-overlay");
  let s = await hw();
  assert.ok(s.overlay.includes("promp"), `promp is overlaid (${s.overlay})`);
  assert.ok(s.overlay.includes("kmp") && s.metrics.some((m) => m.method === "kmp"), `kmp is overlaid and in the metrics (${s.overlay})`);
  assert.ok(!options.includes("kmp"), `kmp is not in the method list (${options})`);
  const row = s.metrics.find((m) => m.method === "promp");
  assert.ok(row, `the metrics include promp (${s.metrics.map((m) => m.method)})`);
  for (const key of ["viaErrorMean", "viaErrorMax", "shapeDistance", "jerk"]) assert.ok(Number.isFinite(row[key]), `promp's ${key} is a number (${row[key]})`);
  assert.ok(s.panels.metricsMethods.includes("promp"), "the metrics table has a promp row");
  const table = await page.textContent("#hw-metrics");
  assert.match(table, /promp/);
  const withOverlay = await pixelsOf(PROMP);
  assert.ok(withOverlay > without + 20, `the promp curve and key are drawn in promp's colour (${without} → ${withOverlay} pixels)`);
  // It follows the edits: a dragged via-point changes promp's trajectory and metrics too.
  const [sx, sy] = s.viaScreen[1];
  const box = await page.locator("#hw-canvas").boundingBox();
  await page.mouse.move(box.x + sx, box.y + sy);
  await page.mouse.down();
  for (let k = 1; k <= 6; k++) await page.mouse.move(box.x + sx + 5 * k, box.y + sy + 4 * k);
  await page.mouse.up();
  s = await hw();
  const moved = s.metrics.find((m) => m.method === "promp");
  assert.ok(moved, "promp stays in the metrics after a drag");
  assert.notDeepEqual([moved.shapeDistance, moved.jerk], [row.shapeDistance, row.jerk], "promp's metrics follow the moved via-point");
  await page.uncheck("#hw-overlay");
  await page.click("#hw-reset");
});

test("importing a file (JSON) fits its demos", async () => {
  const letter = JSON.parse(await readFile(join(ROOT, "data", "letters", "Z.json"), "utf8"));
  const doc = { name: "my-z", dt: null, demos: letter.demos.slice(0, 5) };
  await page.setInputFiles("#hw-file", { name: "my-z.json", mimeType: "application/json", buffer: Buffer.from(JSON.stringify(doc)) });
  await page.waitForFunction(() => window.mktState.handwriting.source === "my-z.json");
  const s = await hw();
  assert.equal(s.demoCount, 5);
  assert.equal(await visibleError("err-demos"), null);
});

test("a bad file shows an error beside the file control; the previous state stays; a good file recovers", async () => {
  await chooseLetter("W");
  const before = await hw();
  await page.setInputFiles("#hw-file", { name: "broken.json", mimeType: "application/json", buffer: Buffer.from('{"demos": [ {"x": [[1, 2], [3') });
  await page.waitForFunction(() => !document.getElementById("err-demos").hidden);
  const msg = await visibleError("err-demos");
  assert.match(msg, /broken\.json/, "the message names the file");
  const during = await hw();
  assert.equal(during.source, "letter W", "the letter stays loaded");
  assert.equal(during.k, before.k);
  assert.deepEqual(during.via, before.via, "the via-points are untouched");
  // Too few samples: a demo of one point.
  await page.setInputFiles("#hw-file", { name: "short.json", mimeType: "application/json", buffer: Buffer.from('{"demos": [{"x": [[1, 2]]}]}') });
  await page.waitForFunction(() => /short\.json/.test(document.getElementById("err-demos").textContent));
  assert.equal((await hw()).source, "letter W");
  await chooseLetter("V");
  assert.equal(await visibleError("err-demos"), null, "the error goes once a valid letter loads");
  await chooseLetter("W");
  assert.deepEqual(problems, [], "user errors are shown on the page, not as console errors");
});

test("drawing three demonstrations with the mouse and fitting them (DTW)", async () => {
  await page.click("#hw-draw");
  const box = await page.locator("#hw-canvas").boundingBox();
  for (let d = 0; d < 3; d++) {
    const x0 = box.x + 120 + 6 * d, y0 = box.y + 150 + 4 * d;
    await page.mouse.move(x0, y0);
    await page.mouse.down();
    // A "V": down-right then up-right, at a slightly different pace each time.
    const n = 30 + 8 * d;
    for (let k = 1; k <= n; k++) {
      const u = k / n;
      const x = x0 + 300 * u;
      const y = y0 + (u < 0.5 ? 2 * u : 2 - 2 * u) * 260;
      await page.mouse.move(x, y);
    }
    await page.mouse.up();
  }
  assert.equal((await hw()).strokes, 3);
  await page.click("#hw-fit-drawn");
  await page.waitForFunction(() => /drawn/.test(window.mktState.handwriting.source || ""));
  const s = await hw();
  assert.equal(s.demoCount, 3);
  assert.equal(s.dtw, true, "drawn demos are aligned by DTW");
  assert.equal(s.drawing, false);
  assert.ok(s.k >= 1);
  await chooseLetter("W");
});

test("K = auto fits in the worker: the current letter can be dragged while it runs", async () => {
  await chooseLetter("W");
  await page.selectOption("#hw-k", "auto");
  await page.waitForFunction(() => /^K = .* chosen by BIC/.test(document.getElementById("hw-model-info").textContent), null, { timeout: 60_000 });
  await chooseLetter("W");
  const before = await hw();
  const [sx, sy] = before.viaScreen[1];
  const box = await page.locator("#hw-canvas").boundingBox();
  // A workload that keeps the worker busy for seconds, however fast auto K gets: W's 13 demos,
  // each copied 12 times with a small distinct offset (156 demos × 200 samples, EM for
  // K = 2..15). The letter W stays in use (and draggable) until that fit arrives.
  const letter = JSON.parse(await readFile(join(ROOT, "data", "letters", "W.json"), "utf8"));
  const demos = [];
  for (let c = 0; c < 12; c++) {
    for (const [i, d] of letter.demos.entries()) {
      const ox = 0.3 * Math.sin(7 * c + i), oy = 0.3 * Math.cos(5 * c + 2 * i);
      demos.push({ t: d.t, x: d.x.map(([x, y]) => [x + ox, y + oy]) });
    }
  }
  const doc = { name: "many-w", dt: null, demos };
  const started = Date.now();
  await page.setInputFiles("#hw-file", { name: "many-w.json", mimeType: "application/json", buffer: Buffer.from(JSON.stringify(doc)) });
  await page.waitForFunction(() => /fitting/.test(document.getElementById("hw-model-info").textContent));
  // A short drag of via-point 1 while EM runs in the worker: on a blocked main thread these
  // events would only be handled once the fit was over. Each move is checked as it happens.
  await page.mouse.move(box.x + sx, box.y + sy);
  await page.mouse.down();
  let handledDuringFit = 0;
  let seen = before.dragTimesMs.length;
  for (let k = 1; k <= 8; k++) {
    await page.mouse.move(box.x + sx + 3 * k, box.y + sy + 2 * k);
    const now = await page.evaluate(() => ({
      fitting: /fitting/.test(document.getElementById("hw-model-info").textContent),
      updates: window.mktState.handwriting.dragTimesMs.length,
      source: window.mktState.handwriting.source,
      k: window.mktState.handwriting.k,
    }));
    if (now.fitting && now.updates > seen) {
      handledDuringFit++;
      assert.equal(now.source, "letter W", "the letter stays in use meanwhile");
      assert.equal(now.k, before.k, "the old model stays in use meanwhile");
    }
    seen = now.updates;
  }
  await page.mouse.up();
  const during = await page.evaluate(() => document.getElementById("hw-model-info").textContent);
  assert.match(during, /fitting/, "the fit is still running after the drag");
  assert.ok(handledDuringFit >= 1, `drag moves were handled during the fit (${handledDuringFit} of 8)`);
  await page.waitForFunction(() => window.mktState.handwriting.source === "many-w.json", null, { timeout: 120_000 });
  console.log(`# K = auto on 156 demos in the worker: ${Date.now() - started} ms from opening the file to its model`);
  const after = await hw();
  assert.equal(after.demoCount, demos.length);
  assert.ok(after.bic.length > 3 && after.bic.some((b) => b.k === after.k), "the worker's model arrived with its BIC report");
  await page.selectOption("#hw-k", "4");
  await page.waitForFunction(() => window.mktState.handwriting.k === 4);
  await chooseLetter("W");
});

test("the drag update time (median over many drags) is measured and printed", async (t) => {
  if (skipUnless(t, "transfer", "TransferSession")) return;
  await chooseLetter("W");
  const s = await hw();
  const [sx, sy] = s.viaScreen[1];
  const box = await page.locator("#hw-canvas").boundingBox();
  const start = s.dragTimesMs.length;
  await page.mouse.move(box.x + sx, box.y + sy);
  await page.mouse.down();
  for (let k = 0; k < 200; k++) {
    await page.mouse.move(box.x + sx + 30 * Math.sin(k / 10), box.y + sy + 30 * Math.cos(k / 13));
    if (k % 4 === 3) await page.evaluate(() => new Promise(requestAnimationFrame));
  }
  await page.mouse.up();
  const times = (await hw()).dragTimesMs.slice(start);
  assert.ok(times.length >= 20, `got ${times.length} drag updates`);
  console.log(`# drag update (setTarget, full result, every method compared, via-point errors, panels): median ${median(times).toFixed(3)} ms over ${times.length} updates, max ${Math.max(...times).toFixed(3)} ms`);
  await page.click("#hw-reset");
});

test("exports download non-empty, parseable files", async (t) => {
  if (skipUnless(t, "transfer", "TransferSession")) return;
  await chooseLetter("W");
  const kinds = [["model-json", "json"]];
  if (caps.trajectoryExport) kinds.push(["traj-csv", "csv"], ["traj-json", "json"]);
  if (caps.ur5Writing) kinds.push(["urscript", "script"], ["ros-json", "json"]);
  for (const [kind, type] of kinds) {
    const [dl] = await Promise.all([page.waitForEvent("download"), page.click(`#view-hw [data-export="${kind}"]`)]);
    const text = await readFile(await dl.path(), "utf8");
    assert.ok(text.length > 20, `${kind} is not empty`);
    if (type === "json") JSON.parse(text);
    if (type === "csv") {
      const lines = text.trim().split(/\r?\n/);
      assert.match(lines[0], /^t,x,y/);
      assert.ok(lines.slice(1).every((l) => l.split(",").length === 3 && l.split(",").every((v) => Number.isFinite(Number(v)))));
    }
    if (type === "script") assert.match(text, /servoj|movej/);
    // An export's warnings show under the buttons: a URScript program over 2000 lines says so.
    const note = await page.evaluate(() => { const e = document.getElementById("note-export-hw"); return e.hidden ? null : e.textContent; });
    const lines = text.split(/\r?\n/).filter((l, i, all) => i < all.length - 1 || l !== "").length;
    if (kind === "urscript" && lines > 2000) assert.match(note || "", new RegExp(`the URScript program has ${lines} lines, over 2000`), `note for ${lines} lines`);
    else assert.equal(note, null, `${kind}: no export warning (${lines} lines)`);
    if (kind === "urscript") t.diagnostic(`URScript: ${lines} lines, note: ${note ? "shown" : "none"}`);
  }
  t.diagnostic(`exported: ${kinds.map((k) => k[0]).join(", ")}`);
});

test("screenshots of the handwriting view are not blank (1280×800 and phone)", async () => {
  await chooseLetter("W");
  if (caps.transfer) {
    // The README's picture: W with its middle corner pulled down and the other methods overlaid.
    const s = await hw();
    const [sx, sy] = s.viaScreen[2];
    const box = await page.locator("#hw-canvas").boundingBox();
    await page.mouse.move(box.x + sx, box.y + sy);
    await page.mouse.down();
    for (let k = 1; k <= 10; k++) await page.mouse.move(box.x + sx + 3 * k, box.y + sy + 9 * k);
    await page.mouse.up();
    await page.check("#hw-overlay");
  }
  const shot = await screenshotColours(page, "handwriting-1280x800.png", browser.context);
  console.log(`# ${shot.path}: ${shot.colours} distinct colours`);
  assert.ok(shot.colours > 200, `screenshot has ${shot.colours} colours`);
  await updateDocs(shot.path, "screenshot-handwriting.png");
  if (caps.transfer) {
    await page.uncheck("#hw-overlay");
    await page.click("#hw-reset");
  }
  await checkOnPhone(server.url, "handwriting-phone.png");
});

test("the pick-and-place view animates the UR5 along its joint path", async (t) => {
  await page.click("#tab-pp");
  assert.equal((await state(page)).view, "pp");
  if (skipUnless(t, "ur5", "UR5 (ur5LinkFrames, ur5PickPlacePath, fitDemosToWorkspace)")) {
    await page.click("#tab-hw");
    return;
  }
  await page.waitForFunction(() => window.mktState.pickPlace.pathSamples > 0, null, { timeout: 30_000 });
  const s0 = await pp();
  assert.equal(s0.picks.length, 3);
  assert.equal(s0.places.length, 3);
  assert.equal(s0.method, "auto", "the default transfer");
  assert.equal(s0.pathFrom, "core", "the path comes from the core pipeline (planPickPlacePartial)");
  assert.ok((await wasmFetched()).includes("mkt_gmm_robot_bg.wasm"), "opening pick and place loads the robot module");
  await page.click("#pp-play");
  await page.waitForTimeout(700);
  const s1 = await pp();
  assert.ok(s1.time > 0, "time advances while playing");
  assert.ok(s1.frameUpdates > s0.frameUpdates + 5, "the arm is redrawn from WASM FK on each frame");
  assert.notDeepEqual(s1.q, s0.q, "the joints move");
  await page.click("#pp-play");
  assert.equal((await pp()).playing, false);
  await page.locator("#pp-scrub").fill("500");
  const s2 = await pp();
  assert.ok(Math.abs(s2.time - s2.duration / 2) < 0.05 * s2.duration + 0.05, "scrubbing seeks");
  await page.check("#pp-all");
  if (caps.transfer) assert.equal((await pp()).allPairs, 9, "every pick→place pair at once");
  else t.diagnostic("every-pair view needs the TransferSession binding; arm animation checked on the source motion");
  const shot = await screenshotColours(page, "pickplace-1280x800.png", browser.context);
  console.log(`# ${shot.path}: ${shot.colours} distinct colours`);
  assert.ok(shot.colours > 200);
  await updateDocs(shot.path, "screenshot-pickplace.png");
  await page.uncheck("#pp-all");
  for (const [kind, check] of [["urscript", (x) => assert.match(x, /servoj|movej/)], ["ros-json", (x) => assert.ok(JSON.parse(x).points?.length || JSON.parse(x).joint_names)], ["traj-csv", (x) => assert.match(x, /^t,x,y,z/)], ["model-json", (x) => assert.equal(JSON.parse(x).dimension, 3)]]) {
    const [dl] = await Promise.all([page.waitForEvent("download"), page.click(`#view-pp [data-export="${kind}"]`)]);
    const text = await readFile(await dl.path(), "utf8");
    assert.ok(text.length > 20, `${kind} is not empty`);
    check(text);
  }
  assert.deepEqual(problems, []);
  await page.click("#tab-hw");
});

test("the pick-and-place view on a phone-sized screen is drawn and fits the width", async (t) => {
  if (skipUnless(t, "ur5", "UR5")) return;
  await checkOnPhone(`${server.url}#pp`, "pickplace-phone.png", (p) =>
    p.waitForFunction(() => window.mktState.pickPlace.pathSamples > 0, null, { timeout: 30_000 }));
});

test("a place out of reach: the arm stays, the bad stretches are marked and listed in the app's words", async (t) => {
  await page.click("#tab-pp");
  if (skipUnless(t, "ur5", "UR5 bindings")) {
    await page.click("#tab-hw");
    return;
  }
  await page.waitForFunction(() => window.mktState.pickPlace.pathSamples > 0, null, { timeout: 30_000 });
  const box = await page.locator("#pp-canvas").boundingBox();
  const s0 = await pp();
  const [px, py] = s0.markerScreen.places[s0.pair[1]];
  // Drag the chosen place far out, beyond the arm's reach.
  await page.mouse.move(box.x + px, box.y + py);
  await page.mouse.down();
  for (let k = 1; k <= 10; k++) await page.mouse.move(box.x + px + 40 * k, box.y + py + 25 * k);
  await page.mouse.up();
  await page.waitForFunction(() => window.mktState.pickPlace.intervals.length > 0, null, { timeout: 30_000 });
  const s1 = await pp();
  assert.ok(s1.pathSamples > 0, "the feasible part is still there");
  assert.ok(s1.q && s1.q.every(Number.isFinite), "the arm is drawn");
  const warnings = await page.locator("#pp-warnings").innerText();
  assert.match(warnings, /cannot reach|too close|limit|too fast/);
  const err = await page.locator("#err-pp-task").innerText();
  assert.match(err, /cannot run this motion/);
  assert.doesNotMatch(err + warnings, /--|writing plane/);
  const shot = await screenshotColours(page, "pickplace-partial.png", browser.context);
  console.log(`# ${shot.path}: ${shot.colours} distinct colours`);
  await page.click("#tab-hw");
});
