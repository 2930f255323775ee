// The app's state outside the page: the URL hash, localStorage and IndexedDB.
//
// The hash holds the view first, then the handwriting state as query parameters, e.g.
//   #hw?letter=W&k=4&method=mkt&via=0:12.3:-4.5,1:...&pp=ur5,3D-pick-box,mkt&pair=1,1&picks=...
// (`letter=W` or `file=my-demos.json`; `via` lists t:x:y of each via-point, targets only: the
// sources are the source reproduction at those times). The pick-and-place view adds `pp`
// (robot, demonstration set or opened file name, method), `pair` (pick index, place index) and
// `picks` / `places` (x:y:z of each location, metres) and `path` (the robot-path controls: IK
// branch, timing by, its value, gripper wait, gripper length, URScript form and its value). The same string is kept in localStorage,
// so a page opened without a hash starts where the user left it. A dropped or opened file is kept
// in IndexedDB under its name, one per view (slot), so a reload can read its bytes again.

const STORAGE_KEY = "mkt-gmm.state";
const DB_NAME = "mkt-gmm";
const DB_STORE = "files";
const VIEWS = ["hw", "pp"];

/** Six significant digits: exact enough for a via-point, short enough for a link. */
function num(v) {
  return Number(Number(v).toPrecision(6)).toString();
}

/** The app state → the hash string (without the leading "#"). */
export function encodeState({ view, hw, pp }) {
  const q = new URLSearchParams();
  if (hw) {
    if (hw.letter) q.set("letter", hw.letter);
    else if (hw.file) q.set("file", hw.file);
    if (hw.k !== undefined && hw.k !== null) q.set("k", String(hw.k));
    if (hw.method) q.set("method", hw.method);
    if (hw.dtw) q.set("dtw", "1");
    if (hw.via && hw.via.times) q.set("via", hw.via.times.map((t, i) => [t, ...hw.via.target[i]].map(num).join(":")).join(","));
  }
  if (pp) {
    q.set("pp", [pp.robot, pp.dataset, pp.method].join(","));
    if (pp.pair) q.set("pair", pp.pair.join(","));
    if (pp.picks && pp.picks.length) q.set("picks", points(pp.picks));
    if (pp.places && pp.places.length) q.set("places", points(pp.places));
    if (pp.path && pp.path.length) q.set("path", pp.path.map((v) => String(v).replace(/[^A-Za-z0-9.+-]/g, "")).join(","));
  }
  const query = q.toString().replace(/%3A/gi, ":").replace(/%2C/gi, ",");
  return query ? `${view}?${query}` : view;
}

/** The hash string (with or without "#") → {view, hw, pp}; anything unreadable is left out. */
export function decodeState(hash) {
  const text = (hash || "").replace(/^#/, "");
  const [head, query = ""] = text.split("?");
  const view = VIEWS.includes(head) ? head : null;
  const q = new URLSearchParams(query);
  const out = { view, hw: null, pp: null };
  const hw = {};
  if (q.get("letter")) hw.letter = q.get("letter");
  else if (q.get("file")) hw.file = q.get("file");
  const k = q.get("k");
  if (k === "auto") hw.k = "auto";
  else if (k && /^\d+$/.test(k)) hw.k = Number(k);
  if (q.get("method")) hw.method = q.get("method");
  if (q.get("dtw") === "1") hw.dtw = true;
  const via = q.get("via");
  if (via) {
    const rows = via.split(",").map((r) => r.split(":").map(Number));
    if (rows.length >= 2 && rows.every((r) => r.length === 3 && r.every(Number.isFinite))) {
      hw.via = { times: rows.map((r) => r[0]), target: rows.map((r) => [r[1], r[2]]) };
    }
  }
  if (Object.keys(hw).length) out.hw = hw;
  const pp = q.get("pp");
  if (pp) {
    const [robot, dataset, method] = pp.split(",");
    out.pp = { robot, dataset, method };
    const pair = (q.get("pair") || "").split(",");
    if (pair.length === 2 && pair.every((v) => /^\d+$/.test(v))) out.pp.pair = pair.map(Number);
    const picks = readPoints(q.get("picks"));
    const places = readPoints(q.get("places"));
    if (picks && places) Object.assign(out.pp, { picks, places });
    const path = q.get("path");
    if (path) out.pp.path = path.split(",");
  }
  return out;
}

/** 3D points → "x:y:z,x:y:z,…". */
function points(list) {
  return list.map((p) => p.map(num).join(":")).join(",");
}

/** "x:y:z,…" → 3D points, or null if any is not three finite numbers. */
function readPoints(text) {
  if (!text) return null;
  const rows = text.split(",").map((r) => r.split(":").map(Number));
  return rows.length && rows.every((r) => r.length === 3 && r.every(Number.isFinite)) ? rows : null;
}

const SESSION_KEY = "mkt-gmm.session";

/**
 * Records, for this tab (sessionStorage survives a reload), the newest state and the URL hash it
 * replaced. A reload can come back with either: URL writes are coalesced, and the browser may
 * reload the URL it had when the reload began, before the page's last write on `pagehide`.
 */
export function saveSession(previous, latest) {
  try {
    sessionStorage.setItem(SESSION_KEY, JSON.stringify({ previous, latest }));
  } catch {
    // No sessionStorage: the URL and localStorage still hold the state.
  }
}

/**
 * The hash to start from: this tab's newest state when the URL is that state or the one it
 * replaced (a reload, even one begun before the last write), else the URL's ("" for none: the
 * caller then reads the last visit's, localStorage). A link typed or pasted (any other hash)
 * always wins.
 */
export function startHash(urlHash, session) {
  const url = (urlHash || "").replace(/^#/, "");
  const ok = session && typeof session.latest === "string" && session.latest;
  if (ok && (url === session.latest || url === session.previous)) return session.latest;
  return url;
}

export function loadSession() {
  try {
    const v = JSON.parse(sessionStorage.getItem(SESSION_KEY) || "null");
    return v && typeof v === "object" ? v : null;
  } catch {
    return null;
  }
}

export function saveLocal(hash) {
  try {
    localStorage.setItem(STORAGE_KEY, hash);
  } catch {
    // Private mode or a full quota: the URL still holds the state.
  }
}

export function loadLocal() {
  try {
    return localStorage.getItem(STORAGE_KEY);
  } catch {
    return null;
  }
}

function openDb() {
  return new Promise((resolve, reject) => {
    if (typeof indexedDB === "undefined") return reject(new Error("no IndexedDB"));
    const req = indexedDB.open(DB_NAME, 1);
    req.onupgradeneeded = () => req.result.createObjectStore(DB_STORE);
    req.onsuccess = () => resolve(req.result);
    req.onerror = () => reject(req.error);
  });
}

function inStore(mode, run) {
  return openDb().then(
    (db) =>
      new Promise((resolve, reject) => {
        const tx = db.transaction(DB_STORE, mode);
        const req = run(tx.objectStore(DB_STORE));
        tx.oncomplete = () => {
          db.close();
          resolve(req.result);
        };
        tx.onerror = tx.onabort = () => {
          db.close();
          reject(tx.error);
        };
      }),
  );
}

/**
 * Keeps a user's file (its name and bytes) for the next visit: the newest file of each `slot`
 * (the handwriting view uses "last", the pick-and-place view "pp").
 */
export async function saveFile(name, bytes, slot = "last") {
  try {
    await inStore("readwrite", (store) => store.put({ name, bytes: bytes.slice() }, slot));
    return true;
  } catch {
    return false;
  }
}

/** The file kept in `slot` if its name is `name`: Uint8Array, or null. */
export async function loadFile(name, slot = "last") {
  try {
    const rec = await inStore("readonly", (store) => store.get(slot));
    return rec && rec.name === name ? new Uint8Array(rec.bytes) : null;
  } catch {
    return null;
  }
}
