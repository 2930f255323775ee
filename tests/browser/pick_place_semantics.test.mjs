// Issue 24, "the app behaves the same": the pick-and-place semantics of the core
// (docs/pick-place.md; tests/pick_place_semantics.rs natively) checked on the joint paths the
// real page plans, in headless Chromium, for offered pairs chosen with the app's own controls
// (both shipped 3D sets, both robots), after dragging a pick and a place marker with real mouse
// events, after typing a place and a pick at other heights, and on issue 24's own app case.
// Against the app of main at 9b56947 (before issue 24, the same read-only hook added) every
// case but the FK self-check fails: no vertical lift-off (0–4 mm), the carry at the pick's
// height (3D-cube-pick P1→L1 down to z = 0.033 m, floor 0.154 m), and in issue 24's case the
// path starting with the grasp, 33.2 mm above the pick.
//
// Each path is read from the page (window.mktState.pickPlace.plannedPath(): the joints, phases
// and gripper events of the JointPath it holds) and checked with a forward kinematics written
// here from the DH tables of /work/shared/UR5.md §2 (standard DH, A_i = Rz(q_i) Tz(d_i) Tx(a_i)
// Rx(α_i)), not the package's: the TCP is the flange frame moved by the page's gripper offset.
// The pick and the place are where the object's bottom stands, and the TCP is there:
//   - every `grasp` sample is within 1 mm of the pick, every `release` sample within 1 mm of
//     the place (so some sample is at each);
//   - the descent onto the pick and the lift-off after the grasp (up to the carry), and the
//     set-down before the release and the retreat after it, stay within 1 mm of the vertical
//     through the pick or the place, the lift-off and the set-down spanning the 5 cm lift;
//   - during the carry (`task`) the TCP, the object's bottom, is at or above
//     max(pick z, place z, 0) + 0.02 m − 1 mm;
//   - the TCP is never below the table (z ≥ 0).
//
//   node --test tests/browser/pick_place_semantics.test.mjs     (needs pkg/ built: scripts/build-wasm.sh)
import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { choosePickPlace, openApp, shownPickPlaceErrors, state } from "./harness.mjs";

const MM = 1e-3;
const LIFT = 0.05; // the default lift-off height (docs/pick-place.md, `liftHeight`)
const CLEARANCE = 0.02; // the default carry clearance (`carryClearance`)

// ---- independent FK (UR5.md §2) ----
/** (d1, a2, a3, d4, d5, d6) of UR5.md §2. */
const DH = {
  ur5: [0.089159, -0.425, -0.39225, 0.10915, 0.09465, 0.0823],
  ur5e: [0.1625, -0.425, -0.3922, 0.1333, 0.0997, 0.0996],
};

const mul = (A, B) => A.map((row) => [0, 1, 2, 3].map((j) => row[0] * B[0][j] + row[1] * B[1][j] + row[2] * B[2][j] + row[3] * B[3][j]));

function link(q, d, a, alpha) {
  const [cq, sq, ca, sa] = [Math.cos(q), Math.sin(q), Math.cos(alpha), Math.sin(alpha)];
  return [
    [cq, -sq * ca, sq * sa, a * cq],
    [sq, cq * ca, -cq * sa, a * sq],
    [0, sa, ca, d],
    [0, 0, 0, 1],
  ];
}

/** The TCP position (base frame) for joints q: the flange frame of the DH product, moved by `tcp` in it. */
function tcpOf(robot, q, tcp) {
  const [d1, a2, a3, d4, d5, d6] = DH[robot];
  const h = Math.PI / 2;
  const table = [[d1, 0, h], [0, a2, 0], [0, a3, 0], [d4, 0, h], [d5, 0, -h], [d6, 0, 0]];
  let F = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]];
  table.forEach(([d, a, alpha], i) => (F = mul(F, link(q[i], d, a, alpha))));
  return [0, 1, 2].map((r) => F[r][0] * tcp[0] + F[r][1] * tcp[1] + F[r][2] * tcp[2] + F[r][3]);
}

test("the independent FK reproduces UR5.md §2's zero-pose check", () => {
  // "at q = 0 the UR5 flange origin is (a2+a3, −(d4+d6), d1−d5) = (−0.81725, −0.19145, −0.005491)"
  const p = tcpOf("ur5", [0, 0, 0, 0, 0, 0], [0, 0, 0]);
  [-0.81725, -0.19145, -0.005491].forEach((v, i) => assert.ok(Math.abs(p[i] - v) < 1e-9, `axis ${i}: ${p[i]} vs ${v}`));
});

// ---- the checks ----
const dist = (p, q) => Math.hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]);
const horizontal = (p, q) => Math.hypot(p[0] - q[0], p[1] - q[1]);
const fmtP = (p) => `(${p.map((v) => v.toFixed(4)).join(", ")})`;

/**
 * Every semantic property of one planned path (as the page holds it), checked by the FK above.
 * Returns the list of what is broken (empty when all holds) and some figures for diagnostics.
 */
function checkPath(path) {
  const bad = [];
  const { robot, tcp, pick, place, t, phases } = path;
  const n = t.length;
  if (!n || path.q.length !== 6 * n || phases.length !== n) return { bad: [`a path of ${n} samples, ${path.q.length} joint values, ${phases.length} phases`] };
  const x = Array.from({ length: n }, (_, i) => tcpOf(robot, path.q.slice(6 * i, 6 * i + 6), tcp));
  const idx = (ph) => phases.flatMap((p, i) => (p === ph ? [i] : []));
  const grasp = idx("grasp");
  const release = idx("release");
  if (!grasp.length || !release.length) return { bad: [`no grasp (${grasp.length}) or no release (${release.length}) phase`] };
  const gEnd = grasp[grasp.length - 1], gStart = grasp[0];
  const rStart = release[0], rEnd = release[release.length - 1];
  // The gripper events the page uses to show the object carried agree with the phases.
  if (Math.abs(path.events.grasp - t[gEnd]) > 1e-9) bad.push(`the grasp event at ${path.events.grasp} s, the last grasp sample at ${t[gEnd]} s`);
  if (Math.abs(path.events.release - t[rStart]) > 1e-9) bad.push(`the release event at ${path.events.release} s, the first release sample at ${t[rStart]} s`);
  if (phases[0] !== "approach") bad.push(`the path starts in phase ${phases[0]}, not above the pick (approach)`);
  // Grasp and release exactly at the pick and the place.
  const worst = (ids, at) => ids.reduce((m, i) => Math.max(m, dist(x[i], at)), 0);
  const graspMiss = worst(grasp, pick), releaseMiss = worst(release, place);
  if (graspMiss > MM) bad.push(`the grasp is ${(graspMiss / MM).toFixed(2)} mm from the pick ${fmtP(pick)} (TCP ${fmtP(x[gStart])})`);
  if (releaseMiss > MM) bad.push(`the release is ${(releaseMiss / MM).toFixed(2)} mm from the place ${fmtP(place)} (TCP ${fmtP(x[rStart])})`);
  const nearestPick = Math.min(...x.map((p) => dist(p, pick)));
  const nearestPlace = Math.min(...x.map((p) => dist(p, place)));
  if (nearestPick > MM) bad.push(`no sample within 1 mm of the pick (nearest ${(nearestPick / MM).toFixed(2)} mm)`);
  if (nearestPlace > MM) bad.push(`no sample within 1 mm of the place (nearest ${(nearestPlace / MM).toFixed(2)} mm)`);
  // The carry: from the first task sample after the grasp to the last before the release.
  let firstTask = -1, lastTask = -1;
  for (let i = gEnd; i < n; i++) if (phases[i] === "task") { firstTask = i; break; }
  for (let i = rStart; i >= 0; i--) if (phases[i] === "task") { lastTask = i; break; }
  if (firstTask < 0 || lastTask < firstTask) return { bad: [...bad, "no carry (task phase) between the grasp and the release"] };
  // Vertical stretches: the descent (start → grasp), the lift-off (grasp → carry), the
  // set-down (carry → release) and the retreat (release → end), each within 1 mm of the
  // vertical through its point and never below it.
  const vertical = (what, from, to, at) => {
    let side = 0, low = Infinity, high = -Infinity;
    for (let i = from; i <= to; i++) {
      side = Math.max(side, horizontal(x[i], at));
      low = Math.min(low, x[i][2]);
      high = Math.max(high, x[i][2]);
    }
    if (side > MM) bad.push(`the ${what} leaves the vertical through ${fmtP(at)} by ${(side / MM).toFixed(2)} mm`);
    if (low < at[2] - MM) bad.push(`the ${what} goes ${((at[2] - low) / MM).toFixed(2)} mm below ${fmtP(at)}`);
    return { side, rise: high - at[2] };
  };
  vertical("descent onto the pick", 0, gStart, pick);
  const lift = vertical("lift-off", gEnd, firstTask - 1, pick);
  const setDown = vertical("set-down", lastTask + 1, rStart, place);
  vertical("retreat from the place", rEnd, n - 1, place);
  if (lift.rise < LIFT - MM) bad.push(`the vertical lift-off rises only ${(lift.rise / MM).toFixed(1)} mm above the pick`);
  if (setDown.rise < LIFT - MM) bad.push(`the vertical set-down starts only ${(setDown.rise / MM).toFixed(1)} mm above the place`);
  // The carried object's bottom (the TCP) clear of the table and both surfaces.
  const floor = Math.max(pick[2], place[2], 0) + CLEARANCE;
  let carryLow = Infinity, lowAt = 0;
  for (let i = firstTask; i <= lastTask; i++) if (x[i][2] < carryLow) { carryLow = x[i][2]; lowAt = i; }
  if (carryLow < floor - MM) bad.push(`the carry goes down to z = ${carryLow.toFixed(4)} m at t = ${t[lowAt].toFixed(3)} s, below the floor ${floor.toFixed(4)} m`);
  // (1e-9 m: the FK's rounding at a pick or place on the table itself, z = 0.)
  const tcpLow = Math.min(...x.map((p) => p[2]));
  if (tcpLow < -1e-9) bad.push(`the TCP goes ${(-tcpLow / MM).toFixed(2)} mm below the table`);
  return {
    bad,
    figures: `${n} samples, grasp ${(graspMiss * 1e6).toFixed(2)} µm, release ${(releaseMiss * 1e6).toFixed(2)} µm, lift-off ${(lift.side * 1e6).toFixed(2)} µm off vertical over ${(lift.rise * 100).toFixed(1)} cm, set-down ${(setDown.side * 1e6).toFixed(2)} µm over ${(setDown.rise * 100).toFixed(1)} cm, carry ≥ ${carryLow.toFixed(4)} m (floor ${floor.toFixed(4)})`,
  };
}

// ---- the page ----
let page, problems, close;

before(async () => {
  ({ page, problems, close } = await openApp({ pickPlace: true }));
});

after(() => close?.());

const pp = async () => (await state(page)).pickPlace;
const planned = () => page.evaluate(() => window.mktState.pickPlace.plannedPath());
const shownErrors = () => shownPickPlaceErrors(page);

/** The path the page holds for the chosen pair, checked; `what` names the case in messages. */
async function assertSemantics(t, what) {
  const s = await pp();
  assert.equal(s.intervals.length, 0, `${what}: no infeasible stretch (${JSON.stringify(s.intervals)})`);
  assert.deepEqual(await shownErrors(), [], `${what}: no error shown`);
  const path = await planned();
  assert.ok(path, `${what}: the page holds a joint path`);
  assert.equal(path.robot, s.robot);
  assert.deepEqual(path.pick, s.picks[s.pair[0]], `${what}: the path is the chosen pick's`);
  assert.deepEqual(path.place, s.places[s.pair[1]], `${what}: the path is the chosen place's`);
  const { bad, figures } = checkPath(path);
  t.diagnostic(`${what}: pick ${fmtP(path.pick)} → place ${fmtP(path.place)}: ${figures ?? ""}`);
  assert.deepEqual(bad, [], `${what}: pick ${fmtP(path.pick)} → place ${fmtP(path.place)}`);
  return path;
}

const choose = (dataset, robot) => choosePickPlace(page, dataset, robot);

async function choosePair(i, j) {
  await page.selectOption("#pp-pick", String(i));
  await page.selectOption("#pp-place", String(j));
  await page.waitForFunction(([a, b]) => { const s = window.mktState.pickPlace; return s.pair[0] === a && s.pair[1] === b; }, [i, j]);
}

/** Types `value` into the locations table's input named `label` (e.g. "place 3 z"), as a user does. */
async function typeLocation(label, value) {
  const input = page.locator(`#pp-locations input[aria-label="${label}"]`);
  await input.fill(String(value));
  await input.dispatchEvent("change");
}

// A few of the nine offered pairs per set and robot (the full grid plays in pickplace-pairs.test.mjs).
const PAIRS = [[0, 0], [1, 2], [2, 1]];

for (const dataset of ["3D-pick-box", "3D-cube-pick"]) {
  for (const robot of ["ur5", "ur5e"]) {
    test(`${dataset} on ${robot}: offered pairs grasp at the pick, lift and set down vertically, carry clear`, async (t) => {
      await choose(dataset, robot);
      for (const [i, j] of PAIRS) {
        await choosePair(i, j);
        await assertSemantics(t, `${dataset} ${robot} P${i + 1}→L${j + 1}`);
      }
    });
  }
}

/**
 * Drags the `kind` marker of the chosen pair with real mouse events to the table spot (x, y):
 * press on it, move in steps, release. The pixels → metres map of the view is measured during
 * the drag (the page moves the marker live), so the drag does not depend on the camera's
 * framing. Resolves to the location before and after.
 */
async function dragMarkerTo(kind, [x, y]) {
  const s = await pp();
  const index = kind === "pick" ? s.pair[0] : s.pair[1];
  const list = kind === "pick" ? "picks" : "places";
  const [sx, sy] = s.markerScreen[list][index];
  const box = await page.locator("#pp-canvas").boundingBox();
  const from = s[list][index];
  const where = async () => (await pp())[list][index];
  let px = box.x + sx, py = box.y + sy;
  await page.mouse.move(px, py);
  await page.mouse.down();
  const moveBy = async (dx, dy, steps = 4) => {
    for (let k = 1; k <= steps; k++) await page.mouse.move(px + (dx * k) / steps, py + (dy * k) / steps);
    px += dx;
    py += dy;
  };
  for (let round = 0; round < 3; round++) {
    // The local Jacobian d(x, y)/d(px, py) from two small moves, then a Newton step to (x, y).
    const p0 = await where();
    await moveBy(8, 0, 1);
    const p1 = await where();
    await moveBy(-8, 8, 1);
    const p2 = await where();
    await moveBy(0, -8, 1);
    // p1 = p0 + 8 (a, c) after (+8, 0) px; p2 = p0 + 8 (b, d) after (0, +8) px in all.
    const [a, c] = [(p1[0] - p0[0]) / 8, (p1[1] - p0[1]) / 8];
    const [b, d] = [(p2[0] - p0[0]) / 8, (p2[1] - p0[1]) / 8];
    const det = a * d - b * c;
    const [ex, ey] = [x - p0[0], y - p0[1]];
    if (Math.hypot(ex, ey) < 0.002 || !Number.isFinite(det) || det === 0) break;
    await moveBy((d * ex - b * ey) / det, (-c * ex + a * ey) / det, 12);
  }
  await page.mouse.up();
  const after = await pp();
  assert.deepEqual(after.active, { kind, index }, `the drag took the ${kind} marker`);
  return { from, to: after[list][index] };
}

test("a dragged pick marker and a dragged place marker: the new path keeps the semantics", async (t) => {
  await choose("3D-pick-box", "ur5e");
  await choosePair(1, 1);
  for (const [kind, target] of [["pick", [-0.5, -0.15]], ["place", [-0.35, 0.4]]]) {
    const { from, to } = await dragMarkerTo(kind, target);
    const moved = horizontal(from, to);
    t.diagnostic(`${kind} dragged from ${fmtP(from)} to ${fmtP(to)} (${(moved * 100).toFixed(1)} cm; aimed at ${fmtP(target)})`);
    assert.ok(moved > 0.03, `the drag moved the ${kind} on the table (${(moved * 100).toFixed(1)} cm)`);
    assert.ok(horizontal(to, target) < 0.01, `the ${kind} landed within 1 cm of ${fmtP(target)}: ${fmtP(to)}`);
    assert.equal(to[2], from[2], "a plain drag keeps the height");
    await assertSemantics(t, `dragged ${kind}`);
  }
});

test("typed locations at other heights (place raised, pick on the table): the new path keeps the semantics", async (t) => {
  await choose("3D-cube-pick", "ur5");
  await choosePair(0, 2);
  const before = await pp();
  const placeZ = Math.round((before.places[2][2] + 0.04) * 1000) / 1000;
  await typeLocation("place 3 z", placeZ);
  let s = await pp();
  assert.equal(s.places[2][2], placeZ, "the typed place height is taken");
  await assertSemantics(t, `place typed at z = ${placeZ}`);
  await typeLocation("pick 1 z", 0);
  s = await pp();
  assert.equal(s.picks[0][2], 0, "the typed pick height is taken");
  assert.ok(s.places[2][2] - s.picks[0][2] > 0.03, "pick and place at different heights");
  await assertSemantics(t, "pick typed at z = 0");
});

test("issue 24's app case, typed: 3D-pick-box (−0.3149, −0.2296, 0.0317) → (−0.4752, 0.3525, 0.0441) grasps at the pick, not in the air", async (t) => {
  // Before: the first phase was `grasp`, at TCP z = 0.0649 (33 mm above the pick).
  await choose("3D-pick-box", "ur5");
  await choosePair(0, 0);
  const [pick, place] = [[-0.3149, -0.2296, 0.0317], [-0.4752, 0.3525, 0.0441]];
  for (let a = 0; a < 3; a++) await typeLocation(`pick 1 ${"xyz"[a]}`, pick[a]);
  for (let a = 0; a < 3; a++) await typeLocation(`place 1 ${"xyz"[a]}`, place[a]);
  const s = await pp();
  assert.deepEqual([s.picks[0], s.places[0]], [pick, place], "the typed locations are taken");
  await assertSemantics(t, "issue 24 app case");
});

test("the object is drawn where the safety model has it: standing on its surface at the pick and the place, its bottom at the TCP while held", async (t) => {
  // Before: the app drew the cube's centre 3 cm below the TCP and the stands 5.5 cm below the
  // pick and place, where the safety model (src/kinematics/safety.rs, `CarriedObject`) has the
  // object's bottom face at the TCP and on the surface at the grasp height.
  await choose("3D-cube-pick", "ur5");
  await choosePair(1, 2);
  const path = await planned();
  const s0 = await pp();
  for (const [i, at] of [...s0.picks, ...s0.places].entries()) {
    assert.ok(Math.abs(s0.stands[i].z - Math.max(0, at[2])) < 1e-12, `stand ${i} top at z = ${s0.stands[i].z}, the location at ${at[2]}`);
  }
  const [tg, tr, T] = [path.events.grasp, path.events.release, path.t[path.t.length - 1]];
  let held = 0, worst = 0;
  for (const f of [0.02, 0.2, 0.35, 0.5, 0.65, 0.8, 0.98]) {
    await page.locator("#pp-scrub").fill(String(Math.round(f * 1000)));
    const s = await pp();
    const tcp = tcpOf(path.robot, s.q, path.tcp);
    const expected = s.time < tg ? path.pick : s.time >= tr ? path.place : tcp;
    assert.equal(s.carrying, s.time >= tg && s.time < tr, `carrying at t = ${s.time}`);
    assert.ok(s.objectBottom, `an object drawn at t = ${s.time}`);
    const miss = dist(s.objectBottom, expected);
    worst = Math.max(worst, miss);
    if (s.carrying) held++;
    assert.ok(miss < MM, `t = ${s.time.toFixed(3)} s of ${T.toFixed(3)} (${s.carrying ? "held" : "standing"}): the object's bottom drawn at ${fmtP(s.objectBottom)}, the model has it at ${fmtP(expected)}`);
  }
  assert.ok(held >= 2, `some scrubbed times fall in the carry (${held})`);
  t.diagnostic(`object bottom within ${(worst * 1e6).toFixed(2)} µm of the model at 7 scrubbed times (${held} held)`);
});

test("no console errors or warnings", () => {
  assert.deepEqual(problems, []);
});
