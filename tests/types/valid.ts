// Calls an adopter writes, which must compile under `tsc --strict` (tests/js/types.test.mjs).
import init, { loadRobot, robotLoaded, importDemos, fit, Model, Transfer, ur5Fk, ur5Robot, memoryBytes, pickPlaceScene, planPickPlace, type PickPlaceSceneData, type Knowledge, type Method, type TransferMethod, type Robot, type TransferMetrics } from "mkt-gmm";
import wasmUrl from "mkt-gmm/mkt_gmm_bg.wasm";
import robotUrl from "mkt-gmm/mkt_gmm_robot_bg.wasm";

export async function main(bytes: Uint8Array): Promise<number> {
  await init({ module_or_path: wasmUrl });
  await loadRobot({ module_or_path: robotUrl });
  const robotReady: boolean = robotLoaded();
  if (!robotReady) return 0;
  const model: Model = fit(importDemos("W.json", bytes), { k: "auto", init: "kmeans", samples: 100 });
  const plain = fit([[[0, 0], [1, 1], [2, 0]]], { k: { min: 2, max: 4 } });
  const data = model.toJSON();
  const copy = Model.fromArrays(data.priors, data.means, data.covariances, data.timeRange);
  const spread = Model.fromArrays(data.priors, data.means, data.covariances); // timeRange is optional
  const dims: 2 | 3 = copy.dim + spread.dim > 4 ? model.dim : plain.dim;
  const via = [[0, 0], [1, 1]];
  // Inputs are only read: readonly arrays (as const) pass everywhere.
  const constVia = [[0, 0], [1, 1]] as const;
  const frozen = new Transfer(fit([[[0, 0], [1, 1], [2, 0]]] as const), { sourceVia: constVia, targetVia: constVia, sourceViaTimes: [0, 1] as const });
  frozen.free();
  const constPath = ur5Fk("ur5", Float64Array.of(0, 0, 0, 0, 0, 0), { tcp: [0, 0, 0.1] as const });
  const transfer = new Transfer(model, { sourceVia: via, targetVia: via, method: "mkt-similarity" });
  transfer.setTarget(1, Float64Array.of(1, 2));
  const ran: TransferMethod = transfer.method;
  const method: Method = ran;
  const result = transfer.result();
  const metrics: TransferMetrics = result.metrics;
  const k: Knowledge | undefined = result.target.knowledge[0];
  const which: 1 | 2 | undefined = k?.case;
  const robot: Robot = ur5Robot("ur5e").name;
  const pose: Float64Array = ur5Fk(robot, Float64Array.of(0, 0, 0, 0, 0, 0));
  const home: readonly number[] = Object.freeze([0, -1.57, 1.57, -1.57, -1.57, 0]);
  const posed: Float64Array = ur5Fk(robot, home); // array arguments are only read: readonly ones pass
  {
    using scoped = new Transfer(model, { sourceVia: via, targetVia: via });
    scoped.trajectory();
  }
  const report = model.fitReport();
  const scene = pickPlaceScene(importDemos("3D-cube-pick.json", bytes));
  const sceneData: PickPlaceSceneData = scene.toJSON();
  const [t0, t1]: [number, number] = sceneData.timeRange;
  const [sx, sy, sz]: [number, number, number] = sceneData.start;
  const duration = planPickPlace(scene, sceneData.picks[0], sceneData.places[0]).duration + planPickPlace(scene, sceneData.picks[1], sceneData.places[1], "mkt", { robot: "ur5e", taskPose: "as-is" }).duration + planPickPlace(scene, [0.3, 0, 0.1] as const, sceneData.places[0], "promp").duration;
  [plain, copy, spread, transfer].forEach((h) => h.free());
  return dims + t1 - t0 + sx + sy + sz + metrics.viaErrorMax + (which ?? 0) + pose[0] + posed[0] + constPath[0] + (report?.k ?? 0) + memoryBytes() + method.length + duration;
}
