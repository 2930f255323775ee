// DOM helpers: error boxes beside their controls, tables, small line plots, downloads.

import { componentColour, fitCanvas } from "./render2d.js";

export const $ = (id) => {
  const el = document.getElementById(id);
  if (!el) throw new Error(`page element #${id} is missing`);
  return el;
};

/** The message of anything thrown (a WASM JsError, a TypeError, a string). */
export function messageOf(e) {
  if (e instanceof Error) return e.message || String(e);
  if (typeof e === "string") return e;
  try {
    return JSON.stringify(e);
  } catch {
    return String(e);
  }
}

export function showError(id, text) {
  const el = $(id);
  el.textContent = text;
  el.hidden = false;
}

/** Notes after a successful action (an export's warnings); hidden when there are none. */
export function showNotes(id, lines) {
  const el = $(id);
  el.textContent = lines.join(" ");
  el.hidden = lines.length === 0;
}

export function clearError(id) {
  const el = $(id);
  el.textContent = "";
  el.hidden = true;
}

export function setStatus(text, bad = false) {
  const el = $("status");
  el.textContent = text;
  el.classList.toggle("bad", bad);
}

export function fmt(v, digits = 3) {
  if (v === null || v === undefined) return "–";
  if (typeof v !== "number") return String(v);
  if (!Number.isFinite(v)) return "–";
  const a = Math.abs(v);
  if (a !== 0 && (a < 1e-3 || a >= 1e5)) return v.toExponential(2);
  const text = v.toFixed(digits);
  // A value that rounds to zero is shown as 0.00, never −0.00.
  return Number(text) === 0 ? text.replace("-", "") : text;
}

/**
 * About `count` round tick values covering [lo, hi]: steps of 1, 2 or 5 × 10^n, the ticks
 * inside the range (Heckbert's "nice numbers" for graph labels). `integer`: steps of at least 1.
 */
export function niceTicks(lo, hi, count = 4, { integer = false } = {}) {
  if (!(hi > lo) || !Number.isFinite(lo) || !Number.isFinite(hi)) return [lo];
  const raw = (hi - lo) / Math.max(1, count);
  const mag = 10 ** Math.floor(Math.log10(raw));
  const f = raw / mag;
  let step = (f <= 1 ? 1 : f <= 2 ? 2 : f <= 5 ? 5 : 10) * mag;
  if (integer) step = Math.max(1, Math.round(step));
  const first = Math.ceil(lo / step - 1e-9) * step;
  const ticks = [];
  for (let v = first; v <= hi + step * 1e-9; v += step) ticks.push(Math.abs(v) < step * 1e-9 ? 0 : v);
  return ticks;
}

/** A tick label: as many decimals as the step needs, no more (0.5, 1, 1.5; 2, 4, 6). */
function tickLabel(v, step) {
  const decimals = Math.max(0, Math.min(6, -Math.floor(Math.log10(step) + 1e-9)));
  if (Math.abs(v) >= 1e5 || (v !== 0 && Math.abs(v) < 1e-4)) return v.toExponential(1).replace("e-", "e−");
  const text = v.toFixed(decimals);
  return Number(text) === 0 ? text.replace("-", "") : text.replace("-", "−");
}

/**
 * Fills `table` with a header row and body rows; cells are strings or {html} or {text, cls}.
 * The header is built once per distinct `head` (a drag refills the rows every frame: the
 * headers, and a help box or keyboard focus on one, stay), and a body row's cells are written
 * only where they changed.
 */
export function fillTable(table, head, rows, { currentRow = -1 } = {}) {
  const key = head.join("\u0000");
  if (table.mktHead !== key || !table.tHead) {
    table.textContent = "";
    const thead = table.createTHead();
    const hr = thead.insertRow();
    for (const h of head) {
      const th = document.createElement("th");
      th.innerHTML = h;
      // A header's help (its <abbr title>) is reachable by keyboard and touch (installHelpTips).
      for (const a of th.querySelectorAll("abbr[title]")) a.tabIndex = 0;
      hr.appendChild(th);
    }
    table.createTBody();
    table.mktHead = key;
  }
  const body = table.tBodies[0];
  while (body.rows.length > rows.length) body.deleteRow(-1);
  rows.forEach((r, i) => {
    const tr = body.rows[i] || body.insertRow();
    tr.className = i === currentRow ? "current" : "";
    while (tr.cells.length > r.length) tr.deleteCell(-1);
    r.forEach((c, j) => {
      const td = tr.cells[j] || tr.insertCell();
      const html = c && typeof c === "object" && "html" in c;
      const want = html ? c.html : String(c ?? "");
      if (td.mktCell === want && td.mktHtml === html) return;
      if (html) td.innerHTML = want;
      else td.textContent = want;
      td.mktCell = want;
      td.mktHtml = html;
    });
  });
}

export function swatch(k) {
  return `<i class="sw-k" style="background:${componentColour(k)}"></i>`;
}

/**
 * A small line plot. `series`: [{x: number[], y: number[], colour, width?, dash?}];
 * `marks`: vertical lines [{x, colour, dash?, label?}]; `points`: [{x, y, colour, r}].
 * Returns the plot's x-mapping (for hit-testing).
 */
export function linePlot(canvas, { series = [], marks = [], points = [], bands = [], xRange, yRange, xLabel = "", yTicks = true, cursor = null, xInteger = false }) {
  const ctx = fitCanvas(canvas);
  const w = canvas.clientWidth, h = canvas.clientHeight;
  ctx.clearRect(0, 0, w, h);
  const L = 34, R = 8, T = 8, B = xLabel ? 20 : 12;
  let [x0, x1] = xRange || extent(series.flatMap((s) => s.x));
  let [y0, y1] = yRange || extent(series.flatMap((s) => s.y).concat(points.map((p) => p.y)));
  if (!(x1 > x0)) { x0 -= 1; x1 += 1; }
  if (!(y1 > y0)) { const c = y0; y0 = c - 1; y1 = c + 1; }
  const X = (x) => L + ((x - x0) / (x1 - x0)) * (w - L - R);
  const Y = (y) => T + (1 - (y - y0) / (y1 - y0)) * (h - T - B);
  ctx.font = "10px system-ui, sans-serif";
  ctx.strokeStyle = "#d8dde3";
  ctx.lineWidth = 1;
  ctx.strokeRect(L + 0.5, T + 0.5, w - L - R - 1, h - T - B - 1);
  ctx.fillStyle = "#6b7580";
  if (yTicks) {
    ctx.textAlign = "right";
    const yt = niceTicks(y0, y1, 3);
    const ys = yt.length > 1 ? yt[1] - yt[0] : 1;
    for (const v of yt) ctx.fillText(tickLabel(v, ys), L - 3, Y(v) + 3);
  }
  ctx.textAlign = "center";
  // x ticks at round values; the axis name sits in the middle, so ticks near it are skipped.
  const xt = niceTicks(x0, x1, 4, { integer: xInteger });
  const xs = xt.length > 1 ? xt[1] - xt[0] : 1;
  const nameHalf = xLabel ? ctx.measureText(xLabel).width / 2 + 10 : 0;
  const mid = (L + w - R) / 2;
  for (const v of xt) {
    const px = X(v);
    if (xLabel && Math.abs(px - mid) < nameHalf) continue;
    ctx.fillText(tickLabel(v, xs), Math.min(w - 8, Math.max(L + 4, px)), h - 3);
  }
  if (xLabel) ctx.fillText(xLabel, mid, h - 3);
  ctx.textAlign = "left";
  for (const b of bands) {
    ctx.fillStyle = b.colour;
    ctx.fillRect(X(b.x0), T, Math.max(2, X(b.x1) - X(b.x0)), h - T - B);
  }
  for (const m of marks) {
    ctx.save();
    ctx.strokeStyle = m.colour || "#555";
    if (m.dash) ctx.setLineDash(m.dash);
    ctx.beginPath();
    ctx.moveTo(X(m.x) + 0.5, T);
    ctx.lineTo(X(m.x) + 0.5, h - B);
    ctx.stroke();
    ctx.restore();
  }
  for (const s of series) {
    ctx.save();
    ctx.strokeStyle = s.colour;
    ctx.lineWidth = s.width || 1.5;
    if (s.dash) ctx.setLineDash(s.dash);
    ctx.beginPath();
    for (let i = 0; i < s.x.length; i++) {
      const px = X(s.x[i]), py = Y(s.y[i]);
      if (i) ctx.lineTo(px, py);
      else ctx.moveTo(px, py);
    }
    ctx.stroke();
    ctx.restore();
  }
  for (const p of points) {
    ctx.beginPath();
    ctx.arc(X(p.x), Y(p.y), p.r || 3, 0, 2 * Math.PI);
    ctx.fillStyle = p.colour;
    ctx.fill();
  }
  if (cursor !== null) {
    ctx.strokeStyle = "#111";
    ctx.lineWidth = 1.5;
    ctx.beginPath();
    ctx.moveTo(X(cursor), T);
    ctx.lineTo(X(cursor), h - B);
    ctx.stroke();
  }
  return { X, Y, x0, x1, L, R, w };
}

function extent(values) {
  let lo = Infinity, hi = -Infinity;
  for (const v of values) {
    if (!Number.isFinite(v)) continue;
    if (v < lo) lo = v;
    if (v > hi) hi = v;
  }
  return Number.isFinite(lo) ? [lo, hi] : [0, 1];
}

/** Saves `text` as a file: an <a download> click on a Blob URL. */
export function download(filename, text, mime = "text/plain") {
  const blob = new Blob([text], { type: `${mime};charset=utf-8` });
  const url = URL.createObjectURL(blob);
  const a = document.createElement("a");
  a.href = url;
  a.download = filename;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 1000);
}

export function fillSelect(select, options, value) {
  select.textContent = "";
  for (const [v, label] of options) {
    const o = document.createElement("option");
    o.value = String(v);
    o.textContent = label;
    select.appendChild(o);
  }
  if (value !== undefined) select.value = String(value);
}

export function warningsList(ul, warnings, okText) {
  ul.textContent = "";
  if (!warnings.length && okText) {
    const li = document.createElement("li");
    li.className = "ok";
    li.textContent = okText;
    ul.appendChild(li);
    return;
  }
  for (const w of warnings) {
    const li = document.createElement("li");
    li.textContent = typeof w === "string" ? w : w.text;
    if (w.onClick) {
      const b = document.createElement("button");
      b.type = "button";
      b.textContent = w.button || "show";
      b.addEventListener("click", w.onClick);
      li.appendChild(b);
    }
    ul.appendChild(li);
  }
}

/**
 * The URScript export control of a view (`prefix`-ur-mode, `prefix`-ur-value): a decimated,
 * blended movel program within a TCP tolerance (mm) or of at most N targets, or the servoj
 * stream of every sample. Keeps the value's label, limits and help line in step with the mode.
 */
export function wireUrscriptControl(prefix, onChange = () => {}) {
  // The control's markup, the same in both views, is written here into its place (#prefix-ur).
  $(`${prefix}-ur`).innerHTML = `<div class="row">
      <label for="${prefix}-ur-mode">URScript as</label>
      <select id="${prefix}-ur-mode" aria-describedby="${prefix}-ur-help">
        <option value="tolerance" selected>movel within a tolerance</option>
        <option value="waypoints">movel, at most N targets</option>
        <option value="servoj">servoj stream (every sample)</option>
      </select>
      <input id="${prefix}-ur-value" type="number" min="0.01" max="100" step="0.1" value="1" aria-label="URScript tolerance (mm)" aria-describedby="${prefix}-ur-help">
    </div>
    <p id="${prefix}-ur-help" class="hint"></p>`;
  const mode = $(`${prefix}-ur-mode`);
  const value = $(`${prefix}-ur-value`);
  const help = $(`${prefix}-ur-help`);
  const sync = ({ fresh = false } = {}) => {
    const m = mode.value;
    value.hidden = m === "servoj";
    if (m === "tolerance") {
      Object.assign(value, { min: "0.01", max: "100", step: "0.1" });
      if (fresh) value.value = "1";
      value.setAttribute("aria-label", "URScript tolerance (mm)");
      help.textContent = `A blended movel program whose TCP stays within ${value.value || "…"} mm of the path (a few hundred lines at most).`;
    } else if (m === "waypoints") {
      Object.assign(value, { min: "2", max: "100000", step: "1" });
      if (fresh) value.value = "200";
      value.setAttribute("aria-label", "URScript targets (at most)");
      help.textContent = `A blended movel program of at most ${value.value || "…"} targets, spread where the path bends.`;
    } else help.textContent = "The servoj stream: every sample of the path, thousands of lines (controllers may refuse programs over a few thousand).";
  };
  mode.addEventListener("change", () => {
    sync({ fresh: true });
    onChange();
  });
  value.addEventListener("change", () => {
    sync();
    onChange();
  });
  sync();
  return { sync };
}

/**
 * The package's `PathOptions` for the URScript export chosen in `prefix`'s control:
 * `{tolerance}` (mm), `{waypoints}` or `{}` (servoj). Throws, naming the control, when its
 * value is not valid.
 */
export function urscriptOptions(prefix) {
  const mode = $(`${prefix}-ur-mode`).value;
  const el = $(`${prefix}-ur-value`);
  if (mode === "servoj") {
    el.classList.remove("bad");
    // The stream whatever its length: without `servoj` the package decimates a stream over
    // 2 000 lines into a movel program by default.
    return { servoj: true };
  }
  const v = Number(el.value);
  const ok = el.value.trim() !== "" && Number.isFinite(v) && (mode === "tolerance" ? v >= 0.01 && v <= 100 : Number.isInteger(v) && v >= 2);
  el.classList.toggle("bad", !ok);
  if (!ok) {
    throw new Error(
      mode === "tolerance"
        ? `URScript tolerance: "${el.value}" is not a number of millimetres from 0.01 to 100; type e.g. 1`
        : `URScript targets: "${el.value}" is not a whole number of at least 2; type e.g. 200`,
    );
  }
  return mode === "tolerance" ? { tolerance: v } : { waypoints: v };
}

/**
 * A core message's indices counted from 1, as the page counts via-points, segments and
 * components (the core counts from 0: "segment 0 (via-points 0–1)", "source component 2",
 * "target via-points 1 and 2"). Every number right after one of those words, and the second of
 * a pair ("0–1", "1 and 2"), is raised by one; other numbers (times, distances) are untouched.
 */
export function oneBased(text) {
  return String(text).replace(
    /\b(segments?|via-points?|components?)(\s+#?)(\d+)(?:(\s*(?:–|-|and|to)\s*)(\d+))?/g,
    (_, word, gap, a, sep, b) => `${word}${gap}${Number(a) + 1}${sep !== undefined ? `${sep}${Number(b) + 1}` : ""}`,
  );
}

/**
 * The help of `abbr[title]` (table headers) and `[data-help]` elements, reachable without a
 * mouse: such an element takes the keyboard focus (tabindex 0) and shows its text in a box on
 * focus or on a tap; Escape, a tap elsewhere or leaving it hides the box.
 */
export function installHelpTips(root = document) {
  const tip = document.createElement("div");
  tip.className = "tip";
  tip.id = "help-tip";
  tip.setAttribute("role", "tooltip");
  tip.hidden = true;
  document.body.appendChild(tip);
  let owner = null;
  const textOf = (el) => el.dataset.help || el.dataset.tip || el.getAttribute("title") || "";
  const show = (el) => {
    // The title moves to data-tip while shown, so the browser's own tooltip does not double it.
    if (el.hasAttribute("title")) {
      el.dataset.tip = el.getAttribute("title");
      el.removeAttribute("title");
    }
    owner?.classList.remove("open");
    owner = el;
    el.classList.add("open");
    tip.textContent = textOf(el);
    tip.hidden = false;
    el.setAttribute("aria-describedby", "help-tip");
    const r = el.getBoundingClientRect();
    const w = tip.offsetWidth, h = tip.offsetHeight;
    tip.style.left = `${Math.max(4, Math.min(innerWidth - w - 4, r.left))}px`;
    tip.style.top = `${r.bottom + 6 + h > innerHeight ? Math.max(4, r.top - h - 6) : r.bottom + 6}px`;
  };
  const hide = () => {
    if (!owner) return;
    owner.classList.remove("open");
    owner.removeAttribute("aria-describedby");
    if (owner.dataset.tip) owner.setAttribute("title", owner.dataset.tip);
    owner = null;
    tip.hidden = true;
  };
  const helpOf = (t) => (t instanceof Element ? t.closest("abbr[title], abbr[data-tip], [data-help]") : null);
  root.addEventListener("focusin", (e) => {
    const el = helpOf(e.target);
    if (el) show(el);
    else hide();
  });
  root.addEventListener("focusout", (e) => {
    if (helpOf(e.target) === owner) hide();
  });
  root.addEventListener("click", (e) => {
    const el = helpOf(e.target);
    if (el) show(el);
    else if (owner) hide();
  });
  root.addEventListener("keydown", (e) => {
    if (e.key === "Escape") hide();
  });
  return { show, hide, tip };
}
