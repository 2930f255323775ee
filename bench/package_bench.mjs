// The npm package's own figures (npm/README.md, "Figures"), from pkg/ in Node:
//
//   scripts/build-wasm.sh --size && node --expose-gc bench/package_bench.mjs
//
// - the .wasm sizes (raw, Node's zlib -9) and what a bundler adds of the package's JS;
// - the times of init (instantiating the start module), fit of the letter W (K = 8 and
//   "auto"), a prepared Transfer (W, K = 8, 200 samples), an interactive update (setTarget +
//   trajectoryInto) and fitAsync (four at once, in worker_threads), medians of --repeats;
// - the WASM memory each forgotten Transfer keeps (10 000 in a synchronous loop).
// Timings are measured, never asserted (they depend on the machine and its load).
import { existsSync, readFileSync } from "node:fs";
import { gzipSync } from "node:zlib";
import { fileURLToPath } from "node:url";

const root = new URL("../", import.meta.url);
const pkg = new URL("pkg/", root);
const arg = (name, dflt) => {
  const i = process.argv.indexOf(name);
  return i >= 0 ? process.argv[i + 1] : dflt;
};
const repeats = Number(arg("--repeats", "7"));
const median = (xs) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];
const time = (f) => {
  const t = performance.now();
  f();
  return performance.now() - t;
};
const rows = [];
const row = (what, value) => rows.push([what, value]);

for (const f of ["mkt_gmm_bg.wasm", "mkt_gmm_robot_bg.wasm"]) {
  const bytes = readFileSync(new URL(f, pkg));
  row(`${f}`, `${bytes.length} B raw, ${gzipSync(bytes, { level: 9 }).length} B gzip -9 (Node zlib)`);
}
const js = ["mkt_gmm.js", "mkt_gmm_raw.js", "mkt_gmm_robot_raw.js", "mkt_gmm_wrap.js", "fit-job.js", "fit-worker.js"];
const jsBytes = js.filter((f) => existsSync(new URL(f, pkg))).map((f) => readFileSync(new URL(f, pkg)));
row("the package's JS (unminified)", `${jsBytes.reduce((s, b) => s + b.length, 0)} B, ${jsBytes.reduce((s, b) => s + gzipSync(b, { level: 9 }).length, 0)} B gzip -9`);

const startBytes = readFileSync(new URL("mkt_gmm_bg.wasm", pkg));
row("compiling the start module (most of init)", `${median(Array.from({ length: repeats }, () => time(() => new WebAssembly.Module(startBytes)))).toFixed(1)} ms`);
// The Node entry: both modules loaded from disk, fitAsync in worker_threads.
const mkt = await import(new URL("node.js", pkg).href);
const set = mkt.importDemos("W.json", readFileSync(fileURLToPath(new URL("data/letters/W.json", root))));
const fits = (options) => median(Array.from({ length: repeats }, () => time(() => mkt.fit(set, options).free())));
row("fit W, K = 8", `${fits({ k: 8 }).toFixed(1)} ms`);
row('fit W, k: "auto"', `${fits({ k: "auto" }).toFixed(1)} ms`);
const model = mkt.fit(set, { k: 8 });
const src = model.reproduceEvenly(200).mean;
const via = [0, 100, 199].map((i) => [src[2 * i], src[2 * i + 1]]);
const made = 50;
const making = median(Array.from({ length: repeats }, () => time(() => {
  for (let i = 0; i < made; i++) new mkt.Transfer(model, { sourceVia: via, targetVia: via }).free();
})));
row("new Transfer (W, K = 8, 200 samples, auto, exact)", `${(making / made).toFixed(3)} ms`);
const transfer = new mkt.Transfer(model, { sourceVia: via, targetVia: via });
const out = new Float64Array(400);
const moves = 2000;
const update = median(
  Array.from({ length: repeats }, () =>
    time(() => {
      for (let i = 0; i < moves; i++) {
        transfer.setTarget(1, Float64Array.of(via[1][0] + Math.cos(i / 50), via[1][1] + Math.sin(i / 50)));
        transfer.trajectoryInto(out);
      }
    }),
  ),
);
row("interactive update (setTarget + trajectoryInto, 200 samples)", `${((update / moves) * 1000).toFixed(1)} µs`);
const t0 = performance.now();
await Promise.all([0, 1, 2, 3].map(() => mkt.fitAsync(set, { k: "auto" }).then((m) => m.free())));
row('four fitAsync(W, { k: "auto" }) at once (worker_threads, first call starts them)', `${(performance.now() - t0).toFixed(0)} ms`);

const before = mkt.memoryBytes();
for (let i = 0; i < 10_000; i++) new mkt.Transfer(model, { sourceVia: via, targetVia: via });
const after = mkt.memoryBytes();
row("WASM memory per forgotten Transfer (10 000, one synchronous loop)", `${((after - before) / 10_000 / 1024).toFixed(1)} KB (${((after - before) / 2 ** 20).toFixed(0)} MiB in all)`);

console.log("| figure | value |\n| --- | --- |");
for (const [what, value] of rows) console.log(`| ${what} | ${value} |`);
