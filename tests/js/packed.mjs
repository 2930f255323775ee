// The package as an adopter gets it: `npm pack` of pkg/ and `npm install` of the tarball into a
// fresh temporary project (offline: the package has no dependencies). Used by the tests that
// must run against the packed tarball (tests/js/adopter.test.mjs, tests/js/bundlers.test.mjs).
import { execFileSync } from "node:child_process";
import { mkdtempSync, mkdirSync, writeFileSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { fileURLToPath } from "node:url";
import { root } from "./helpers.mjs";

export const npm = (args, cwd) => execFileSync("npm", [...args, "--no-audit", "--no-fund", "--loglevel=error"], { cwd, encoding: "utf8" });

/**
 * Packs pkg/ and installs the tarball into `dir/project` (a new temporary `dir`); returns
 * `{ dir, project, packed, remove() }` (`packed`: npm pack's JSON of the tarball).
 */
export function installPacked(prefix = "mkt-packed-") {
  const dir = mkdtempSync(join(tmpdir(), prefix));
  const packed = JSON.parse(npm(["pack", fileURLToPath(new URL("pkg/", root)), "--json", "--pack-destination", dir], dir))[0];
  const project = join(dir, "project");
  mkdirSync(project);
  writeFileSync(join(project, "package.json"), JSON.stringify({ name: "user", private: true, type: "module" }));
  npm(["install", "--offline", join(dir, packed.filename)], project);
  return { dir, project, packed, remove: () => rmSync(dir, { recursive: true, force: true }) };
}
