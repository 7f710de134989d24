// uavsearch replay viewer: plain canvas, no library, nothing fetched.
// The files of static/ are joined in one scope (html.py, SCRIPTS): core.js
// (data, decoding, state), scales.js, draw.js, layout.js, timeline.js,
// export.js, viewer.js (controls and page; it starts the viewer).
// The data block holds 1 to 6 mission records; maps are float16 of
// value / (the map's largest value), deflated and base64-encoded.
const DATA = JSON.parse(document.getElementById("replay-data").textContent);
const G = DATA.grid;
const CMAP = Uint8Array.from(DATA.cmap);
const MAPKEYS = DATA.maps.map(m => m.key);
const MAPS = Object.fromEntries(DATA.maps.map(m => [m.key, m]));
/** Colours of the records (timeline lines, swatches), not the UAVs'. */
const RUN_COLOURS = ["#1f5fbf", "#1e8f3a", "#8e44ad", "#222222", "#b8860b", "#0a8a8a"];
const state = { step: 0, mapsOf: -1, maxStep: 0, playing: false, speed: 5, last: 0, hover: null, layout: "auto",
                layers: { prob: true, certainty: true, response: true, paths: true, planned: true,
                          targets: true, alarms: true, links: true, heard: true },
                scale: Object.fromEntries(DATA.maps.map(m => [m.key, DATA.scale || "all"])) };
const stats = { frames: 0, drawMs: 0, playFrames: 0, playStart: 0, playMs: 0 };
const panels = [];
const $ = id => document.getElementById(id);
const runColour = r => RUN_COLOURS[r % RUN_COLOURS.length];
const uavColour = u => DATA.uav_colours[u % DATA.uav_colours.length];

// --- decoding ------------------------------------------------------------
/** The value of every float16 code, and its log10 (-Infinity for 0). */
const F16 = new Float64Array(65536);
const L16 = new Float32Array(65536);
for (let h = 0; h < 65536; h++) {
  const s = h & 0x8000 ? -1 : 1, e = (h >> 10) & 0x1f, f = h & 0x3ff;
  F16[h] = e === 0 ? s * Math.pow(2, -24) * f : e === 31 ? (f ? NaN : s * Infinity)
    : s * Math.pow(2, e - 15) * (1 + f / 1024);
  L16[h] = F16[h] > 0 ? Math.log10(F16[h]) : -Infinity;
}

async function inflate(b64) {
  const bin = atob(b64);
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
  const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("deflate"));
  return new Uint8Array(await new Response(stream).arrayBuffer());
}

function mapShape(m) { return m.grid === "fine" ? [G.my, G.mx] : [G.ny, G.nx]; }

/** One set of maps (a record's shared maps, or one UAV's own): each map's float16 codes and each frame's
 *  lowest and highest value (per-step scales). */
async function decodeSet(run, encoded, what) {
  const set = { codes: {}, fmin: {}, fmax: {} };
  for (const m of DATA.maps) {
    const bytes = await inflate(encoded[m.key]);
    const [h, w] = mapShape(m), n = h * w;
    if (bytes.length !== 2 * run.frames * n) throw new Error(`${what} ${m.key}: ${bytes.length} bytes, expected ${2 * run.frames * n}`);
    const codes = new Uint16Array(bytes.buffer, bytes.byteOffset, bytes.length / 2);
    const lo = new Float64Array(run.frames), hi = new Float64Array(run.frames);
    for (let i = 0; i < run.frames; i++) {
      let a = 0, b = 0;
      for (let c = i * n, end = c + n; c < end; c++) { const v = F16[codes[c]]; if (v < a) a = v; if (v > b) b = v; }
      lo[i] = a * m.hi; hi[i] = b * m.hi;
    }
    set.codes[m.key] = codes; set.fmin[m.key] = lo; set.fmax[m.key] = hi;
  }
  return set;
}

/** Inflate every map of every record: sets[0] the shared maps, sets[1 + u] UAV u's own (with [comms]). */
async function decode() {
  for (const run of DATA.runs) {
    run.frames = run.step.length;
    run.sets = [await decodeSet(run, run.maps, "map")];
    for (let u = 0; run.own && u < run.n_uavs; u++) {
      run.sets.push(await decodeSet(run, Object.fromEntries(MAPKEYS.map(k => [k, run.own[k][u]])), `UAV ${u}'s map`));
    }
    Object.assign(run, run.sets[0]);
    state.maxStep = Math.max(state.maxStep, run.step[run.frames - 1]);
  }
}

/** Show the shared maps (u = -1) or UAV u's own maps, in every record that keeps them (the others: shared). */
function showMapsOf(u) {
  state.mapsOf = u;
  for (const run of DATA.runs) Object.assign(run, run.sets[u + 1] || run.sets[0]);
}

/** Whose maps record `run` shows: "shared" or "UAV u's own". */
function mapsOfText(run) { return state.mapsOf >= 0 && run.sets[state.mapsOf + 1] ? `UAV ${state.mapsOf}'s own maps` : "shared maps"; }

/** The UAV markers of frame i: each UAV at its true cell (age 0, frame i), unless one UAV's own maps are
 *  shown, the record says where it last heard of the others ([comms]) and the "heard" layer is on: then
 *  each other UAV at the cell of its last message heard, age = the frame's step minus that message's step
 *  (-1: never heard, its start cell), frame = the frame of that news (its path is drawn up to it). */
function uavMarkers(run, i) {
  const nU = run.n_uavs, v = state.mapsOf, out = [];
  const heard = state.layers.heard && v >= 0 && v < nU && run.heard_cell.length > 0;
  for (let u = 0; u < nU; u++) {
    if (!heard || u === v) { out.push({ uav: u, cell: run.uav_cells[i * nU + u], age: 0, frame: i }); continue; }
    const at = (i * nU + v) * nU + u, when = run.heard_step[at];
    out.push({ uav: u, cell: run.heard_cell[at], age: when < 0 ? -1 : run.step[i] - when, frame: Math.max(0, when) });
  }
  return out;
}

/** The value of a map at a frame and cell (row, col), as the viewer holds it. */
function value(r, key, frame, row, col) {
  const m = MAPS[key], run = DATA.runs[r];
  const [h, w] = mapShape(m);
  return F16[run.codes[key][frame * h * w + row * w + col]] * m.hi;
}

function frameOf(run, step) { return Math.min(step, run.frames - 1); }
function cellXY(c) { return [(c % G.nx + 0.5) * G.l_u, (Math.floor(c / G.nx) + 0.5) * G.l_u]; }

// --- text ------------------------------------------------------------------
const fmt = v => v === 0 ? "0" : Math.abs(v) < 1e-3 ? v.toExponential(3) : v.toPrecision(4);
/** A tick label: three significant digits at most, no trailing zeros (2.5e-4, 0.01, 4000). */
function tickText(v) {
  const t = Number(v.toPrecision(3));
  return t === 0 ? "0" : Math.abs(t) < 1e-3 || Math.abs(t) >= 1e5 ? t.toExponential() : String(t);
}

/** Round values from lo to hi about `n` apart (1, 2, 5 times a power of ten). */
function niceTicks(lo, hi, n) {
  if (!(hi > lo)) return [lo];
  const raw = (hi - lo) / Math.max(1, n), p = Math.pow(10, Math.floor(Math.log10(raw)));
  const step = [1, 2, 2.5, 5, 10].map(k => k * p).find(s => s >= raw * 0.999) || 10 * p;
  const out = [];
  for (let v = Math.ceil(lo / step - 1e-9) * step; v <= hi + step * 1e-9; v += step) out.push(+v.toPrecision(12));
  return out;
}

function countLocks(run, i) {
  let n = 0;
  for (let a = 0; a < (i + 1) * run.n_uavs; a++) if (run.false_locks[a] >= 0) n++;
  return n;
}
