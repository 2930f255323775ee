// The declared types against the runtime: `tsc --strict --noEmit` over tests/types/ (valid.ts
// must compile; every line of invalid.ts marked `@ts-expect-error` must fail), and every result
// shape compared, member by member, with its interface in the package's .d.ts (required
// members present, optional ones absent (no own key set to undefined) or set, never null, no undeclared member, primitive
// types and literal unions as declared).
import { test } from "node:test";
import assert from "node:assert/strict";
import { execFileSync } from "node:child_process";
import { readFileSync, existsSync } from "node:fs";
import { fileURLToPath } from "node:url";
import { mkt, loadSet, root } from "./helpers.mjs";

const tsc = fileURLToPath(new URL("node_modules/.bin/tsc", root));

test("tsc --strict: valid calls compile, calls that must fail do fail", { skip: !existsSync(tsc) && "npm ci first (typescript)" }, () => {
  const project = fileURLToPath(new URL("tests/types/tsconfig.json", root));
  try {
    execFileSync(tsc, ["-p", project], { encoding: "utf8" });
  } catch (e) {
    assert.fail(`tsc reported errors:\n${e.stdout}`);
  }
});

/** The bindings' declarations: both modules' .d.ts (the start module's and the robot module's). */
const rawTypes = ["pkg/mkt_gmm_raw.d.ts", "pkg/mkt_gmm_robot_raw.d.ts"].map((f) => readFileSync(new URL(f, root), "utf8")).join("\n");

/** Every `export interface` of the .d.ts: name → { member: { optional, type } } (top level only). */
function interfaces() {
  const text = rawTypes;
  const out = {};
  for (const [, name, body] of text.matchAll(/^export interface (\w+) \{\n([\s\S]*?)^\}/gm)) {
    const members = {};
    for (const [, key, optional, type] of body.matchAll(/^ {4}(\w+)(\?)?: (.+?);?$/gm)) members[key] = { optional: !!optional, type };
    out[name] = members;
  }
  return out;
}
const declared = interfaces();

/** Every one-line `export type Name = …;` of the .d.ts (Robot, Method, PathTask, …): name → type. */
const aliases = Object.fromEntries(
  [...rawTypes.matchAll(/^export type (\w+) = (.+?);$/gm)].map(([, name, type]) => [name, type]),
);

/** Checks `value` against interface `name`; returns the list of mismatches. */
function mismatches(value, name, path = name) {
  const members = declared[name];
  if (!members) return [`${path}: no interface ${name} in the .d.ts`];
  if (value === null || typeof value !== "object") return [`${path}: not an object`];
  const found = [];
  for (const key of Object.keys(value)) if (!(key in members)) found.push(`${path}.${key}: not declared`);
  for (const [key, { optional, type }] of Object.entries(members)) {
    const v = value[key];
    if (v === undefined) {
      if (!optional) found.push(`${path}.${key}: missing`);
      // An optional member is absent, not an own key set to undefined (`"plane" in summary`,
      // exactOptionalPropertyTypes).
      else if (key in value) found.push(`${path}.${key}: an own key set to undefined`);
      continue;
    }
    if (v === null) found.push(`${path}.${key}: null`);
    else found.push(...typeMismatches(v, type.trim(), `${path}.${key}`));
  }
  return found;
}

/** The members of a union type, with the aliases among them expanded (`Method` = `TransferMethod | "promp"`). */
const unionMembers = (type) => type.split(" | ").flatMap((l) => (aliases[l] ? unionMembers(aliases[l]) : [l]));

function typeMismatches(v, type, path) {
  const literals = unionMembers(type);
  if (literals.length > 1 && literals.every((l) => declared[l])) {
    // A union of interfaces: the value matches one of them (the closest one's mismatches otherwise).
    const each = literals.map((l) => mismatches(v, l, path));
    return each.find((m) => m.length === 0) ?? each.reduce((a, b) => (a.length <= b.length ? a : b));
  }
  if (literals.every((l) => /^"[^"]*"$/.test(l))) return literals.includes(JSON.stringify(v)) ? [] : [`${path}: ${JSON.stringify(v)} is not ${type}`];
  if (literals.every((l) => /^\d+$/.test(l))) return literals.includes(String(v)) ? [] : [`${path}: ${v} is not ${type}`];
  if (["number", "string", "boolean"].includes(type)) return typeof v === type ? [] : [`${path}: ${typeof v} is not ${type}`];
  if (type === "Float64Array") return v instanceof Float64Array ? [] : [`${path}: not a Float64Array`];
  const tuple = type.match(/^\[(\w+(?:, \w+)*)\]$/);
  if (tuple) {
    const items = tuple[1].split(", ");
    if (!Array.isArray(v) || v.length !== items.length) return [`${path}: not a ${type}`];
    return v.flatMap((item, i) => typeMismatches(item, items[i], `${path}[${i}]`));
  }
  const tuples = type.match(/^(\[\w+(?:, \w+)*\])\[\]$/);
  if (tuples) return Array.isArray(v) ? v.flatMap((item, i) => typeMismatches(item, tuples[1], `${path}[${i}]`)) : [`${path}: not an array`];
  const array = type.match(/^(\w+)\[\]$/);
  if (array) {
    if (!Array.isArray(v)) return [`${path}: not an array`];
    return v.flatMap((item, i) => (declared[array[1]] ? mismatches(item, array[1], `${path}[${i}]`) : typeMismatches(item, array[1], `${path}[${i}]`)));
  }
  if (/\[\]$/.test(type) || type.startsWith("[")) return Array.isArray(v) ? [] : [`${path}: not an array`];
  if (declared[type]) return mismatches(v, type, path);
  if (aliases[type]) return typeMismatches(v, aliases[type], path);
  return []; // inline object types: their members are checked where an interface names them
}

test("every result shape agrees with its declared interface", () => {
  const set = loadSet("data/letters/W.json");
  const model = mkt.fit(set, { k: 4, samples: 100 });
  const r = model.reproduceEvenly(200);
  const via = [0, 100, 199].map((i) => [r.mean[2 * i], r.mean[2 * i + 1]]);
  const transfer = new mkt.Transfer(model, { sourceVia: via, targetVia: [via[0], [via[1][0] + 2, via[1][1]], via[2]] });
  const result = transfer.result();
  const scale = 0.01; // the W spans about 20 units: 0.2 m
  const path = mkt.ur5Path(r.t, r.mean.map((v) => v * scale), "writing", { robot: "ur5" });
  const q = Float64Array.of(0.1, -1.2, 1.1, -1.5, -1.57, 0);
  const cube = loadSet("data/pick-place/3D-cube-pick.json");
  const scene = mkt.pickPlaceScene(cube);
  const partial = mkt.planPickPlacePartial(scene, scene.toJSON().picks[0], [2.5, 0, 0.1]);
  const shapes = [
    [r, "Trajectory"],
    [model.fitReport(), "FitReport"],
    [model.toJSON(), "ModelData"],
    [set.toJSON(), "DemoSetData"],
    [result, "TransferResult"],
    [transfer.targetTrajectory(), "Trajectory"],
    // The trajectory baselines' rows (kmp, and promp with the demos) have a type of their own
    // (issue 25: the ProMP row was typed as the mixtures' rows).
    ...mkt.compareMethods(model, { sourceVia: via, targetVia: via }).map((c) => [c, c.method === "kmp" ? "BaselineComparison" : "MixtureComparison"]),
    ...mkt.compareMethodsWithDemos(model, { sourceVia: via, targetVia: via }, set).map((c) => [c, c.method === "promp" || c.method === "kmp" ? "BaselineComparison" : "MixtureComparison"]),
    ...result.target.knowledge.map((k) => [k, "Knowledge"]),
    [result.metrics, "TransferMetrics"],
    [mkt.ur5Ik("ur5", mkt.ur5Fk("ur5", q)), "IkResult"],
    [mkt.ur5Singularities("ur5", q), "SingularityReport"],
    [mkt.ur5Robot("ur5e"), "RobotInfo"],
    [path.toJSON(), "JointPathData"],
    ...path.warnings().map((w) => [w, "PathWarning"]),
    [path.summary(), "TaskSummary"],
    [scene.toJSON(), "PickPlaceSceneData"],
    [partial.toJSON(), "JointPathData"],
    ...partial.intervals().map((iv) => [iv, "PathInterval"]),
  ];
  assert.ok(partial.intervals().length > 0);
  assert.ok(result.target.knowledge.length === 4);
  assert.deepEqual(shapes.flatMap(([value, name]) => mismatches(value, name)), []);
  [path, partial, transfer, model, set, scene, cube].forEach((h) => h.free());
});
