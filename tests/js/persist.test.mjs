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
