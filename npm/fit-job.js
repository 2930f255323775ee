// One job of the Workers behind `fitAsync` (npm/mkt_gmm_wrap.js), in a browser (fit-worker.js)
// or in Node's worker_threads (fit-worker-node.js): the first message is the compiled start
// module, which the Worker instantiates (so it needs no URL of the .wasm); every later one a
// fit, answered with the model JSON or the error's message and code.
import { initSync, fit, importDemos } from "./mkt_gmm.js";

/** The answer to `data` (none to the module). */
export function fitJob(data) {
  if (data.module) {
    initSync({ module: data.module });
    return undefined;
  }
  const { id, demos, demoSetJson, options } = data;
  let set;
  try {
    set = demoSetJson === undefined ? undefined : importDemos("demos.json", new TextEncoder().encode(demoSetJson));
    const model = fit(set ?? demos, options);
    const json = model.toJson();
    model.free();
    return { id, model: json };
  } catch (e) {
    return { id, error: { message: String(e?.message ?? e), code: e?.code ?? "internal" } };
  } finally {
    set?.free();
  }
}
