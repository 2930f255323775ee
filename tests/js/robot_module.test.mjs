// The package's two modules (issue 13, item 7): the browser entry loads only the start module
// with `init`/`initSync`; the robot module (UR5, joint paths, CSV/MAT import) comes with
// `loadRobot`/`loadRobotSync`. Before it is loaded its calls throw a coded error and JSON
// import still works; once loaded, CSV and MAT files are read and the two-step
// planPickPlace (transfer in the start module, joint path in the robot module) plans exactly
// the path of its two public halves. This file loads the package itself (not helpers.mjs,
// which loads both modules), so it runs as a page does before the user needs the robot.
import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { execFileSync } from "node:child_process";

const root = new URL("../../", import.meta.url);
const pkg = new URL("pkg/", root);
const mkt = await import(new URL("mkt_gmm.js", pkg));
mkt.initSync({ module: readFileSync(new URL("mkt_gmm_bg.wasm", pkg)) });
const bytes = (relative) => new Uint8Array(readFileSync(new URL(relative, root)));
const csv = new TextEncoder().encode("t,x,y\n0,0,0\n1,1,1\n2,2,4\n3,3,9\n");

test("before loadRobot: robot calls throw robot_not_loaded, CSV/MAT import throws needs_robot, JSON import and fit work", () => {
  assert.equal(mkt.robotLoaded(), false);
  assert.throws(() => mkt.ur5Fk("ur5", [0, 0, 0, 0, 0, 0]), (e) => e.code === "robot_not_loaded" && /loadRobot\(\)/.test(e.message) && /ur5Fk/.test(e.message));
  assert.throws(() => mkt.ur5Path(Float64Array.of(0, 1), Float64Array.of(0, 0, 1, 1), "writing"), (e) => e.code === "robot_not_loaded");
  assert.throws(() => mkt.importDemos("a.csv", csv), (e) => e.code === "needs_robot" && /CSV/.test(e.message) && /loadRobot\(\)/.test(e.message));
  assert.throws(() => mkt.importDemos("l.mat", bytes("tests/fixtures/mat/letters-z.mat")), (e) => e.code === "needs_robot" && /MAT/.test(e.message));
  // Other import errors keep their codes: an unknown format is not sent to the robot module.
  assert.throws(() => mkt.importDemos("x.bin", Uint8Array.of(0, 1, 2, 255)), (e) => e.code === "invalid_file" && /unknown format/.test(e.message));
  const set = mkt.importDemos("W.json", bytes("data/pick-place/3D-pick-box.json"));
  const scene = mkt.pickPlaceScene(set);
  const { picks, places } = scene.toJSON();
  assert.throws(() => mkt.planPickPlacePartial(scene, picks[0], places[0]), (e) => e.code === "robot_not_loaded");
  scene.free();
  set.free();
});

test("loadRobot before init is refused with code not_initialised (the robot module imports the start module's exports); with an init under way it waits for it", () => {
  // A fresh package in a child process: here the start module is already initialised.
  const script = `
    import { readFileSync } from "node:fs";
    const mkt = await import(${JSON.stringify(new URL("mkt_gmm.js", pkg).href)});
    const robot = readFileSync(new URL("mkt_gmm_robot_bg.wasm", ${JSON.stringify(pkg.href)}));
    const seen = [];
    await mkt.loadRobot({ module_or_path: robot }).catch((e) => seen.push(e.code, /init\\(\\)/.test(e.message)));
    try { mkt.loadRobotSync({ module: robot }); } catch (e) { seen.push(e.code); }
    seen.push(mkt.robotLoaded());
    // Both started together: loadRobot waits for the init under way.
    const start = readFileSync(new URL("mkt_gmm_bg.wasm", ${JSON.stringify(pkg.href)}));
    await Promise.all([mkt.default({ module_or_path: start }), mkt.loadRobot({ module_or_path: robot })]);
    seen.push(mkt.robotLoaded(), mkt.ur5Fk("ur5", [0, 0, 0, 0, 0, 0]).length);
    console.log(JSON.stringify(seen));`;
  const out = execFileSync(process.execPath, ["--input-type=module", "-e", script], { encoding: "utf8" });
  assert.deepEqual(JSON.parse(out), ["not_initialised", true, "not_initialised", false, true, 16]);
});

test("after loadRobotSync: CSV and MAT files are read (through the robot module) into start-module DemoSets", async () => {
  mkt.loadRobotSync({ module: readFileSync(new URL("mkt_gmm_robot_bg.wasm", pkg)) });
  assert.equal(mkt.robotLoaded(), true);
  await mkt.loadRobot(); // a second load does nothing
  const set = mkt.importDemos("a.csv", csv);
  assert.equal(set.demoCount, 1);
  assert.equal(set.dim, 2);
  assert.deepEqual(Array.from(set.times(0)), [0, 1, 2, 3]);
  assert.deepEqual(Array.from(set.points(0)), [0, 0, 1, 1, 2, 4, 3, 9]);
  // It is a start-module handle: fit takes it.
  const model = mkt.fit(set, { k: 1, samples: 4 });
  assert.equal(model.componentCount, 1);
  model.free();
  set.free();
  const mat = mkt.importDemos("letters-z.mat", bytes("tests/fixtures/mat/letters-z.mat"));
  assert.equal(mat.demoCount, 3);
  assert.equal(mat.dim, 2);
  mat.free();
  // Errors of the robot module's readers come through with their codes.
  assert.throws(() => mkt.importDemos("bad.csv", new TextEncoder().encode("t,x,y\n0,1\n")), (e) => e.code === "invalid_file" || e.code === "invalid_demos");
  assert.equal(mkt.ur5Fk("ur5", [0, 0, 0, 0, 0, 0]).length, 16);
});

test("planPickPlace across the two modules equals its halves: the scene's transfer and carry, then ur5Path as-is through pick and place", async () => {
  mkt.loadRobotSync({ module: readFileSync(new URL("mkt_gmm_robot_bg.wasm", pkg)) });
  const set = mkt.importDemos("3D-pick-box.json", bytes("data/pick-place/3D-pick-box.json"));
  const scene = mkt.pickPlaceScene(set);
  const s = scene.toJSON();
  const [pick, place] = [s.picks[1], s.places[2]];
  const model = scene.model;
  // The start module's half: the scene's transfer and its carry (kinematics::carry: lift-off
  // to set-down, docs/pick-place.md); the robot module's half: ur5Path of that carry, as-is.
  const raw = await import(new URL("mkt_gmm_raw.js", pkg));
  const transfer = new mkt.Transfer(model, { sourceVia: [s.start, s.end], sourceViaTimes: s.timeRange, targetVia: [pick, place], samples: 200 });
  const carried = raw._pickPlaceTransfer("planPickPlace", scene, Float64Array.from(pick), Float64Array.from(place), "auto");
  const options = { robot: "ur5e" };
  const halves = mkt.ur5Path(carried.t, carried.mean, "pick-place", { ...options, taskPose: "as-is", pick, place });
  const joined = mkt.planPickPlace(scene, pick, place, undefined, options);
  assert.ok(joined.sampleCount > 100);
  assert.deepEqual(joined.joints(), halves.joints());
  assert.deepEqual(joined.times(), halves.times());
  const partial = mkt.planPickPlacePartial(scene, pick, place, "auto", options);
  assert.deepEqual(partial.joints(), halves.joints());
  // Bad arguments of either half are named after the public call.
  assert.throws(() => mkt.planPickPlace(scene, [0, 0], place), (e) => e.code === "invalid_argument" && /planPickPlace: pick/.test(e.message));
  assert.throws(() => mkt.planPickPlace(scene, pick, place, "nope"), (e) => e.code === "invalid_options" && /unknown method/.test(e.message));
  assert.throws(() => mkt.planPickPlacePartial(scene, pick, place, "auto", { speeed: 1 }), (e) => e.code === "invalid_options" && /planPickPlacePartial options/.test(e.message));
  for (const h of [joined, partial, halves, transfer, model, scene, set]) h.free();
});

test("CSV and MAT files cross from the robot module bit for bit: the same sets as the JSON route", () => {
  const values = [0.1, -0.5, 1e-300, 123456789.12345679, 2 ** -1074, -7.25e12];
  const rows = values.map((v, i) => [i / 3, v, values[(i + 1) % values.length]]);
  const csvText = "t,x,y\n" + rows.map((r) => r.join(",")).join("\n") + "\n";
  const json = JSON.stringify({ name: "odd", dt: null, demos: [{ t: rows.map((r) => r[0]), x: rows.map((r) => [r[1], r[2]]) }] });
  const fromCsv = mkt.importDemos("odd.csv", new TextEncoder().encode(csvText));
  const fromJson = mkt.importDemos("odd.json", new TextEncoder().encode(json));
  assert.equal(fromCsv.toJson(), fromJson.toJson());
  // Each MAT fixture: its demos, re-read from the set's own JSON, are the same set.
  for (const file of ["letters-z.mat", "dsopt-z.mat", "lasa-plain.mat"]) {
    const set = mkt.importDemos(file, bytes(`tests/fixtures/mat/${file}`));
    const again = mkt.importDemos(set.name + ".json", new TextEncoder().encode(set.toJson()));
    assert.equal(again.toJson(), set.toJson(), file);
    assert.ok(set.demoCount >= 1 && (set.dim === 2 || set.dim === 3), file);
    for (const h of [set, again]) h.free();
  }
  for (const h of [fromCsv, fromJson]) h.free();
});

test("the robot module reads CSV and MAT only: JSON is the start module's (so the robot module carries no JSON parser)", async () => {
  const robotRaw = await import(new URL("mkt_gmm_robot_raw.js", pkg)); // the instance loadRobotSync set up
  const arrays = robotRaw._importDemosArrays("a.csv", csv);
  assert.deepEqual([arrays.dim, [...arrays.lengths], arrays.points.length, arrays.times.length], [2, [4], 8, 4]);
  assert.throws(() => robotRaw._importDemosArrays("W.json", bytes("data/letters/W.json")), (e) => e.code === "invalid_argument" && /W\.json is a JSON file; importDemos reads it/.test(e.message));
  // Through the package, both formats still come back as DemoSets.
  for (const set of [mkt.importDemos("W.json", bytes("data/letters/W.json")), mkt.importDemos("a.csv", csv)]) {
    assert.ok(set.demoCount >= 1);
    set.free();
  }
});
