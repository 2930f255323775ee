// Types of the Node entry (node.js): the same API as the browser entry.
export * from "./mkt_gmm.js";
export { default } from "./mkt_gmm.js";
