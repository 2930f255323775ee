// The `mkt bench` stages through the WASM package in Node, and the native/WASM ratio.
//
//   scripts/build-wasm.sh && cargo build --release && node bench/node_bench.mjs [--pkg DIR] [--mkt BIN]
//
// Same data and settings as `mkt bench` (benches/workload/mod.rs): the first 7 demos of the letter W
// aligned to 1000 samples, K = 8, EM with a scalar regulariser ε = 1e-4 × the smallest
// per-dimension variance (taken from `mkt bench --dump-samples`, so both sides use the same ε)
// and the default tolerance; the GMR means at 1000 times (Model.meanInto); the mixed-case transfer
// task; the interactive update (one target via-point moved on a small circle, then the GMR mean
// at 1000 samples, copied out to a Float64Array as the page does). Medians over --repeats
// samples of ≥ 1 ms each (performance.now()). The native figures come from `mkt bench --json`
// in the same run.
import { readFileSync, mkdtempSync } from "node:fs";
import { execFileSync } from "node:child_process";
import { tmpdir } from "node:os";
import { join, dirname, resolve } from "node:path";
import { fileURLToPath, pathToFileURL } from "node:url";

const root = resolve(dirname(fileURLToPath(import.meta.url)), "..");
const arg = (name, dflt) => {
  const i = process.argv.indexOf(name);
  return i >= 0 ? process.argv[i + 1] : dflt;
};
const pkg = resolve(arg("--pkg", join(root, "pkg")));
const mktBin = resolve(arg("--mkt", join(root, "target", "release", "mkt")));
const repeats = Number(arg("--repeats", "11"));
const K = Number(arg("--k", "8"));
const N = 1000;
const clockName = arg("--clock", "wall");
// Elapsed ms, or the process's CPU ms (user + system, all threads) with --clock cpu.
const now = clockName === "cpu" ? () => { const u = process.cpuUsage(); return (u.user + u.system) / 1e3; } : () => performance.now();

const wasm = await import(pathToFileURL(join(pkg, "mkt_gmm.js")).href);
await wasm.default({ module_or_path: readFileSync(join(pkg, "mkt_gmm_bg.wasm")) });

function medianMs(fn) {
  let t = now();
  fn();
  const once = now() - t;
  const inner = Math.min(1e6, Math.max(1, Math.ceil(1 / Math.max(once, 1e-6))));
  const s = [];
  for (let r = 0; r < repeats; r++) {
    t = now();
    for (let i = 0; i < inner; i++) fn();
    s.push((now() - t) / inner);
  }
  s.sort((a, b) => a - b);
  return s.length % 2 ? s[(s.length - 1) / 2] : 0.5 * (s[s.length / 2 - 1] + s[s.length / 2]);
}

// Native figures and the exact ε, from one `mkt bench` run.
const dumpPath = join(mkdtempSync(join(tmpdir(), "mkt-node-bench-")), "dump.json");
const native = JSON.parse(
  execFileSync(mktBin, ["bench", "--json", "--k", String(K), "--samples", String(N), "--repeats", String(repeats), "--clock", clockName, "--dump-samples", dumpPath], {
    encoding: "utf8",
  }),
);
const dump = JSON.parse(readFileSync(dumpPath, "utf8"));

// The first 7 demos of W as a DemoSet.
const letter = JSON.parse(readFileSync(join(root, "data/letters/W.json"), "utf8"));
const first7 = { ...letter, demos: letter.demos.slice(0, 7) };
const demos = wasm.importDemos("W.json", new TextEncoder().encode(JSON.stringify(first7)));
const options = { k: K, samples: N, regularization: { kind: "absolute", value: dump.reg_covar } };

const model = wasm.fit(demos, options);
const iterations = model.fitReport().iterations;
const emFit = medianMs(() => wasm.fit(demos, options).free());

const [t0, t1] = model.timeRange();
const times = Float64Array.from({ length: N }, (_, i) => t0 + ((t1 - t0) * i) / (N - 1));
// Like `mkt bench`'s gmr_1000_ms: the means only, into a reused buffer.
const meanBuf = new Float64Array(N * model.dim);
const gmr = medianMs(() => model.meanInto(times, meanBuf));

// The mixed task of benches/workload/mod.rs: via-points at t0, between the first two time means, t1.
const means = model.means();
const dim = model.dim + 1;
const mu = Array.from({ length: model.componentCount }, (_, k) => means[k * dim]);
const viaTimes = [t0, 0.5 * (mu[0] + mu[1]), t1];
const at = (t) => Array.from(model.mean(Float64Array.of(t)));
const source = viaTimes.map(at);
const xs = model.mean(Float64Array.from({ length: 200 }, (_, i) => t0 + ((t1 - t0) * i) / 199));
let size = 0;
for (let a = 0; a < model.dim; a++) {
  let lo = Infinity, hi = -Infinity;
  for (let i = a; i < xs.length; i += model.dim) { lo = Math.min(lo, xs[i]); hi = Math.max(hi, xs[i]); }
  size += (hi - lo) ** 2;
}
size = Math.sqrt(size);
const target = source.map((p, i) => p.map((v, a) => (a === 0 ? 1.2 * v : v) + 0.03 * size * Math.sin(i + a)));
const task = { samples: N, method: "mkt", sourceVia: source, sourceViaTimes: viaTimes, targetVia: target };

const transfer = medianMs(() => {
  const s = new wasm.Transfer(model, task);
  s.result();
  s.free();
});

const session = new wasm.Transfer(model, task);
let step = 0;
const moved = target[1];
const p = new Float64Array(model.dim);
const interactive = medianMs(() => {
  step += 1;
  const a = step * 0.1;
  p[0] = moved[0] + 0.5 * Math.cos(a);
  p[1] = moved[1] + 0.5 * Math.sin(a);
  session.setTarget(1, p);
  session.trajectory();
});

const rows = [
  ["EM to convergence", native.em_fit_ms, emFit, `${native.em_iterations} vs ${iterations} iterations`],
  ["EM per iteration", native.em_ms_per_iteration, emFit / iterations, ""],
  [`GMR of ${N} samples`, native.gmr_1000_ms, gmr, "means only"],
  ["transfer (mixed)", native.transfer_ms, transfer, "WASM: session + result()"],
  [`interactive update, K = ${K}`, native.interactive_update_ms, interactive, "target <= 0.5 ms in WASM"],
];
console.log(`node ${process.version}, ${pkg}, ${clockName} clock`);
console.log(`${"stage".padEnd(30)}${"native ms".padStart(12)}${"wasm ms".padStart(12)}${"wasm/native".padStart(13)}  note`);
for (const [name, n, w, note] of rows) {
  console.log(`${name.padEnd(30)}${n.toPrecision(4).padStart(12)}${w.toPrecision(4).padStart(12)}${(w / n).toFixed(2).padStart(12)}x  ${note}`);
}
console.log(JSON.stringify({ wasm: { em_fit_ms: emFit, em_iterations: iterations, em_ms_per_iteration: emFit / iterations, gmr_1000_ms: gmr, transfer_ms: transfer, interactive_update_ms: interactive }, native }));
