#!/usr/bin/env node
// Static server for the browser app: www/ at `/`, the WASM package at `/pkg/`, the built-in
// demonstrations at `/data/`. Files only, read from disk, no network. Uses npm's `sirv`
// (lukeed/sirv: MIME types incl. application/wasm, ETags, safe path resolution — it never
// serves outside its folder).
//
//   node scripts/serve.mjs            # http://localhost:8080
//   PORT=9000 node scripts/serve.mjs  # another port; PORT=0 picks a free one
//   HOST=0.0.0.0 node scripts/serve.mjs  # reachable from other devices (a phone); default loopback
//
// Prints `serving http://localhost:<port>/` on stdout once listening (tests wait for that line).
import { createServer } from "node:http";
import { existsSync } from "node:fs";
import { fileURLToPath } from "node:url";
import { dirname, join } from "node:path";
import sirv from "sirv";

const root = join(dirname(fileURLToPath(import.meta.url)), "..");
const port = process.env.PORT === undefined || process.env.PORT === "" ? 8080 : Number(process.env.PORT);
if (!Number.isInteger(port) || port < 0 || port > 65535) {
  console.error(`serve: PORT must be an integer 0..65535, got ${JSON.stringify(process.env.PORT)}`);
  process.exit(2);
}
if (!existsSync(join(root, "pkg", "mkt_gmm.js"))) {
  console.error("serve: pkg/mkt_gmm.js is missing; build it first with scripts/build-wasm.sh (scripts/run.sh does both)");
}

const noStore = (res) => res.setHeader("Cache-Control", "no-cache");
// dev: read from disk on every request, so a rebuilt pkg/ is served without a restart.
const options = { dev: true, etag: true, dotfiles: false, setHeaders: noStore };
const mounts = [
  ["/pkg/", sirv(join(root, "pkg"), options)],
  ["/data/", sirv(join(root, "data"), options)],
  ["/", sirv(join(root, "www"), options)],
];

function notFound(res) {
  res.statusCode = 404;
  res.setHeader("Content-Type", "text/plain; charset=utf-8");
  res.end("not found\n");
}

const server = createServer((req, res) => {
  if (req.method !== "GET" && req.method !== "HEAD") {
    res.statusCode = 405;
    res.end();
    return;
  }
  const url = req.url || "/";
  for (const [prefix, handler] of mounts) {
    if (url.startsWith(prefix)) {
      // sirv resolves paths against its own folder: strip the mount prefix (keep a leading /).
      if (prefix !== "/") req.url = url.slice(prefix.length - 1);
      handler(req, res, () => notFound(res));
      return;
    }
  }
  notFound(res);
});

server.listen(port, process.env.HOST || "127.0.0.1", () => {
  const { port: actual } = server.address();
  console.log(`serving http://localhost:${actual}/`);
});
for (const signal of ["SIGINT", "SIGTERM"]) process.on(signal, () => server.close(() => process.exit(0)));
