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
  // 3D-cube-pick's carry is horizontal like the target's, so the method's horizontal shape is
  // carried (docs/pick-place.md).
  const set = loadSet("data/pick-place/3D-cube-pick.json");
  const scene = mkt.pickPlaceScene(set);
  const { picks, places } = scene.toJSON();
  const auto = mkt.planPickPlace(scene, picks[1], places[1]);
  const paper = mkt.planPickPlace(scene, picks[1], places[1], "mkt");
  assert.ok(miss(paper.tcpPositions(), picks[1]) <= 5e-4 && miss(paper.tcpPositions(), places[1]) <= 5e-4);
  assert.notEqual(auto.duration, paper.duration, "the method reaches the core");
  // 3D-pick-box is a vertical lift, the target a horizontal move: the carry is the
  // demonstration's own profile, unrotated and unscaled, whatever the method.
  const boxSet = loadSet("data/pick-place/3D-pick-box.json");
  const box = mkt.pickPlaceScene(boxSet);
  const b = box.toJSON();
  const [boxAuto, boxPaper] = [mkt.planPickPlace(box, b.picks[1], b.places[1]), mkt.planPickPlace(box, b.picks[1], b.places[1], "mkt")];
  assert.deepEqual(boxAuto.joints(), boxPaper.joints());
  [auto, paper, scene, set, boxAuto, boxPaper, box, boxSet].forEach((h) => h.free());
});

test("bad input to pickPlaceScene and planPickPlace: clear errors, then a valid call works", () => {
  const letter = loadSet("data/letters/W.json");
  assert.throws(() => mkt.pickPlaceScene(letter), /pick-and-place needs 3D demonstrations/);
  letter.free();
  const set = loadSet("data/pick-place/3D-cube-pick.json");
  const scene = mkt.pickPlaceScene(set);
  const { picks, places } = scene.toJSON();
  assert.throws(() => mkt.planPickPlace(scene, [0.3, 0.1], places[0]), (e) => e.code === "invalid_argument" && /^planPickPlace: pick must be 3 finite numbers .* got 2 numbers/.test(e.message));
  assert.throws(() => mkt.planPickPlace(scene, picks[0], [0.3, NaN, 0.1]), (e) => e.code === "invalid_argument" && /^planPickPlace: place must be 3 finite numbers .* got \[0\.3, NaN, 0\.1\]/.test(e.message));
  assert.throws(() => mkt.planPickPlace(scene, picks[0], places[0], "mtk"), (e) => e.code === "invalid_options" && /unknown method `mtk`.*auto/.test(e.message));
  assert.throws(() => mkt.planPickPlace(scene, picks[0], places[0], undefined, { robto: "ur5" }), /unknown field `robto`/);
  // A place far beyond the arm's reach.
  assert.throws(() => mkt.planPickPlace(scene, picks[0], [2.5, 0, 0.1]), /reach/);
  // The same place through planPickPlacePartial: the path comes back with its bad stretches.
  const partial = mkt.planPickPlacePartial(scene, picks[0], [2.5, 0, 0.1]);
  const intervals = partial.intervals();
  assert.ok(intervals.length > 0 && intervals.every((iv) => iv.message.length > 0 && iv.t <= iv.tEnd));
  // `part` is a string where the reason names a joint or a link, and absent otherwise (the
  // types said `string | null`; the value was an own key set to undefined).
  assert.ok(intervals.some((iv) => iv.reason === "unreachable"));
  assert.ok(intervals.every((iv) => ("part" in iv ? typeof iv.part === "string" : iv.reason === "unreachable" || iv.reason === "speed")), JSON.stringify(intervals));
  assert.ok(partial.joints().every(Number.isFinite));
  assert.throws(() => partial.export("urscript"), /cannot be exported/);
  partial.free();
  assert.throws(() => mkt.planPickPlacePartial(scene, [0.3], places[0]), (e) => e.code === "invalid_argument" && /^planPickPlacePartial: pick/.test(e.message));
  const whole = mkt.planPickPlacePartial(scene, picks[1], places[1], "auto", { robot: "ur5e" });
  assert.deepEqual(whole.intervals(), []);
  whole.free();
  const ok = mkt.planPickPlace(scene, picks[0], places[0]);
  assert.ok(ok.sampleCount > 0 && ok.export("urscript").startsWith("def "));
  ok.free();
  scene.free();
  set.free();
});

test("planPickPlace and the bindings' two-step route (fitDemosToWorkspace, fit K = 6, Transfer, ur5PathPartial) both grasp at the pick and release at the place", () => {
  // www/pickplace.js plans with the core pipeline (planPickPlacePartial) where it has a scene,
  // and composes these bindings only for demonstrations without one. The core pipeline carries
  // the transfer's shape from a vertical lift-off to a set-down (docs/pick-place.md); the
  // two-step route plans the transferred arc as it is given. The case: 3D-cube-pick P2 → L2 on
  // the UR5 (43 s and out of the workspace with `mkt` before the default became `auto`).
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
  for (const [route, path] of [["bindings", app], ["core", core]]) {
    assert.ok(miss(path.tcpPositions(), pick) <= 5e-4 && miss(path.tcpPositions(), place) <= 5e-4, `${route}: pick and place`);
    assert.ok(path.duration <= 30, `${route}: ${path.duration} s`);
  }
  [app, core, transfer, model, demos, scene, raw].forEach((h) => h.free());
});

test("planPickPlace: the ProMP baseline learns from the scene's own demos and plans through pick and place", () => {
  // Before, "promp" (declared as a method of planPickPlace) threw code invalid_trajectory with
  // advice for the CLI ("give the demos (`mkt transfer --demos` …)"), though the scene holds them.
  const set = loadSet("data/pick-place/3D-cube-pick.json");
  const scene = mkt.pickPlaceScene(set);
  const { picks, places } = scene.toJSON();
  for (const [pick, place] of [[picks[0], places[0]], [picks[1], places[1]], [picks[2], places[2]]]) {
    const path = mkt.planPickPlace(scene, pick, place, "promp");
    const tcp = path.tcpPositions();
    assert.ok(miss(tcp, pick) <= 5e-4 && miss(tcp, place) <= 5e-4, `${pick} → ${place}`);
    assert.ok(path.joints().every(Number.isFinite));
    path.free();
  }
  scene.free();
  set.free();
});

test("planPickPlace: each bad pick, place or option is named, with a fix that works and a stable code", () => {
  const set = loadSet("data/pick-place/3D-cube-pick.json");
  const scene = mkt.pickPlaceScene(set);
  const { picks, places } = scene.toJSON();
  const [P, L] = [picks[1], places[1]];
  // Below the table: before, the error named `taskPose` (never given) and advised the `fit`
  // placement, which planPickPlace does not use.
  const below = (e) => e.code === "invalid_options" && /`pick`: is 0\.300 m below the table .*\(z ≥ 0\)/.test(e.message) && !/taskPose|fit/.test(e.message);
  assert.throws(() => mkt.planPickPlace(scene, [P[0], P[1], -0.3], L), below);
  assert.throws(() => mkt.planPickPlacePartial(scene, [P[0], P[1], -0.3], L), below);
  assert.throws(() => mkt.planPickPlace(scene, P, [L[0], L[1], -0.01]), (e) => e.code === "invalid_options" && /`place`: is 0\.010 m below the table/.test(e.message));
  // Options the scene sets itself are refused, not dropped without a word.
  // `taskPose: "fit"` too: it is the default, so only the bindings see it was given (before, it
  // was overridden by the as-is placement without a word); `"as-is"`, which is what is used, plans.
  for (const options of [{ taskPose: [0.1, 0.1, 0.1] }, { taskPose: "fit" }, Object.create({ taskPose: "fit" }), { pick: [0.4, 0, 0.1] }, Object.create({ place: [0.4, 0, 0.1] })]) {
    const name = ["taskPose", "pick", "place"].find((key) => options[key] !== undefined);
    for (const plan of [mkt.planPickPlace, mkt.planPickPlacePartial]) {
      assert.throws(
        () => plan(scene, P, L, undefined, options),
        (e) => e.code === "invalid_options" && e.message.includes(`\`${name}\`: a pick and place of the scene sets`) && /drop this option/.test(e.message),
        JSON.stringify(options),
      );
    }
  }
  const asIs = mkt.planPickPlace(scene, P, L, undefined, { taskPose: undefined });
  const given = mkt.planPickPlace(scene, P, L, undefined, { taskPose: "as-is" });
  assert.deepEqual(given.joints(), asIs.joints(), "taskPose as-is plans as the default does");
  for (const options of [{ taskPose: null }, Object.create({ taskPose: "as-is" })]) {
    const same = mkt.planPickPlace(scene, P, L, undefined, options);
    assert.deepEqual(same.joints(), asIs.joints(), "taskPose null or an inherited as-is");
    same.free();
  }
  asIs.free();
  given.free();
  // An export option its URScript would refuse: named when planning (before, only at the export).
  assert.throws(() => mkt.planPickPlace(scene, P, L, undefined, { gripper: "digital-out:9" }), (e) => e.code === "invalid_options" && /^invalid parameter `gripper`/.test(e.message));
  // Not numbers: before, "0.4" became 0.4, null 0 and true 1 (a plan to a point never given).
  for (const [pick, got] of [[["0.4", "0", "0.1"], "string at index 0"], [[null, P[1], P[2]], "null at index 0"], [[P[0], true, P[2]], "boolean at index 1"]]) {
    assert.throws(() => mkt.planPickPlace(scene, pick, L), (e) => e.code === "invalid_argument" && e.message === `planPickPlace: expected numbers, got ${got}`, got);
  }
  assert.throws(() => mkt.ur5Fk("ur5", [null, 0, 0, 0, 0, 0]), (e) => e.code === "invalid_argument" && e.message === "ur5Fk: expected numbers, got null at index 0");
  // The argument is named when it is not an array at all, and the call when the scene is missing.
  assert.throws(() => mkt.planPickPlace(scene, "x", L), (e) => e.code === "invalid_argument" && /^planPickPlace: pick must be 3 finite numbers .* got string$/.test(e.message));
  assert.throws(() => mkt.planPickPlace(scene, P, null), (e) => e.code === "invalid_argument" && /^planPickPlace: place .* got null$/.test(e.message));
  assert.throws(() => mkt.planPickPlace(undefined, P, L), (e) => e.code === "invalid_argument" && /^planPickPlace: expected a PickPlaceScene \(from pickPlaceScene\(\)\), got undefined$/.test(e.message));
  assert.throws(() => mkt.planPickPlace(), (e) => e.code === "invalid_argument" && /^planPickPlace: expected a PickPlaceScene/.test(e.message));
  assert.throws(() => mkt.planPickPlace(scene, P, L, "bogus"), (e) => e.code === "invalid_options" && /the methods are auto, .*, promp$/.test(e.message));
  // A pick and a place on the table (z = 0): before, the carry floor (5 mm below them) went
  // under the table and the plan was refused with "`taskPose`: … below the mounting plane".
  const onTable = mkt.planPickPlace(scene, [P[0], P[1], 0], [L[0], L[1], 0]);
  assert.ok(miss(onTable.tcpPositions(), [P[0], P[1], 0]) <= 5e-4 && miss(onTable.tcpPositions(), [L[0], L[1], 0]) <= 5e-4);
  onTable.free();
  const ok = mkt.planPickPlace(scene, P, L);
  assert.ok(ok.sampleCount > 0);
  ok.free();
  scene.free();
  set.free();
});

test("scene.model and scene.demos: one handle per scene, read as often as wanted without freeing", () => {
  // Before, every read copied the model or the demos into a new handle: 10 000 reads of
  // scene.demos.dim with gc() took the module's memory from 2.4 MB to 688 MB.
  const set = loadSet("data/pick-place/3D-pick-box.json");
  const scene = mkt.pickPlaceScene(set);
  assert.equal(scene.model, scene.model);
  assert.equal(scene.demos, scene.demos);
  const before = mkt.memoryBytes();
  for (let i = 0; i < 2000; i++) assert.equal(scene.demos.dim + scene.model.dim, 6);
  assert.ok(mkt.memoryBytes() - before <= 1 << 20, `${mkt.memoryBytes() - before} bytes more`);
  // Freeing it is allowed: the next read makes a new one.
  const first = scene.model;
  first.free();
  const second = scene.model;
  assert.notEqual(second, first);
  assert.equal(second.componentCount, 6);
  scene.free();
  assert.throws(() => scene.model, (e) => e.code === "freed" && /PickPlaceScene\.model/.test(e.message));
  assert.throws(() => new mkt.JointPath(), (e) => e.code === "no_constructor" && /ur5PathPartial\(\), planPickPlace\(\) or planPickPlacePartial\(\)/.test(e.message));
  assert.equal(second.componentCount, 6, "a model read from a scene outlives the scene");
  second.free();
  set.free();
});

test("a warning about the whole plan has no time; one about a stretch has its times", () => {
  // Before, the task mapping's warnings (out_of_workspace, a raised carry) came with t = tEnd = 0
  // and samples = 0, so a timeline put them at the start of the path.
  const set = loadSet("data/pick-place/3D-cube-pick.json");
  const scene = mkt.pickPlaceScene(set);
  const { picks, places } = scene.toJSON();
  const path = mkt.planPickPlacePartial(scene, picks[2], places[0], "mkt");
  const warnings = path.warnings();
  const whole = warnings.filter((w) => w.message.startsWith("out_of_workspace"));
  assert.ok(whole.length > 0, JSON.stringify(warnings.map((w) => w.message)));
  for (const w of whole) assert.ok(!("t" in w) && !("tEnd" in w) && !("samples" in w), JSON.stringify(w));
  for (const w of warnings.filter((w) => "t" in w)) assert.ok(w.t <= w.tEnd && w.samples > 0 && w.tEnd <= path.duration + 1e-9, JSON.stringify(w));
  path.free();
  // A path infeasible in parts keeps the whole plan's warnings too (before, warnings() was []
  // there, though summary().warnings held out_of_workspace: the case the warning is for).
  const far = mkt.planPickPlacePartial(scene, picks[0], [2.5, 0, 0.1]);
  assert.ok(far.intervals().length > 0);
  const listed = far.warnings().map((w) => w.message);
  assert.ok(far.summary().warnings.length > 0 && far.summary().warnings.every((m) => listed.includes(m)), JSON.stringify(listed));
  far.free();
  scene.free();
  set.free();
});
