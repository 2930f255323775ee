// The browser app's two performance figures (issue 26), measured and printed, never asserted
// (timings on a shared machine are not a pass/fail property; docs/app.md states the targets
// and the figures this prints):
//   - page ready: the median of 5 cold loads (a fresh browser profile each) as the page itself
//     reports it (`mktState.loadMs`, from its start-up code to the W's model, transfer and
//     panels on screen; target ≤ 150 ms);
//   - a drag with every method overlaid: the whole frame's work per animation frame
//     (`mktState.handwriting.frameTimesMs`: WASM updates, panels, canvas; target p99 ≤ 16.7 ms).
//
//   node --test tests/browser/perf.test.mjs     (PERF_LOADS=N for more cold loads)
import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { startServer, launch, openPage, waitReady, state, median } from "./harness.mjs";

let server;
before(async () => {
  server = await startServer();
});
after(async () => {
  await server?.stop();
});

const quantile = (xs, q) => {
  const a = [...xs].sort((p, r) => p - r);
  return a[Math.min(a.length - 1, Math.max(0, Math.ceil(q * a.length) - 1))];
};

test("page ready: median of cold loads (printed)", async (t) => {
  const loads = Number(process.env.PERF_LOADS || 5);
  const ms = [];
  const stages = [];
  for (let i = 0; i < loads; i++) {
    const b = await launch();
    try {
      const { page } = await openPage(b.context, server.url);
      await waitReady(page);
      const st = await state(page);
      ms.push(st.loadMs);
      stages.push(st.loadStages);
    } finally {
      await b.close();
    }
  }
  const line = `page ready: median ${median(ms).toFixed(0)} ms over ${loads} cold loads (${ms.map((v) => v.toFixed(0)).join(", ")}); target ≤ 150 ms`;
  const part = (name) => (stages.every(Boolean) ? `${median(stages.map((x) => x[name])).toFixed(0)} ms` : "–");
  const parts = `of which the WASM engine's load ${part("engine")}, the W's fit, transfer and panels ${part("restore")} (medians)`;
  for (const l of [line, parts]) {
    t.diagnostic(l);
    console.log(l);
  }
  assert.ok(ms.every(Number.isFinite));
});

test("a drag with every method overlaid: frame times (printed)", async (t) => {
  const b = await launch();
  try {
    const { page } = await openPage(b.context, server.url);
    await waitReady(page);
    await page.check("#hw-overlay");
    await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
    const s = (await state(page)).handwriting;
    assert.ok(s.overlay.length >= 4, `${s.overlay.length} methods overlaid`);
    const box = await page.locator("#hw-canvas").boundingBox();
    const [sx, sy] = s.viaScreen[2];
    await page.mouse.move(box.x + sx, box.y + sy);
    await page.mouse.down();
    const steps = 300;
    for (let k = 1; k <= steps; k++) {
      const a = (2 * Math.PI * k) / 100;
      await page.mouse.move(box.x + sx + 60 * Math.sin(a), box.y + sy + 40 * (1 - Math.cos(a)));
      if (k % 3 === 0) await page.evaluate(() => new Promise(requestAnimationFrame));
    }
    await page.mouse.up();
    const f = (await state(page)).handwriting.frameTimesMs;
    assert.ok(f.length >= 50, `${f.length} drag frames`);
    const line = `drag, all ${s.overlay.length + 1} methods: ${f.length} frames, median ${median(f).toFixed(2)} ms, p95 ${quantile(f, 0.95).toFixed(2)} ms, p99 ${quantile(f, 0.99).toFixed(2)} ms, max ${Math.max(...f).toFixed(2)} ms; target p99 ≤ 16.7 ms`;
    t.diagnostic(line);
    console.log(line);
  } finally {
    await b.close();
  }
});
