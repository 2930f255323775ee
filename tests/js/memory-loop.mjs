// Run by package.test.mjs under `node --expose-gc`, with the handle kind as its argument:
// - `transfer`: 10 000 cycles of `new Transfer` + `setTarget` + `trajectory()` on the letter W;
// - `path`: 10 000 `ur5Path` of the letter W (a `JointPath` handle each, in the robot module);
// - `sync`: 10 000 `new Transfer` of the letter W with K = 8 (200 samples), in one synchronous
//   loop: no gc(), no yield, so no FinalizationRegistry callback frees one (issue 25);
// none of them freed, calling gc() and yielding to the event loop every 100 cycles (but `sync`:
// so that the FinalizationRegistry frees the forgotten handles); prints `memoryBytes()` (both
// modules) before, after 5 000 cycles (`mid`) and after, in bytes, as JSON.
import { mkt, loadSet } from "./helpers.mjs";

const kind = process.argv[2];
const model = mkt.fit(loadSet("data/letters/W.json"), { k: kind === "sync" ? 8 : 4 });
const source = model.reproduceEvenly(200).mean;
const via = [0, 100, 199].map((i) => [source[2 * i], source[2 * i + 1]]);
const writing = model.reproduceEvenly(60);
const cycles = {
  transfer(i) {
    const transfer = new mkt.Transfer(model, { sourceVia: via, targetVia: via });
    transfer.setTarget(1, Float64Array.of(via[1][0] + (i % 7), via[1][1]));
    transfer.trajectory();
  },
  path() {
    mkt.ur5Path(writing.t, writing.mean, "writing", {}).joints();
  },
  sync() {
    new mkt.Transfer(model, { sourceVia: via, targetVia: via });
  },
};
if (!(kind in cycles)) throw new Error(`memory-loop.mjs: give one of ${Object.keys(cycles).join(", ")}`);
const before = mkt.memoryBytes();
let mid;
for (let i = 0; i < 10_000; i++) {
  if (i === 5_000) mid = mkt.memoryBytes();
  cycles[kind](i);
  if (i % 100 === 99 && kind !== "sync") {
    globalThis.gc();
    await new Promise((resolve) => setTimeout(resolve, 0));
  }
}
console.log(JSON.stringify({ before, mid, after: mkt.memoryBytes() }));
