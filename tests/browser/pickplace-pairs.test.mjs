// Every pick-and-place pair (P1–P3 × L1–L3) of both shipped 3D datasets on both robots, in real
// headless Chromium, chosen with the app's own controls as a user would: each plans and its arm
// animation plays to the final sample, with no error shown and a warnings list that says what
// the path's own warnings say (issue 14, "every pick-and-place pair ... playing to the end").
//
// To stay fast, each pair is scrubbed to 95 % of its path and played from there at 8× (the
// app's animation loop runs to the end and stops by itself): seconds per pair, not the
// path's real time.
//
//   node --test tests/browser/pickplace-pairs.test.mjs     (needs pkg/ built: scripts/build-wasm.sh)
import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { choosePickPlace, openApp, shownPickPlaceErrors, state } from "./harness.mjs";

let page, problems, close;

before(async () => {
  ({ page, problems, close } = await openApp({ pickPlace: true }));
});

after(() => close?.());

const pp = async () => (await state(page)).pickPlace;

const shownErrors = () => shownPickPlaceErrors(page);

/** The items of the Warnings list, as shown. */
const warningItems = () => page.evaluate(() => [...document.querySelectorAll("#pp-warnings li")].map((li) => ({ ok: li.classList.contains("ok"), text: li.textContent })));

const DATASETS = ["3D-pick-box", "3D-cube-pick"];
const ROBOTS = [["ur5", /UR5 \(CB3\)/], ["ur5e", /UR5e/]];

for (const dataset of DATASETS) {
  for (const [robot, robotName] of ROBOTS) {
    test(`${dataset} on ${robot}: every pick → place pair plans and plays to its final sample`, async (t) => {
      await page.selectOption("#pp-speed", "8");
      await choosePickPlace(page, dataset, robot);
      const loaded = await pp();
      assert.match(loaded.info, robotName, "the info line names the chosen robot");
      assert.equal(loaded.picks.length, 3);
      assert.equal(loaded.places.length, 3);
      const failures = [];
      const played = [];
      const messages = new Set();
      for (let i = 0; i < 3; i++) {
        for (let j = 0; j < 3; j++) {
          const pair = `P${i + 1}→L${j + 1}`;
          await page.selectOption("#pp-pick", String(i));
          await page.selectOption("#pp-place", String(j));
          await page.waitForFunction(([a, b]) => { const s = window.mktState.pickPlace; return s.pair[0] === a && s.pair[1] === b; }, [i, j]);
          const planned = await pp();
          const errors = await shownErrors();
          if (!planned.pathSamples || planned.intervals.length || errors.length) {
            failures.push(`${pair}: ${planned.pathSamples} path samples, ${planned.intervals.length} infeasible stretches${errors.length ? `; ${errors.join(" | ")}` : ""}`);
            continue;
          }
          assert.ok(planned.duration > 0, `${pair}: the path has a duration`);
          // The warnings list says what the path's warnings say: one "t = …" line per warning
          // about a stretch, its bare message for one about the whole plan (no time: before,
          // those were listed at "t = 0.00 s"), none otherwise (then the "reachable" line, or
          // only the transfer's own notes).
          const items = await warningItems();
          const timed = items.filter((w) => /^t = /.test(w.text));
          const stretch = planned.warnings.filter((w) => w.t !== undefined && w.t !== null);
          assert.equal(timed.length, stretch.length, `${pair}: one listed line per path warning (${JSON.stringify(items)})`);
          for (const w of planned.warnings.filter((w) => w.t === undefined || w.t === null)) {
            assert.ok(items.some((item) => item.text === w.message), `${pair}: the whole-plan warning is listed as it is (${w.message})`);
          }
          if (!items.length) failures.push(`${pair}: the warnings list is empty (neither warnings nor the reachable line)`);
          assert.equal(items.some((w) => w.ok), items.length === 1 && !planned.warnings.length && items[0].ok, `${pair}: "reachable" only when nothing is listed`);
          // Scrub to 95 % (as a user drags the time slider), then play: the app's animation
          // loop must reach the final sample and stop there.
          await page.locator("#pp-scrub").fill("950");
          const near = await pp();
          assert.ok(near.sample < planned.pathSamples - 1, `${pair}: scrubbing to 95 % is before the end`);
          await page.click("#pp-play");
          await page.waitForFunction(() => !window.mktState.pickPlace.playing, null, { timeout: 30_000 });
          const end = await pp();
          assert.equal(end.sample, end.pathSamples - 1, `${pair}: the animation shows the final sample`);
          assert.ok(Math.abs(end.time - end.duration) < 1e-9, `${pair}: the clock stops at the path's end (${end.time} of ${end.duration} s)`);
          assert.ok(end.frameUpdates > near.frameUpdates, `${pair}: the arm was redrawn (WASM FK) while playing`);
          assert.ok(end.q && end.q.length === 6 && end.q.every(Number.isFinite), `${pair}: the arm is shown at the end (six finite joint angles)`);
          assert.equal(await page.textContent("#pp-play"), "▶ Play", `${pair}: the play button is back to Play`);
          assert.deepEqual(await shownErrors(), [], `${pair}: no error after playing`);
          for (const w of planned.warnings) messages.add(`${w.kind}: ${String(w.message).replace(/[-\d.]+/g, "#")}`);
          played.push(`${pair} ${end.duration.toFixed(2)} s, ${end.pathSamples} samples${planned.warnings.length ? `, warnings: ${planned.warnings.map((w) => w.kind).join(", ")}` : ""}`);
        }
      }
      t.diagnostic(`${dataset} on ${robot}: ${played.join("; ")}`);
      if (messages.size) t.diagnostic(`warnings seen (numbers as #): ${[...messages].join(" | ")}`);
      if (failures.length) t.diagnostic(failures.join("\n"));
      assert.deepEqual(failures, [], `${dataset} on ${robot}: every pair plans without an infeasible stretch or an error`);
    });
  }
}

test("no console errors or warnings over every pair", () => {
  assert.deepEqual(problems, []);
});
