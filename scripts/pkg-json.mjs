// Completes the pkg/package.json that wasm-pack generates from Cargo.toml: the fields a
// published ES-module package needs (name, description, licence, repository, types, files,
// exports, engines). Run by scripts/build-wasm.sh after every build; idempotent.
import { readFileSync, writeFileSync, existsSync } from "node:fs";

const pkgDir = new URL("../pkg/", import.meta.url);
const path = new URL("package.json", pkgDir);
const pkg = JSON.parse(readFileSync(path, "utf8"));
const cargo = readFileSync(new URL("../Cargo.toml", import.meta.url), "utf8");
const field = (name) => cargo.match(new RegExp(`^${name} = "(.*)"$`, "m"))?.[1];

const js = "mkt_gmm.js";
const types = "mkt_gmm.d.ts";
const wasm = "mkt_gmm_bg.wasm";
for (const f of [js, types, wasm]) {
  if (!existsSync(new URL(f, pkgDir))) throw new Error(`pkg/${f} is missing; did wasm-pack build with --out-name mkt_gmm?`);
}

const complete = {
  name: "mkt-gmm",
  version: field("version") ?? pkg.version,
  description: field("description") ?? pkg.description,
  license: field("license") ?? pkg.license,
  repository: { type: "git", url: `git+${field("repository")}.git` },
  keywords: pkg.keywords,
  type: "module",
  main: js,
  module: js,
  types,
  exports: {
    ".": { types: `./${types}`, default: `./${js}` },
    [`./${wasm}`]: `./${wasm}`,
    "./package.json": "./package.json",
  },
  files: [wasm, js, types, `mkt_gmm_bg.wasm.d.ts`, "README.md"].filter((f) => existsSync(new URL(f, pkgDir))),
  sideEffects: ["./snippets/*"],
  engines: { node: ">=20" },
};
if (existsSync(new URL("snippets", pkgDir))) complete.files.push("snippets");
writeFileSync(path, JSON.stringify(complete, null, 2) + "\n");
