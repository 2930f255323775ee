// The UR5 bindings from JS: FK against the committed public test vectors
// (tests/fixtures/ur5_fk_examples.json, provenance in the README beside it), IK round trips and
// the listed solution count and branch, singularity kinds, link frames, a pick-and-place and a
// writing joint path whose every export parses back, and every error path followed by a valid
// call (the module never traps).
import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { mkt, root, loadSet, allFinite, assertRejects } from "./helpers.mjs";

const fixture = JSON.parse(readFileSync(new URL("tests/fixtures/ur5_fk_examples.json", root), "utf8"));
const TOL = fixture.suggested_tolerance.T_abs; // 1e-9

const maxAbsDiff = (a, b) => a.reduce((m, v, i) => Math.max(m, Math.abs(v - b[i])), 0);
/** Angles equal modulo 2π. */
const sameAngles = (a, b, tol) => a.every((v, i) => Math.abs(Math.atan2(Math.sin(v - b[i]), Math.cos(v - b[i]))) < tol);

test("ur5Fk matches every public vector to 1e-9, as a row-major 4×4", () => {
  assert.equal(fixture.vectors.length, 10);
  for (const v of fixture.vectors) {
    const T = mkt.ur5Fk(v.robot, Float64Array.from(v.q));
    assert.ok(T instanceof Float64Array && T.length === 16, v.id);
    assert.ok(maxAbsDiff(T, v.T.flat()) < TOL, `${v.id}: off by ${maxAbsDiff(T, v.T.flat())}`);
  }
});

test("ur5Fk with a TCP offset moves the point along the flange axes", () => {
  const q = Float64Array.from(fixture.vectors[2].q);
  const F = mkt.ur5Fk("ur5", q);
  const T = mkt.ur5Fk("ur5", q, { tcp: [0, 0, 0.15] });
  for (let r = 0; r < 3; r++) {
    assert.ok(Math.abs(T[4 * r + 3] - (F[4 * r + 3] + 0.15 * F[4 * r + 2])) < 1e-12, `row ${r}`);
    for (let c = 0; c < 3; c++) assert.equal(T[4 * r + c], F[4 * r + c]);
  }
});

test("ur5Ik: the listed count and branch, every solution round-trips through ur5Fk to 1e-9", () => {
  for (const v of fixture.vectors) {
    for (const pose of [v.T.flat(), v.T.slice(0, 3).flat()]) {
      const { solutions, unsolved } = mkt.ur5Ik(v.robot, Float64Array.from(pose));
      assert.equal(solutions.length + unsolved.length, 8, v.id);
      for (const s of solutions) {
        assert.ok(Number.isInteger(s.branch) && s.branch >= 0 && s.branch < 8);
        assert.ok(s.q.every((a) => a > -Math.PI - 1e-12 && a <= Math.PI + 1e-12), `${v.id}: angles in (−π, π]`);
        const err = maxAbsDiff(mkt.ur5Fk(v.robot, Float64Array.from(s.q)), v.T.flat());
        assert.ok(err < TOL, `${v.id} branch ${s.branch}: FK round trip off by ${err}`);
      }
      if (v.ik_solution_count !== undefined) {
        assert.equal(solutions.length, v.ik_solution_count, v.id);
        const mine = solutions.find((s) => s.branch === v.branch);
        assert.ok(mine && sameAngles(mine.q, v.q, 1e-9), `${v.id}: branch ${v.branch} gives back q`);
      }
    }
  }
});

test("ur5Ik with a TCP inverts ur5Fk with the same TCP; q6 picks the free angle at a wrist singularity", () => {
  const v = fixture.vectors[3];
  const tcp = [0.01, -0.02, 0.15, 0.1, 0.2, -0.3];
  const T = mkt.ur5Fk("ur5", Float64Array.from(v.q), { tcp });
  const { solutions } = mkt.ur5Ik("ur5", T, { tcp });
  assert.equal(solutions.length, 8);
  assert.ok(solutions.some((s) => s.branch === v.branch && sameAngles(s.q, v.q, 1e-9)));
  // q5 = 0 is an exact wrist singularity (UR5.md §13): every solution there takes the q6 given.
  const singular = mkt.ur5Fk("ur5", Float64Array.of(0.4, -1.2, 1.3, -0.7, 0, 0.9));
  const sols = mkt.ur5Ik("ur5", singular, { q6: 0.7 }).solutions;
  assert.equal(sols.length, 8);
  let free = 0;
  for (const s of sols) {
    assert.ok(maxAbsDiff(mkt.ur5Fk("ur5", Float64Array.from(s.q)), singular) < TOL);
    if (Math.abs(Math.sin(s.q[4])) < 1e-12) {
      free++;
      assert.ok(Math.abs(s.q[5] - 0.7) < 1e-12, `branch ${s.branch}: q6 = ${s.q[5]}`);
    }
  }
  assert.ok(free > 0, "some solutions sit at the singularity");
  // Out of reach: no solution, each branch says why.
  const far = Float64Array.of(1, 0, 0, 3, 0, 1, 0, 0, 0, 0, 1, 0);
  const r = mkt.ur5Ik("ur5", far);
  assert.equal(r.solutions.length, 0);
  assert.ok(r.unsolved.every((u) => /reach|cylinder/.test(u.reason)));
});

test("ur5Singularities reports the kinds of the public vectors", () => {
  for (const v of fixture.vectors) {
    const s = mkt.ur5Singularities(v.robot, Float64Array.from(v.q));
    assert.ok(Math.abs(s.sinQ3 - v.singularity.sin_q3) < 1e-12 && Math.abs(s.sinQ5 - v.singularity.sin_q5) < 1e-12, v.id);
    assert.ok(Math.abs(s.shoulderR - v.singularity.shoulder_r_m) < 1e-12, v.id);
    const d4 = fixture.robots[v.robot].d4;
    const expected = [
      Math.hypot(v.singularity.shoulder_r_m, d4) - d4 < 0.05 && "shoulder",
      Math.abs(v.singularity.sin_q3) < 0.1 && "elbow",
      Math.abs(v.singularity.sin_q5) < 0.1 && "wrist",
    ].filter(Boolean);
    assert.deepEqual(s.kinds, expected, v.id);
  }
  // The upright pose is singular in all three ways.
  assert.deepEqual(mkt.ur5Singularities("ur5", Float64Array.from(fixture.vectors[1].q)).kinds, ["shoulder", "elbow", "wrist"]);
  assert.deepEqual(mkt.ur5Singularities("ur5", Float64Array.from(fixture.vectors[2].q), { wrist: 0, elbow: 0, shoulder: 0 }).kinds, []);
  // A negative threshold would never warn: refused by name (before, it gave a report).
  assert.throws(
    () => mkt.ur5Singularities("ur5", Float64Array.from(fixture.vectors[1].q), { wrist: -1 }),
    (e) => e.code === "invalid_options" && e.message === "ur5Singularities thresholds: invalid parameter `wrist`: is -1; give a finite threshold ≥ 0",
  );
});

test("ur5LinkFrames: 7 rigid frames, base identity, the last equal to ur5Fk", () => {
  for (const v of fixture.vectors) {
    const f = mkt.ur5LinkFrames(v.robot, Float64Array.from(v.q));
    assert.equal(f.length, 7 * 16);
    assert.deepEqual(Array.from(f.subarray(0, 16)), [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]);
    assert.ok(maxAbsDiff(f.subarray(96), v.T.flat()) < 1e-12, v.id);
    // Frame 1 sits d1 above the base.
    assert.ok(Math.abs(f[16 + 11] - fixture.robots[v.robot].d1) < 1e-15);
  }
  const info = mkt.ur5Robot("ur5e");
  assert.deepEqual(info.dh, fixture.robots.ur5e);
  assert.equal(info.rateHz, 500);
});

/** A path's exports all parse back, with joint values matching the path to 9 decimals. */
function checkExports(path) {
  const n = path.sampleCount;
  const q = path.joints();
  const t = path.times();
  assert.equal(q.length, 6 * n);
  assert.ok(allFinite(q) && allFinite(t) && allFinite(path.velocities()));
  const script = path.export("urscript");
  assert.match(script, /^def mktgmm_path\(\):/m);
  assert.match(script, /^end\s*$/m);
  // The servoj stream, or past 2 000 lines the decimated movel program (the default).
  const servo = script.match(/servoj\(/g) ?? [];
  assert.ok(servo.length > 0 || (/movel\(\[/.test(script) && script.split("\n").length <= 2001), "a servoj stream or a movel program");
  assert.match(path.export("urscript-cartesian"), /move[lp]\(p\[/);
  const ros = JSON.parse(path.export("ros-json"));
  const points = ros.points ?? ros.joint_trajectory?.points ?? ros.trajectory?.points;
  assert.ok(Array.isArray(points) && points.length >= 2, "ROS points");
  assert.equal(points[0].positions.length, 6);
  assert.ok("sec" in points[0].time_from_start, "ROS 2 time fields by default");
  assert.ok(points.at(-1).velocities.every((v) => v === 0), "the last point is exactly at rest (ROS 2 Jazzy)");
  assert.match(path.export("ros-yaml"), /positions:/);
  const csv = path.export("csv").trim().split("\n");
  assert.equal(csv.length, n + 1, "header + one row per sample");
  const last = csv[n].split(",").map(Number);
  assert.equal(last.length, 7);
  assert.ok(Math.abs(last[0] - t[n - 1]) < 1e-9);
  for (let j = 0; j < 6; j++) assert.ok(Math.abs(last[1 + j] - q[6 * (n - 1) + j]) <= 5e-10, `joint ${j}`);
  const rtde = path.export("csv-rtde").trim().split("\n");
  assert.match(rtde[0], /^timestamp target_q_0/);
  const meta = JSON.parse(path.exportMeta("csv"));
  assert.equal(typeof meta, "object");
  // Joint steps stay within the planning limit (no jump) and speeds within it.
  const limit = path.velocityLimit();
  const peak = path.peakVelocity();
  for (let j = 0; j < 6; j++) assert.ok(peak[j] <= limit[j] * (1 + 1e-9), `joint ${j} peak speed ${peak[j]} over ${limit[j]}`);
  for (let i = 1; i < n; i++) {
    for (let j = 0; j < 6; j++) assert.ok(Math.abs(q[6 * i + j] - q[6 * (i - 1) + j]) <= limit[j] * path.dt * 1.5, `jump at sample ${i}`);
  }
}

test("a writing joint path for the letter W: times, joints, phases, and every export parses", () => {
  const set = loadSet("data/letters/W.json");
  const model = mkt.fit(set, { k: 4, samples: 100 });
  const r = model.reproduceEvenly(120);
  const path = mkt.ur5Path(r.t, r.mean, "writing", { robot: "ur5" });
  assert.equal(path.robot, "ur5");
  assert.ok(Math.abs(path.dt - 1 / 125) < 1e-12);
  assert.ok(path.timeScale >= 1);
  const phases = path.phases();
  assert.equal(phases.length, path.sampleCount);
  assert.equal(phases[0], "approach");
  assert.ok(phases.includes("task") && phases.at(-1) === "retreat");
  assert.equal(path.summary().kind, "writing");
  assert.deepEqual(Object.values(path.events()).filter((v) => v !== undefined), [], "no gripper events on a writing path");
  checkExports(path);
  // ROS 1 on request, a body-only script, a named program: the options given to ur5Path.
  const ros1 = mkt.ur5Path(r.t, r.mean, "writing", { ros1: true, bodyOnly: true, programName: "w_letter" });
  assert.ok("secs" in JSON.parse(ros1.export("ros-json")).points[0].time_from_start);
  assert.doesNotMatch(ros1.export("urscript"), /^def /m);
  ros1.free();
  path.free();
  model.free();
  set.free();
});

test("a pick-and-place joint path on the UR5e: grasp and release events, and every export parses", () => {
  const set = loadSet("data/pick-place/3D-pick-box.json");
  const moved = mkt.fitDemosToWorkspace(set);
  assert.equal(moved.demoCount, set.demoCount);
  const model = mkt.fit(moved, { k: 5, samples: 100 });
  const r = model.reproduceEvenly(100);
  const path = mkt.ur5Path(r.t, r.mean, "pick-place", { robot: "ur5e", taskPose: "as-is", tcp: [0, 0, 0.15] });
  assert.equal(path.robot, "ur5e");
  assert.ok(Math.abs(path.dt - 1 / 500) < 1e-12);
  const ev = path.events();
  assert.ok(ev.grasp > 0 && ev.release > ev.grasp, JSON.stringify(ev));
  const tcp = path.tcpPositions();
  assert.equal(tcp.length, 3 * path.sampleCount);
  // The TCP of each sample is FK of its joints plus the 0.15 m tool.
  const q = path.joints();
  for (const i of [0, path.sampleCount >> 1, path.sampleCount - 1]) {
    const T = mkt.ur5Fk("ur5e", q.subarray(6 * i, 6 * i + 6), { tcp: [0, 0, 0.15] });
    for (let a = 0; a < 3; a++) assert.ok(Math.abs(T[4 * a + 3] - tcp[3 * i + a]) < 1e-6, `sample ${i} axis ${a}`);
  }
  checkExports(path);
  for (const h of [path, model, moved, set]) h.free();
});

test("pick-and-place exports: the gripper output and payload lines in order, a decimated program, export warnings", () => {
  const set = loadSet("data/pick-place/3D-pick-box.json");
  const moved = mkt.fitDemosToWorkspace(set);
  const model = mkt.fit(moved, { k: 5, samples: 100 });
  const r = model.reproduceEvenly(100);
  const base = { robot: "ur5e", taskPose: "as-is", gripper: "digital-out:1", payload: 0.5, toolPayload: 1 };
  const full = mkt.ur5Path(r.t, r.mean, "pick-place", { ...base, servoj: true });
  const stream = full.export("urscript");
  assert.ok(stream.split("\n").length > 2000);
  assert.ok(full.exportWarnings("urscript").some((w) => /over 2000/.test(w)));
  // Without `servoj`, a stream that long is written as the decimated movel program (0.5 mm).
  const auto = mkt.ur5Path(r.t, r.mean, "pick-place", base);
  const decimated = auto.export("urscript");
  assert.ok(decimated.split("\n").length <= 2001 && /movel\(\[/.test(decimated) && !/servoj\(/.test(decimated));
  assert.match(decimated, /within 0\.500 mm/);
  assert.deepEqual(auto.exportWarnings("urscript"), []);
  auto.free();
  const short = mkt.ur5Path(r.t, r.mean, "pick-place", { ...base, tolerance: 0.5 });
  const script = short.export("urscript");
  assert.deepEqual(short.exportWarnings("urscript"), []);
  assert.ok(script.split("\n").length < 300 && /movel\(\[/.test(script));
  const at = (needle) => script.indexOf(needle);
  const order = [
    "set_standard_digital_out(1, True)",
    "set_target_payload(1.5, [0, 0, 0])",
    "set_standard_digital_out(1, False)",
    "set_target_payload(1, [0, 0, 0])",
  ].map(at);
  assert.ok(order.every((i, k) => i >= 0 && (k === 0 || i > order[k - 1])), JSON.stringify(order));
  for (const [extra, pattern] of [
    [{ payload: -1 }, /invalid parameter `payload`/],
    [{ gripper: "vacuum" }, /digital-out:N/],
    [{ programName: "end" }, /reserved URScript word/],
  ]) {
    // Refused when the path is planned (before, ur5Path accepted them and the export threw).
    rejects(() => mkt.ur5Path(r.t, r.mean, "pick-place", { ...base, ...extra }), pattern);
  }
  for (const h of [full, short, model, moved, set]) h.free();
});

test("errors and warnings name the options as JS spells them (`maxTimeScale`), never by a CLI flag", () => {
  const model = mkt.fit(loadSet("data/letters/W.json"), { k: 4, samples: 100 });
  const r = model.reproduceEvenly(120);
  const messageOf = (call) => {
    try {
      call();
    } catch (e) {
      return e.message;
    }
    assert.fail(`no error from ${call}`);
  };
  const messages = {
    force: messageOf(() => mkt.ur5Path(r.t, r.mean, "writing", { amax: 6 })),
    vmaxScale: messageOf(() => mkt.ur5Path(r.t, r.mean, "writing", { vmaxScale: 2 })),
    maxTimeScale: messageOf(() => mkt.ur5Path(r.t, r.mean, "writing", { duration: 0.05, maxTimeScale: 1 })),
    press: messageOf(() => mkt.ur5Path(r.t, r.mean, "writing", { press: 0.5 })),
    graspScript: messageOf(() => mkt.ur5Path(r.t, r.mean, "writing", { gripper: "vacuum" }).export("urscript")),
    tolerance: messageOf(() => mkt.ur5Path(r.t, r.mean, "writing", { waypoints: 10, tolerance: 1 }).export("urscript")),
    linkClearance: messageOf(() => mkt.ur5Path(r.t, r.mean, "writing", { linkClearance: 5 })),
  };
  const path = mkt.ur5Path(r.t, r.mean, "writing", { payload: 0.5, duration: 40, servoj: true });
  const warnings = path.exportWarnings("urscript");
  assert.equal(warnings.length, 3, JSON.stringify(warnings));
  [messages.waypoints, messages.gripper, messages.toolPayload] = warnings;
  const expected = {
    force: "`force`",
    vmaxScale: "`vmaxScale`",
    maxTimeScale: "`maxTimeScale`",
    press: "invalid parameter `press`",
    graspScript: "`graspScript` and `releaseScript`",
    tolerance: "give `waypoints` or `tolerance`, not both",
    linkClearance: "`linkClearance`",
    gripper: "`gripper` and `payload`",
    toolPayload: "`toolPayload`",
    waypoints: "`waypoints` (a count) or `tolerance` (mm)",
  };
  for (const [what, text] of Object.entries(messages)) {
    assert.ok(text.includes(expected[what]), `${what}: ${JSON.stringify(text)} lacks ${expected[what]}`);
    assert.doesNotMatch(text, /--[a-z]/, `${what} names a CLI flag`);
  }
  assert.doesNotMatch(path.export("urscript"), /--[a-z]/);
  path.free();
  model.free();
});

/** `call` throws a plain Error matching `pattern`; a valid UR5 call right after works. */
function rejects(call, pattern) {
  assertRejects(call, pattern, () => {
    const T = mkt.ur5Fk("ur5", Float64Array.from(fixture.vectors[2].q));
    assert.ok(maxAbsDiff(T, fixture.vectors[2].T.flat()) < TOL, "the next valid call works");
  });
}

test("every UR5 error path throws the core's text, and the next call works", () => {
  const home = Float64Array.from(fixture.vectors[2].q);
  const line = (n, d) => [Float64Array.from({ length: n }, (_, i) => i), Float64Array.from({ length: n * d }, (_, i) => 0.01 * (i % d) + 0.001 * i)];
  const [t2, x2] = line(20, 2);
  rejects(() => mkt.ur5Fk("ur10", home), /unknown robot `ur10`; use one of ur5, ur5e/);
  rejects(() => mkt.ur5Fk("ur5", Float64Array.of(0, 0, 0)), /q has 3 values; give the 6 joint angles/);
  rejects(() => mkt.ur5Fk("ur5", Float64Array.of(0, 0, NaN, 0, 0, 0)), /value NaN at index 2/);
  rejects(() => mkt.ur5Fk("ur5", home, { tcp: [0, 0] }), /2 values given; expected \[x, y, z\]/);
  rejects(() => mkt.ur5Fk("ur5", home, { tool: 1 }), /unknown field `tool`/);
  rejects(() => mkt.ur5Ik("ur5", Float64Array.of(1, 0, 0)), /pose has 3 values/);
  rejects(() => mkt.ur5Ik("ur5", Float64Array.of(1, 0, 0, 0.3, 0, 2, 0, 0, 0, 0, 1, 0)), /invalid pose: the rotation part is not a rotation matrix/);
  rejects(() => mkt.ur5Ik("ur5", Float64Array.of(1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 1, 1)), /last row of the 4×4 pose/);
  rejects(() => mkt.ur5Ik("ur5", Float64Array.of(1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, Infinity)), /not a finite number/);
  rejects(() => mkt.ur5Ik("ur5", Float64Array.from(fixture.vectors[2].T.flat()), { q6: NaN }), /q6 is not a finite number/);
  rejects(() => mkt.ur5LinkFrames("ur5", Float64Array.of(1)), /q has 1 values/);
  rejects(() => mkt.ur5Singularities("ur5", home, { wrist: NaN }), /`wrist`: is NaN; give a finite threshold ≥ 0/);
  rejects(() => mkt.ur5Robot("abb"), /unknown robot `abb`/);
  rejects(() => mkt.ur5Path(t2, x2, "drawing"), /invalid parameter `task`: `drawing`; use `writing` or `pick-place`/);
  rejects(() => mkt.ur5Path(t2, x2, "pick-place"), /x\[0\] has 2 values; the pick-place task takes 3D positions/);
  rejects(() => mkt.ur5Path(t2.subarray(0, 15), x2, "writing"), /x holds 40 numbers, which is not a whole row per time for 15 times/);
  rejects(() => mkt.ur5Path(Float64Array.of(0), Float64Array.of(0, 0), "writing"), /1 samples; a path needs at least 2/);
  rejects(() => mkt.ur5Path(Float64Array.of(1, 0), Float64Array.of(0, 0, 1, 1), "writing"), /times must increase strictly/);
  rejects(() => mkt.ur5Path(t2, x2.map((v, i) => (i === 7 ? NaN : v)), "writing"), /not a finite number/);
  rejects(() => mkt.ur5Path(t2, x2, "writing", { letterHieght: 0.1 }), /unknown field `letterHieght`/);
  rejects(() => mkt.ur5Path(t2, x2, "writing", { robot: "ur3" }), /unknown robot `ur3`/);
  rejects(() => mkt.ur5Path(t2, x2, "writing", { letterHeight: -1 }), /invalid parameter `letterHeight`/);
  rejects(() => mkt.ur5Path(t2, x2, "writing", { tcp: [0, 0, NaN] }), /tcp/);
  rejects(() => mkt.ur5Path(t2, x2, "writing", { plane: [5, 0, 0, 0, 0, 0] }), /samples cannot be reached: t = /);
  rejects(() => mkt.ur5Path(t2, x2, "writing", { rate: 1000 }), /invalid parameter `rate`: 1000 Hz/);
  rejects(() => mkt.ur5Path(t2, x2, "writing", { duration: 0.001, maxTimeScale: 1 }), /exceed the joint limits at time scale/);
  rejects(() => mkt.ur5Path(t2, x2, "writing", { duration: 1e9 }), /invalid parameter `duration`: .* over the limit of 1000000 samples; give a shorter `duration`$/);
  rejects(() => mkt.ur5Path(t2, x2, "writing", { speed: 1e-9 }), /invalid parameter `speed`: .* over the limit of 1000000 samples; give a higher `speed`$/);
  const ok = mkt.ur5Path(t2, x2, "writing");
  rejects(() => ok.export("pdf"), /invalid parameter `format`: `pdf`; use one of urscript/);
  rejects(() => ok.exportMeta("docx"), /`docx`/);
  rejects(() => mkt.ur5Path(t2, x2, "writing", { servoGain: 5 }), /invalid parameter `servoGain`: 5; servoj accepts 100 to 2000/);
  assert.ok(ok.export("csv").length > 0, "the path still exports after the errors");
  ok.free();
  const set = loadSet("data/letters/C.json");
  rejects(() => mkt.fitDemosToWorkspace(set), /pick-and-place needs 3D demonstrations/);
  set.free();
});
