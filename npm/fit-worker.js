// The module Worker behind `fitAsync` in browsers (npm/mkt_gmm_wrap.js): runs fit-job.js. The
// package's entry starts it as `new URL("./fit-worker.js", import.meta.url)`, which Vite and
// webpack bundle and emit; with esbuild or Rollup make it an entry of your build and give its
// URL as `init({ module_or_path, workerUrl })` (the package README, Bundlers). It receives the
// compiled module from the page: it fetches nothing.
import { fitJob } from "./fit-job.js";

self.onmessage = ({ data }) => {
  const answer = fitJob(data);
  if (answer) self.postMessage(answer);
};
