// The pick-and-place view: a 3D demonstration mapped into the UR5 workspace, transferred to each
// pick→place pair, and run as a UR5 joint path (IK, limits and speeds checked in WASM).

import { OrbitCamera, drawScene, toolTip, PICK_COLOUR, PLACE_COLOUR } from "./render3d.js";
import { loadFile as loadKept, saveFile as keepFile } from "./persist.js";
import { TARGET_COLOUR, fitCanvas } from "./render2d.js";
import { $, clearError, download, fillSelect, fillTable, fmt, linePlot, messageOf, oneBased, showError, showNotes, urscriptOptions, warningsList, wireUrscriptControl } from "./ui.js";

const JOINT_COLOURS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b"];
const TABLE = { x0: -0.95, x1: 0.35, y0: -0.75, y1: 0.75 };
const TOOL_LENGTH = 0.15;
const SAMPLES = 200;
// Extra pick and place locations, as offsets (m) from the demonstration's own start and end.
const PICK_OFFSETS = [[0, 0, 0], [0.08, 0.16, 0], [-0.1, -0.12, 0]];
const PLACE_OFFSETS = [[0, 0, 0], [0.1, -0.14, 0], [-0.08, 0.12, 0.05]];
const HIT_PX = 14;
const HIT_TOUCH_PX = 22; // a 44 px target under a finger
const DEFAULT_DISTANCE = 1.7; // the camera's distance (m) to a fresh scene's centre, at most
// Components for the 3D demos: enough for the lift, carry and descent (Case 2 between pick and
// place); BIC over 2..15 in the browser takes seconds for little gain here.
const PP_K = 6;
// The IndexedDB slot (persist.js) of the user's 3D file; the handwriting view keeps its own.
const KEPT_SLOT = "pp";
// The robot-path controls a link and a reload keep (persist.js `path=`), in this order.
const PATH_CONTROLS = ["pp-branch", "pp-timing", "pp-timing-value", "pp-dwell", "pp-tool", "pp-ur-mode", "pp-ur-value"];

export class PickPlaceView {
  constructor(engine, { onState } = {}) {
    this.engine = engine;
    this.onState = onState || (() => {});
    this.canvas = $("pp-canvas");
    this.cam = new OrbitCamera();
    this.s = {
      dataset: "3D-pick-box",
      robot: "ur5",
      method: "auto",
      demos: null,
      fit: null,
      source: null, // {start, end, times}
      picks: [],
      places: [],
      pair: [1, 1],
      all: false,
      session: null,
      scene: null, // the core pipeline's PickPlaceScene (engine.pickPlaceScene)
      traj: null, // Float64Array n×3 for the chosen pair
      allTraj: [], // [{pair, x}]
      path: null, // {t, q, warnings}
      metrics: null,
      time: 0,
      playing: false,
      frameCount: 0,
      q: null,
      drag: null,
      orbit: null,
      hover: null,
      error: null,
      loaded: false,
    };
    this.raf = 0;
    this.lastTick = 0;
    this.bindControls();
  }

  bindControls() {
    const s = this.s;
    $("pp-dataset").addEventListener("change", (e) => this.load(e.target.value));
    $("pp-robot").addEventListener("change", (e) => {
      s.robot = e.target.value;
      this.updateInfo();
      this.updatePath();
    });
    $("pp-method").addEventListener("change", (e) => {
      s.method = e.target.value;
      this.rebuildSession();
    });
    $("pp-pick").addEventListener("change", (e) => this.choosePair(Number(e.target.value), s.pair[1]));
    $("pp-place").addEventListener("change", (e) => this.choosePair(s.pair[0], Number(e.target.value)));
    $("pp-all").addEventListener("change", (e) => {
      s.all = e.target.checked;
      this.computeAll();
      this.redraw();
    });
    $("pp-play").addEventListener("click", () => this.setPlaying(!s.playing));
    $("pp-open").addEventListener("click", () => $("pp-file").click());
    $("pp-file").addEventListener("change", async (e) => {
      const f = e.target.files[0];
      e.target.value = "";
      if (f) await this.loadFile(f);
    });
    for (const id of ["pp-branch", "pp-timing", "pp-timing-value", "pp-dwell", "pp-tool"]) {
      $(id).addEventListener("change", () => {
        if (id === "pp-timing") $("pp-timing-value").value = $("pp-timing").value === "duration" ? "4" : "0.15";
        this.updatePath();
        this.redraw();
      });
    }
    this.urControl = wireUrscriptControl("pp", () => {
      clearError("err-export-pp");
      this.publish();
    });
    $("pp-zoom-in").addEventListener("click", () => this.zoomBy(0.8));
    $("pp-zoom-out").addEventListener("click", () => this.zoomBy(1.25));
    $("pp-up").addEventListener("click", () => this.raiseActive(0.01));
    $("pp-down").addEventListener("click", () => this.raiseActive(-0.01));
    $("pp-scrub").addEventListener("input", (e) => {
      this.setPlaying(false);
      if (s.path) this.seek((Number(e.target.value) / 1000) * this.duration());
    });
    const c = this.canvas;
    c.addEventListener("pointerdown", (e) => this.onDown(e));
    c.addEventListener("pointermove", (e) => this.onMove(e));
    c.addEventListener("pointerup", (e) => this.onUp(e));
    c.addEventListener("pointercancel", (e) => this.onUp(e));
    c.addEventListener("wheel", (e) => {
      e.preventDefault();
      this.zoomBy(Math.exp(e.deltaY * 0.001));
    }, { passive: false });
  }

  /**
   * The camera distance of a fresh scene: every pick and place marker on the canvas (with a
   * margin), and no two markers closer on screen than two touch radii (2 × HIT_TOUCH_PX), so a
   * finger's target is never ambiguous: the farthest distance up to DEFAULT_DISTANCE that does
   * both; else the one that parts the markers most while all stay in view.
   */
  frameMarkers() {
    const c = this.canvas;
    const cam = this.cam;
    cam.resize(c.clientWidth || 600, c.clientHeight || 400);
    const pts = [...this.s.picks, ...this.s.places];
    const margin = HIT_TOUCH_PX + 6;
    const measure = (d) => {
      cam.distance = d;
      cam.update();
      const q = pts.map((p) => cam.project(p));
      const fits = q.every(([x, y, z]) => z > 0 && x >= margin && y >= margin && x <= cam.w - margin && y <= cam.h - margin);
      let sep = Infinity;
      for (let i = 0; i < q.length; i++) for (let j = i + 1; j < q.length; j++) sep = Math.min(sep, Math.hypot(q[i][0] - q[j][0], q[i][1] - q[j][1]));
      return { d, fits, sep };
    };
    const tried = [];
    for (let d = 3; d >= 0.6; d *= 0.96) tried.push(measure(d));
    const fitting = tried.filter((m) => m.fits);
    const apart = fitting.filter((m) => m.sep >= 2 * HIT_TOUCH_PX && m.d <= DEFAULT_DISTANCE);
    const best = apart.length ? apart[0] : fitting.length ? fitting.reduce((a, b) => (b.sep > a.sep ? b : a)) : { d: DEFAULT_DISTANCE };
    cam.distance = best.d;
    cam.update();
  }

  /** Moves the camera `factor` × as far from its target (below 1: closer, a zoom in). */
  zoomBy(factor) {
    this.cam.zoom(factor);
    this.redraw();
  }

  // ------------------------------------------------------------------ loading
  /** A built-in demonstration set (data/pick-place/NAME.json). */
  async load(name) {
    let bytes;
    try {
      const res = await fetch(`/data/pick-place/${name}.json`);
      if (!res.ok) throw new Error(`/data/pick-place/${name}.json: HTTP ${res.status}`);
      bytes = new Uint8Array(await res.arrayBuffer());
    } catch (e) {
      showError("err-pp-task", `${name}: ${messageOf(e)}`);
      $("pp-dataset").value = this.s.dataset;
      this.publish();
      return false;
    }
    return this.loadBytes(name, `${name}.json`, bytes);
  }

  /** A user's 3D demonstrations (JSON, CSV, .mat: any format the importer reads). */
  async loadFile(file) {
    return this.openUserBytes(file.name, new Uint8Array(await file.arrayBuffer()));
  }

  /**
   * A user's file by name and bytes (opened here, or handed over by the handwriting view);
   * `keep`: once fitted, kept in IndexedDB (persist.js) so a reload opens it again.
   */
  async openUserBytes(fileName, bytes, { keep = true } = {}) {
    const file = { name: fileName };
    const ok = await this.loadBytes(file.name, file.name, bytes);
    if (ok) {
      if (keep) await keepFile(file.name, bytes, KEPT_SLOT);
      const select = $("pp-dataset");
      let o = [...select.options].find((x) => x.dataset.file);
      if (!o) {
        o = document.createElement("option");
        o.dataset.file = "1";
        select.appendChild(o);
      }
      o.value = file.name;
      o.textContent = `${file.name} (${this.s.demos.demos.length} demos)`;
      select.value = file.name;
    }
    return ok;
  }

  /** Imports `bytes` (file `fileName`), maps them into the workspace and fits them; on error the previous task stays. */
  async loadBytes(name, fileName, bytes) {
    const s = this.s;
    clearError("err-pp-task");
    let demos, fit, scene;
    try {
      const raw = await this.engine.importFile(fileName, bytes);
      if (raw.dim !== 3) {
        const dim = raw.dim;
        raw.free?.();
        throw new Error(`${fileName} has ${dim} spatial axes; pick and place needs 3D demonstrations (x, y, z). Open 2D demos in the handwriting view.`);
      }
      // The core pipeline's scene where the package has it (the same fit as below).
      scene = this.engine.pickPlaceScene?.(raw, SAMPLES) ?? null;
      demos = scene ? scene.demos : this.engine.fitToWorkspace(raw);
      raw.free?.();
      fit = scene ? scene.fit : this.engine.fit(demos, { k: PP_K, dtw: false, samples: SAMPLES });
    } catch (e) {
      demos?.free?.();
      scene?.free?.();
      showError("err-pp-task", `${fileName}: ${messageOf(e)}`);
      $("pp-dataset").value = s.dataset;
      this.publish();
      return false;
    }
    s.demos?.free?.();
    s.fit?.free?.();
    s.scene?.free?.();
    s.scene = scene;
    s.dataset = name;
    s.demos = demos;
    s.fit = fit;
    const x = fit.repro.x;
    const n = x.length / 3;
    const start = [x[0], x[1], x[2]];
    const end = [x[3 * (n - 1)], x[3 * (n - 1) + 1], x[3 * (n - 1) + 2]];
    s.source = { start, end, times: [fit.timeRange[0], fit.timeRange[1]] };
    s.picks = scene ? scene.picks : PICK_OFFSETS.map((o) => start.map((v, i) => round3(v + o[i])));
    s.places = scene ? scene.places : PLACE_OFFSETS.map((o) => end.map((v, i) => round3(v + o[i])));
    s.pair = [1, 1];
    this.updateInfo();
    const all = [...s.picks, ...s.places];
    this.cam.target = [0, 1, 2].map((j) => all.reduce((a, p) => a + p[j], 0) / all.length);
    this.cam.target[2] = Math.max(0.1, this.cam.target[2]);
    this.frameMarkers();
    this.fillLocations();
    this.fillPairSelects();
    this.rebuildSession();
    s.loaded = true;
    return true;
  }

  rebuildSession() {
    const s = this.s;
    if (!s.fit) return;
    s.session?.free?.();
    s.session = null;
    try {
      s.session = this.engine.session(s.fit, { method: s.method, sourceVia: [s.source.start, s.source.end], sourceViaTimes: s.source.times });
      clearError("err-pp-task");
    } catch (e) {
      // Without a transfer the arm still runs the source reproduction (GMR from WASM).
      showError("err-pp-task", `${messageOf(e)}\nShowing the source motion (demo start → end) until then.`);
      s.traj = s.fit.repro.x;
      s.trajT = s.fit.repro.t;
    }
    this.updateTransfer();
    this.computeAll();
    this.updatePath();
  }

  /** Trajectory for the chosen pair (cheap path while dragging). */
  updateTransfer(live = false) {
    const s = this.s;
    if (!s.session) return;
    try {
      s.session.setTarget(0, s.picks[s.pair[0]]);
      s.session.setTarget(1, s.places[s.pair[1]]);
      s.traj = s.session.trajectory();
      clearError("err-pp-loc");
      if (!live) {
        const r = s.session.result();
        s.traj = r.x;
        s.trajT = r.t;
        s.warningsTransfer = r.warnings || [];
        try {
          s.metrics = this.engine.compare(s.fit, { sourceVia: [s.source.start, s.source.end], sourceViaTimes: s.source.times, targetVia: [s.picks[s.pair[0]], s.places[s.pair[1]]] });
        } catch {
          s.metrics = null;
        }
        this.fillMetrics();
      }
    } catch (e) {
      showError("err-pp-loc", messageOf(e));
    }
  }

  computeAll() {
    const s = this.s;
    s.allTraj = [];
    if (!s.all || !s.session) return;
    try {
      for (let i = 0; i < s.picks.length; i++) {
        for (let j = 0; j < s.places.length; j++) {
          s.session.setTarget(0, s.picks[i]);
          s.session.setTarget(1, s.places[j]);
          s.allTraj.push({ pair: [i, j], x: s.session.trajectory().slice() });
        }
      }
      s.session.setTarget(0, s.picks[s.pair[0]]);
      s.session.setTarget(1, s.places[s.pair[1]]);
    } catch (e) {
      showError("err-pp-loc", messageOf(e));
    }
  }

  /** The joint path for the chosen pair (WASM IK, continuity, limits, time scaling). */
  updatePath() {
    const s = this.s;
    if (!s.traj) return;
    s.path?.free?.();
    s.path = null;
    try {
      const ends = s.session ? { pick: s.picks[s.pair[0]], place: s.places[s.pair[1]] } : {};
      const traj = { t: s.trajT || s.fit.repro.t, x: s.traj };
      s.lastPathOptions = this.pathOptions();
      const opts = { ...s.lastPathOptions, ...ends };
      // A path infeasible in parts still comes back, with its bad stretches (shown below).
      // The core pipeline (transfer + plan in one call) where the scene exists; else the bindings composed here.
      s.pathFrom = s.session && s.scene ? "core" : "bindings";
      if (s.pathFrom === "core") s.path = this.engine.planPickPlacePartial(s.scene, ends.pick, ends.place, s.method, s.lastPathOptions);
      else s.path = this.engine.pickPlacePathPartial ? this.engine.pickPlacePathPartial(traj, opts) : this.engine.pickPlacePath(traj, opts);
      if (s.path.intervals && s.path.intervals.length) {
        const n = s.path.intervals.length;
        // Where on the path the bad stretches are (a marker every ~20 samples of each).
        const tcp = s.path.handle.tcpPositions();
        s.path.badPoints = [];
        for (const iv of s.path.intervals) {
          const step = Math.max(1, Math.round((iv.last - iv.first) / 20));
          for (let i = iv.first; i <= iv.last; i += step) s.path.badPoints.push([tcp[3 * i], tcp[3 * i + 1], tcp[3 * i + 2]]);
        }
        showError("err-pp-task", `The robot cannot run this motion: ${n} stretch${n > 1 ? "es" : ""} marked in red (see Warnings). ${capitalise(intervalWords(s.path.intervals[0]))}`);
      } else if (s.session) clearError("err-pp-task");
    } catch (e) {
      showError("err-pp-task", `Joint path: ${inAppWords(withSubject(messageOf(e), s.pair))}`);
    }
    this.seek(0);
    this.fillWarnings();
    this.drawJoints();
  }

  choosePair(i, j) {
    this.s.pair = [i, j];
    $("pp-pick").value = String(i);
    $("pp-place").value = String(j);
    this.fillLocations();
    this.updateTransfer();
    this.updatePath();
  }

  // ------------------------------------------------------------------ playback
  duration() {
    const t = this.s.path ? this.s.path.t : null;
    return t && t.length ? t[t.length - 1] - t[0] : 0;
  }

  setPlaying(on) {
    const s = this.s;
    if (on && !s.path) return;
    s.playing = on;
    $("pp-play").textContent = on ? "❚❚ Pause" : "▶ Play";
    $("pp-play").setAttribute("aria-pressed", String(on));
    if (on) {
      if (s.time >= this.duration()) s.time = 0;
      this.lastTick = performance.now();
      this.tick();
    }
    this.publish();
  }

  tick() {
    const s = this.s;
    if (!s.playing) return;
    const now = performance.now();
    const dt = ((now - this.lastTick) / 1000) * Number($("pp-speed").value || 1);
    this.lastTick = now;
    let t = s.time + dt;
    if (t >= this.duration()) {
      t = this.duration();
      this.seek(t);
      this.setPlaying(false);
      return;
    }
    this.seek(t);
    this.raf = requestAnimationFrame(() => this.tick());
  }

  /** Shows the arm at time t: the path sample at or before t, its link frames from WASM FK. */
  seek(t) {
    const s = this.s;
    s.time = t;
    const p = s.path;
    if (p && p.t.length) {
      const t0 = p.t[0];
      let i = 0;
      let lo = 0, hi = p.t.length - 1;
      while (lo <= hi) {
        const m = (lo + hi) >> 1;
        if (p.t[m] - t0 <= t) { i = m; lo = m + 1; } else hi = m - 1;
      }
      s.sample = i;
      s.q = p.q.subarray(6 * i, 6 * i + 6);
      try {
        s.frames = this.engine.linkFrames(s.robot, s.q);
        s.frameCount++;
      } catch (e) {
        showError("err-pp-task", messageOf(e));
      }
      const d = this.duration();
      $("pp-scrub").value = String(d > 0 ? Math.round((t / d) * 1000) : 0);
    } else {
      s.q = null;
      s.frames = null;
    }
    $("pp-time").textContent = `${t.toFixed(2)} s`;
    this.redraw();
    this.drawJoints();
  }

  // ------------------------------------------------------------------ pointer
  pos(e) {
    const r = this.canvas.getBoundingClientRect();
    return [e.clientX - r.left, e.clientY - r.top];
  }

  hit(px, py, radius = HIT_PX) {
    const s = this.s;
    let best = null, bd = radius;
    const test = (kind, list) => list.forEach((p, index) => {
      const [qx, qy] = this.cam.project(p);
      const d = Math.hypot(qx - px, qy - py);
      if (d < bd) { bd = d; best = { kind, index }; }
    });
    test("pick", s.picks);
    test("place", s.places);
    return best;
  }

  onDown(e) {
    const [px, py] = this.pos(e);
    this.canvas.setPointerCapture(e.pointerId);
    if (e.pointerType === "touch") {
      this.touches = this.touches || new Map();
      this.touches.set(e.pointerId, [px, py]);
      if (this.touches.size === 2) {
        // A second finger: pinch to zoom. A marker drag the first finger began is undone.
        const s = this.s;
        if (s.drag) {
          const list = s.drag.kind === "pick" ? s.picks : s.places;
          list[s.drag.index] = [...s.drag.start];
          s.drag = null;
          this.afterLocationChange();
        }
        s.orbit = null;
        const [a, b] = [...this.touches.values()];
        this.pinch = { d: Math.hypot(a[0] - b[0], a[1] - b[1]) || 1 };
        return;
      }
    }
    const h = this.hit(px, py, e.pointerType === "touch" ? HIT_TOUCH_PX : HIT_PX);
    if (h) {
      const list = h.kind === "pick" ? this.s.picks : this.s.places;
      this.s.drag = { ...h, vertical: e.shiftKey, start: [...list[h.index]] };
      this.s.active = { ...h };
      $("pp-active").textContent = `${h.kind === "pick" ? "P" : "L"}${h.index + 1}`;
      if (h.kind === "pick") this.s.pair[0] = h.index;
      else this.s.pair[1] = h.index;
      $("pp-pick").value = String(this.s.pair[0]);
      $("pp-place").value = String(this.s.pair[1]);
      this.setPlaying(false);
    } else {
      this.s.orbit = [px, py];
    }
  }

  onMove(e) {
    const s = this.s;
    const [px, py] = this.pos(e);
    if (this.touches && this.touches.has(e.pointerId)) this.touches.set(e.pointerId, [px, py]);
    if (this.pinch && this.touches && this.touches.size >= 2) {
      const [a, b] = [...this.touches.values()];
      const d = Math.hypot(a[0] - b[0], a[1] - b[1]) || 1;
      this.zoomBy(this.pinch.d / d);
      this.pinch.d = d;
      return;
    }
    if (s.drag) {
      const list = s.drag.kind === "pick" ? s.picks : s.places;
      const cur = list[s.drag.index];
      const p = s.drag.vertical ? this.cam.pickVertical(px, py, cur) : this.cam.pickPlane(px, py, cur[2]);
      if (p) {
        list[s.drag.index] = s.drag.vertical ? [cur[0], cur[1], round3(Math.max(0, p[2]))] : [round3(p[0]), round3(p[1]), cur[2]];
        this.updateTransfer(true);
        this.fillLocations();
        this.redraw();
      }
      return;
    }
    if (s.orbit) {
      this.cam.orbit(px - s.orbit[0], py - s.orbit[1]);
      s.orbit = [px, py];
      this.redraw();
      return;
    }
    const h = this.hit(px, py);
    this.canvas.style.cursor = h ? "grab" : "default";
    if ((h && (!s.hover || h.kind !== s.hover.kind || h.index !== s.hover.index)) || (!h && s.hover)) {
      s.hover = h;
      this.redraw();
    }
  }

  onUp(e) {
    const s = this.s;
    if (this.touches) this.touches.delete(e.pointerId);
    if (this.pinch) {
      if (!this.touches || this.touches.size < 2) this.pinch = null;
      return;
    }
    if (s.drag) {
      s.drag = null;
      this.afterLocationChange();
    }
    s.orbit = null;
  }

  afterLocationChange() {
    this.updateTransfer();
    this.computeAll();
    this.updatePath();
    this.fillLocations();
  }

  // ------------------------------------------------------------------ panels
  fillLocations() {
    const s = this.s;
    const table = $("pp-locations");
    table.textContent = "";
    const head = table.createTHead().insertRow();
    for (const h of ["point", "x", "y", "z"]) {
      const th = document.createElement("th");
      th.textContent = h;
      th.scope = "col";
      head.appendChild(th);
    }
    const body = table.createTBody();
    const row = (kind, list, i) => {
      const tr = body.insertRow();
      const sel = kind === "pick" ? s.pair[0] === i : s.pair[1] === i;
      if (sel) tr.className = "sel";
      const th = document.createElement("th");
      th.innerHTML = `<span style="color:${kind === "pick" ? PICK_COLOUR : PLACE_COLOUR}">●</span> ${kind === "pick" ? "P" : "L"}${i + 1}`;
      tr.appendChild(th);
      for (let a = 0; a < 3; a++) {
        const td = tr.insertCell();
        const input = document.createElement("input");
        input.type = "number";
        input.step = "0.01";
        input.value = list[i][a].toFixed(3);
        input.setAttribute("aria-label", `${kind} ${i + 1} ${"xyz"[a]}`);
        input.dataset.kind = kind;
        input.dataset.index = String(i);
        input.dataset.axis = String(a);
        input.addEventListener("change", () => {
          const v = Number(input.value);
          const name = `${kind === "pick" ? "P" : "L"}${i + 1} ${"xyz"[a]}`;
          if (input.value.trim() === "" || !Number.isFinite(v)) {
            input.classList.add("bad");
            showError("err-pp-loc", `${name}: "${input.value}" is not a number; type metres, e.g. -0.45`);
            return;
          }
          if (a === 2 && v < 0) {
            // Below the table: refused here, naming the point; its path stays as it was.
            input.classList.add("bad");
            showError("err-pp-loc", `${name}: ${fmt(v, 3)} m is ${fmt(-v, 3)} m below the table (z = 0); type a height of 0 or more. ${kind === "pick" ? "P" : "L"}${i + 1} stays at z = ${fmt(list[i][2], 3)} m.`);
            return;
          }
          input.classList.remove("bad");
          clearError("err-pp-loc");
          list[i][a] = v;
          this.afterLocationChange();
          this.redraw();
        });
        td.appendChild(input);
      }
    };
    s.picks.forEach((_, i) => row("pick", s.picks, i));
    s.places.forEach((_, i) => row("place", s.places, i));
  }

  fillPairSelects() {
    const s = this.s;
    fillSelect($("pp-pick"), s.picks.map((_, i) => [i, `P${i + 1}`]), s.pair[0]);
    fillSelect($("pp-place"), s.places.map((_, i) => [i, `L${i + 1}`]), s.pair[1]);
  }

  fillMetrics() {
    const rows = (this.s.metrics || []).map((c) => [c.method, fmt(c.metrics?.viaErrorMean), fmt(c.metrics?.shapeDistance), fmt(c.metrics?.jerk)]);
    fillTable($("pp-metrics"), ["method", "via err (m)", "shape dist.", "jerk"], rows, { currentRow: rows.findIndex((r) => r[0] === this.s.method) });
  }

  fillWarnings() {
    const s = this.s;
    const items = [];
    for (const w of s.warningsTransfer || []) items.push({ text: `transfer: ${oneBased(typeof w === "string" ? w : w.message)}` });
    for (const iv of (s.path && s.path.intervals) || []) {
      items.push({ text: `t = ${fmt(iv.t, 2)}–${fmt(iv.tEnd, 2)} s: ${intervalWords(iv)}`, button: "go", onClick: () => { this.setPlaying(false); this.seek(iv.t - (s.path.t[0] || 0)); } });
    }
    for (const w of (s.path && s.path.warnings) || []) {
      const t = w.t ?? w.time;
      // A warning about the whole plan (the task mapping's) has no time: no "go" button.
      if (t === undefined) items.push({ text: w.message || w.kind });
      else items.push({ text: `t = ${fmt(t, 2)} s: ${w.message || w.kind}`, button: "go", onClick: () => { this.setPlaying(false); this.seek(t - (s.path.t[0] || 0)); } });
    }
    warningsList($("pp-warnings"), items, s.path ? "Reachable, within joint limits and speeds." : "");
  }

  drawJoints() {
    const s = this.s;
    const p = s.path;
    const canvas = $("pp-joints");
    if (!p) {
      linePlot(canvas, { xLabel: "t (s)" });
      return;
    }
    const t0 = p.t[0];
    const t = Array.from(p.t, (v) => v - t0);
    const series = JOINT_COLOURS.map((colour, j) => ({ x: t, y: t.map((_, i) => p.q[6 * i + j]), colour }));
    const marks = (p.warnings || []).filter((w) => (w.t ?? w.time) !== undefined).map((w) => ({ x: (w.t ?? w.time) - t0, colour: "rgba(210,0,0,.7)", dash: [2, 2] }));
    // Infeasible stretches: red bands over the joint plot.
    const bands = (p.intervals || []).map((iv) => ({ x0: iv.t - t0, x1: iv.tEnd - t0, colour: "rgba(210,0,0,.25)" }));
    linePlot(canvas, { series, marks, bands, xLabel: "t (s)", cursor: s.time });
    const legend = $("pp-joint-legend");
    if (!legend.childElementCount) {
      legend.innerHTML = JOINT_COLOURS.map((c, j) => `<span><i class="sw" style="background:${c}"></i>q${j + 1}</span>`).join(" ");
    }
  }

  // ------------------------------------------------------------------ render
  redraw() {
    const s = this.s;
    const c = this.canvas;
    const ctx = fitCanvas(c);
    this.cam.resize(c.clientWidth, c.clientHeight);
    const trajectories = [];
    if (s.all) for (const a of s.allTraj) trajectories.push({ x: a.x, colour: "#5b6b7f", width: 1.5, alpha: 0.55 });
    if (s.demos && !s.all) for (const d of s.demos.demos) trajectories.push({ x: d.x, colour: "rgba(120,130,142,.5)", width: 1 });
    if (s.fit && !s.all) trajectories.push({ x: s.fit.repro.x, colour: "#1f6feb", width: 1.5, dash: [6, 4] });
    if (s.traj) trajectories.push({ x: s.traj, colour: TARGET_COLOUR, width: 3 });
    let arm = null, warnAt = (s.path && s.path.badPoints) || [];
    if (s.frames) arm = { frames: s.frames, tool: s.toolLength ?? TOOL_LENGTH, gripperOpen: !this.carrying() };
    const object = this.objectBottom();
    const carry = object && this.carrying() ? object : null;
    const objectAt = object && !carry ? object : null;
    drawScene(ctx, this.cam, { table: TABLE, picks: s.picks, places: s.places, pair: s.pair, trajectories, arm, carry, objectAt, hover: s.hover, warnAt, stands: this.stands() });
    this.publish();
  }

  graspTime() {
    const ev = this.s.path && this.s.path.events;
    return ev && Number.isFinite(ev.grasp) ? ev.grasp : 0;
  }

  releaseTime() {
    const ev = this.s.path && this.s.path.events;
    return ev && Number.isFinite(ev.release) ? ev.release : this.duration();
  }

  carrying() {
    const s = this.s;
    return !!s.path && s.time >= this.graspTime() && s.time < this.releaseTime();
  }

  /**
   * Where the object is drawn, as the safety model has it (src/kinematics/safety.rs,
   * `CarriedObject`): its bottom face centre at the TCP while held, else standing on its
   * surface at the pick (before the grasp) or the place (after the release); null with no
   * path or no arm pose.
   */
  objectBottom() {
    const s = this.s;
    if (!s.frames || !s.path) return null;
    if (this.carrying()) return toolTip(s.frames, s.toolLength ?? TOOL_LENGTH);
    const p = s.time >= this.releaseTime() ? s.places[s.pair[1]] : s.picks[s.pair[0]];
    return [...p];
  }

  state() {
    const s = this.s;
    return {
      loaded: s.loaded,
      dataset: s.dataset,
      robot: s.robot,
      method: s.method,
      k: s.fit ? s.fit.k : null,
      picks: s.picks.map((p) => [...p]),
      places: s.places.map((p) => [...p]),
      pair: [...s.pair],
      stands: this.stands(),
      objectBottom: this.objectBottom(),
      carrying: this.carrying(),
      demoCount: s.demos ? s.demos.demos.length : 0,
      active: s.active ? { ...s.active } : null,
      info: $("pp-info").textContent,
      pathOptions: s.lastPathOptions || null,
      pathSettings: this.pathSettings(),
      lastExport: s.lastExport ? { ...s.lastExport } : null,
      cameraDistance: this.cam.distance,
      showAll: s.all,
      allPairs: s.allTraj.length,
      trajectory: s.traj ? Array.from(s.traj) : null,
      pathSamples: s.path ? s.path.t.length : 0,
      pathFrom: s.pathFrom || null,
      duration: this.duration(),
      time: s.time,
      playing: s.playing,
      q: s.q ? Array.from(s.q) : null,
      sample: s.sample ?? null,
      frameUpdates: s.frameCount,
      warnings: s.path ? (s.path.warnings || []).map((w) => ({ t: w.t ?? w.time, kind: w.kind, message: w.message })) : [],
      intervals: s.path ? (s.path.intervals || []).map((iv) => ({ t: iv.t, tEnd: iv.tEnd, reason: iv.reason, phase: iv.phase })) : [],
      markerScreen: {
        picks: s.picks.map((p) => this.cam.project(p).slice(0, 2)),
        places: s.places.map((p) => this.cam.project(p).slice(0, 2)),
      },
      // The planned joint path, copied on request (a function: JSON and state reads skip it).
      plannedPath: () => this.plannedPath(),
    };
  }

  /**
   * A copy of the joint path the page holds, for tests: `{robot, tcp, pick, place, t, q (n × 6
   * flat), phases, events}`, or null before one is planned.
   */
  plannedPath() {
    const s = this.s;
    const p = s.path;
    if (!p) return null;
    return {
      robot: s.robot,
      tcp: s.lastPathOptions?.tcp ? [...s.lastPathOptions.tcp] : null,
      pick: [...s.picks[s.pair[0]]],
      place: [...s.places[s.pair[1]]],
      t: Array.from(p.t),
      q: Array.from(p.q),
      phases: p.handle.phases(),
      events: { ...p.events },
    };
  }

  publish() {
    this.onState();
  }

  /**
   * The joint-path options from the controls, named as the package's `PathOptions`
   * (src/kinematics/options.rs): robot, IK branch, speed or duration, gripper dwell and length.
   * A control that does not hold a valid number is named in the path error box and left out.
   */
  pathOptions() {
    const opts = { robot: this.s.robot, tcp: [0, 0, TOOL_LENGTH] };
    const bad = [];
    const num = (id, what, { min = 0, positive = false } = {}) => {
      const el = $(id);
      const v = Number(el.value);
      const ok = el.value.trim() !== "" && Number.isFinite(v) && (positive ? v > min : v >= min);
      el.classList.toggle("bad", !ok);
      if (!ok) bad.push(`${what}: "${el.value}" is not ${positive ? "a number above" : "a number of at least"} ${min}`);
      return ok ? v : null;
    };
    const branch = $("pp-branch").value;
    opts.branch = branch === "auto" ? "auto" : Number(branch);
    const timing = $("pp-timing").value;
    const t = num("pp-timing-value", timing === "duration" ? "Duration (s)" : "Speed (m/s)", { positive: true });
    if (t !== null) opts[timing] = t;
    const dwell = num("pp-dwell", "Gripper wait (s)");
    if (dwell !== null) opts.dwell = dwell;
    const tool = num("pp-tool", "Gripper length (m)");
    if (tool !== null) opts.tcp = [0, 0, tool];
    this.s.toolLength = opts.tcp[2];
    if (bad.length) showError("err-pp-path", `${bad.join("\n")}; the default is used until then.`);
    else clearError("err-pp-path");
    return opts;
  }

  /**
   * The URScript of the chosen pair with the export control's options: `{text, warnings,
   * options}`. A decimated program (tolerance or waypoints) is planned again with that option
   * (the package keeps export options with the path); the servoj stream is the shown path's.
   */
  urscript() {
    const s = this.s;
    const options = urscriptOptions("pp");
    if (!Object.keys(options).length) return { text: this.engine.exportPath(s.path, "urscript"), warnings: this.engine.exportWarnings(s.path, "urscript"), options };
    const ends = { pick: s.picks[s.pair[0]], place: s.places[s.pair[1]] };
    const opts = { ...(s.lastPathOptions || this.pathOptions()), ...options };
    const path =
      s.pathFrom === "core"
        ? this.engine.planPickPlacePartial(s.scene, ends.pick, ends.place, s.method, opts)
        : this.engine.pickPlacePathPartial({ t: s.trajT || s.fit.repro.t, x: s.traj }, { ...opts, ...(s.session ? ends : {}) });
    try {
      return { text: this.engine.exportPath(path, "urscript"), warnings: this.engine.exportWarnings(path, "urscript"), options };
    } finally {
      path.free?.();
    }
  }

  /** The robot-path controls' values, in PATH_CONTROLS order (a link and a reload keep them). */
  pathSettings() {
    return PATH_CONTROLS.map((id) => $(id).value);
  }

  /** Puts saved robot-path control values back (a value a list does not offer, or not a number, is skipped). */
  setPathSettings(values) {
    if (!Array.isArray(values)) return;
    PATH_CONTROLS.forEach((id, i) => {
      const v = values[i];
      if (v === undefined || v === "") return;
      const el = $(id);
      if (el.tagName === "SELECT") {
        if ([...el.options].some((o) => o.value === v)) el.value = v;
      } else if (Number.isFinite(Number(v))) el.value = v;
    });
    this.urControl?.sync();
  }

  /** Moves the active marker (the last one touched) up or down by `dz` metres (not below the table). */
  raiseActive(dz) {
    const s = this.s;
    const a = s.active || { kind: "place", index: s.pair[1] };
    const list = a.kind === "pick" ? s.picks : s.places;
    if (!list[a.index]) return;
    list[a.index] = [list[a.index][0], list[a.index][1], round3(Math.max(0, list[a.index][2] + dz))];
    this.afterLocationChange();
    this.redraw();
  }

  /** The table tops the objects stand on: under every pick and place location, at its height. */
  stands() {
    return [...this.s.picks, ...this.s.places].map((p) => ({ x: p[0], y: p[1], z: Math.max(0, p[2]) }));
  }

  /** The info line: the demos, the selected robot (its name as in the robot list), K. */
  updateInfo() {
    const s = this.s;
    if (!s.demos || !s.fit) return;
    const robot = $("pp-robot").selectedOptions[0]?.textContent || s.robot;
    $("pp-info").textContent = `${s.demos.demos.length} demos mapped into the ${robot} workspace · K = ${s.fit.k}`;
  }

  /**
   * What a link or a reload keeps of this view: robot, demonstration set (or opened file), method,
   * the chosen pair and every location. Before the first load: the settings still to restore.
   */
  persistState() {
    const s = this.s;
    const pending = !s.loaded && this.restoring;
    const path = this.pathSettings();
    if (pending) return { robot: s.robot, method: s.method, dataset: pending.dataset || s.dataset, pair: pending.pair, picks: pending.picks, places: pending.places, path };
    return { robot: s.robot, dataset: s.dataset, method: s.method, pair: [...s.pair], picks: s.picks, places: s.places, path };
  }

  /**
   * Starts the view: the saved demonstration set (a built-in one, or the user's file kept in
   * IndexedDB) with its pair and locations, else the built-in set `name`.
   */
  async start(name) {
    const want = this.restoring;
    let ok = false;
    if (want && want.dataset && ![...$("pp-dataset").options].some((o) => o.value === want.dataset)) {
      const bytes = await loadKept(want.dataset, KEPT_SLOT);
      if (bytes) ok = await this.openUserBytes(want.dataset, bytes, { keep: false });
    }
    if (!ok) ok = await this.load(name);
    this.restoring = null;
    if (ok && want && want.dataset === this.s.dataset) this.restoreLocations(want);
    return ok;
  }

  /** The saved pair and locations, if they fit this demonstration set's lists; then re-planned. */
  restoreLocations({ pair, picks, places }) {
    const s = this.s;
    if (picks && places && picks.length === s.picks.length && places.length === s.places.length) {
      s.picks = picks.map((p) => [...p]);
      s.places = places.map((p) => [...p]);
    }
    if (pair && pair[0] < s.picks.length && pair[1] < s.places.length) s.pair = [...pair];
    this.fillPairSelects();
    this.afterLocationChange();
    this.redraw();
  }

  /** Restores saved settings (values not in the page's lists are ignored); before the first load. */
  setSettings({ robot, dataset, method, pair, picks, places, path }) {
    this.restoring = { dataset, pair, picks, places };
    this.setPathSettings(path);
    const s = this.s;
    const pick = (id, v) => {
      const select = $(id);
      if (!v || ![...select.options].some((o) => o.value === v)) return null;
      select.value = v;
      return v;
    };
    s.robot = pick("pp-robot", robot) || s.robot;
    s.method = pick("pp-method", method) || s.method;
    s.dataset = pick("pp-dataset", dataset) || s.dataset;
  }

  exportAs(kind) {
    const s = this.s;
    clearError("err-export-pp");
    showNotes("note-export-pp", []);
    try {
      if (!s.traj) throw new Error("Nothing to export yet: the demonstration is still loading.");
      const base = `${s.dataset}-P${s.pair[0] + 1}-L${s.pair[1] + 1}-${s.method}`;
      const traj = { t: s.trajT || s.fit.repro.t, x: s.traj, dim: 3 };
      if (kind === "traj-csv") download(`${base}.csv`, this.engine.trajectoryCsv(traj), "text/csv");
      else if (kind === "traj-json") download(`${base}.json`, this.engine.trajectoryJson(traj), "application/json");
      else if (kind === "model-json") download(`${base}-model.json`, s.session.modelJson(), "application/json");
      else {
        if (!s.path) throw new Error("No joint path: fix the warnings above first.");
        if (s.path.intervals && s.path.intervals.length) throw new Error("This motion cannot be exported: the robot cannot run the stretches marked in red (see Warnings).");
        if (kind === "urscript") {
          const text = this.urscript();
          s.lastExport = { kind, lines: text.text.split("\n").length, options: text.options };
          download(`${base}-${s.robot}.script`, text.text, "text/plain");
          showNotes("note-export-pp", text.warnings);
        } else {
          const text = this.engine.exportPath(s.path, "ros-json");
          s.lastExport = { kind, lines: text.split("\n").length, options: {} };
          download(`${base}-${s.robot}-joint-trajectory.json`, text, "application/json");
          showNotes("note-export-pp", this.engine.exportWarnings(s.path, kind));
        }
      }
    } catch (e) {
      showError("err-export-pp", messageOf(e));
    }
  }
}

/** The core's "invalid parameter `pick`: is …" with its subject: the pick or place named as on the page. */
function withSubject(msg, pair) {
  return String(msg)
    .replace(/invalid parameter `pick`: /g, `the pick P${pair[0] + 1} `)
    .replace(/invalid parameter `place`: /g, `the place L${pair[1] + 1} `);
}

function round3(v) {
  return Math.round(v * 1000) / 1000;
}

function capitalise(text) {
  return text.charAt(0).toUpperCase() + text.slice(1);
}

// An infeasible stretch of the joint path, in the app's words.
function intervalWords(iv) {
  const where = { approach: "on the way down to the pick", retreat: "on the way up from the place", task: "while carrying", grasp: "at the grasp", release: "at the release" }[iv.phase] || "";
  const part = iv.part || "arm";
  switch (iv.reason) {
    case "unreachable": return `the arm cannot reach this stretch ${where}; move the pick or place closer to the robot.`;
    case "limit": return `the ${part} joint would pass its limit ${where}; try other pick or place points.`;
    case "clearance": return `the ${part} would come too close to the table or itself ${where}; raise or move the pick or place.`;
    case "speed": return `the ${part} joint would have to move too fast ${where}; try other pick or place points.`;
    default: return iv.message;
  }
}

// A core message in the app's words: the core names options as the JS API spells them
// (`duration`), which the app shows as its own controls.
function inAppWords(msg) {
  return String(msg)
    .replace(/the writing plane or the task/g, "the pick and place")
    .replace(/writing plane/g, "task")
    .replace(/,? ?or (try|choose) another `branch`/g, "")
    .replace(/`branch`/g, "another arm configuration")
    .replace(/a longer `duration`, a lower `speed` or a larger `maxTimeScale`/g, "pick and place points closer together")
    .replace(/give a shorter `duration`/g, "shorten the duration")
    .replace(/give a higher `speed`/g, "raise the speed")
    .replace(/give a shorter `dwell`/g, "shorten the gripper wait")
    .replace(/invalid parameter `\w+`: /g, "")
    .replace(/`(duration|speed|maxTimeScale|taskPose|plane|press|linkClearance)`/g, "the settings");
}
