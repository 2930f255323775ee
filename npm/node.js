// The package's entry under Node (the "node" export condition): the same API as the browser
// entry, with the WebAssembly module already loaded from disk, so that
// `import { fit } from "mkt-gmm"` just works. `await init()` stays allowed (it does nothing).
import { readFileSync } from "node:fs";
import { initSync } from "./mkt_gmm.js";

initSync({ module: readFileSync(new URL("./mkt_gmm_bg.wasm", import.meta.url)) });

export * from "./mkt_gmm.js";
export { default } from "./mkt_gmm.js";
