// Browser app 2.0 (issue 14) in real headless Chromium: state kept across reloads and links,
// Back/Forward, consistent panels after a refused K, the live overlay while dragging, keyboard
// editing, contrast (axe-core), phone touch targets, and via-points added anywhere on the line.
//
//   node --test tests/browser/     (needs pkg/ built: scripts/build-wasm.sh)
import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { readFile } from "node:fs/promises";
import { join } from "node:path";
import { openApp, launch, PHONE, openPage, waitReady, state, visibleText, canvasColours as canvasColoursOf, withCanvasPixels, median, nearestSampleDistance, diagonal, chooseLetter, chooseK, seeded, axeViolations, ROOT } from "./harness.mjs";

let server, browser, page, problems, close;

before(async () => {
  ({ server, browser, page, problems, close } = await openApp());
});

after(() => close?.());

const hw = async () => (await state(page)).handwriting;
const visibleError = (id) => visibleText(page, id);
const canvasBox = () => page.locator("#hw-canvas").boundingBox();

/** Drags via-point `i` by (dx, dy) CSS pixels in `steps` mouse moves; `during` runs before release. */
async function dragVia(i, dx, dy, { steps = 10, during } = {}) {
  const s = await hw();
  const [sx, sy] = s.viaScreen[i];
  const box = await canvasBox();
  await page.mouse.move(box.x + sx, box.y + sy);
  await page.mouse.down();
  for (let k = 1; k <= steps; k++) {
    await page.mouse.move(box.x + sx + (dx * k) / steps, box.y + sy + (dy * k) / steps);
  }
  await page.evaluate(() => new Promise(requestAnimationFrame));
  const result = during ? await during() : undefined;
  await page.mouse.up();
  return result;
}

/** Every panel describes the model in use: K, β, knowledge, curve and K list agree. */
function assertPanelsConsistent(s, kValue, label) {
  const p = s.panels;
  assert.ok(p, `${label}: panels drawn`);
  assert.equal(p.fitK, s.k, `${label}: panels drawn from the model in use`);
  assert.equal(p.betaComponents, s.k + p.splitComponents, `${label}: β plot has one curve per component of the transferred mixture`);
  // One knowledge row per component of the mixture transferred: the model's K, plus one per
  // component the core split for a segment that held none (each split is a listed warning).
  assert.equal(p.knowledgeRows, s.k + p.splitComponents, `${label}: one knowledge row per component (K = ${s.k}, ${p.splitComponents} split)`);
  if (p.splits) assert.equal(s.warningTexts.filter((w) => /was split into \d+ pieces/.test(w)).length, p.splits, `${label}: each split is listed in the warnings`);
  assert.equal(p.resultK, s.k, `${label}: the shown result comes from this model`);
  assert.ok(Math.abs(p.betaTimeEnd - p.trajectoryTimeEnd) < 1e-9, `${label}: β plot spans the trajectory's time (${p.betaTimeEnd} vs ${p.trajectoryTimeEnd})`);
  assert.equal(s.knowledgeRows, p.knowledgeRows);
  assert.equal(kValue, String(s.kSetting), `${label}: the K list shows the K in use`);
}

test("a reload restores the letter, K, method and edited via-points (URL and localStorage)", async () => {
  await chooseLetter(page, "C");
  assert.equal(await chooseK(page, 5), null);
  await page.selectOption("#hw-method", "direct");
  // The URL is written after the drag (coalesced, never during one): wait for a hash that is
  // not the one before the drag, so it holds the moved via-point (a reload before that write
  // would restore the older hash).
  const preDrag = await page.evaluate(() => location.hash);
  await dragVia(1, -30, 25);
  await page.waitForFunction((pre) => location.hash !== pre && /via=/.test(location.hash) && /method=direct/.test(location.hash), preDrag);
  const before_ = await hw();
  const hash = await page.evaluate(() => location.hash);
  assert.match(hash, /letter=C/);
  assert.match(hash, /k=5/);
  await page.reload();
  await waitReady(page);
  let s = await hw();
  assert.equal(s.source, "letter C");
  assert.equal(s.kSetting, 5);
  assert.equal(s.k, 5);
  assert.equal(s.method, "direct");
  assert.equal(await page.inputValue("#hw-method"), "direct");
  assert.equal(s.via.target.length, before_.via.target.length);
  const scale = diagonal(before_.trajectory.x);
  s.via.target.forEach((p, i) => assert.ok(Math.hypot(p[0] - before_.via.target[i][0], p[1] - before_.via.target[i][1]) < 1e-4 * scale, `via-point ${i} restored`));
  // Without a hash, the last visit's state comes back from localStorage.
  await page.goto(server.url);
  await waitReady(page);
  s = await hw();
  assert.equal(s.source, "letter C");
  assert.equal(s.method, "direct");
  assert.equal(s.k, 5);
  await page.selectOption("#hw-method", "mkt");
  await chooseLetter(page, "W");
  assert.deepEqual(problems, []);
});

test("a link typed or pasted into the open tab is applied (letter and K), not overwritten", async () => {
  await chooseLetter(page, "W");
  await page.waitForFunction(() => /letter=W/.test(location.hash));
  const linked = (await page.evaluate(() => location.hash)).replace(/letter=W/, "letter=C").replace(/([?&])k=[^&]*/, "$1k=4");
  await page.evaluate((h) => {
    location.hash = h;
  }, linked);
  await page.waitForFunction(() => /letter=C/.test(location.hash) && /k=4/.test(location.hash));
  await page
    .waitForFunction(() => window.mktState?.handwriting?.source === "letter C" && window.mktState.handwriting.k === 4, null, { timeout: 30000 })
    .catch(() => {});
  const s = await hw();
  assert.equal(s.source, "letter C");
  assert.equal(s.kSetting, 4);
  assert.equal(s.k, 4);
  assert.match(await page.evaluate(() => location.hash), /letter=C/);
  await chooseLetter(page, "W");
  assert.deepEqual(problems, []);
});

test("an edit made just before a reload is kept (the tab's newest state wins over the older URL)", async () => {
  await chooseLetter(page, "W");
  const s0 = await hw();
  // Reload right after the release, before the coalesced URL write (150 ms).
  await dragVia(2, 25, -20);
  const moved = (await hw()).via.target;
  await page.reload();
  await waitReady(page);
  const s = await hw();
  assert.equal(s.source, "letter W");
  const scale = diagonal(s0.trajectory.x);
  assert.ok(Math.hypot(moved[2][0] - s0.via.target[2][0], moved[2][1] - s0.via.target[2][1]) > 1e-3 * scale, "the drag moved the via-point");
  s.via.target.forEach((p, i) => assert.ok(Math.hypot(p[0] - moved[i][0], p[1] - moved[i][1]) < 1e-4 * scale, `via-point ${i} as edited`));
  assert.deepEqual(problems, []);
});

test("an opened file is kept (IndexedDB): a reload opens it again", async () => {
  const letter = JSON.parse(await readFile(join(ROOT, "data", "letters", "Z.json"), "utf8"));
  const doc = { name: "my-z", dt: null, demos: letter.demos.slice(0, 5) };
  await page.setInputFiles("#hw-file", { name: "my-z.json", mimeType: "application/json", buffer: Buffer.from(JSON.stringify(doc)) });
  await page.waitForFunction(() => window.mktState.handwriting.source === "my-z.json" && /file=my-z\.json/.test(location.hash));
  await page.reload();
  await waitReady(page);
  const s = await hw();
  assert.equal(s.source, "my-z.json");
  assert.equal(s.demoCount, 5);
  await chooseLetter(page, "W");
});

test("the copy-link button gives a link that opens the same state in a fresh browser", async () => {
  await chooseLetter(page, "V");
  await dragVia(1, 20, -20);
  await page.click("#copy-link");
  // The clipboard write is asynchronous: wait for its status line, then read the link.
  await page.waitForFunction(() => /link copied/.test(document.querySelector("#status").textContent) || document.querySelector("#status").textContent.includes(location.href));
  const url = await page.evaluate(() => location.href);
  const status = await page.textContent("#status");
  assert.ok(/link copied/.test(status) || status.includes(url), `status says where the link is: ${status}`);
  const want = await hw();
  const fresh = await launch();
  try {
    const { page: p, problems: pr } = await openPage(fresh.context, url);
    await waitReady(p);
    const s = (await state(p)).handwriting;
    assert.equal(s.source, "letter V");
    const scale = diagonal(want.trajectory.x);
    s.via.target.forEach((q, i) => assert.ok(Math.hypot(q[0] - want.via.target[i][0], q[1] - want.via.target[i][1]) < 1e-4 * scale));
    assert.deepEqual(pr, []);
  } finally {
    await fresh.close();
  }
  await chooseLetter(page, "W");
});

test("a reload restores the pick-and-place view with its robot and demonstrations", async () => {
  await page.click("#tab-pp");
  await page.waitForFunction(() => window.mktState.pickPlace.pathSamples > 0, null, { timeout: 30_000 });
  await page.selectOption("#pp-robot", "ur5e");
  await page.selectOption("#pp-dataset", "3D-cube-pick");
  await page.waitForFunction(() => window.mktState.pickPlace.dataset === "3D-cube-pick" && /^#pp\?.*pp=ur5e,3D-cube-pick/.test(location.hash));
  await page.reload();
  await waitReady(page);
  let s = await state(page);
  assert.equal(s.view, "pp");
  assert.equal(s.pickPlace.robot, "ur5e");
  assert.equal(s.pickPlace.dataset, "3D-cube-pick");
  assert.equal(await page.inputValue("#pp-robot"), "ur5e");
  assert.match(s.pickPlace.info, /UR5e/);
  await page.selectOption("#pp-robot", "ur5");
  await page.selectOption("#pp-dataset", "3D-pick-box");
  await page.waitForFunction(() => window.mktState.pickPlace.dataset === "3D-pick-box");
  await page.click("#tab-hw");
  s = await state(page);
  assert.equal(s.handwriting.source, "letter W", "the handwriting state came back too");
});

test("a reload restores the pick-and-place pair, edited locations and an opened 3D file (URL, localStorage, IndexedDB)", async () => {
  const cube = JSON.parse(await readFile(join(ROOT, "data", "pick-place", "3D-cube-pick.json"), "utf8"));
  const doc = { ...cube, name: "my-cubes", demos: cube.demos.slice(0, 3) };
  const pp = async () => (await state(page)).pickPlace;
  await page.click("#tab-pp");
  await page.waitForFunction(() => window.mktState.pickPlace.pathSamples > 0, null, { timeout: 30_000 });
  await page.setInputFiles("#pp-file", { name: "my-cubes.json", mimeType: "application/json", buffer: Buffer.from(JSON.stringify(doc)) });
  await page.waitForFunction(() => window.mktState.pickPlace.dataset === "my-cubes.json" && window.mktState.pickPlace.pathSamples > 0, null, { timeout: 30_000 });
  // A non-default pair (the default is P2 → L2), then P3 dragged on the table (which also picks it).
  await page.selectOption("#pp-place", "0");
  let s = await pp();
  const [sx, sy] = s.markerScreen.picks[2];
  const box = await page.locator("#pp-canvas").boundingBox();
  await page.mouse.move(box.x + sx, box.y + sy);
  await page.mouse.down();
  for (let k = 1; k <= 8; k++) await page.mouse.move(box.x + sx + 4 * k, box.y + sy - 3 * k);
  await page.mouse.up();
  // And one coordinate typed: L2's z.
  await page.fill('#pp-locations input[data-kind="place"][data-index="1"][data-axis="2"]', "0.321");
  await page.dispatchEvent('#pp-locations input[data-kind="place"][data-index="1"][data-axis="2"]', "change");
  const want = await pp();
  assert.deepEqual(want.pair, [2, 0], "the dragged pick and the chosen place are the pair");
  assert.notDeepEqual(want.picks[2], s.picks[2], "the drag moved P3");
  assert.equal(want.places[1][2], 0.321);
  assert.ok(want.pathSamples > 0, "a joint path for the edited pair");
  // The URL is written coalesced (150 ms after the last edit): wait until it holds every edit.
  await page.waitForFunction(() => /pair=2,0/.test(location.hash) && /my-cubes\.json/.test(location.hash) && /0\.321/.test(location.hash));
  await page.reload();
  await waitReady(page);
  await page.waitForFunction(() => window.mktState.pickPlace.loaded && window.mktState.pickPlace.pathSamples > 0, null, { timeout: 30_000 });
  s = await pp();
  assert.equal((await state(page)).view, "pp");
  assert.equal(s.dataset, "my-cubes.json", "the opened file came back (IndexedDB)");
  assert.equal(s.demoCount, 3);
  assert.equal(await page.inputValue("#pp-dataset"), "my-cubes.json");
  assert.deepEqual(s.pair, [2, 0]);
  assert.equal(await page.inputValue("#pp-pick"), "2");
  assert.equal(await page.inputValue("#pp-place"), "0");
  const close = (a, b, what) => a.forEach((p, i) => p.forEach((v, j) => assert.ok(Math.abs(v - b[i][j]) < 1e-6, `${what} ${i + 1} axis ${j}: ${v} vs ${b[i][j]}`)));
  close(s.picks, want.picks, "pick");
  close(s.places, want.places, "place");
  assert.equal(await page.inputValue('#pp-locations input[data-kind="place"][data-index="1"][data-axis="2"]'), "0.321");
  // The path is planned for the restored pair: the same transferred motion as before the reload.
  assert.equal(s.trajectory.length, want.trajectory.length);
  const scale = diagonal(want.trajectory, 3);
  assert.ok(s.trajectory.every((v, i) => Math.abs(v - want.trajectory[i]) < 1e-6 * scale), "the restored pair's trajectory is the one planned before");
  assert.equal(s.pathSamples, want.pathSamples);
  // Without a hash, localStorage brings the same back (the page opens on the handwriting view,
  // which writes the pick-and-place state still to restore unchanged).
  await page.goto(server.url);
  await waitReady(page);
  await page.click("#tab-pp");
  await page.waitForFunction(() => window.mktState.pickPlace.loaded && window.mktState.pickPlace.pathSamples > 0, null, { timeout: 30_000 });
  s = await pp();
  assert.equal(s.dataset, "my-cubes.json");
  assert.deepEqual(s.pair, [2, 0]);
  close(s.picks, want.picks, "pick (localStorage)");
  await page.selectOption("#pp-dataset", "3D-pick-box");
  await page.waitForFunction(() => window.mktState.pickPlace.dataset === "3D-pick-box" && window.mktState.pickPlace.pathSamples > 0, null, { timeout: 30_000 });
  assert.deepEqual((await pp()).pair, [1, 1], "another dataset starts from its own default pair");
  await page.click("#tab-hw");
  assert.equal((await hw()).source, "letter W", "the handwriting state came back too");
  assert.deepEqual(problems, []);
});

test("Back and Forward move between the views; a typed hash switches the view", async () => {
  await page.click("#tab-pp");
  assert.equal((await state(page)).view, "pp");
  await page.goBack();
  await page.waitForFunction(() => window.mktState.view === "hw");
  assert.equal(await page.isVisible("#view-hw"), true);
  await page.goForward();
  await page.waitForFunction(() => window.mktState.view === "pp");
  assert.equal(await page.isVisible("#view-pp"), true);
  await page.evaluate(() => (location.hash = "#hw"));
  await page.waitForFunction(() => window.mktState.view === "hw");
  assert.equal(await page.isVisible("#view-pp"), false);
  assert.equal((await hw()).source, "letter W", "switching views keeps the handwriting state");
});

test("a K change leaves every panel consistent (used, or refused with the last good model kept)", async (t) => {
  await chooseLetter(page, "W");
  for (const k of [2, 3, 6, 8, 12, 4]) {
    const err = await chooseK(page, k);
    const s = await hw();
    t.diagnostic(`K = ${k}: ${err ? `refused (${err.split("\n")[0]}); K = ${s.k} kept` : "used"}${s.panels?.splitComponents ? `, ${s.panels.splitComponents} component split` : ""}`);
    if (!err) assert.equal(s.k, k);
    assertPanelsConsistent(s, await page.inputValue("#hw-k"), `after K = ${k}`);
  }
});

test("the method overlay, metrics and knowledge update live during a drag (all methods on)", async () => {
  await chooseLetter(page, "W");
  await page.check("#hw-overlay");
  const before_ = await hw();
  assert.equal(before_.overlay.length, before_.metrics.length - 1, "every other method is overlaid");
  const start = before_.frameTimesMs.length;
  const t0 = Date.now();
  const during = await dragVia(2, 30, 60, {
    steps: 60,
    during: async () => ({ s: await hw(), info: await page.evaluate(() => document.getElementById("hw-metrics").textContent) }),
  });
  const wall = Date.now() - t0;
  const s = during.s;
  const metricsOf = (st) => JSON.stringify(st.metrics);
  assert.notEqual(metricsOf(s), metricsOf(before_), "metrics of every method changed before the release");
  assert.notDeepEqual(s.knowledge, before_.knowledge, "the knowledge table changed before the release");
  assert.notDeepEqual(s.trajectory.x, before_.trajectory.x);
  assert.equal(s.overlay.length, before_.overlay.length, "the overlay stays on during the drag");
  assert.deepEqual([...s.panels.metricsMethods].sort(), before_.metrics.map((m) => m.method).sort(), "the metrics table lists every method mid-drag");
  // Each frame's work (WASM result + compare of every method + panels + canvas), measured in the page.
  const frames = s.frameTimesMs.slice(start);
  assert.ok(frames.length >= 10, `got ${frames.length} drag frames`);
  const med = median(frames);
  console.log(`# live drag with every method overlaid: frame work median ${med.toFixed(2)} ms (≈ ${(1000 / med).toFixed(0)} fps possible), max ${Math.max(...frames).toFixed(2)} ms over ${frames.length} frames; ${frames.length} frames in ${wall} ms of test time`);
  await page.uncheck("#hw-overlay");
  await page.click("#hw-reset");
});

test("keyboard: Tab selects via-points, arrows move them, Delete, Ctrl+Z / Ctrl+Shift+Z, a focus ring", async () => {
  await chooseLetter(page, "W");
  const s0 = await hw();
  const n = s0.via.target.length;
  await page.focus("#hw-letter");
  await page.keyboard.press("Shift");
  await page.evaluate(() => document.getElementById("hw-canvas").focus());
  const ring = await page.evaluate(() => {
    const c = document.getElementById("hw-canvas");
    const st = getComputedStyle(c);
    return { visible: c.matches(":focus-visible"), style: st.outlineStyle, width: parseFloat(st.outlineWidth) };
  });
  assert.ok(ring.visible && ring.style !== "none" && ring.width >= 2, `the focused canvas shows a focus ring: ${JSON.stringify(ring)}`);
  await page.keyboard.press("Tab");
  assert.equal((await hw()).selected, 0, "Tab selects the first via-point");
  await page.keyboard.press("Tab");
  assert.equal((await hw()).selected, 1, "Tab selects the next one");
  assert.match(await page.textContent("#hw-announce"), /via-point 2 of/, "the selection is announced");
  const scale = await page.evaluate(() => {
    const s = window.mktState.handwriting;
    return (s.viaScreen[1][0] - s.viaScreen[0][0]) / (s.via.target[1][0] - s.via.target[0][0]);
  });
  await page.keyboard.press("ArrowRight");
  let s = await hw();
  assert.ok(Math.abs(s.via.target[1][0] - s0.via.target[1][0] - 4 / scale) < 1e-6 * Math.abs(4 / scale) + 1e-9, "an arrow moves it 4 px");
  await page.keyboard.press("Shift+ArrowUp");
  s = await hw();
  assert.ok(Math.abs(s.via.target[1][1] - s0.via.target[1][1] - 40 / scale) < 1e-6 * Math.abs(40 / scale) + 1e-9, "Shift+arrow moves it 40 px (y up)");
  assert.equal(s.viaError, null, s.viaError || "");
  assert.ok(nearestSampleDistance(s.trajectory.x, s.via.target[1]) < 0.02 * diagonal(s.trajectory.x), "the trajectory follows the moved via-point");
  await page.keyboard.press("Delete");
  assert.equal((await hw()).via.target.length, n - 1, "Delete removes it");
  await page.keyboard.press("Control+z");
  s = await hw();
  assert.equal(s.via.target.length, n, "Ctrl+Z brings it back");
  await page.keyboard.press("Control+Shift+z");
  assert.equal((await hw()).via.target.length, n - 1, "Ctrl+Shift+Z deletes it again");
  await page.keyboard.press("Control+z");
  for (let k = 0; k < 2; k++) await page.keyboard.press("Control+z");
  s = await hw();
  assert.deepEqual(s.via.target, s0.via.target, "undoing every step restores the start");
  await page.keyboard.press("Escape");
  await page.click("#hw-reset");
});

test("contrast and names: axe-core finds no WCAG 2 A/AA violation (hovered tab, disabled buttons, both views)", async () => {
  await chooseLetter(page, "W");
  assert.equal(await page.isDisabled("#hw-redo"), true, "a disabled button is on the page");
  // axe-core skips disabled controls; their text is checked here with the same WCAG formula.
  const disabled = await page.evaluate(() => {
    const lum = (css) => {
      const [r, g, b] = css.match(/[\d.]+/g).slice(0, 3).map((v) => {
        const c = Number(v) / 255;
        return c <= 0.04045 ? c / 12.92 : ((c + 0.055) / 1.055) ** 2.4;
      });
      return 0.2126 * r + 0.7152 * g + 0.0722 * b;
    };
    return [...document.querySelectorAll("button:disabled")].filter((b) => b.offsetParent !== null).map((b) => {
      const st = getComputedStyle(b);
      const [l1, l2] = [lum(st.color), lum(st.backgroundColor)].sort((a, b2) => b2 - a);
      return { id: b.id || b.textContent, ratio: (l1 + 0.05) / (l2 + 0.05) };
    });
  });
  assert.ok(disabled.length >= 1);
  for (const d of disabled) assert.ok(d.ratio >= 4.5, `disabled ${d.id}: contrast ${d.ratio.toFixed(2)}:1`);
  await page.hover("#tab-pp");
  let v = await axeViolations(page);
  assert.deepEqual(v, [], JSON.stringify(v, null, 1));
  await page.click("#tab-pp");
  await page.waitForFunction(() => window.mktState.pickPlace.pathSamples > 0, null, { timeout: 30_000 });
  await page.hover("#tab-hw");
  v = await axeViolations(page);
  assert.deepEqual(v, [], JSON.stringify(v, null, 1));
  await page.click("#tab-hw");
});

test("on a phone: touch targets of at least 44 px, a finger picks a via-point, no stuck hover colour", async () => {
  const phone = await launch(PHONE);
  try {
    const { page: p, problems: pr } = await openPage(phone.context, server.url);
    await waitReady(p);
    const small = await p.evaluate(() =>
      [...document.querySelectorAll("#view-hw button, #view-hw select, #view-hw label.check, .top button")]
        .filter((el) => el.offsetParent !== null)
        .map((el) => ({ el: el.id || el.textContent.trim().slice(0, 20), r: el.getBoundingClientRect() }))
        .filter(({ r }) => r.width < 44 || r.height < 44)
        .map(({ el, r }) => `${el}: ${r.width.toFixed(0)}×${r.height.toFixed(0)}`),
    );
    assert.deepEqual(small, [], "every control is at least 44×44 px");
    const clipped = await p.evaluate(() => [...document.querySelectorAll(".top button")].filter((b) => b.getBoundingClientRect().right > innerWidth).map((b) => b.id));
    assert.deepEqual(clipped, [], "the header's buttons fit the phone's width");
    const s = (await state(p)).handwriting;
    const box = await p.locator("#hw-canvas").boundingBox();
    const [vx, vy] = s.viaScreen[1];
    await p.touchscreen.tap(box.x + vx + 14, box.y + vy + 12);
    assert.equal((await state(p)).handwriting.selected, 1, "a tap 18 px from a via-point selects it");
    await p.tap("#tab-pp");
    await p.waitForFunction(() => window.mktState.pickPlace.pathSamples > 0, null, { timeout: 30_000 });
    const smallPp = await p.evaluate(() =>
      [...document.querySelectorAll("#view-pp button, #view-pp select, #view-pp input, #view-pp label.check")]
        .filter((el) => el.offsetParent !== null && el.type !== "checkbox")
        .map((el) => ({ el: el.id || el.getAttribute("aria-label") || el.textContent.trim().slice(0, 20), r: el.getBoundingClientRect() }))
        .filter(({ r }) => r.height < 44 || (r.width < 44))
        .map(({ el, r }) => `${el}: ${r.width.toFixed(0)}×${r.height.toFixed(0)}`),
    );
    assert.deepEqual(smallPp, [], "pick and place: every control is at least 44 px");
    await p.tap("#pp-up");
    const pps = (await state(p)).pickPlace;
    assert.ok(pps.places[1][2] > 0, "the ▲ button moves a marker up without Shift");
    await p.tap("#tab-hw");
    const v = await axeViolations(p);
    assert.deepEqual(v, [], JSON.stringify(v, null, 1));
    assert.deepEqual(pr, []);
  } finally {
    await phone.close();
  }
});

test("small things: µs timings, nice axis ticks, no −0.00, drawing clears the letter, one drawn stroke with K = auto warns", async () => {
  await chooseLetter(page, "W");
  const tables = await page.evaluate(() => document.getElementById("hw-knowledge").textContent + document.getElementById("hw-metrics").textContent);
  assert.doesNotMatch(tables, /[-−]0\.0+(?!\d*[1-9])/, "no negative zero");
  // The µs column is measured once the task has stayed unchanged a moment (app3.test.mjs, 12).
  await page.waitForFunction(() => window.mktState.handwriting.timing, null, { timeout: 20_000 });
  const ms = await page.evaluate(() => [...document.querySelectorAll("#hw-metrics tbody tr")].map((r) => r.lastElementChild.textContent));
  assert.ok(ms.length >= 1 && ms.every((x) => /^\d+$/.test(x)), `µs column: ${ms}`);
  assert.ok(new Set(ms).size > 1 || Number(ms[0]) > 0, `timings are measured in µs: ${ms}`);
  // Axis ticks at round steps (1, 2 or 5 × 10^n) inside the range; the BIC axis in whole K.
  const ticks = await page.evaluate(async () => {
    const ui = await import("/ui.js");
    return { bic: ui.niceTicks(2, 15, 4, { integer: true }), beta: ui.niceTicks(0, 1.02, 3), small: ui.niceTicks(-0.013, 0.021, 4), zero: [ui.fmt(-0.002, 2), ui.fmt(-0.004, 2), ui.fmt(-0.006, 2)] };
  });
  for (const [name, lo, hi, tk] of [["bic", 2, 15, ticks.bic], ["beta", 0, 1.02, ticks.beta], ["small", -0.013, 0.021, ticks.small]]) {
    assert.ok(tk.length >= 2 && tk.length <= 9, `${name}: ${tk}`);
    const step = tk[1] - tk[0];
    const mant = step / 10 ** Math.floor(Math.log10(step) + 1e-9);
    assert.ok([1, 2, 5].some((m) => Math.abs(mant - m) < 1e-6), `${name}: step ${step} is 1, 2 or 5 × 10^n`);
    for (const v of tk) {
      assert.ok(v >= lo - 1e-12 && v <= hi + 1e-12, `${name}: ${v} inside [${lo}, ${hi}]`);
      assert.ok(Math.abs(v / step - Math.round(v / step)) < 1e-6, `${name}: ${v} is a multiple of the step`);
    }
  }
  assert.ok(ticks.bic.every(Number.isInteger), "whole K on the BIC axis");
  assert.deepEqual(ticks.beta, [0, 0.5, 1], "β axis: 0, 0.5, 1");
  assert.deepEqual(ticks.zero, ["0.00", "0.00", "-0.01"], "a value that rounds to zero has no sign");
  // Drawing hides the current letter: only the grid is left (few colours) until ink is drawn.
  const full = await canvasColours("hw-canvas");
  await page.click("#hw-draw");
  const drawingColours = await canvasColours("hw-canvas");
  assert.ok(drawingColours < full / 3, `the letter is cleared while drawing (${full} → ${drawingColours} colours)`);
  await page.click("#hw-draw");
  // One stroke, K = auto.
  await page.selectOption("#hw-k", "auto");
  await page.waitForFunction(() => /^K = /.test(document.getElementById("hw-model-info").textContent), null, { timeout: 60_000 });
  await page.click("#hw-draw");
  assert.equal((await hw()).drawing, true);
  const box = await canvasBox();
  await page.mouse.move(box.x + 100, box.y + 100);
  await page.mouse.down();
  for (let k = 1; k <= 40; k++) await page.mouse.move(box.x + 100 + 8 * k, box.y + 100 + 150 * Math.sin(k / 6));
  await page.mouse.up();
  await page.click("#hw-fit-drawn");
  await page.waitForFunction(() => /drawn/.test(window.mktState.handwriting.source || ""), null, { timeout: 60_000 });
  const s = await hw();
  assert.equal(s.demoCount, 1);
  assert.match(s.modelWarning || "", /single demonstration/);
  assert.match(await page.textContent("#hw-warnings"), /single demonstration/);
  await chooseK(page, 4);
  await chooseLetter(page, "W");
});

const canvasColours = (id) => canvasColoursOf(page, id);

/** A digest of a canvas's pixels (changes when anything drawn changes). */
const canvasDigest = (id) =>
  withCanvasPixels(page, id, (d) => {
    let h = 0;
    for (let k = 0; k < d.length; k += 7) h = (Math.imul(h, 31) + d[k]) | 0;
    return h;
  });

test("the paper-figures menu sets up each experiment in one click and says what it shows", async (t) => {
  const figures = await page.evaluate(() => [...document.querySelectorAll("#hw-figure option")].filter((o) => o.value).map((o) => o.value));
  assert.ok(figures.length >= 9, `${figures.length} figures`);
  for (const id of figures) {
    const n = (await state(page)).figureReady;
    await page.selectOption("#hw-figure", id);
    const info = await page.textContent("#hw-figure-info");
    assert.match(info, /Fig/, `${id}: a line says what the figure shows`);
    if (id.startsWith("fig19")) {
      await page.waitForFunction(() => window.mktState.view === "pp" && window.mktState.pickPlace.allPairs > 0, null, { timeout: 30_000 });
      t.diagnostic(`${id}: ${(await state(page)).pickPlace.allPairs} pick → place pairs shown`);
      await page.click("#tab-hw");
      continue;
    }
    await page.waitForFunction((m) => window.mktState.figureReady > m, n);
    const s = await hw();
    const want = await page.evaluate(async (f) => (await import("/figures.js")).figureById(f).method, id);
    assert.equal(s.method, want, `${id}: the figure's method`);
    const moved = s.via.target.some((p, i) => Math.hypot(p[0] - s.via.source[i][0], p[1] - s.via.source[i][1]) > 1e-6);
    assert.ok(moved, `${id}: the target task differs from the source`);
    if (s.viaError) t.diagnostic(`${id}: ${s.viaError.split("\n")[0]}`);
    else {
      const diag = diagonal(s.trajectory.x);
      for (const [i, e] of s.viaErrors.entries()) assert.ok(e < 0.05 * diag, `${id}: via-point ${i + 1} reached (${e.toFixed(3)})`);
    }
    t.diagnostic(`${id}: letter ${s.source}, K = ${s.k}, ${s.via.target.length} via-points, ${s.viaError ? "refused" : "reached"}`);
  }
  await page.selectOption("#hw-figure", "");
  await chooseLetter(page, "W");
});

test("zoom, pan and fit to view; a via-point dragged off the canvas stays on it", async () => {
  await chooseLetter(page, "W");
  const box = await canvasBox();
  const s0 = await hw();
  await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  await page.mouse.wheel(0, -400);
  await page.waitForFunction(() => window.mktState.handwriting.zoom.z > 1.2);
  const s1 = await hw();
  const spread = (s) => Math.hypot(s.viaScreen[0][0] - s.viaScreen[4][0], s.viaScreen[0][1] - s.viaScreen[4][1]);
  assert.ok(spread(s1) > 1.2 * spread(s0), "zooming in spreads the via-points on screen");
  // Pan: drag an empty corner of the canvas.
  await page.click("#hw-fit-view");
  const s2 = await hw();
  await page.mouse.move(box.x + 12, box.y + box.height - 12);
  await page.mouse.down();
  for (let k = 1; k <= 5; k++) await page.mouse.move(box.x + 12 + 10 * k, box.y + box.height - 12 - 6 * k);
  await page.mouse.up();
  const s3 = await hw();
  assert.ok(Math.abs(s3.viaScreen[0][0] - s2.viaScreen[0][0] - 50) < 1 && Math.abs(s3.viaScreen[0][1] - s2.viaScreen[0][1] + 30) < 1, "panning moves everything with the pointer");
  assert.deepEqual(s3.via.target, s2.via.target, "panning moves no via-point");
  // Drag via-point 5 far past the right edge: it stops at the edge.
  await page.click("#hw-fit-view");
  await dragVia(4, box.width + 400, 0, { steps: 12 });
  const s4 = await hw();
  const [vx, vy] = s4.viaScreen[4];
  assert.ok(vx >= 0 && vx <= box.width && vy >= 0 && vy <= box.height, `the via-point is still on the canvas (${vx.toFixed(0)}, ${vy.toFixed(0)})`);
  await page.click("#hw-fit-view");
  const s5 = await hw();
  for (const [x, y] of s5.viaScreen) assert.ok(x >= 0 && x <= box.width && y >= 0 && y <= box.height, "fit to view shows every via-point");
  await page.click("#hw-reset");
  await page.click("#hw-fit-view");
});

test("the target GMM's ellipses, numbered via-points with their own errors, explained headers", async () => {
  await chooseLetter(page, "W");
  await dragVia(2, 20, 40);
  const s = await hw();
  const rows = await page.evaluate(() => [...document.querySelectorAll("#hw-via tbody tr")].map((r) => [...r.cells].map((c) => c.textContent)));
  assert.equal(rows.length, s.via.target.length, "one row per via-point");
  rows.forEach((r, i) => assert.equal(r[0], String(i + 1), "numbered from 1, as on the canvas"));
  assert.equal(s.viaErrors.length, s.via.target.length);
  const diag = diagonal(s.trajectory.x);
  s.viaErrors.forEach((e, i) => {
    assert.ok(Number.isFinite(e) && e >= 0 && e < 0.05 * diag, `via-point ${i + 1}: error ${e}`);
    assert.ok(Math.abs(e - nearestSampleDistance(s.trajectory.x, s.via.target[i])) < 0.05 * diag, "its error is its distance to the curve");
  });
  const before_ = await canvasDigest("hw-canvas");
  await page.uncheck("#show-target-ellipses");
  const without = await canvasDigest("hw-canvas");
  await page.check("#show-target-ellipses");
  assert.notEqual(before_, without, "the target GMM's ellipses are drawn");
  assert.equal(await canvasDigest("hw-canvas"), before_);
  const cells = await page.evaluate(() => [...document.querySelectorAll("#hw-knowledge tbody tr")].map((r) => [...r.cells].slice(1).map((c) => c.textContent)));
  assert.equal(cells.length, s.k);
  for (const row of cells) {
    assert.match(row[0], /^\d+ · C[12]$/, `segment and case: ${row[0]}`);
    for (const c of row.slice(1)) assert.match(c, /^-?\d/, `every knowledge cell holds numbers: ${row.join(" | ")}`);
  }
  const titles = await page.evaluate(() => [...document.querySelectorAll("#hw-knowledge thead abbr")].map((a) => a.title).join("\n"));
  for (const want of [/Case 1/, /Case 2/, /η/, /λ\^f/, /λ\^b/, /A_k/]) assert.match(titles, want);
  await page.click("#hw-explain summary");
  assert.equal(await page.evaluate(() => document.getElementById("hw-explain").open), true);
  assert.match(await page.textContent("#hw-explain"), /Case 1.*Case 2/s);
  await page.click("#hw-explain summary");
  await page.click("#hw-reset");
});

test("pick and place: the info line names the robot, tables stand under the locations, path controls, up/down buttons", async () => {
  await page.click("#tab-pp");
  await page.waitForFunction(() => window.mktState.pickPlace.pathSamples > 0, null, { timeout: 30_000 });
  const pp = async () => (await state(page)).pickPlace;
  await page.selectOption("#pp-robot", "ur5e");
  let s = await pp();
  assert.equal(s.robot, "ur5e");
  assert.match(s.info, /UR5e/, `the info line names the UR5e: ${s.info}`);
  await page.selectOption("#pp-robot", "ur5");
  assert.match((await pp()).info, /UR5 \(CB3\)/);
  // A table top under every pick and place location, at the height the object stands on: the
  // location itself, where the safety model has the object's bottom (src/kinematics/safety.rs).
  s = await pp();
  const spots = [...s.picks, ...s.places];
  assert.equal(s.stands.length, spots.length);
  s.stands.forEach((st, i) => {
    assert.deepEqual([st.x, st.y], spots[i].slice(0, 2), "under the location");
    assert.equal(st.z, Math.max(0, spots[i][2]), `at its height (${st.z} for ${spots[i][2]})`);
  });
  // Path controls are passed to the joint path (PathOptions names).
  const d0 = s.duration;
  await page.selectOption("#pp-timing", "duration");
  await page.fill("#pp-timing-value", "9");
  await page.dispatchEvent("#pp-timing-value", "change");
  s = await pp();
  assert.equal(s.pathOptions.duration, 9);
  assert.ok(Math.abs(s.duration - d0) > 0.1 && s.duration >= 9, `a 9 s trajectory part changes the path's duration (${d0.toFixed(2)} → ${s.duration.toFixed(2)} s)`);
  await page.fill("#pp-dwell", "1.5");
  await page.dispatchEvent("#pp-dwell", "change");
  await page.fill("#pp-tool", "0.2");
  await page.dispatchEvent("#pp-tool", "change");
  s = await pp();
  assert.equal(s.pathOptions.dwell, 1.5);
  assert.deepEqual(s.pathOptions.tcp, [0, 0, 0.2]);
  await page.selectOption("#pp-branch", "auto");
  assert.equal((await pp()).pathOptions.branch, "auto");
  await page.fill("#pp-dwell", "-1");
  await page.dispatchEvent("#pp-dwell", "change");
  assert.match(await visibleError("err-pp-path"), /Gripper wait/, "a bad value is named");
  await page.fill("#pp-dwell", "0.5");
  await page.dispatchEvent("#pp-dwell", "change");
  assert.equal(await visibleError("err-pp-path"), null);
  await page.selectOption("#pp-timing", "speed");
  await page.fill("#pp-tool", "0.15");
  await page.dispatchEvent("#pp-tool", "change");
  // Up/down without Shift: the buttons move the selected place marker by 1 cm.
  const z0 = (await pp()).places[1][2];
  await page.click("#pp-up");
  await page.click("#pp-up");
  await page.click("#pp-down");
  const z1 = (await pp()).places[1][2];
  assert.ok(Math.abs(z1 - z0 - 0.01) < 1e-9, `up, up, down: +1 cm (${z0} → ${z1})`);
  await page.click("#pp-down");
  await page.click("#tab-hw");
});

test("pick and place: a file input for one's own 3D demos; a 3D file opened in the handwriting view goes there", async () => {
  const box = JSON.parse(await readFile(join(ROOT, "data", "pick-place", "3D-pick-box.json"), "utf8"));
  const doc = { ...box, name: "my-boxes", demos: box.demos.slice(0, 3) };
  await page.click("#tab-pp");
  await page.waitForFunction(() => window.mktState.pickPlace.pathSamples > 0, null, { timeout: 30_000 });
  await page.setInputFiles("#pp-file", { name: "my-boxes.json", mimeType: "application/json", buffer: Buffer.from(JSON.stringify(doc)) });
  await page.waitForFunction(() => window.mktState.pickPlace.dataset === "my-boxes.json");
  let s = (await state(page)).pickPlace;
  assert.equal(s.demoCount, 3);
  assert.ok(s.pathSamples > 0 || (await visibleError("err-pp-task")), "a joint path, or the planner's reason in words");
  if (!s.pathSamples) console.log(`# my-boxes.json (3 of the 4 box demos): ${await visibleError("err-pp-task")}`);
  await page.click("#tab-hw");
  const doc2 = { ...doc, name: "mine-2", demos: box.demos.slice(1, 3) };
  await page.setInputFiles("#hw-file", { name: "mine-2.json", mimeType: "application/json", buffer: Buffer.from(JSON.stringify(doc2)) });
  await page.waitForFunction(() => window.mktState.view === "pp" && window.mktState.pickPlace.dataset === "mine-2.json", null, { timeout: 30_000 });
  s = (await state(page)).pickPlace;
  assert.equal(s.demoCount, 2);
  assert.equal((await hw()).source, "letter W", "the handwriting view keeps its letter");
  await page.selectOption("#pp-dataset", "3D-pick-box");
  await page.waitForFunction(() => window.mktState.pickPlace.dataset === "3D-pick-box");
  await page.click("#tab-hw");
  assert.deepEqual(problems, []);
});

test("a via-point can be added at 20 random places on the red line, for 5 letters and K = 4, 8, 12", async (t) => {
  // Needs exact via-points allowed anywhere (the core's `exact` transfer, default method `auto`).
  const random = seeded(14);
  const failures = [];
  let tried = 0;
  for (const letter of ["W", "C", "G", "M", "Z"]) {
    await chooseLetter(page, letter);
    for (const k of [4, 8, 12]) {
      const err = await chooseK(page, k);
      if (err) {
        failures.push(`${letter}, K = ${k}: the model was refused: ${err.split("\n")[0]}`);
        continue;
      }
      for (let r = 0; r < 20; r++) {
        const s = await hw();
        const n = s.via.target.length;
        const m = s.trajectory.t.length;
        // A random sample of the line, not within 15 px of a via-point (a click there drags it).
        let j = -1;
        for (let a = 0; a < 50 && j < 0; a++) {
          const c = 1 + Math.floor(random() * (m - 2));
          const [px, py] = s.trajectoryScreen[c];
          if (s.viaScreen.every(([vx, vy]) => Math.hypot(vx - px, vy - py) > 15)) j = c;
        }
        if (j < 0) continue;
        const box = await canvasBox();
        await page.mouse.click(box.x + s.trajectoryScreen[j][0], box.y + s.trajectoryScreen[j][1]);
        const a = await hw();
        tried++;
        if (a.via.target.length !== n + 1) failures.push(`${letter}, K = ${k}, sample ${j}: no via-point added`);
        else if (a.viaError) failures.push(`${letter}, K = ${k}, t = ${s.trajectory.t[j].toFixed(2)}: ${a.viaError.split("\n")[0]}`);
        if (a.via.target.length === n + 1) {
          await page.keyboard.press("Delete");
          await page.waitForFunction((c) => window.mktState.handwriting.via.target.length === c, n);
        }
      }
    }
  }
  t.diagnostic(`${tried} via-points added, ${failures.length} refused`);
  await chooseK(page, 4);
  await chooseLetter(page, "W");
  assert.equal(failures.length, 0, `${failures.length} of ${tried} via-points refused, e.g.:\n${failures.slice(0, 3).join("\n")}`);
});

test("no console errors or warnings over the whole run (history writes are coalesced)", () => {
  assert.deepEqual(problems, []);
});
