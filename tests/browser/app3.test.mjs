// Browser app 3.0 (issue 26) in real headless Chromium: one test per defect the issue lists
// (numbered as there), each of which failed before its fix.
//
//   node --test tests/browser/app3.test.mjs     (needs pkg/ built: scripts/build-wasm.sh)
import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { readFile } from "node:fs/promises";
import { join } from "node:path";
import { openApp, launch, PHONE, openPage, waitReady, state, visibleText, median, diagonal, chooseLetter, chooseK, seeded, axeViolations, ROOT } from "./harness.mjs";

let server, browser, page, problems, close;

before(async () => {
  ({ server, browser, page, problems, close } = await openApp());
});

after(() => close?.());

const hw = async () => (await state(page)).handwriting;
const pp = async () => (await state(page)).pickPlace;
const frame = (p = page) => p.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));

/** Clicks the red line at the sample nearest time `t` (a new via-point there). */
async function clickLineAt(t) {
  const s = await hw();
  let j = 0;
  s.trajectory.t.forEach((u, i) => { if (Math.abs(u - t) < Math.abs(s.trajectory.t[j] - t)) j = i; });
  const [x, y] = s.trajectoryScreen[j];
  const box = await page.locator("#hw-canvas").boundingBox();
  const n = s.via.target.length;
  await page.mouse.click(box.x + x, box.y + y);
  await page.waitForFunction((m) => window.mktState.handwriting.via.target.length === m + 1, n);
}

/** The β plot and the knowledge table describe the same mixture (the result's, split components included). */
function assertBetaMatchesKnowledge(s, label) {
  const p = s.panels;
  assert.equal(p.betaComponents, p.knowledgeRows, `${label}: one β curve per knowledge row (${p.betaComponents} vs ${p.knowledgeRows})`);
  assert.equal(p.knowledgeRows, s.k + p.splitComponents, `${label}: K + splits rows`);
}

async function toPickPlace(p = page) {
  await p.click("#tab-pp");
  await p.waitForFunction(() => window.mktState.pickPlace.pathSamples > 0, null, { timeout: 60_000 });
}

test("1. β after a component split: K + the added pieces' curves, as the knowledge table's rows", async () => {
  await chooseLetter(page, "W");
  let s = await hw();
  assert.equal(s.k, 4);
  await clickLineAt((s.via.times[2] + s.via.times[3]) / 2);
  s = await hw();
  assert.ok(s.panels.splitComponents >= 1, `the added via-point splits a component (${s.warningTexts.join(" | ")})`);
  assertBetaMatchesKnowledge(s, "W, via-point added between 3 and 4");
  // W at K = 12 after Reset.
  assert.equal(await chooseK(page, 12), null);
  await page.click("#hw-reset");
  await frame();
  s = await hw();
  assertBetaMatchesKnowledge(s, "W, K = 12, Reset");
  await chooseK(page, 4);
  await chooseLetter(page, "W");
});

test("2. a drag held across a background fit ends when the new model arrives; the new model is untouched", async (t) => {
  await chooseLetter(page, "W");
  const letter = JSON.parse(await readFile(join(ROOT, "data", "letters", "W.json"), "utf8"));
  const rnd = seeded(26);
  // 156 demos (W's 13, twelve times, jittered): a K = auto fit that takes seconds, in the worker.
  const demos = [];
  for (let r = 0; r < 12; r++) for (const d of letter.demos) demos.push({ t: d.t, x: d.x.map(([x, y]) => [x + (rnd() - 0.5) * 0.4, y + (rnd() - 0.5) * 0.4]) });
  const doc = { name: "w156", dt: null, demos };
  const s0 = await hw();
  const [sx, sy] = s0.viaScreen[1];
  const box = await page.locator("#hw-canvas").boundingBox();
  await page.mouse.move(box.x + sx, box.y + sy);
  await page.mouse.down();
  await page.mouse.move(box.x + sx + 5, box.y + sy + 5);
  assert.equal((await hw()).selected, 1, "via-point 2 is held");
  await page.setInputFiles("#hw-file", { name: "w156.json", mimeType: "application/json", buffer: Buffer.from(JSON.stringify(doc)) });
  const t0 = Date.now();
  let k = 0;
  while ((await hw()).source !== "w156.json") {
    assert.ok(Date.now() - t0 < 90_000, "the 156-demo fit arrives");
    k++;
    await page.mouse.move(box.x + sx + 5 + 40 * Math.sin(k / 5), box.y + sy + 5 + 30 * Math.cos(k / 7));
  }
  t.diagnostic(`fit arrived after ${Date.now() - t0} ms and ${k} pointer moves during it`);
  // The pointer keeps moving after the new model came.
  for (let j = 0; j < 10; j++) await page.mouse.move(box.x + sx + 60 + j, box.y + sy + 40 - j);
  await frame();
  const s = await hw();
  assert.equal(s.demoCount, 156);
  const size = diagonal(s.trajectory.x);
  s.via.target.forEach((p, i) => assert.ok(Math.hypot(p[0] - s.via.source[i][0], p[1] - s.via.source[i][1]) < 1e-9 * size, `new model's via-point ${i + 1} is on its source (not moved by the old drag)`));
  assert.equal(s.dragging, false, "the drag ended with its model");
  await page.mouse.up();
  await chooseLetter(page, "W");
});

/** A download's text from clicking `selector`. */
async function downloadText(p, selector) {
  const [dl] = await Promise.all([p.waitForEvent("download"), p.click(selector)]);
  return readFile(await dl.path(), "utf8");
}

test("3. robot export from the page: a decimated movel URScript by default, under 2 000 lines; the servoj stream on request", async (t) => {
  await toPickPlace();
  assert.deepEqual((await pp()).pair, [1, 1], "P2 → L2");
  const rows = [];
  for (const robot of ["ur5", "ur5e"]) {
    await page.selectOption("#pp-robot", robot);
    await page.waitForFunction((r) => window.mktState.pickPlace.pathOptions?.robot === r, robot);
    await page.selectOption("#pp-ur-mode", "tolerance");
    const movel = await downloadText(page, '#view-pp [data-export="urscript"]');
    const nMovel = movel.split("\n").length;
    assert.match(movel, /movel\(/, `${robot}: a movel program`);
    assert.ok(nMovel < 2000, `${robot}: ${nMovel} lines with the default tolerance`);
    assert.equal(await visibleText(page, "err-export-pp"), null);
    await page.selectOption("#pp-ur-mode", "servoj");
    const servo = await downloadText(page, '#view-pp [data-export="urscript"]');
    const nServo = servo.split("\n").length;
    assert.match(servo, /servoj\(/, `${robot}: the servoj stream`);
    await page.selectOption("#pp-ur-mode", "waypoints");
    await page.fill("#pp-ur-value", "50");
    await page.dispatchEvent("#pp-ur-value", "change");
    const fifty = await downloadText(page, '#view-pp [data-export="urscript"]');
    const targets = (fifty.match(/movel\(/g) || []).length;
    assert.ok(targets <= 50 && targets >= 2, `${robot}: at most 50 movel targets (${targets})`);
    // A bad value is named, and nothing is downloaded.
    await page.fill("#pp-ur-value", "1");
    await page.dispatchEvent("#pp-ur-value", "change");
    await page.click('#view-pp [data-export="urscript"]');
    assert.match((await visibleText(page, "err-export-pp")) || "", /URScript targets: "1"/);
    await page.selectOption("#pp-ur-mode", "tolerance");
    rows.push(`${robot}: movel ${nMovel} lines, servoj ${nServo} lines, 50 targets → ${targets} movel`);
  }
  await page.selectOption("#pp-robot", "ur5");
  for (const r of rows) t.diagnostic(r);
  // The handwriting view has the same control.
  await page.click("#tab-hw");
  const hwText = await downloadText(page, '#view-hw [data-export="urscript"]');
  assert.match(hwText, /movel\(/);
  assert.ok(hwText.split("\n").length < 2000, `handwriting: ${hwText.split("\n").length} lines`);
});

test("4. paper-figure presets: every via-point and curve in view; the scaled C is what its line says", async (t) => {
  for (const id of ["fig12-1", "fig12-3", "fig14-1", "fig14-3", "fig3-d"]) {
    const n = (await state(page)).figureReady;
    await page.selectOption("#hw-figure", id);
    await page.waitForFunction((m) => window.mktState.figureReady > m, n);
    await frame();
    const s = await hw();
    const box = await page.locator("#hw-canvas").boundingBox();
    const inside = ([x, y]) => x >= 4 && y >= 4 && x <= box.width - 4 && y <= box.height - 4;
    s.viaScreen.forEach((p, i) => assert.ok(inside(p), `${id}: via-point ${i + 1} on the canvas (${p.map((v) => v.toFixed(0))} in ${box.width.toFixed(0)}×${box.height.toFixed(0)})`));
    assert.ok(s.trajectoryScreen.every(inside), `${id}: the whole target curve on the canvas`);
    if (id === "fig14-1") {
      const info = await page.textContent("#hw-figure-info");
      const ext = (x) => { const xs = x.filter((_, i) => i % 2 === 0), ys = x.filter((_, i) => i % 2 === 1); return [Math.max(...xs) - Math.min(...xs), Math.max(...ys) - Math.min(...ys)]; };
      const [tw, th] = ext(s.trajectory.x);
      const [sw, sh] = ext(s.sourceTrajectory);
      const wide = tw / sw, tall = th / sh;
      t.diagnostic(`${id} (${s.method}): ${wide.toFixed(3)}× as wide, ${tall.toFixed(3)}× as tall; "${info}"`);
      // The line states the factors it draws, to two digits.
      assert.ok(info.includes(`${wide.toFixed(2)}× as wide`) || (Math.abs(wide - 1.5) < 0.05 && /1\.5× (larger|as large)/.test(info)), `${id}: the width factor ${wide.toFixed(2)} is what the line says`);
      assert.ok(info.includes(`${tall.toFixed(2)}× as tall`) || (Math.abs(tall - 1.5) < 0.05 && /1\.5× (larger|as large)/.test(info)), `${id}: the height factor ${tall.toFixed(2)} is what the line says`);
    }
  }
  await page.selectOption("#hw-figure", "");
  await page.selectOption("#hw-method", "auto");
  await chooseLetter(page, "W");
});

/** The colour of the canvas pixel at CSS (x, y), as [r, g, b]. */
const pixel = (x, y) => page.evaluate(([px, py]) => {
  const src = document.getElementById("hw-canvas");
  const d = window.devicePixelRatio || 1;
  const c = document.createElement("canvas");
  c.width = c.height = 1;
  const ctx = c.getContext("2d", { willReadFrequently: true });
  ctx.drawImage(src, Math.round(px * d), Math.round(py * d), 1, 1, 0, 0, 1, 1);
  return Array.from(ctx.getImageData(0, 0, 1, 1).data.slice(0, 3));
}, [x, y]);
const dist = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);

test("5. the overlay key shows the colours the curves are drawn in; no overlay curve is the main curve's red", async (t) => {
  await chooseLetter(page, "W");
  await page.check("#hw-overlay");
  await frame();
  for (const method of ["auto", "mkt"]) {
    await page.selectOption("#hw-method", method);
    await frame();
    const s = await hw();
    const methods = [s.method, ...s.overlay];
    const bars = await page.evaluate(async (n) => { const R = await import("/render2d.js"); const c = document.getElementById("hw-canvas"); return Array.from({ length: n }, (_, i) => R.methodKeyBar(c, n, i)); }, methods.length);
    const keyColours = [];
    for (const [x, y] of bars) keyColours.push(await pixel(x, y));
    // The main curve's colour where it runs alone: a sample away from via-points.
    const main = [];
    for (const j of [30, 70, 130, 170]) main.push(await pixel(...s.trajectoryScreen[j]));
    const mainColour = main.sort((a, b) => dist(a, keyColours[0]) - dist(b, keyColours[0]))[0];
    t.diagnostic(`${method}: key ${methods.map((m, i) => `${m} rgb(${keyColours[i]})`).join(", ")}; main curve rgb(${mainColour})`);
    assert.ok(dist(mainColour, keyColours[0]) < 40, `${method}: the key's first entry is the main curve's colour`);
    for (let i = 1; i < methods.length; i++) {
      assert.ok(dist(keyColours[i], keyColours[0]) > 60, `${method}: ${methods[i]}'s key colour differs from the main curve's`);
      for (let j = 1; j < i; j++) assert.ok(dist(keyColours[i], keyColours[j]) > 60, `${methods[i]} and ${methods[j]} differ`);
    }
  }
  await page.uncheck("#hw-overlay");
  await page.selectOption("#hw-method", "auto");
});

/** WCAG contrast of an element's text against its own background. */
const contrastOf = (p, selector) => p.evaluate((sel) => {
  const lum = (css) => {
    const [r, g, b] = css.match(/[\d.]+/g).slice(0, 3).map((v) => { const c = Number(v) / 255; return c <= 0.04045 ? c / 12.92 : ((c + 0.055) / 1.055) ** 2.4; });
    return 0.2126 * r + 0.7152 * g + 0.0722 * b;
  };
  const st = getComputedStyle(document.querySelector(sel));
  const [l1, l2] = [lum(st.color), lum(st.backgroundColor)].sort((a, b) => b - a);
  return (l1 + 0.05) / (l2 + 0.05);
}, selector);

test("6. “Stop drawing” under the pointer right after the click keeps 4.5:1", async () => {
  await page.click("#hw-draw");
  assert.equal(await page.textContent("#hw-draw"), "Stop drawing");
  const ratio = await contrastOf(page, "#hw-draw");
  assert.ok(ratio >= 4.5, `contrast ${ratio.toFixed(2)}:1 while hovered and pressed`);
  const v = await axeViolations(page, { include: "#hw-draw" });
  assert.deepEqual(v, [], JSON.stringify(v));
  await page.click("#hw-draw");
});

/** Two fingers moving apart (`spread` > 1) or together, by CDP touch events. */
async function pinch(p, selector, spread) {
  const box = await p.locator(selector).boundingBox();
  const cx = box.x + box.width / 2, cy = box.y + box.height / 2;
  const cdp = await p.context().newCDPSession(p);
  const at = (d) => [{ x: cx - d, y: cy, id: 1 }, { x: cx + d, y: cy, id: 2 }];
  await cdp.send("Input.dispatchTouchEvent", { type: "touchStart", touchPoints: at(30) });
  for (let k = 1; k <= 10; k++) await cdp.send("Input.dispatchTouchEvent", { type: "touchMove", touchPoints: at(30 * (1 + ((spread - 1) * k) / 10)) });
  await cdp.send("Input.dispatchTouchEvent", { type: "touchEnd", touchPoints: [] });
  await cdp.detach();
  await frame(p);
}

test("7. phones: the status line shows, pinch zooms both canvases, the 3D view has zoom buttons", async () => {
  const phone = await launch(PHONE);
  try {
    const { page: p, problems: pr } = await openPage(phone.context, server.url);
    await waitReady(p);
    await p.tap("#copy-link");
    await p.waitForFunction(() => /link/.test(document.getElementById("status").textContent));
    const r = await p.locator("#status").boundingBox();
    assert.ok(r && r.height >= 10 && r.width >= 100 && r.y + r.height <= 844 && r.x >= 0, `the status line is visible: ${JSON.stringify(r)}`);
    const z0 = (await state(p)).handwriting.zoom.z;
    await pinch(p, "#hw-canvas", 2);
    const z1 = (await state(p)).handwriting.zoom.z;
    assert.ok(z1 > 1.5 * z0, `pinch zooms the handwriting canvas (${z0} → ${z1})`);
    await toPickPlace(p);
    const d0 = (await state(p)).pickPlace.cameraDistance;
    await pinch(p, "#pp-canvas", 2);
    const d1 = (await state(p)).pickPlace.cameraDistance;
    assert.ok(d1 < 0.75 * d0, `pinch zooms the 3D view (${d0} → ${d1})`);
    await p.tap("#pp-zoom-out");
    const d2 = (await state(p)).pickPlace.cameraDistance;
    assert.ok(d2 > d1, `the zoom-out button (${d1} → ${d2})`);
    await p.tap("#pp-zoom-in");
    assert.ok((await state(p)).pickPlace.cameraDistance < d2, "the zoom-in button");
    for (const id of ["#pp-zoom-in", "#pp-zoom-out"]) {
      const b = await p.locator(id).boundingBox();
      assert.ok(b.width >= 44 && b.height >= 44, `${id}: a 44 px touch target`);
    }
    assert.deepEqual(pr, []);
  } finally {
    await phone.close();
  }
});

test("8. a link to an opened file, opened in another browser, says so and keeps the URL", async () => {
  const letter = JSON.parse(await readFile(join(ROOT, "data", "letters", "Z.json"), "utf8"));
  const doc = { name: "my-z", dt: null, demos: letter.demos.slice(0, 5) };
  await page.setInputFiles("#hw-file", { name: "my-z.json", mimeType: "application/json", buffer: Buffer.from(JSON.stringify(doc)) });
  await page.waitForFunction(() => window.mktState.handwriting.source === "my-z.json" && /file=my-z\.json/.test(location.hash) && /via=/.test(location.hash));
  const url = await page.evaluate(() => location.href);
  const fresh = await launch();
  try {
    const { page: p } = await openPage(fresh.context, url);
    await waitReady(p);
    await p.waitForTimeout(600); // past the coalesced URL write
    assert.equal(await p.evaluate(() => location.href), url, "the link stays in the address bar");
    const msg = await visibleText(p, "err-demos");
    assert.match(msg || "", /my-z\.json/, `the page says which file is missing: ${msg}`);
    assert.match(msg || "", /Open file/, "and how to get it");
    assert.match(await p.textContent("#status"), /my-z\.json/);
    assert.equal((await state(p)).handwriting.source, "letter W");
    // An edit makes the page's own state the URL again.
    await p.selectOption("#hw-method", "direct");
    await p.waitForFunction(() => /letter=W/.test(location.hash) && /method=direct/.test(location.hash));
  } finally {
    await fresh.close();
  }
  await chooseLetter(page, "W");
});

test("9. warnings count via-points, segments and components from 1, as the page does", async () => {
  await chooseLetter(page, "W");
  let s = await hw();
  await clickLineAt((s.via.times[2] + s.via.times[3]) / 2);
  s = await hw();
  // The core's structured warnings for this very task, from the package itself (a transfer of
  // the same model, via-points and method), as the truth to number against.
  const core = await page.evaluate(async ({ times, target, method }) => {
    const { initEngine } = await import("/engine.js");
    const E = await initEngine();
    const demos = E.importDemos("W.json", new Uint8Array(await (await fetch("/data/letters/W.json")).arrayBuffer()));
    const fit = E.fit(demos, { k: 4, samples: 200 });
    const session = E.session(fit, { method, sourceVia: E.sourceAt(fit, times), sourceViaTimes: times });
    target.forEach((p, i) => session.setTarget(i, p));
    return session.result().warnings;
  }, { times: s.via.times, target: s.via.target, method: s.method });
  const raw = core.filter((w) => w.segment !== undefined);
  assert.ok(raw.length >= 1, "a warning about a segment");
  for (const w of raw) {
    // Each segment warning (a split, a refinement) as the page shows it: its segment and
    // component counted from 1.
    const named = `segment ${w.segment + 1} (via-points ${w.segment + 1}–${w.segment + 2})`;
    const component = w.component === undefined ? "" : `source component ${w.component + 1}`;
    const text = s.warningTexts.find((x) => x.includes(named) && x.includes(component));
    assert.ok(text, `a warning text names ${named} and "${component}" (core segment ${w.segment}): ${JSON.stringify(s.warningTexts)}`);
    // The segment named lies next to the via-point just added (numbered as on the canvas).
    assert.ok([w.segment + 1, w.segment + 2].includes(s.selected + 1), `the segment touches the added via-point ${s.selected + 1}`);
  }
  await chooseLetter(page, "W");
});

test("10. the robot-path settings survive a reload and travel in links", async () => {
  await toPickPlace();
  await page.selectOption("#pp-timing", "duration");
  await page.fill("#pp-timing-value", "21.73");
  await page.dispatchEvent("#pp-timing-value", "change");
  await page.fill("#pp-dwell", "1.2");
  await page.dispatchEvent("#pp-dwell", "change");
  await page.selectOption("#pp-branch", "3");
  await page.waitForFunction(() => /path=3,duration,21\.73,1\.2/.test(location.hash), null, { timeout: 10_000 }).catch(() => {});
  const want = (await pp()).pathSettings;
  const wantDuration = (await pp()).duration;
  await page.reload();
  await waitReady(page);
  await page.waitForFunction(() => window.mktState.pickPlace.pathSamples > 0, null, { timeout: 60_000 });
  const got = await pp();
  assert.deepEqual(got.pathSettings, want, "the controls after a reload");
  assert.equal(got.pathOptions.dwell, 1.2);
  assert.equal(got.pathOptions.duration, 21.73);
  assert.ok(Math.abs(got.duration - wantDuration) < 1e-6, `the same path duration (${got.duration} vs ${wantDuration})`);
  const url = await page.evaluate(() => location.href);
  const fresh = await launch();
  try {
    const { page: p } = await openPage(fresh.context, url);
    await waitReady(p);
    await p.waitForFunction(() => window.mktState.pickPlace.pathSamples > 0, null, { timeout: 60_000 });
    assert.deepEqual((await state(p)).pickPlace.pathSettings, want, "the controls from a link");
  } finally {
    await fresh.close();
  }
  await page.selectOption("#pp-branch", "auto");
  await page.selectOption("#pp-timing", "speed");
  await page.fill("#pp-dwell", "0.5");
  await page.dispatchEvent("#pp-dwell", "change");
  await page.click("#tab-hw");
});

test("11. a location below the table: the error names the point and marks its input; the path stays", async () => {
  await toPickPlace();
  const before_ = await pp();
  const input = '#pp-locations input[data-kind="pick"][data-index="1"][data-axis="2"]';
  await page.fill(input, "-0.2");
  await page.dispatchEvent(input, "change");
  const msg = (await visibleText(page, "err-pp-loc")) || (await visibleText(page, "err-pp-task")) || "";
  assert.match(msg, /P2/, `the error names the point: ${msg}`);
  assert.match(msg, /below the table/);
  assert.equal(await page.evaluate((sel) => document.querySelector(sel).classList.contains("bad"), input), true, "the input is marked");
  const after_ = await pp();
  assert.deepEqual(after_.picks, before_.picks, "the locations stay");
  assert.equal(after_.pathSamples, before_.pathSamples, "the path stays");
  await page.fill(input, String(before_.picks[1][2]));
  await page.dispatchEvent(input, "change");
  await page.click("#tab-hw");
});

test("12. the µs column is the median of several timed runs", async (t) => {
  await chooseLetter(page, "W");
  await page.waitForFunction(() => window.mktState.handwriting.timing, null, { timeout: 20_000 });
  const s = await hw();
  const cells = await page.evaluate(() => Object.fromEntries([...document.querySelectorAll("#hw-metrics tbody tr")].map((r) => [r.firstElementChild.textContent, r.lastElementChild.textContent])));
  for (const [method, tm] of Object.entries(s.timing)) {
    if (tm.single) continue;
    assert.ok(tm.runs.length >= 5, `${method}: ${tm.runs.length} runs`);
    assert.equal(tm.median, median(tm.runs), `${method}: the median of its runs`);
    assert.equal(cells[method], String(Math.round(tm.median)), `${method}: the table shows the median`);
    const spread = Math.max(...tm.runs) / Math.min(...tm.runs);
    t.diagnostic(`${method}: median ${tm.median.toFixed(1)} µs, runs ${tm.runs.map((v) => v.toFixed(0)).join(" ")} (max/min ${spread.toFixed(2)})`);
  }
});

test("13. Undo after a K change brings back that K with its via-points", async () => {
  await chooseLetter(page, "W");
  const s4 = await hw();
  assert.equal(s4.k, 4);
  assert.equal(await chooseK(page, 7), null);
  const s7 = await hw();
  assert.equal(s7.k, 7);
  await page.click("#hw-undo");
  await page.waitForFunction(() => window.mktState.handwriting.k === 4 && /^K = 4/.test(document.getElementById("hw-model-info").textContent));
  let s = await hw();
  assert.equal(s.kSetting, 4);
  assert.equal(await page.inputValue("#hw-k"), "4");
  assert.deepEqual(s.via.target, s4.via.target, "K = 4's via-points");
  assert.equal(s.panels.knowledgeRows, 4 + s.panels.splitComponents);
  await page.click("#hw-redo");
  await page.waitForFunction(() => window.mktState.handwriting.k === 7);
  s = await hw();
  assert.equal(await page.inputValue("#hw-k"), "7");
  assert.equal(s.via.target.length, s7.via.target.length);
  await chooseK(page, 4);
  await chooseLetter(page, "W");
});

test("14a. a link with k=99 is clamped to the list and says so", async () => {
  const fresh = await launch();
  try {
    const { page: p } = await openPage(fresh.context, `${server.url}#hw?letter=C&k=99&method=auto`);
    await waitReady(p);
    const s = (await state(p)).handwriting;
    assert.equal(s.k, 12);
    assert.equal(await p.inputValue("#hw-k"), "12", "the K list shows the K in use");
    assert.match(await p.textContent("#status"), /K = 99 is not offered/);
  } finally {
    await fresh.close();
  }
});

test("14b. a 2-sample single-demo file warns that K is far above what the samples carry", async () => {
  const doc = { name: "tiny", dt: null, demos: [{ t: [0, 1], x: [[0, 0], [1, 1]] }] };
  await page.setInputFiles("#hw-file", { name: "tiny.json", mimeType: "application/json", buffer: Buffer.from(JSON.stringify(doc)) });
  await page.waitForFunction(() => window.mktState.handwriting.source === "tiny.json" || !document.getElementById("err-demos").hidden, null, { timeout: 60_000 });
  const s = await hw();
  if (s.source === "tiny.json") {
    assert.match(await page.textContent("#hw-warnings"), /fewer than 5 samples per component/, `K = ${s.k} on 2 samples is flagged`);
  } else {
    assert.match(await page.textContent("#err-demos"), /tiny\.json/);
  }
  await chooseLetter(page, "W");
});

test("14c. help without a mouse: header help on focus and tap; the keyboard adds a via-point", async () => {
  await chooseLetter(page, "W");
  const abbr = page.locator("#hw-metrics thead abbr").first();
  await abbr.focus();
  const title = await abbr.evaluate((a) => a.dataset.tip || a.title);
  assert.ok(title.length > 10);
  assert.equal(await page.isVisible("#help-tip"), true, "focus shows the header's help");
  assert.equal(await page.textContent("#help-tip"), title);
  await page.keyboard.press("Escape");
  assert.equal(await page.isVisible("#help-tip"), false);
  // The method's help is on the page, under the list.
  assert.match(await page.textContent("#hw-method-help"), /rotated, scaled or mirrored/);
  // Keyboard: focus the canvas, Tab to a via-point, Insert adds one after it.
  const n = (await hw()).via.target.length;
  await page.focus("#hw-canvas");
  await page.keyboard.press("Tab");
  await page.keyboard.press("Insert");
  await page.waitForFunction((m) => window.mktState.handwriting.via.target.length === m + 1, n);
  assert.equal((await hw()).selected, 1, "the new via-point follows the selected one");
  await chooseLetter(page, "W");
});

test("14d. touch: a tap shows a header's help", async () => {
  const phone = await launch(PHONE);
  try {
    const { page: p } = await openPage(phone.context, server.url);
    await waitReady(p);
    const abbr = p.locator("#hw-knowledge thead abbr").nth(2);
    await abbr.scrollIntoViewIfNeeded();
    await abbr.tap();
    assert.equal(await p.isVisible("#help-tip"), true);
    assert.match(await p.textContent("#help-tip"), /correlation/);
  } finally {
    await phone.close();
  }
});

test("14e. at 860 px wide the canvas keeps most of the width; no empty header cell; pick and place markers apart", async (t) => {
  const mid = await launch({ viewport: { width: 860, height: 800 } });
  try {
    const { page: p } = await openPage(mid.context, server.url);
    await waitReady(p);
    const w = (await p.locator("#hw-canvas").boundingBox()).width;
    t.diagnostic(`canvas ${w.toFixed(0)} px wide at 860 px`);
    assert.ok(w >= 500, `canvas ${w} px`);
  } finally {
    await mid.close();
  }
  await toPickPlace();
  const empty = await page.evaluate(() => [...document.querySelectorAll("#pp-locations th")].filter((th) => !th.textContent.trim()).length);
  assert.equal(empty, 0, "every header cell of #pp-locations has text");
  for (const viewport of [{ width: 1280, height: 800 }, { width: 390, height: 844 }]) {
    const b = await launch({ viewport, hasTouch: viewport.width < 800, isMobile: viewport.width < 800 });
    try {
      const { page: p } = await openPage(b.context, server.url);
      await waitReady(p);
      await toPickPlace(p);
      const m = (await state(p)).pickPlace.markerScreen;
      const all = [...m.picks, ...m.places];
      let least = Infinity;
      for (let i = 0; i < all.length; i++) for (let j = i + 1; j < all.length; j++) least = Math.min(least, Math.hypot(all[i][0] - all[j][0], all[i][1] - all[j][1]));
      t.diagnostic(`${viewport.width} px: markers at least ${least.toFixed(1)} px apart`);
      assert.ok(least >= 44, `two 22 px touch radii do not overlap (${least.toFixed(1)} px)`);
      const box = await p.locator("#pp-canvas").boundingBox();
      assert.ok(all.every(([x, y]) => x >= 0 && y >= 0 && x <= box.width && y <= box.height), "every marker on the canvas");
    } finally {
      await b.close();
    }
  }
  await page.click("#tab-hw");
});

test("axe-core: 0 violations in both views, hovered and pressed states included", async (t) => {
  await chooseLetter(page, "W");
  const check = async (label) => {
    const v = await axeViolations(page);
    t.diagnostic(`${label}: ${v.length} violations`);
    assert.deepEqual(v, [], `${label}: ${JSON.stringify(v, null, 1)}`);
  };
  await page.check("#hw-overlay");
  await check("handwriting");
  for (const id of ["#hw-reset", "#hw-open", "#tab-pp", "#copy-link", '#view-hw [data-export="urscript"]']) {
    await page.hover(id);
    await check(`handwriting, ${id} hovered`);
  }
  await page.click("#hw-draw");
  await check("handwriting, Draw pressed and hovered");
  await page.mouse.move(5, 300);
  await check("handwriting, Draw pressed");
  await page.click("#hw-draw");
  await page.uncheck("#hw-overlay");
  await page.focus("#hw-metrics thead abbr");
  await check("handwriting, a header's help shown");
  await toPickPlace();
  await check("pick and place");
  await page.click("#pp-play");
  await check("pick and place, Play pressed and hovered");
  await page.click("#pp-play");
  for (const id of ["#pp-zoom-in", "#pp-up", "#tab-hw", '#view-pp [data-export="urscript"]']) {
    await page.hover(id);
    await check(`pick and place, ${id} hovered`);
  }
  await page.click("#tab-hw");
});

test("no console errors or warnings over the whole run", () => {
  assert.deepEqual(problems, []);
});
