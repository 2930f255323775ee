// The module Worker behind `fitAsync` (mkt_gmm_wrap.js): loads the module next to this file,
// fits what it is sent and answers with the model JSON (or the error's message and code).
import init, { fit, importDemos } from "./mkt_gmm.js";

const ready = init({ module_or_path: new URL("./mkt_gmm_bg.wasm", import.meta.url) });
self.onmessage = async ({ data: { id, demos, demoSetJson, options } }) => {
  try {
    await ready;
    const set = demoSetJson === undefined ? undefined : importDemos("demos.json", new TextEncoder().encode(demoSetJson));
    const model = fit(set ?? demos, options);
    set?.free();
    self.postMessage({ id, model: model.toJson() });
    model.free();
  } catch (e) {
    self.postMessage({ id, error: { message: String(e?.message ?? e), code: e?.code ?? "error" } });
  }
};
