// www/persist.js's choice of the state to start from (issue 14: an edit made less than 150 ms
// before a reload was lost, because the URL, written late, won over localStorage).
import { test } from "node:test";
import assert from "node:assert/strict";
import { startHash } from "../../www/persist.js";

const A = "hw?letter=W&k=4";
const B = "hw?letter=W&k=4&via=0:1:2,5:3:4";

test("a reload that comes back with the replaced or the written URL starts from the tab's newest state", () => {
  const session = { previous: A, latest: B };
  assert.equal(startHash(`#${A}`, session), B, "the reload began before the last write");
  assert.equal(startHash(`#${B}`, session), B, "the last write reached the URL");
});

test("a link typed or pasted wins, and without a session the URL is used", () => {
  const other = "hw?letter=C&k=3";
  assert.equal(startHash(`#${other}`, { previous: A, latest: B }), other);
  assert.equal(startHash(`#${A}`, null), A);
  assert.equal(startHash("", null), "", "no hash: the caller reads localStorage");
  assert.equal(startHash(`#${A}`, { previous: A }), A, "a malformed session is ignored");
  assert.equal(startHash(`#${A}`, { previous: A, latest: 7 }), A);
});

test("the robot-path settings round-trip through the hash (issue 26, item 10)", async () => {
  const { encodeState, decodeState } = await import("../../www/persist.js");
  const path = ["3", "duration", "21.73", "1.2", "0.15", "waypoints", "200"];
  const hash = encodeState({ view: "pp", hw: null, pp: { robot: "ur5e", dataset: "3D-pick-box", method: "auto", pair: [1, 1], path } });
  assert.match(hash, /path=3,duration,21\.73,1\.2,0\.15,waypoints,200/);
  assert.deepEqual(decodeState(`#${hash}`).pp.path, path);
  // Characters that would break the list are dropped, not carried into the link.
  const odd = encodeState({ view: "pp", hw: null, pp: { robot: "ur5", dataset: "d", method: "auto", path: ["a,b", "1&2"] } });
  assert.deepEqual(decodeState(`#${odd}`).pp.path, ["ab", "12"]);
});

test("core messages are numbered from 1 as the page counts (issue 26, item 9)", async () => {
  const { oneBased } = await import("../../www/ui.js");
  assert.equal(
    oneBased("segment 0 (via-points 0–1) held no Gaussian component: source component 2 was split into 5 pieces"),
    "segment 1 (via-points 1–2) held no Gaussian component: source component 3 was split into 5 pieces",
  );
  assert.equal(oneBased("target via-points 1 and 2 (almost) coincide"), "target via-points 2 and 3 (almost) coincide");
  assert.equal(oneBased("components 3 and 4: β_k = β_{k+1} has no root; used t = 12.5000"), "components 4 and 5: β_k = β_{k+1} has no root; used t = 12.5000");
  assert.equal(oneBased("needs at least 2 via-points; K = 4 components"), "needs at least 2 via-points; K = 4 components", "counts before the word are not indices");
});
