// Splits the package's one WebAssembly build into the start module and the lazily loaded robot
// module, which share one memory, one function table and every function both need
// (scripts/build-wasm.sh runs it; README, "WebAssembly package", Size).
//
//   node scripts/split-wasm.mjs COMBINED START PRIMARY SECONDARY
//
// - COMBINED: the whole package (`--features wasm-core,wasm-robot`), after wasm-bindgen and
//   wasm-opt, with its name section (wasm-opt -g);
// - START: the start module alone (`--features wasm-core`), built the same way: the oracle of
//   what the start module needs (LLVM's own dead-code elimination of that build);
// - PRIMARY (the start module, mkt_gmm_bg.wasm) and SECONDARY (the robot module,
//   mkt_gmm_robot_bg.wasm): written by binaryen's `wasm-split`, names stripped.
//
// The functions kept in the primary: the functions the start module's exports call, directly or
// through the function table, closed under direct calls. A function is taken as needed when
//   (a) START has a function of the same name (crate hashes aside) or of the same body, or
//   (b) it is in the function table (so some `call_indirect` may reach it) and is not robot code
//       by its name (the UR5 kinematics, joint paths, exports, CSV/MAT readers, csv, miniz_oxide).
// (b) costs under 1 KB and covers what (a) could miss when the two builds inline or merge a
// function differently. Every other function goes to the secondary; the primary calls it through
// the table, where `wasm-split` leaves a placeholder import (namespace "placeholder") until the
// secondary is instantiated against the primary's exports (namespace "primary"), which fills the
// table. The package's entry refuses robot calls before `loadRobot()`, so a placeholder is never
// called; if one is (a function this analysis missed), it throws code "internal".
//
// Tools: wasm-opt from npm's binaryen (node_modules/.bin), wasm-split and wasm-dis from Debian's
// binaryen (npm's package does not ship wasm-split; scripts/setup.sh installs it). wasm-split 108 writes
// the export `__wbindgen_externrefs` (wasm-bindgen's externref table, table 1) with table index 0;
// that one byte is corrected here, and the result is checked.
import { execFileSync } from "node:child_process";
import { mkdtempSync, readFileSync, writeFileSync, rmSync } from "node:fs";
import { createHash } from "node:crypto";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { fileURLToPath } from "node:url";

const [combinedPath, startPath, primaryPath, secondaryPath] = process.argv.slice(2);
if (!secondaryPath) {
  console.error("usage: node scripts/split-wasm.mjs COMBINED.wasm START.wasm PRIMARY.wasm SECONDARY.wasm");
  process.exit(2);
}
const bin = fileURLToPath(new URL("../node_modules/.bin/", import.meta.url));
// Debian's binaryen 108 (wasm-split, and its wasm-dis, whose text this script parses: names
// escaped as \hh, not quoted as newer versions print them), the first wasm-split on the PATH.
const BINARYEN_VERSION = "108";
const binaryen = (() => {
  const found = execFileSync("sh", ["-c", "command -v wasm-split || true"], { encoding: "utf8" }).trim();
  if (!found) throw new Error("split-wasm: wasm-split is missing; run scripts/setup.sh (it installs Debian's binaryen)");
  const version = execFileSync(found, ["--version"], { encoding: "utf8" }).trim();
  if (!new RegExp(`version ${BINARYEN_VERSION}\\b`).test(version)) {
    throw new Error(`split-wasm: ${found} is "${version}"; this script reads the text of binaryen ${BINARYEN_VERSION}'s wasm-dis (Debian bookworm's binaryen package)`);
  }
  return found.slice(0, found.lastIndexOf("/"));
})();
const FEATURES = [
  "--enable-bulk-memory",
  "--enable-nontrapping-float-to-int",
  "--enable-sign-ext",
  "--enable-mutable-globals",
  "--enable-reference-types",
  "--enable-multivalue",
];
const ROBOT_CODE =
  /\b(csv|csv_core|miniz_oxide)\[[0-9a-f]+\]::|\bmkt_gmm\[[0-9a-f]+\]::(kinematics::(path|export|options|ik|task|robot|fk|safety)|import::(csv|mat)|wasm::(ur5|path|import))::/;
// A name in wasm-dis's text: escaped, so it holds no space or parenthesis (`(call $f)`).
const NAME = String.raw`\$([^\s()]+)`;

const temp = mkdtempSync(join(tmpdir(), "mkt-split-"));
try {
  const run = (tool, args) => execFileSync(tool, args, { stdio: ["ignore", "ignore", "inherit"], maxBuffer: 1 << 30 });

  /** The module's text (wasm-dis), parsed into its functions, exports and table entries. */
  const parse = (path) => {
    const wat = join(temp, "module.wat");
    run(join(binaryen, "wasm-dis"), [path, "-o", wat]);
    const text = readFileSync(wat, "utf8");
    const functions = []; // [name, body] in index order (defined functions only)
    for (const chunk of text.split(/\n(?= \()/)) {
      const m = new RegExp(String.raw`^ \(func ${NAME}([\s\S]*)$`).exec(chunk);
      if (m) functions.push([unescape(m[1]), m[2]]);
    }
    const exports = new Map([...text.matchAll(new RegExp(String.raw`^ \(export "([^"]*)" \(func ${NAME}\)\)`, "gm"))].map((m) => [m[1], unescape(m[2])]));
    // Every function in an element segment of the function table (the entries `call_indirect` reaches).
    const segments = [...text.matchAll(/^ \(elem [^\n]*?\bfunc ((?:\$[^\s()]+ ?)+)\)$/gm)];
    if (!segments.length) throw new Error(`split-wasm: no element segment found in ${path}; wasm-dis's format changed?`);
    const table = segments.flatMap((m) => m[1].split(" ").filter(Boolean).map((n) => unescape(n.slice(1))));
    const start = [...text.matchAll(new RegExp(String.raw`^ \(start ${NAME}\)`, "gm"))].map((m) => unescape(m[1]));
    return { functions, exports, table, start };
  };
  // wasm-dis escapes the bytes of a name that are not identifier characters as \hh.
  const unescape = (name) => Buffer.from(name.replace(/\\([0-9a-f]{2})/g, (_, h) => String.fromCharCode(parseInt(h, 16))), "latin1").toString("utf8");
  /** A name without its crate hashes (`mkt_gmm[530bf03427efd98e]::…`, `::h0123…`), which differ between the builds. */
  const normal = (name) => name.replace(/\[[0-9a-f]{8,}\]/g, "").replace(/::h[0-9a-f]{16}$/, "");
  const calls = (body) => [...body.matchAll(new RegExp(String.raw`\((?:call|return_call|ref\.func) ${NAME}`, "g"))].map((m) => unescape(m[1]));
  const bodyKey = (body) => createHash("sha1").update(body.replace(new RegExp(NAME, "g"), (_, n) => `$${normal(unescape(n))}`)).digest("hex");

  const combined = parse(combinedPath);
  const start = parse(startPath);
  const startNames = new Set(start.functions.map(([n]) => normal(n)));
  const startBodies = new Set(start.functions.map(([, b]) => bodyKey(b)));
  const bodies = new Map(combined.functions);

  const missing = [...start.exports.keys()].filter((e) => !combined.exports.has(e));
  if (missing.length) throw new Error(`split-wasm: the combined build lacks the start module's exports ${missing.join(", ")}`);
  const roots = [
    ...[...start.exports.keys()].map((e) => combined.exports.get(e)),
    ...combined.start,
    ...combined.functions.filter(([n, b]) => startNames.has(normal(n)) || startBodies.has(bodyKey(b))).map(([n]) => n),
    ...combined.table.filter((n) => !ROBOT_CODE.test(n)),
  ];
  const keep = new Set();
  for (const todo = roots; todo.length; ) {
    const name = todo.pop();
    if (keep.has(name) || !bodies.has(name)) continue;
    keep.add(name);
    todo.push(...calls(bodies.get(name)));
  }
  // wasm-opt --strip-debug keeps the functions' order: after it, function i is named "i"
  // (checked: the same number of functions, each calling the same functions by index).
  const stripped = join(temp, "stripped.wasm");
  run(join(bin, "wasm-opt"), ["--strip-debug", ...FEATURES, combinedPath, "-o", stripped]);
  const unnamed = parse(stripped).functions;
  const index = new Map(combined.functions.map(([n], i) => [n, String(i)]));
  const callees = (body, name) => calls(body).flatMap((c) => (name(c) === undefined ? [] : [name(c)])).sort().join(" ");
  const moved = (i) =>
    unnamed[i][0] !== String(i) ||
    callees(unnamed[i][1], (c) => (/^\d+$/.test(c) ? c : undefined)) !== callees(combined.functions[i][1], (c) => index.get(c));
  if (unnamed.length !== combined.functions.length || unnamed.some((_, i) => moved(i))) {
    throw new Error("split-wasm: stripping the names changed the functions' order; the keep list would name the wrong functions");
  }
  const kept = combined.functions.flatMap(([n], i) => (keep.has(n) ? [String(i)] : []));
  const list = join(temp, "keep.txt");
  writeFileSync(list, kept.join("\n") + "\n");
  run(join(binaryen, "wasm-split"), ["--split", ...FEATURES, stripped, `--keep-funcs=@${list}`, "-o1", primaryPath, "-o2", secondaryPath, "--export-prefix=%"]);
  fixExternrefExport(primaryPath);

  // Checks: the primary exports every binding of the glue (the robot module's as calls through
  // the table), and the two modules link (the robot module's imports are the primary's exports).
  const primary = new WebAssembly.Module(readFileSync(primaryPath));
  const exported = new Set(WebAssembly.Module.exports(primary).map((e) => e.name));
  for (const e of [...combined.exports.keys(), "__wbindgen_externrefs", "memory"]) {
    if (!exported.has(e)) throw new Error(`split-wasm: the split start module does not export ${e}`);
  }
  const placeholders = WebAssembly.Module.imports(primary).filter((i) => i.module === "placeholder").length;
  const secondary = new WebAssembly.Module(readFileSync(secondaryPath));
  const imports = WebAssembly.Module.imports(secondary);
  const unknown = imports.filter((i) => i.module !== "primary" || !exported.has(i.name));
  if (unknown.length) throw new Error(`split-wasm: the robot module imports what the start module does not export: ${unknown.map((i) => `${i.module}.${i.name}`).join(", ")}`);
  const fromPrimary = imports.length;
  console.error(
    `split-wasm: ${kept.length} of ${combined.functions.length} functions in the start module, ` +
      `${combined.functions.length - kept.length} in the robot module (${placeholders} table slots to fill, ${fromPrimary} imports from the start module)`,
  );
} finally {
  rmSync(temp, { recursive: true, force: true });
}

/** Points the export `__wbindgen_externrefs` at the module's externref table (wasm-split 108 writes 0). */
function fixExternrefExport(path) {
  const b = readFileSync(path);
  const leb = (i) => {
    let value = 0;
    let shift = 0;
    for (;;) {
      const x = b[i++];
      value |= (x & 0x7f) << shift;
      shift += 7;
      if (x < 0x80) return [value, i];
    }
  };
  const tables = [];
  let fixed = false;
  for (let i = 8; i < b.length; ) {
    const id = b[i];
    let [size, j] = leb(i + 1);
    const end = j + size;
    if (id === 4) {
      let [count, k] = leb(j);
      for (let t = 0; t < count; t++) {
        tables.push(b[k]);
        const flags = b[k + 1];
        [, k] = leb(k + 2);
        if (flags & 1) [, k] = leb(k);
      }
    } else if (id === 7) {
      let [count, k] = leb(j);
      for (let e = 0; e < count; e++) {
        let length;
        [length, k] = leb(k);
        const name = b.toString("utf8", k, k + length);
        k += length;
        const kind = b[k++];
        const at = k;
        [, k] = leb(k);
        if (name === "__wbindgen_externrefs" && kind === 1) {
          const externref = tables.indexOf(0x6f);
          if (externref < 0 || k - at !== 1 || externref > 127) throw new Error("split-wasm: no externref table to export");
          b[at] = externref;
          fixed = true;
        }
      }
    }
    i = end;
  }
  if (!fixed) throw new Error("split-wasm: the start module has no export __wbindgen_externrefs");
  writeFileSync(path, b);
}
