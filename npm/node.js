// The package's entry under Node (the "node" export condition): the same API as the browser
// entry, with both WebAssembly modules (the start module and the robot module) already loaded
// from disk, so that `import { fit, ur5Path } from "mkt-gmm"` just works. `await init()` and
// `await loadRobot()` stay allowed (they do nothing). `fitAsync` runs in worker_threads: up to
// four Workers (fewer on fewer cores), started on first use, kept while they have work and
// unreferenced while idle (they do not keep the process alive).
import { readFileSync } from "node:fs";
import { availableParallelism } from "node:os";
import { Worker } from "node:worker_threads";
import { initSync, loadRobotSync, _setFitWorkers } from "./mkt_gmm.js";

initSync({ module: readFileSync(new URL("./mkt_gmm_bg.wasm", import.meta.url)) });
loadRobotSync({ module: readFileSync(new URL("./mkt_gmm_robot_bg.wasm", import.meta.url)) });
_setFitWorkers(() => {
  const worker = new Worker(new URL("./fit-worker-node.js", import.meta.url));
  worker.unref();
  return {
    post: (message) => worker.postMessage(message),
    terminate: () => worker.terminate(),
    onMessage: (f) => worker.on("message", f),
    onError: (f) => {
      worker.on("error", (e) => f(e.message));
      worker.on("exit", (code) => code !== 0 && f(`exit code ${code}`));
    },
    busy: (busy) => (busy ? worker.ref() : worker.unref()),
  };
}, Math.max(1, Math.min(4, availableParallelism())));

export * from "./mkt_gmm.js";
export { default } from "./mkt_gmm.js";
