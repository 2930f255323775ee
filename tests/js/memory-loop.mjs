// Run by package.test.mjs under `node --expose-gc`: 10 000 cycles of `new Transfer` +
// `setTarget` + `trajectory()` on the letter W without `free()`, calling gc() and yielding to
// the event loop every 100 cycles (so that the FinalizationRegistry frees the forgotten
// handles); prints the WASM memory before and after, in bytes, as JSON.
import { mkt, loadSet } from "./helpers.mjs";

const model = mkt.fit(loadSet("data/letters/W.json"), { k: 4 });
const source = model.reproduceEvenly(200).mean;
const via = [0, 100, 199].map((i) => [source[2 * i], source[2 * i + 1]]);
const before = mkt.memoryBytes();
for (let i = 0; i < 10_000; i++) {
  const transfer = new mkt.Transfer(model, { sourceVia: via, targetVia: via });
  transfer.setTarget(1, Float64Array.of(via[1][0] + (i % 7), via[1][1]));
  transfer.trajectory();
  if (i % 100 === 99) {
    globalThis.gc();
    await new Promise((resolve) => setTimeout(resolve, 0));
  }
}
console.log(JSON.stringify({ before, after: mkt.memoryBytes() }));
