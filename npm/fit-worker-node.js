// The worker_threads Worker behind `fitAsync` in Node (node.js): runs fit-job.js.
import { parentPort } from "node:worker_threads";
import { fitJob } from "./fit-job.js";

parentPort.on("message", (data) => {
  const answer = fitJob(data);
  if (answer) parentPort.postMessage(answer);
});
