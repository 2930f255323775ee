// The page's one door to the WASM package (pkg/mkt_gmm.js, built with wasm-pack --target web).
// Everything the core computes — import, alignment, EM, BIC, GMR, transfer, knowledge, metrics,
// IK, joint paths, exports — is a call into WASM made here; this file only converts between the
// bindings' shapes and the plain objects the views draw; it never replaces a binding by JS maths.
// Long fits (K = auto) go to fit-worker.js, which runs the same package's `fit` off the main thread.
// The page starts with the package's start module only (`init`); its robot module (UR5 IK, joint
// paths and exports, the CSV/MAT readers) is loaded by `loadRobot` when the pick-and-place view
// opens, a CSV or MAT file is imported, or a robot export is asked for.

let W = null;
let pkgUrl = null;

export async function initEngine(url = "/pkg/mkt_gmm.js") {
  pkgUrl = new URL(url, location.href).href;
  W = await import(pkgUrl);
  await W.default();
  return makeEngine();
}

/**
 * The fit worker (fit-worker.js), started on first use. `run` resolves to the fitted model's
 * JSON or rejects with the core's message; if the worker cannot start (no module workers, a
 * failed load), it rejects every pending request with `WorkerUnavailable` and is not used again.
 */
class WorkerUnavailable extends Error {}

const fitWorker = {
  worker: null,
  broken: false,
  nextId: 1,
  pending: new Map(),

  run(demosJson, options) {
    if (this.broken || typeof Worker !== "function") return Promise.reject(new WorkerUnavailable("no fit worker"));
    if (!this.worker) {
      try {
        this.worker = new Worker(new URL("./fit-worker.js", import.meta.url), { type: "module" });
      } catch {
        this.broken = true;
        return Promise.reject(new WorkerUnavailable("the fit worker could not start"));
      }
      this.worker.onmessage = ({ data }) => {
        const request = this.pending.get(data.id);
        if (!request) return;
        this.pending.delete(data.id);
        if (data.error !== undefined) request.reject(new Error(data.error));
        else request.resolve(data.modelJson);
      };
      this.worker.onerror = (event) => {
        event.preventDefault();
        this.broken = true;
        this.worker.terminate();
        for (const request of this.pending.values()) request.reject(new WorkerUnavailable(event.message || "the fit worker failed"));
        this.pending.clear();
      };
    }
    const id = this.nextId++;
    return new Promise((resolve, reject) => {
      this.pending.set(id, { resolve, reject });
      this.worker.postMessage({ id, pkgUrl, demosJson, options });
    });
  },
};

function f64(a) {
  return a instanceof Float64Array ? a : Float64Array.from(a);
}

const enc = new TextEncoder();

/** Which groups of bindings this build has (the browser tests print it; all are in the package). */
function capabilities() {
  const fn = (name) => typeof W[name] === "function";
  return {
    fit: fn("fit") && fn("importDemos"),
    junctions: typeof W.Model?.prototype?.junctionTimes === "function",
    transfer: typeof W.Transfer === "function",
    compare: fn("compareMethods"),
    compareWithDemos: fn("compareMethodsWithDemos"),
    trajectoryExport: fn("trajectoryCsv") && fn("trajectoryJson"),
    ur5: fn("ur5LinkFrames") && fn("ur5Path") && fn("fitDemosToWorkspace"),
    ur5Writing: fn("ur5Path"),
  };
}

function makeEngine() {
  return {
    caps: capabilities(),
    version: W.version(),

    /** Loads the package's robot module (once; later calls resolve at once). */
    loadRobot: () => W.loadRobot(),

    /** Whether the robot module is loaded. */
    robotLoaded: () => W.robotLoaded(),

    /** bytes → DemoSet handle plus a JS view {dim, demos: [{t, x}]} for drawing (JSON; CSV and MAT once the robot module is loaded). */
    importDemos(name, bytes) {
      const set = W.importDemos(name, bytes);
      return demoView(set);
    },

    /** A user's file, any format: as `importDemos`, loading the robot module first for a CSV or MAT file. */
    async importFile(name, bytes) {
      try {
        return this.importDemos(name, bytes);
      } catch (e) {
        if (e?.code !== "needs_robot") throw e;
      }
      await W.loadRobot();
      return this.importDemos(name, bytes);
    },

    /**
     * Drawn strokes → DemoSet. The strokes are written as the demonstration JSON schema (the
     * importer's own input format) and handed to the same WASM importer as any file.
     */
    demosFromStrokes(strokes) {
      const doc = { name: "drawn", dt: null, demos: strokes.map((s) => ({ t: s.t, x: s.xy })) };
      const bytes = enc.encode(JSON.stringify(doc));
      // The JSON bytes come along, so the page can keep them as a file (a reload restores them).
      return { ...this.importDemos("drawn demos", bytes), bytes };
    },

    /** DemoSet → fitted model (EM, K or BIC) plus everything the view draws. */
    fit(demos, { k = "auto", dtw = false, samples = 200 } = {}) {
      return fitView(W.fit(demos.handle, { k, dtw, samples }), samples);
    },

    /**
     * The same fit in the fit worker, so the page stays live while it runs (for K = auto):
     * resolves to what `fit` gives, or rejects with the core's message. The model comes back
     * as its JSON (`Model.toJson`, which keeps the fit report) and is read by `Model.fromJson`.
     * Where no worker can run, it fits here on the main thread instead.
     */
    async fitInBackground(demos, { k = "auto", dtw = false, samples = 200 } = {}) {
      let modelJson;
      try {
        modelJson = await fitWorker.run(demos.handle.toJson(), { k, dtw, samples });
      } catch (e) {
        if (e instanceof WorkerUnavailable) return this.fit(demos, { k, dtw, samples });
        throw e;
      }
      return fitView(W.Model.fromJson(modelJson), samples);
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
      const task = { method, samples: fit.repro.t.length, sourceVia, targetVia: sourceVia };
      if (sourceViaTimes) task.sourceViaTimes = sourceViaTimes;
      const h = new W.Transfer(fit.handle, task);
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
        /** The target mean, row-major n × D (a fresh array per call). */
        trajectory: () => h.trajectory(),
        result() {
          const r = h.result();
          const traj = h.targetTrajectory();
          const pseudo = r.target.pseudoVia.x;
          return {
            t: traj.t,
            x: traj.mean,
            cov: traj.covariance,
            beta: traj.beta,
            junctionTimes: Array.from(h.junctionTimes()),
            pseudo: pseudo.length ? f64(pseudo.flat()) : null,
            knowledge: (r.target.knowledge || []).map(knowledgeView),
            metrics: metricsView(r.metrics),
            warnings: r.warnings,
            gmm: r.target.gmm,
          };
        },
        /**
         * Each via-point's own error: ‖target − ξ̂^tar(t_m)‖, the target model's GMR mean
         * evaluated (in WASM) at the via-point's time.
         */
        viaErrors(times, targets) {
          const m = h.targetModel();
          try {
            const x = m.mean(f64(times));
            return targets.map((p, i) => Math.hypot(...p.map((v, j) => v - x[i * d + j])));
          } finally {
            m.free();
          }
        },
        modelJson() {
          const m = h.targetModel();
          try {
            return m.toJson();
          } finally {
            m.free();
          }
        },
        free: () => h.free(),
      };
    },

    /**
     * Every method on the same task: [{method, x, metrics}]. With `demos` (the DemoSet view the
     * model was fitted on) it is the package's `compareMethodsWithDemos`, which adds the ProMP
     * baseline's row (`promp`, learned from those demos); without, `compareMethods`.
     */
    compare(fit, { sourceVia, sourceViaTimes, targetVia }, demos = null) {
      const task = { samples: fit.repro.t.length, sourceVia, targetVia };
      if (sourceViaTimes) task.sourceViaTimes = sourceViaTimes;
      const rows = demos && typeof W.compareMethodsWithDemos === "function" ? W.compareMethodsWithDemos(fit.handle, task, demos.handle) : W.compareMethods(fit.handle, task);
      return rows.map((r) => ({ method: r.method, x: r.trajectory.mean, metrics: metricsView(r.metrics) }));
    },

    /**
     * Microseconds one transfer by `method` takes here (a new Transfer, its targets, its
     * trajectory), by performance.now() over repeats until 2 ms have passed (the browser's clock
     * is coarse, 0.1 ms or worse); `minMs`: the batch's length. Throws the core's error if the method refuses the task.
     */
    timeTransfer(fit, { method, sourceVia, sourceViaTimes, targetVia }, minMs = 2) {
      const task = { method, samples: fit.repro.t.length, sourceVia, targetVia };
      if (sourceViaTimes) task.sourceViaTimes = sourceViaTimes;
      let runs = 0;
      const t0 = performance.now();
      let elapsed = 0;
      do {
        const h = new W.Transfer(fit.handle, task);
        try {
          h.trajectory();
        } finally {
          h.free();
        }
        runs++;
        elapsed = performance.now() - t0;
      } while (elapsed < minMs && runs < 200);
      return (1000 * elapsed) / runs;
    },

    trajectoryCsv(traj) {
      return W.trajectoryCsv(f64(traj.t), f64(traj.x), traj.dim);
    },

    trajectoryJson(traj) {
      return W.trajectoryJson(f64(traj.t), f64(traj.x), traj.dim, traj.cov ? f64(traj.cov) : undefined);
    },

    // ------------------------------------------------------------------ UR5
    /** Link frames of the arm at joint angles q: 7 row-major 4×4 matrices (base, joints 1–5, flange). */
    linkFrames(robot, q) {
      return W.ur5LinkFrames(robot, f64(q));
    },

    /**
     * Handwriting trajectory → UR5 joint path on the default writing plane. `options` are the
     * package's `PathOptions` (the `mkt ur5 path` flags in camelCase).
     */
    writingPath(traj, options) {
      return pathView(W.ur5Path(f64(traj.t), f64(traj.x), "writing", options));
    },

    /** 3D trajectory already in the base frame → pick-and-place joint path (`taskPose: "as-is"`). */
    pickPlacePath(traj, options) {
      return pathView(W.ur5Path(f64(traj.t), f64(traj.x), "pick-place", { taskPose: "as-is", ...options }));
    },

    /** As pickPlacePath, but a path infeasible in parts comes back with `intervals` (not thrown). */
    pickPlacePathPartial(traj, options) {
      return pathView(W.ur5PathPartial(f64(traj.t), f64(traj.x), "pick-place", { taskPose: "as-is", ...options }));
    },

    /**
     * The core's pick-and-place scene of a raw 3D set (kinematics::pick_place, as
     * tests/issue_12_defaults.rs runs it): `{ handle, demos, fit, picks, places }`, the demos
     * moved into the workspace and their K = 6 fit as views; null where the package lacks it.
     */
    pickPlaceScene(raw, samples = 200) {
      if (typeof W.pickPlaceScene !== "function") return null;
      const scene = W.pickPlaceScene(raw.handle);
      const { picks, places } = scene.toJSON();
      return { handle: scene, demos: demoView(scene.demos), fit: fitView(scene.model, samples), picks, places, free: () => scene.free() };
    },

    /** The core pipeline's joint path for `pick` → `place` (m) of a scene; a path infeasible in parts comes back with `intervals`. */
    planPickPlacePartial(scene, pick, place, method, options) {
      return pathView(W.planPickPlacePartial(scene.handle, f64(pick), f64(place), method, options));
    },

    /** A 3D demonstration set translated into the robot's comfortable box (UR5.md §9.2 "fit"). */
    fitToWorkspace(demos) {
      return demoView(W.fitDemosToWorkspace(demos.handle));
    },

    exportPath(path, format) {
      return path.handle.export(format);
    },
    /** What `mkt ur5 path` warns about an export in `format` (a long URScript program, …). */
    exportWarnings(path, format) {
      return path.handle.exportWarnings(format);
    },
  };
}

/**
 * The metrics of one transfer under the names the views use: the one place that reads the
 * package's metric fields (either spelling, snake_case or camelCase, is accepted).
 */
function metricsView(m) {
  if (!m) return null;
  const pick = (...names) => {
    for (const n of names) if (m[n] !== undefined) return m[n];
    return undefined;
  };
  return {
    viaErrorMean: pick("viaErrorMean", "via_error_mean"),
    viaErrorMax: pick("viaErrorMax", "via_error_max"),
    viaErrors: pick("viaErrors", "via_errors", "viaError", "via_error"),
    shapeDistance: pick("shapeDistance", "shape_distance"),
    jerk: pick("jerk"),
    timeMs: pick("timeMs", "time_ms"),
  };
}

/**
 * One component's motion knowledge under the names the views use (either spelling of the
 * package's fields is accepted): {component, segment, case, eta, lambdaF, lambdaB, a}.
 */
function knowledgeView(q) {
  const pick = (...names) => {
    for (const n of names) if (q[n] !== undefined) return q[n];
    return undefined;
  };
  return {
    component: pick("component"),
    segment: pick("segment"),
    case: pick("case"),
    eta: pick("eta"),
    lambdaF: pick("lambdaF", "lambda_f"),
    lambdaB: pick("lambdaB", "lambda_b"),
    a: pick("a", "A"),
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

/** A fitted Model handle → the view's fit object (owns the handle; frees it if reading fails). */
function fitView(model, samples) {
  try {
    const K = prop(model, "componentCount");
    const D = prop(model, "dim");
    const gmm = gmmView(model.priors(), model.means(), model.covariances(), K, D);
    const repro = model.reproduceEvenly(samples);
    const junctionTimes = Array.from(model.junctionTimes());
    const info = model.fitReport() || {};
    return {
      handle: model,
      dim: D,
      k: K,
      gmm,
      // {k, bic, effectiveBic}: effectiveBic is null when the package does not report it.
      bic: (info.bic || []).map((b) => ({ k: b.k, bic: b.bic, effectiveBic: b.effectiveBic ?? b.effective_bic ?? null })),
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
    // {t, t_end, kind, message}: kind is the singularity ("shoulder" | "elbow" | "wrist") or "path";
    // t and t_end are undefined for a warning about the whole plan (the task mapping's).
    warnings: p.warnings().map((w) => ({ t: w.t, t_end: w.tEnd, kind: w.singularity ?? "path", message: w.message })),
    timeScale: p.timeScale,
    events: p.events(),
    // Infeasible stretches ({t, tEnd, first, last, phase, reason, part, message}); empty when none.
    intervals: typeof p.intervals === "function" ? p.intervals() : [],
    feasible: typeof p.feasible === "function" ? p.feasible() : null,
    free: () => p.free(),
  };
}
