// The page's one door to the WASM package (pkg/mkt_gmm.js, built with wasm-pack --target web).
// Everything the core computes — import, alignment, EM, BIC, GMR, transfer, knowledge, metrics,
// IK, joint paths, exports — is a call into WASM made here; this file only converts between the
// bindings' shapes and the plain objects the views draw. A binding that is missing is reported by
// name (see www/NEEDS.md), never replaced by JS maths.

let W = null;

export async function initEngine(url = "/pkg/mkt_gmm.js") {
  W = await import(url);
  await W.default();
  return makeEngine();
}

// Each binding by its name in src/wasm.rs, or by its interim name in src/wasm_app.rs ("app…").
function need(name) {
  const interim = "app" + name[0].toUpperCase() + name.slice(1);
  const f = typeof W[name] === "function" ? W[name] : W[interim];
  if (typeof f !== "function") {
    throw new Error(`This build's WASM package has no \`${name}\` binding yet (see www/NEEDS.md); rebuild with scripts/build-wasm.sh after merging the bindings.`);
  }
  return f;
}

function f64(a) {
  return a instanceof Float64Array ? a : Float64Array.from(a);
}

const enc = new TextEncoder();

/** Which groups of bindings this build has (tests skip, with a note, what is not built yet). */
function capabilities() {
  const has = (name) => typeof W[name] === "function" || typeof W["app" + name[0].toUpperCase() + name.slice(1)] === "function";
  return {
    fit: has("fit") && has("importDemos"),
    junctions: typeof W.Model?.prototype?.junctionTimes === "function" || typeof W.appJunctionTimes === "function",
    transfer: typeof (W.TransferSession || W.AppTransferSession) === "function",
    compare: has("compareMethods"),
    trajectoryExport: has("trajectoryCsv") && has("trajectoryJson"),
    ur5: has("ur5LinkFrames") && has("ur5PickPlacePath") && has("fitDemosToWorkspace"),
    ur5Writing: has("ur5WritingPath"),
  };
}

function makeEngine() {
  return {
    caps: capabilities(),
    version: typeof W.version === "function" ? W.version() : typeof W.appVersion === "function" ? W.appVersion() : "?",

    /** bytes → DemoSet handle plus a JS view {dim, demos: [{t, x}]} for drawing. */
    importDemos(name, bytes) {
      const set = need("importDemos")(name, bytes);
      return demoView(set);
    },

    /**
     * Drawn strokes → DemoSet. The strokes are written as the demonstration JSON schema (the
     * importer's own input format) and handed to the same WASM importer as any file.
     */
    demosFromStrokes(strokes) {
      const doc = { name: "drawn", dt: null, demos: strokes.map((s) => ({ t: s.t, x: s.xy })) };
      return this.importDemos("drawn demos", enc.encode(JSON.stringify(doc)));
    },

    /** DemoSet → fitted model (EM, K or BIC) plus everything the view draws. */
    fit(demos, { k = "auto", dtw = false, samples = 200 } = {}) {
      const model = need("fit")(demos.handle, { k, dtw, samples });
      try {
        const K = prop(model, "componentCount");
        const D = prop(model, "dim");
        const gmm = gmmView(model.priors(), model.means(), model.covariances(), K, D);
        const repro = model.reproduceEvenly(samples);
        let junctionTimes = [];
        if (typeof model.junctionTimes === "function") junctionTimes = Array.from(model.junctionTimes());
        else if (typeof W.appJunctionTimes === "function") junctionTimes = Array.from(W.appJunctionTimes(model));
        const info = model.fitReport() || {};
        return {
          handle: model,
          dim: D,
          k: K,
          gmm,
          bic: (info.bic || []).map((b) => ({ ...b })),
          converged: info.converged,
          iterations: info.iterations,
          repro: { t: repro.t, x: repro.mean, cov: repro.covariance, beta: repro.beta },
          junctionTimes,
          timeRange: Array.from(model.timeRange()),
          toJson: () => model.toJson(),
          free: () => model.free(),
        };
      } catch (e) {
        model.free();
        throw e;
      }
    },

    /** Times of the default via-points: start and end, plus the component junctions. */
    defaultViaTimes(fit, style) {
      const [t0, t1] = fit.timeRange;
      if (style === "junctions") return [t0, ...fit.junctionTimes, t1];
      return [t0, t1];
    },

    /** Source reproduction ξ̂^src(t) at the given times: [[x, y(, z)], ...]. */
    sourceAt(fit, times) {
      const x = fit.handle.mean(f64(times));
      const d = fit.dim;
      return Array.from({ length: times.length }, (_, i) => Array.from(x.subarray(i * d, i * d + d)));
    },

    /** The interactive transfer for one method: cheap setTarget/trajectory per frame. */
    session(fit, { method, sourceVia, sourceViaTimes }) {
      const Ctor = W.TransferSession || W.AppTransferSession;
      if (typeof Ctor !== "function") need("TransferSession");
      const task = { method, samples: fit.repro.t.length, source_via: sourceVia, target_via: sourceVia };
      if (sourceViaTimes) task.source_via_times = sourceViaTimes;
      const h = new Ctor(fit.handle, task);
      const d = fit.dim;
      const scratch = new Float64Array(d);
      return {
        handle: h,
        viaTimes: () => h.viaTimes(),
        times: () => h.times(),
        setTarget(i, p) {
          for (let j = 0; j < d; j++) scratch[j] = p[j];
          h.setTarget(i, scratch);
        },
        trajectory: () => h.trajectory(),
        result() {
          const r = h.result();
          return {
            t: f64(r.trajectory.t),
            x: f64(r.trajectory.x),
            cov: f64(r.trajectory.covariance),
            beta: f64(r.beta),
            junctionTimes: Array.from(r.junction_times || []),
            pseudo: r.pseudo_via && r.pseudo_via.x.length ? f64(r.pseudo_via.x.flat()) : null,
            knowledge: r.knowledge,
            metrics: r.metrics,
            warnings: r.warnings,
            gmm: r.gmm,
          };
        },
        modelJson: () => h.modelJson(),
        free: () => h.free(),
      };
    },

    /** Every method on the same task: [{method, x, metrics}]. */
    compare(fit, { sourceVia, sourceViaTimes, targetVia }) {
      const task = { samples: fit.repro.t.length, source_via: sourceVia, target_via: targetVia };
      if (sourceViaTimes) task.source_via_times = sourceViaTimes;
      const rows = need("compareMethods")(fit.handle, task);
      return rows.map((r) => ({ method: r.method, x: r.trajectory ? f64(r.trajectory.x) : null, metrics: r.metrics }));
    },

    trajectoryCsv(traj) {
      return need("trajectoryCsv")(f64(traj.t), f64(traj.x), traj.dim);
    },

    trajectoryJson(traj) {
      return need("trajectoryJson")(f64(traj.t), f64(traj.x), traj.dim, traj.cov ? f64(traj.cov) : undefined);
    },

    // ------------------------------------------------------------------ UR5
    /** Link frames of the arm at joint angles q: 7 row-major 4×4 matrices (base, joints 1–6 = flange). */
    linkFrames(robot, q) {
      return need("ur5LinkFrames")(robot, f64(q));
    },

    /** Handwriting trajectory → UR5 joint path on the default writing plane. */
    writingPath(traj, options) {
      return pathView(need("ur5WritingPath")(f64(traj.t), f64(traj.x), options));
    },

    /** 3D trajectory already in the base frame → pick-and-place joint path. */
    pickPlacePath(traj, options) {
      return pathView(need("ur5PickPlacePath")(f64(traj.t), f64(traj.x), options));
    },

    /** A 3D demonstration set translated into the robot's comfortable box (UR5.md §9.2 "fit"). */
    fitToWorkspace(demos, robot) {
      const set = need("fitDemosToWorkspace")(demos.handle, robot);
      return demoView(set);
    },

    exportPath(path, format) {
      return path.handle.export(format);
    },
  };
}

/** A getter or a method of a wasm-bindgen class, read either way. */
function prop(obj, name) {
  const v = obj[name];
  return typeof v === "function" ? v.call(obj) : v;
}

function demoView(set) {
  const dim = prop(set, "dim");
  const demos = [];
  const n = prop(set, "demoCount");
  for (let i = 0; i < n; i++) demos.push({ t: f64(set.times(i)), x: f64(set.points(i)) });
  return { handle: set, dim, demos, free: () => set.free() };
}

/** Flat K, K×(1+D), K×(1+D)×(1+D) arrays → {priors, means[k][j], covariances[k][r][c]}. */
function gmmView(priors, means, covs, K, D) {
  const J = 1 + D;
  return {
    priors: Array.from(priors),
    means: Array.from({ length: K }, (_, k) => Array.from(means.slice(k * J, k * J + J))),
    covariances: Array.from({ length: K }, (_, k) => Array.from({ length: J }, (_, r) => Array.from(covs.slice(k * J * J + r * J, k * J * J + r * J + J)))),
  };
}

function pathView(p) {
  return {
    handle: p,
    t: p.times(),
    q: p.joints(),
    warnings: p.warnings(),
    timeScale: p.timeScale ? p.timeScale() : 1,
    events: typeof p.events === "function" ? p.events() : null,
    free: () => p.free(),
  };
}
