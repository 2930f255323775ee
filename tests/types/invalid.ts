// Calls that must NOT compile: each line below the `@ts-expect-error` is an error under
// `tsc --strict` (tsc reports an unused `@ts-expect-error` if it compiles).
import { fit, importDemos, loadRobotSync, Model, Transfer, ur5Fk, pickPlaceScene, planPickPlace, type Knowledge, type PathWarning } from "mkt-gmm";

export function wrong(bytes: Uint8Array, knowledge: Knowledge, warning: PathWarning): void {
  const model = fit(importDemos("W.json", bytes));
  // @ts-expect-error: robots are "ur5" | "ur5e"
  ur5Fk("ur10", Float64Array.of(0, 0, 0, 0, 0, 0));
  // @ts-expect-error: k is a number, "auto" or {min, max}
  fit(importDemos("W.json", bytes), { k: "many" });
  // @ts-expect-error: unknown methods are refused
  new Transfer(model, { sourceVia: [], targetVia: [], method: "spline" });
  // @ts-expect-error: "promp" learns from the demonstrations, which a Transfer does not have
  new Transfer(model, { sourceVia: [], targetVia: [], method: "promp" });
  // @ts-expect-error: "kmp" gives a trajectory, not a mixture, so it is no Transfer method
  new Transfer(model, { sourceVia: [], targetVia: [], method: "kmp" });
  // @ts-expect-error: loadRobotSync needs the bytes or the compiled module
  loadRobotSync();
  // @ts-expect-error: planPickPlace takes the transfer methods only
  planPickPlace(pickPlaceScene(importDemos("3D-cube-pick.json", bytes)), [0.3, 0, 0.1], [0.4, 0, 0.1], "spline");
  // @ts-expect-error: the scene sets the placement itself; only "as-is" may be given
  planPickPlace(pickPlaceScene(importDemos("3D-cube-pick.json", bytes)), [0.3, 0, 0.1], [0.4, 0, 0.1], "mkt", { taskPose: "fit" });
  // @ts-expect-error: the pick is an argument, not an option
  planPickPlace(pickPlaceScene(importDemos("3D-cube-pick.json", bytes)), [0.3, 0, 0.1], [0.4, 0, 0.1], "mkt", { pick: [0.3, 0, 0.1] });
  // @ts-expect-error: Model has no public constructor
  new Model();
  // @ts-expect-error: case is 1 | 2, not a string
  const c: string = knowledge.case;
  // @ts-expect-error: an absent singularity is undefined, never null
  const s: "wrist" | null = warning.singularity;
  // @ts-expect-error: the metrics are camelCase
  const e: number = new Transfer(model, { sourceVia: [], targetVia: [] }).result().metrics.via_error_max;
  // @ts-expect-error: the output buffer is a Float64Array
  model.meanInto(Float64Array.of(0), [0, 0]);
  // @ts-expect-error: the dimension is 2 | 3
  const d: 4 = model.dim;
  // @ts-expect-error: the scene's points are [x, y, z]
  const [, , , w] = pickPlaceScene(importDemos("3D-cube-pick.json", bytes)).toJSON().start;
  void [c, s, e, d, w];
}
