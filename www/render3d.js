// The pick-and-place scene on a 2D canvas: an orbit camera (perspective projection, picking
// rays), a table, pick/place markers, trajectories and the arm drawn from its link frames.
// World frame = the robot base frame: metres, z up. Link frames come from WASM FK; here they are
// only projected and drawn.

const UP = [0, 0, 1];
const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
const mul = (a, s) => [a[0] * s, a[1] * s, a[2] * s];
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const unit = (a) => mul(a, 1 / (Math.hypot(a[0], a[1], a[2]) || 1));

export const PICK_COLOUR = "#2a9d8f";
export const PLACE_COLOUR = "#e76f51";
const LINK = "#c9ced6";
const LINK_HI = "#eef1f5";
const JOINT = "#3d6fb6";
const JOINT_HI = "#7fa6dd";

export class OrbitCamera {
  constructor({ target = [-0.3, -0.1, 0.2], azimuth = -2.35, elevation = 0.55, distance = 2.3, fov = 0.75 } = {}) {
    this.target = target;
    this.azimuth = azimuth;
    this.elevation = elevation;
    this.distance = distance;
    this.fov = fov;
    this.w = 1;
    this.h = 1;
    this.update();
  }

  resize(w, h) {
    this.w = w;
    this.h = h;
    this.update();
  }

  update() {
    const ce = Math.cos(this.elevation);
    this.eye = add(this.target, mul([ce * Math.cos(this.azimuth), ce * Math.sin(this.azimuth), Math.sin(this.elevation)], this.distance));
    this.f = unit(sub(this.target, this.eye));
    this.r = unit(cross(this.f, UP));
    this.u = cross(this.r, this.f);
    this.focal = this.h / (2 * Math.tan(this.fov / 2));
  }

  orbit(dx, dy) {
    this.azimuth -= dx * 0.008;
    this.elevation = Math.min(1.45, Math.max(0.05, this.elevation + dy * 0.008));
    this.update();
  }

  zoom(factor) {
    this.distance = Math.min(6, Math.max(0.5, this.distance * factor));
    this.update();
  }

  /** World point → [px, py, depth] (depth ≤ 0 means behind the camera). */
  project(p) {
    const d = sub(p, this.eye);
    const z = dot(d, this.f);
    const s = this.focal / Math.max(z, 1e-3);
    return [this.w / 2 + dot(d, this.r) * s, this.h / 2 - dot(d, this.u) * s, z];
  }

  /** Pixels per metre at depth z. */
  scaleAt(z) {
    return this.focal / Math.max(z, 1e-3);
  }

  /** The world point under pixel (px, py) on the horizontal plane z = z0, or null. */
  pickPlane(px, py, z0) {
    const dir = unit(add(this.f, add(mul(this.r, (px - this.w / 2) / this.focal), mul(this.u, -(py - this.h / 2) / this.focal))));
    if (Math.abs(dir[2]) < 1e-6) return null;
    const s = (z0 - this.eye[2]) / dir[2];
    if (s <= 0) return null;
    return add(this.eye, mul(dir, s));
  }

  /** The world point under (px, py) on the vertical plane through `p` facing the camera. */
  pickVertical(px, py, p) {
    const n = unit([this.f[0], this.f[1], 0]);
    const dir = unit(add(this.f, add(mul(this.r, (px - this.w / 2) / this.focal), mul(this.u, -(py - this.h / 2) / this.focal))));
    const den = dot(dir, n);
    if (Math.abs(den) < 1e-6) return null;
    const s = dot(sub(p, this.eye), n) / den;
    return s > 0 ? add(this.eye, mul(dir, s)) : null;
  }
}

/** Origin and z axis of a row-major 4×4 frame stored at offset 16·i of `frames`. */
function frameAt(frames, i) {
  const o = 16 * i;
  return { p: [frames[o + 3], frames[o + 7], frames[o + 11]], z: [frames[o + 2], frames[o + 6], frames[o + 10]], x: [frames[o], frames[o + 4], frames[o + 8]] };
}

/** The tool tip (the TCP) of arm `frames`: `length` along the flange frame's z from its origin. */
export function toolTip(frames, length) {
  const fl = frameAt(frames, 6);
  return add(fl.p, mul(fl.z, length));
}

/**
 * Draws the whole scene. `scene`: {table: {x0,x1,y0,y1}, picks: [[x,y,z]], places: [[x,y,z]],
 * pair: [i, j], trajectories: [{x: Float64Array n×3, colour, width, alpha}], arm: {frames, tool}
 * or null, carry: [x,y,z] or null, objectAt: [x,y,z] or null (the object's bottom face centre,
 * held or standing), hover: {kind, index} or null, warnAt: [x,y,z][], stands: [{x, y, z}] (the
 * table tops the objects stand on, at the pick and place heights)}.
 */
/**
 * The carried object's side (m): the package's default `objectHeight` and `objectSize` (a 5 cm
 * cube), which the safety model checks (src/kinematics/safety.rs, `CarriedObject`).
 */
export const OBJECT_SIZE = 0.05;

export function drawScene(ctx, cam, scene) {
  const { w, h } = cam;
  ctx.clearRect(0, 0, w, h);
  drawTable(ctx, cam, scene.table);
  // The small tables the objects stand on (at each pick and place height), under the rest.
  for (const st of scene.stands || []) drawStand(ctx, cam, st);
  // Shadows and trajectories lie under everything else.
  for (const tr of scene.trajectories) drawPath(ctx, cam, tr);
  const items = [];
  const marker = (p, colour, label, selected, hovered) => {
    const [px, py, z] = cam.project(p);
    items.push({
      z,
      draw: () => {
        // A drop line and a shadow on the table below the marker.
        const [sx, sy] = cam.project([p[0], p[1], 0]);
        ctx.save();
        ctx.strokeStyle = "rgba(40,50,60,.35)";
        ctx.setLineDash([3, 3]);
        ctx.beginPath();
        ctx.moveTo(sx, sy);
        ctx.lineTo(px, py);
        ctx.stroke();
        ctx.setLineDash([]);
        ctx.fillStyle = "rgba(40,50,60,.18)";
        ctx.beginPath();
        ctx.ellipse(sx, sy, 7, 3.5, 0, 0, 2 * Math.PI);
        ctx.fill();
        const r = Math.max(5, 0.022 * cam.scaleAt(z)) * (hovered ? 1.25 : 1);
        ctx.fillStyle = colour;
        ctx.strokeStyle = selected ? "#111" : "#fff";
        ctx.lineWidth = selected ? 2.5 : 1.5;
        ctx.beginPath();
        ctx.arc(px, py, r, 0, 2 * Math.PI);
        ctx.fill();
        ctx.stroke();
        ctx.fillStyle = "#111";
        ctx.font = "bold 12px system-ui, sans-serif";
        ctx.fillText(label, px + r + 3, py - r);
        ctx.restore();
      },
    });
  };
  const hv = scene.hover || {};
  scene.picks.forEach((p, i) => marker(p, PICK_COLOUR, `P${i + 1}`, scene.pair && scene.pair[0] === i, hv.kind === "pick" && hv.index === i));
  scene.places.forEach((p, i) => marker(p, PLACE_COLOUR, `L${i + 1}`, scene.pair && scene.pair[1] === i, hv.kind === "place" && hv.index === i));
  for (const p of scene.warnAt || []) {
    const [px, py, z] = cam.project(p);
    items.push({ z, draw: () => ring(ctx, px, py, 9, "#d00") });
  }
  if (scene.arm) armItems(ctx, cam, scene.arm, items);
  // The object as the safety model has it: its bottom face centre at the TCP (held) or on its
  // surface (standing), so the cube spans that point to OBJECT_SIZE above it.
  const object = scene.carry || scene.objectAt;
  if (object) {
    const c = [object[0], object[1], object[2] + OBJECT_SIZE / 2];
    const [, , z] = cam.project(c);
    items.push({ z: scene.carry ? z - 0.01 : z, draw: () => drawBox(ctx, cam, c, OBJECT_SIZE) });
  }
  items.sort((a, b) => b.z - a.z);
  for (const it of items) it.draw();
}

/** A square table top of side `size` at height `z` centred on (x, y), with four legs to the floor. */
function drawStand(ctx, cam, { x, y, z, size = 0.14 }) {
  if (z < 0.005) return;
  const h = size / 2;
  const corners = [[x - h, y - h], [x + h, y - h], [x + h, y + h], [x - h, y + h]];
  ctx.save();
  ctx.strokeStyle = "#8a7453";
  ctx.lineWidth = 2;
  ctx.beginPath();
  for (const [cx, cy] of corners) {
    const [ax, ay] = cam.project([cx * 0.85 + x * 0.15, cy * 0.85 + y * 0.15, z]);
    const [bx, by] = cam.project([cx * 0.85 + x * 0.15, cy * 0.85 + y * 0.15, 0]);
    ctx.moveTo(ax, ay);
    ctx.lineTo(bx, by);
  }
  ctx.stroke();
  ctx.fillStyle = "rgba(201,180,143,.92)";
  ctx.strokeStyle = "#8a7453";
  ctx.lineWidth = 1;
  ctx.beginPath();
  corners.forEach(([cx, cy], i) => {
    const [px, py] = cam.project([cx, cy, z]);
    if (i) ctx.lineTo(px, py);
    else ctx.moveTo(px, py);
  });
  ctx.closePath();
  ctx.fill();
  ctx.stroke();
  ctx.restore();
}

function ring(ctx, px, py, r, colour) {
  ctx.save();
  ctx.strokeStyle = colour;
  ctx.lineWidth = 2;
  ctx.beginPath();
  ctx.arc(px, py, r, 0, 2 * Math.PI);
  ctx.stroke();
  ctx.restore();
}

function drawTable(ctx, cam, t) {
  const corners = [[t.x0, t.y0, 0], [t.x1, t.y0, 0], [t.x1, t.y1, 0], [t.x0, t.y1, 0]].map((p) => cam.project(p));
  ctx.save();
  ctx.fillStyle = "#d9c7a7";
  ctx.strokeStyle = "#b59f7a";
  ctx.beginPath();
  corners.forEach(([x, y], i) => (i ? ctx.lineTo(x, y) : ctx.moveTo(x, y)));
  ctx.closePath();
  ctx.fill();
  ctx.stroke();
  ctx.strokeStyle = "rgba(120,95,60,.25)";
  ctx.lineWidth = 1;
  ctx.beginPath();
  for (let x = Math.ceil(t.x0 * 10) / 10; x <= t.x1 + 1e-9; x += 0.1) {
    const a = cam.project([x, t.y0, 0]), b = cam.project([x, t.y1, 0]);
    ctx.moveTo(a[0], a[1]);
    ctx.lineTo(b[0], b[1]);
  }
  for (let y = Math.ceil(t.y0 * 10) / 10; y <= t.y1 + 1e-9; y += 0.1) {
    const a = cam.project([t.x0, y, 0]), b = cam.project([t.x1, y, 0]);
    ctx.moveTo(a[0], a[1]);
    ctx.lineTo(b[0], b[1]);
  }
  ctx.stroke();
  // Base-frame axes at the robot's foot.
  const o = cam.project([0, 0, 0]);
  [[[0.15, 0, 0], "#d33"], [[0, 0.15, 0], "#3a3"], [[0, 0, 0.15], "#33d"]].forEach(([v, c]) => {
    const e = cam.project(v);
    ctx.strokeStyle = c;
    ctx.lineWidth = 2;
    ctx.beginPath();
    ctx.moveTo(o[0], o[1]);
    ctx.lineTo(e[0], e[1]);
    ctx.stroke();
  });
  ctx.restore();
}

function drawPath(ctx, cam, tr) {
  const x = tr.x;
  if (!x || x.length < 6) return;
  ctx.save();
  ctx.globalAlpha = tr.alpha ?? 1;
  // Shadow on the table.
  ctx.strokeStyle = "rgba(60,50,40,.18)";
  ctx.lineWidth = 2;
  ctx.beginPath();
  for (let i = 0; i < x.length; i += 3) {
    const [px, py] = cam.project([x[i], x[i + 1], 0]);
    if (i) ctx.lineTo(px, py);
    else ctx.moveTo(px, py);
  }
  ctx.stroke();
  ctx.strokeStyle = tr.colour;
  ctx.lineWidth = tr.width || 2;
  ctx.lineJoin = "round";
  if (tr.dash) ctx.setLineDash(tr.dash);
  ctx.beginPath();
  for (let i = 0; i < x.length; i += 3) {
    const [px, py] = cam.project([x[i], x[i + 1], x[i + 2]]);
    if (i) ctx.lineTo(px, py);
    else ctx.moveTo(px, py);
  }
  ctx.stroke();
  ctx.restore();
}

function tube(ctx, cam, a, b, width, colour, hi) {
  const pa = cam.project(a), pb = cam.project(b);
  const z = (pa[2] + pb[2]) / 2;
  const px = width * cam.scaleAt(z);
  ctx.lineCap = "round";
  ctx.strokeStyle = colour;
  ctx.lineWidth = px;
  ctx.beginPath();
  ctx.moveTo(pa[0], pa[1]);
  ctx.lineTo(pb[0], pb[1]);
  ctx.stroke();
  if (hi) {
    ctx.strokeStyle = hi;
    ctx.lineWidth = px * 0.3;
    ctx.beginPath();
    ctx.moveTo(pa[0] - px * 0.18, pa[1] - px * 0.18);
    ctx.lineTo(pb[0] - px * 0.18, pb[1] - px * 0.18);
    ctx.stroke();
  }
  return z;
}

/** The UR arm: link tubes between successive frame origins, joint housings along each axis. */
function armItems(ctx, cam, arm, items) {
  const F = Array.from({ length: 7 }, (_, i) => frameAt(arm.frames, i));
  const seg = (a, b, width, colour, hi) => {
    const z = (cam.project(a)[2] + cam.project(b)[2]) / 2;
    items.push({ z, draw: () => tube(ctx, cam, a, b, width, colour, hi) });
  };
  // Base pedestal.
  seg(F[0].p, add(F[0].p, mul(F[0].z, 0.06)), 0.15, "#8d96a3", "#b7bec8");
  // Links between the joint frames.
  for (let i = 0; i < 6; i++) seg(F[i].p, F[i + 1].p, i === 0 ? 0.08 : i < 3 ? 0.065 : 0.055, LINK, LINK_HI);
  // Joint housings: joint i+1 turns about z_i at frame i's origin.
  for (let i = 0; i < 6; i++) {
    const half = i < 3 ? 0.06 : 0.045;
    const c = F[i].p;
    seg(add(c, mul(F[i].z, -half)), add(c, mul(F[i].z, half)), i < 3 ? 0.09 : 0.07, JOINT, JOINT_HI);
  }
  // Tool: along the flange's z, a body and two fingers.
  const fl = F[6];
  const L = arm.tool ?? 0.15;
  const tip = toolTip(arm.frames, L);
  const body = add(fl.p, mul(fl.z, L * 0.55));
  seg(fl.p, body, 0.06, "#2f3540", "#59606b");
  const open = arm.gripperOpen === false ? 0.012 : 0.03;
  for (const s of [-1, 1]) {
    const base = add(body, mul(fl.x, s * open));
    seg(base, add(base, mul(fl.z, L * 0.45)), 0.014, "#2f3540", null);
  }
  const [tx, ty, tz] = cam.project(tip);
  items.push({ z: tz - 0.001, draw: () => ring(ctx, tx, ty, 3, "#111") });
}

function drawBox(ctx, cam, c, s) {
  const h = s / 2;
  const v = [
    [-h, -h, -h], [h, -h, -h], [h, h, -h], [-h, h, -h],
    [-h, -h, h], [h, -h, h], [h, h, h], [-h, h, h],
  ].map((d) => cam.project(add(c, d)));
  const faces = [[0, 1, 2, 3], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]];
  const shade = ["#9c6b30", "#e0a45a", "#c2853f", "#b57a38", "#c98d47", "#ad7334"];
  const order = faces.map((f, i) => ({ f, i, z: f.reduce((a, k) => a + v[k][2], 0) / 4 })).sort((a, b) => b.z - a.z);
  ctx.save();
  ctx.strokeStyle = "#5b3d17";
  ctx.lineWidth = 1;
  for (const { f, i } of order) {
    ctx.fillStyle = shade[i];
    ctx.beginPath();
    f.forEach((k, j) => (j ? ctx.lineTo(v[k][0], v[k][1]) : ctx.moveTo(v[k][0], v[k][1])));
    ctx.closePath();
    ctx.fill();
    ctx.stroke();
  }
  ctx.restore();
}
