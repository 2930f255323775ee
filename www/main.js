// App start-up and wiring: the WASM engine, the two views, tabs, file drop, exports, and the
// read-only `window.mktState` that tests (and curious users) can read.

import { initEngine } from "./engine.js";
import { HandwritingView } from "./handwriting.js";
import { PickPlaceView } from "./pickplace.js";
import { $, messageOf, setStatus, showError } from "./ui.js";

const app = { engine: null, hw: null, pp: null, view: "hw", ready: false, error: null, loadMs: null, ppStarted: null };

Object.defineProperty(window, "mktState", {
  enumerable: true,
  get() {
    return Object.freeze({
      ready: app.ready,
      error: app.error,
      view: app.view,
      loadMs: app.loadMs,
      engineVersion: app.engine ? app.engine.version : null,
      caps: app.engine ? { ...app.engine.caps } : null,
      handwriting: app.hw ? app.hw.state() : null,
      pickPlace: app.pp ? app.pp.state() : null,
    });
  },
});

function selectView(view) {
  app.view = view;
  for (const tab of document.querySelectorAll(".tabs [role=tab]")) tab.setAttribute("aria-selected", String(tab.dataset.view === view));
  for (const sec of document.querySelectorAll("main > .view")) sec.hidden = sec.dataset.view !== view;
  if (location.hash !== `#${view}`) history.replaceState(null, "", `#${view}`);
  if (view === "pp") startPickPlace();
  else app.hw?.redraw();
  if (view === "pp") app.pp?.redraw();
}

function startPickPlace() {
  if (!app.pp || app.ppStarted) return app.ppStarted;
  app.ppStarted = app.pp.load($("pp-dataset").value).then(() => app.pp.redraw());
  return app.ppStarted;
}

function wireDrop() {
  const overlay = $("drop-overlay");
  let depth = 0;
  window.addEventListener("dragenter", (e) => {
    if (!e.dataTransfer || ![...e.dataTransfer.types].includes("Files")) return;
    depth++;
    overlay.hidden = false;
  });
  window.addEventListener("dragleave", () => {
    depth = Math.max(0, depth - 1);
    if (!depth) overlay.hidden = true;
  });
  window.addEventListener("dragover", (e) => e.preventDefault());
  window.addEventListener("drop", async (e) => {
    e.preventDefault();
    depth = 0;
    overlay.hidden = true;
    const file = e.dataTransfer && e.dataTransfer.files[0];
    if (!file) return;
    if (app.view !== "hw") selectView("hw");
    await app.hw.loadFile(file);
  });
}

function wireExports() {
  for (const b of document.querySelectorAll("#view-hw [data-export]")) b.addEventListener("click", () => app.hw.exportAs(b.dataset.export));
  for (const b of document.querySelectorAll("#view-pp [data-export]")) b.addEventListener("click", () => app.pp.exportAs(b.dataset.export));
}

async function start() {
  const t0 = performance.now();
  for (const tab of document.querySelectorAll(".tabs [role=tab]")) tab.addEventListener("click", () => selectView(tab.dataset.view));
  try {
    app.engine = await initEngine();
  } catch (e) {
    app.error = `The WASM package could not be loaded: ${messageOf(e)}. Build it with scripts/build-wasm.sh (scripts/run.sh does it for you).`;
    setStatus("WASM package missing", true);
    showError("err-canvas", app.error);
    return;
  }
  app.hw = new HandwritingView(app.engine);
  app.pp = new PickPlaceView(app.engine);
  wireDrop();
  wireExports();
  let resizeFrame = 0;
  window.addEventListener("resize", () => {
    cancelAnimationFrame(resizeFrame);
    resizeFrame = requestAnimationFrame(() => {
      if (app.view === "hw") {
        app.hw.redraw();
        app.hw.updatePanels();
      } else {
        app.pp.redraw();
        app.pp.drawJoints();
      }
    });
  });
  const initial = location.hash === "#pp" ? "pp" : "hw";
  await app.hw.loadLetter("W");
  selectView(initial);
  if (initial === "pp") await app.ppStarted;
  app.loadMs = performance.now() - t0;
  app.ready = true;
  setStatus(`WASM ${app.engine.version} · ready in ${Math.round(app.loadMs)} ms`);
}

start().catch((e) => {
  app.error = messageOf(e);
  setStatus("start-up failed", true);
  console.error(e);
});
