// The package's entry under Node (the "node" export condition): the same API as the browser
// entry, with both WebAssembly modules (the start module and the robot module) already loaded
// from disk, so that `import { fit, ur5Path } from "mkt-gmm"` just works. `await init()` and
// `await loadRobot()` stay allowed (they do nothing).
import { readFileSync } from "node:fs";
import { initSync, loadRobotSync } from "./mkt_gmm.js";

initSync({ module: readFileSync(new URL("./mkt_gmm_bg.wasm", import.meta.url)) });
loadRobotSync({ module: readFileSync(new URL("./mkt_gmm_robot_bg.wasm", import.meta.url)) });

export * from "./mkt_gmm.js";
export { default } from "./mkt_gmm.js";
