// Transfer through the JS API: the interactive handle (move one via-point, read the
// trajectory back), its agreement with a fresh one-shot transfer, the four methods, the target
// model, and every error path followed by a valid call.
import { test } from "node:test";
import assert from "node:assert/strict";
import { mkt, loadSet, allFinite, assertRejects } from "./helpers.mjs";

const set = loadSet("data/letters/W.json");
const model = mkt.fit(set, { k: 10 });
const D = 2;
const source = model.reproduceEvenly(200).mean;
const at = (i) => [source[i * D], source[i * D + 1]];
const size = Math.hypot(...[0, 1].map((a) => Math.max(...source.filter((_, i) => i % D === a)) - Math.min(...source.filter((_, i) => i % D === a))));
// Start, middle and end of the source reproduction; the middle one moves.
const sourceVia = [at(0), at(100), at(199)];
const moved = [at(0), [at(100)[0] + 2, at(100)[1] + 3], at(199)];

/** The target trajectory's point nearest in time to `t`. */
function pointAt(transfer, traj, t) {
  const times = transfer.times();
  let best = 0;
  for (let i = 1; i < times.length; i++) if (Math.abs(times[i] - t) < Math.abs(times[best] - t)) best = i;
  return [traj[best * D], traj[best * D + 1]];
}

test("fit W, move one via-point, read back a trajectory through it", () => {
  const transfer = new mkt.Transfer(model, { sourceVia, targetVia: sourceVia });
  assert.equal(transfer.viaCount, 3);
  assert.equal(transfer.sampleCount, 200);
  assert.equal(transfer.method, "auto");
  const out = new Float64Array(transfer.sampleCount * D);
  transfer.setTarget(1, Float64Array.from(moved[1]));
  transfer.trajectoryInto(out);
  assert.ok(allFinite(out));
  const viaTimes = transfer.viaTimes();
  for (let m = 0; m < 3; m++) {
    const p = pointAt(transfer, out, viaTimes[m]);
    const err = Math.hypot(p[0] - moved[m][0], p[1] - moved[m][1]);
    assert.ok(err < 0.05 * size, `via-point ${m}: ${err} from the target (size ${size})`);
  }
  const metrics = transfer.result().metrics;
  assert.ok(metrics.viaErrorMax < 0.05 * size, JSON.stringify(metrics));
  assert.deepEqual(transfer.trajectory(), out);
  transfer.free();
});

test("an interactive update gives exactly the one-shot transfer of the same targets", () => {
  const interactive = new mkt.Transfer(model, { sourceVia, targetVia: sourceVia });
  interactive.setTarget(1, Float64Array.from(moved[1]));
  interactive.setTarget(1, Float64Array.from([moved[1][0] - 1, moved[1][1]])); // drag on
  interactive.setTarget(1, Float64Array.from(moved[1]));
  const oneShot = new mkt.Transfer(model, { sourceVia, targetVia: moved });
  assert.deepEqual(interactive.trajectory(), oneShot.trajectory());
  assert.deepEqual(interactive.priors(), oneShot.priors());
  assert.deepEqual(interactive.pseudoVia(), oneShot.pseudoVia());
  assert.equal(interactive.resultJson(), oneShot.resultJson());
  const fromJson = mkt.Transfer.fromTaskJson(model, JSON.stringify({ source_via: sourceVia, target_via: moved }));
  assert.deepEqual(fromJson.trajectory(), oneShot.trajectory());
  for (const h of [interactive, oneShot, fromJson]) h.free();
});

test("the four methods; direct is the source; the target model reproduces the target", () => {
  const results = {};
  for (const method of ["auto", "mkt", "mkt-similarity", "direct", "affine"]) {
    const t = new mkt.Transfer(model, { sourceVia, targetVia: moved, method, samples: 120 });
    assert.equal(t.method, method);
    const traj = t.trajectory();
    assert.equal(traj.length, 120 * D);
    assert.ok(allFinite(traj));
    results[method] = t.result();
    assert.ok(Array.isArray(t.warnings()));
    if (method === "direct") {
      const src = model.reproduce(Float64Array.from(t.times())).mean;
      for (let i = 0; i < traj.length; i++) assert.ok(Math.abs(traj[i] - src[i]) <= 1e-9 * (1 + Math.abs(src[i])));
    }
    const target = t.targetModel();
    const r = target.reproduce(Float64Array.from(t.times()));
    for (let i = 0; i < traj.length; i++) assert.ok(Math.abs(r.mean[i] - traj[i]) <= 1e-9 * (1 + Math.abs(traj[i])), `${method} ${i}`);
    assert.ok(allFinite(r.covariance) && allFinite(r.beta));
    target.free();
    t.free();
  }
  assert.ok(results.mkt.metrics.viaErrorMean < results.direct.metrics.viaErrorMean);
  assert.equal(results.mkt.target.knowledge.length, 10);
});

/** `call` must throw an Error (not a trap) matching `pattern`; a valid transfer then works. */
function rejects(call, pattern) {
  assertRejects(call, pattern, () => {
    const t = new mkt.Transfer(model, { sourceVia, targetVia: moved, samples: 50 });
    assert.ok(allFinite(t.trajectory()));
    t.free();
  });
}

test("Transfer: every error path, each followed by a valid call", () => {
  const T = (task) => new mkt.Transfer(model, task).free();
  rejects(() => T(undefined), /1|0 source via-point\(s\); give at least two/);
  rejects(() => T({ sourceVia: [at(0)], targetVia: [at(0)] }), /1 source via-point\(s\); give at least two/);
  rejects(() => T({ sourceVia, targetVia: moved.slice(0, 2) }), /3 source via-points but 2 target via-points/);
  rejects(() => T({ sourceVia, targetVia: [at(0), [1, 2, 3], at(199)] }), /targetVia\[1\] has 3 coordinates but the model is 2D/);
  rejects(() => T({ sourceVia, targetVia: [at(0), [NaN, 1], at(199)] }), /targetVia\[1\] holds NaN/);
  rejects(() => T({ sourceVia, targetVia: moved, sourceViaTimes: [0, 100, 50] }), /sourceViaTimes\[2\] = 50 does not come after 100/);
  rejects(() => T({ sourceVia, targetVia: moved, sourceViaTimes: [0, 99, 5000] }), /sourceViaTimes\[2\] = 5000 lies outside the model's time range/);
  T({ sourceVia, targetVia: moved, sourceViaTimes: [0, 0.01, 199] }); // an empty segment: a component is split (no error)
  rejects(() => T({ sourceVia, targetVia: moved, method: "magic" }), /`method`: expected .*got the string "magic"/);
  rejects(() => T({ sourceVia, targetVia: moved, samples: 1 }), /`samples` is 1/);
  rejects(() => T({ sourceVia, targetVia: moved, samples: 1e8 }), /more than 67108864 numbers/);
  rejects(() => T({ sourceVia, targetVia: moved, via: 1 }), /Transfer task: unknown field `via`/);
  rejects(() => T({ sourceVia: "abc", targetVia: moved }), /Transfer task/);
  rejects(() => mkt.Transfer.fromTaskJson(model, "{"), /task JSON, line 1/);
  const t = new mkt.Transfer(model, { sourceVia, targetVia: moved });
  const before = t.trajectory();
  rejects(() => t.setTarget(3, Float64Array.of(0, 0)), /via-point index 3 is out of range; the task has 3/);
  rejects(() => t.setTarget(1, Float64Array.of(0)), /has 1 coordinates but the model is 2D/);
  rejects(() => t.setTarget(1, Float64Array.of(0, Infinity)), /not a finite number/);
  rejects(() => t.trajectoryInto(new Float64Array(3)), /buffer of 3 values given; 400 are needed/);
  assert.deepEqual(t.trajectory(), before, "a failed update leaves the transfer unchanged");
  t.free();
  rejects(() => t.trajectory(), /null pointer|destroyed|freed/i);
});

test("a target via-point beyond 1e12 times the source's size is refused the same way by the constructor and setTarget", () => {
  const far = [1e14, 1e14];
  for (const method of ["mkt", "auto", "promp"]) {
    assert.throws(
      () => new mkt.Transfer(model, { sourceVia, targetVia: [sourceVia[0], far, sourceVia[2]], method }),
      (e) => e.code === "invalid_task" && /^task: targetVia\[1\] is 1\.414e14 from the source via-points, more than 1e12 times their size/.test(e.message),
      method,
    );
  }
  const transfer = new mkt.Transfer(model, { sourceVia, targetVia: moved });
  const before = transfer.trajectory();
  assert.throws(() => transfer.setTarget(1, Float64Array.from(far)), (e) => e.code === "invalid_task" && /targetVia\[1\] is .* more than 1e12 times/.test(e.message));
  // The refused move changed nothing; far but allowed ones (1e10 and 1e11 × the size, which
  // once failed with "the transferred mixture is invalid") work everywhere.
  assert.deepEqual(transfer.trajectory(), before);
  for (const far of [1e10 * size, 1e11 * size]) {
    transfer.setTarget(1, Float64Array.of(far, far));
    assert.ok(allFinite(transfer.trajectory()) && allFinite(transfer.targetTrajectory().mean), `${far}`);
    assert.ok(transfer.result().metrics.viaErrorMax <= 1e-6 * far, `${far}: ${transfer.result().metrics.viaErrorMax}`);
  }
  transfer.free();
});
