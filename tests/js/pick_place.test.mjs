// Issue 12, the one pick-and-place pipeline from JS: pickPlaceScene + planPickPlace are the
// core's pick_place_scene / plan_pick_place (the same scene and plan as
// tests/issue_12_defaults.rs). Inputs: the shipped 3D sets data/pick-place/3D-pick-box.json and
// 3D-cube-pick.json (GPL, see data/README).
import { test } from "node:test";
import assert from "node:assert/strict";
import { mkt, loadSet } from "./helpers.mjs";

const distance = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);

/** The closest approach (m) of a path's TCP positions (Float64Array n × 3) to `p`. */
function miss(tcp, p) {
  let best = Infinity;
  for (let i = 0; i < tcp.length; i += 3) best = Math.min(best, distance([tcp[i], tcp[i + 1], tcp[i + 2]], p));
  return best;
}

test("every offered pair of both 3D sets plans on the UR5e with the default method, through pick and place", () => {
  for (const file of ["data/pick-place/3D-pick-box.json", "data/pick-place/3D-cube-pick.json"]) {
    const set = loadSet(file);
    const scene = mkt.pickPlaceScene(set);
    const s = scene.toJSON();
    assert.equal(s.k, 6);
    assert.equal(s.picks.length, 3);
    assert.equal(s.places.length, 3);
    // P1 and L1 are the reproduction's own start and end, rounded to the millimetre.
    assert.ok(distance(s.picks[0], s.start) <= 0.5e-3 * Math.sqrt(3) && distance(s.places[0], s.end) <= 0.5e-3 * Math.sqrt(3));
    const demos = scene.demos;
    assert.equal(demos.dim, 3);
    demos.free();
    for (const pick of s.picks) {
      for (const place of s.places) {
        const path = mkt.planPickPlace(scene, pick, place, undefined, { robot: "ur5e" });
        const tcp = path.tcpPositions();
        const what = `${file} ${JSON.stringify(pick)} → ${JSON.stringify(place)}`;
        assert.equal(path.robot, "ur5e");
        assert.ok(path.duration <= 30, `${what}: ${path.duration} s`);
        assert.ok(miss(tcp, pick) <= 5e-4 && miss(tcp, place) <= 5e-4, what);
        path.free();
      }
    }
    scene.free();
    set.free();
  }
});

test("planPickPlace with the paper's method gives the same pick and place, its own arc", () => {
  const set = loadSet("data/pick-place/3D-pick-box.json");
  const scene = mkt.pickPlaceScene(set);
  const { picks, places } = scene.toJSON();
  const auto = mkt.planPickPlace(scene, picks[1], places[1]);
  const paper = mkt.planPickPlace(scene, picks[1], places[1], "mkt");
  assert.ok(miss(paper.tcpPositions(), picks[1]) <= 5e-4 && miss(paper.tcpPositions(), places[1]) <= 5e-4);
  assert.notEqual(auto.duration, paper.duration, "the method reaches the core");
  auto.free();
  paper.free();
  scene.free();
  set.free();
});

test("bad input to pickPlaceScene and planPickPlace: clear errors, then a valid call works", () => {
  const letter = loadSet("data/letters/W.json");
  assert.throws(() => mkt.pickPlaceScene(letter), /pick-and-place needs 3D demonstrations/);
  letter.free();
  const set = loadSet("data/pick-place/3D-cube-pick.json");
  const scene = mkt.pickPlaceScene(set);
  const { picks, places } = scene.toJSON();
  assert.throws(() => mkt.planPickPlace(scene, [0.3, 0.1], places[0]), (e) => e.code === "invalid_options" && /pick must be 3 finite numbers/.test(e.message));
  assert.throws(() => mkt.planPickPlace(scene, picks[0], [0.3, NaN, 0.1]), (e) => e.code === "invalid_options" && /place/.test(e.message));
  assert.throws(() => mkt.planPickPlace(scene, picks[0], places[0], "mtk"), (e) => e.code === "invalid_options" && /unknown method `mtk`.*auto/.test(e.message));
  assert.throws(() => mkt.planPickPlace(scene, picks[0], places[0], undefined, { robto: "ur5" }), /unknown field `robto`/);
  // A place far beyond the arm's reach.
  assert.throws(() => mkt.planPickPlace(scene, picks[0], [2.5, 0, 0.1]), /reach/);
  // The same place through planPickPlacePartial: the path comes back with its bad stretches.
  const partial = mkt.planPickPlacePartial(scene, picks[0], [2.5, 0, 0.1]);
  const intervals = partial.intervals();
  assert.ok(intervals.length > 0 && intervals.every((iv) => iv.message.length > 0 && iv.t <= iv.tEnd));
  assert.ok(partial.joints().every(Number.isFinite));
  assert.throws(() => partial.export("urscript"), /cannot be exported/);
  partial.free();
  assert.throws(() => mkt.planPickPlacePartial(scene, [0.3], places[0]), (e) => e.code === "invalid_options" && /^planPickPlacePartial: pick/.test(e.message));
  const whole = mkt.planPickPlacePartial(scene, picks[1], places[1], "auto", { robot: "ur5e" });
  assert.deepEqual(whole.intervals(), []);
  whole.free();
  const ok = mkt.planPickPlace(scene, picks[0], places[0]);
  assert.ok(ok.sampleCount > 0 && ok.export("urscript").startsWith("def "));
  ok.free();
  scene.free();
  set.free();
});

test("planPickPlace equals the app's own composition (fitDemosToWorkspace, fit K = 6, Transfer, ur5PathPartial)", () => {
  // www/pickplace.js composes the pipeline from these bindings; the core pipeline must give
  // the same joints. The case: 3D-cube-pick P2 → L2 on the UR5 (43 s and out of the workspace
  // with `mkt` before the default became `auto`).
  const raw = loadSet("data/pick-place/3D-cube-pick.json");
  const scene = mkt.pickPlaceScene(raw);
  const { picks, places, start, end, timeRange } = scene.toJSON();
  const demos = mkt.fitDemosToWorkspace(raw);
  const model = mkt.fit(demos, { k: 6, dtw: false, samples: 200 });
  const repro = model.reproduceEvenly(200);
  const modelTimes = model.toJSON().timeRange;
  const n = repro.mean.length / 3;
  const appStart = [...repro.mean.slice(0, 3)];
  const appEnd = [...repro.mean.slice(3 * (n - 1))];
  assert.ok(distance(appStart, start) < 1e-12 && distance(appEnd, end) < 1e-12, "the same source pick and place");
  const [pick, place] = [picks[1], places[1]];
  const transfer = new mkt.Transfer(model, { method: "auto", sourceVia: [appStart, appEnd], sourceViaTimes: modelTimes, targetVia: [pick, place] });
  assert.deepEqual([...modelTimes], timeRange);
  const traj = transfer.targetTrajectory();
  const app = mkt.ur5PathPartial(traj.t, traj.mean, "pick-place", { robot: "ur5", tcp: [0, 0, 0.15], taskPose: "as-is", pick, place });
  const core = mkt.planPickPlace(scene, pick, place, "auto", { robot: "ur5" });
  assert.deepEqual(app.intervals(), []);
  assert.equal(core.sampleCount, app.sampleCount);
  const [a, b] = [app.joints(), core.joints()];
  let worst = 0;
  for (let i = 0; i < a.length; i++) worst = Math.max(worst, Math.abs(a[i] - b[i]));
  assert.ok(worst <= 1e-9, `joints differ by ${worst} rad`);
  assert.ok(core.duration <= 30, `${core.duration} s`);
  [app, core, transfer, model, demos, scene, raw].forEach((h) => h.free());
});
