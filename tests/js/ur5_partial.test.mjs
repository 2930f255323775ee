// Issue 12, partial failure from JS: ur5PathPartial returns a path that is infeasible in parts
// (the arm holds its last feasible pose there) with its infeasible intervals, refuses to export
// it, and returns no intervals for a feasible path. Input: a synthetic carried arc in the base
// frame (x = 0.45 m, y −0.25 → 0.25 m, z 0.05 m + a 0.14 m lift), as in
// tests/issue_12_pick_place.rs.
import { test } from "node:test";
import assert from "node:assert/strict";
import { mkt } from "./helpers.mjs";

function arc() {
  const n = 300, t = new Float64Array(n), x = new Float64Array(3 * n);
  for (let i = 0; i < n; i++) {
    const s = i / (n - 1);
    t[i] = 4 * s;
    x.set([0.45, -0.25 + 0.5 * s, 0.05 + 1.8 * s * (1 - s) * (s - 0.3)], 3 * i);
  }
  return { t, x };
}

test("an unreachable approach and retreat come back as intervals, the carried part feasible", () => {
  const { t, x } = arc();
  const p = mkt.ur5PathPartial(t, x, "pick-place", { taskPose: "as-is", approachHeight: 0.6 });
  const feasible = p.feasible();
  const phases = p.phases();
  const intervals = p.intervals();
  assert.ok(intervals.length > 0);
  assert.equal(feasible.length, p.sampleCount);
  for (const iv of intervals) {
    assert.ok(["approach", "retreat"].includes(iv.phase), JSON.stringify(iv));
    assert.ok(["unreachable", "clearance", "limit"].includes(iv.reason), JSON.stringify(iv));
    assert.ok(iv.t <= iv.tEnd && iv.first <= iv.last && iv.message.length > 0);
    for (let i = iv.first; i <= iv.last; i++) assert.equal(feasible[i], 0);
  }
  phases.forEach((ph, i) => { if (ph === "task") assert.equal(feasible[i], 1, `sample ${i}`); });
  assert.ok(p.joints().every(Number.isFinite));
  assert.throws(() => p.export("urscript"), /cannot be exported/);
  // Every export is refused, with the code ur5Path throws for the first stretch (before,
  // exportMeta and exportWarnings answered, and export threw code invalid_argument), and the
  // plain data says it is infeasible (before, JSON.stringify(path) looked like a runnable path).
  const code = { unreachable: "unreachable", clearance: "unsafe", limit: "over_limit", speed: "over_limit" }[intervals[0].reason];
  for (const call of [() => p.export("csv"), () => p.exportMeta("csv"), () => p.exportWarnings("urscript")]) {
    assert.throws(call, (e) => e.code === code && /^JointPath\.export\w*: this path is infeasible in \d+ stretch\(es\)/.test(e.message));
  }
  const data = JSON.parse(JSON.stringify(p));
  assert.equal(data.feasible, false);
  assert.deepEqual(data.intervals, intervals);
  p.free();
  const ok = mkt.ur5PathPartial(t, x, "pick-place", { taskPose: "as-is" });
  assert.deepEqual(ok.intervals(), []);
  assert.equal(ok.toJSON().feasible, true);
  assert.ok(ok.feasible().every((f) => f === 1));
  assert.ok(ok.export("urscript").startsWith("def "));
  ok.free();
});
