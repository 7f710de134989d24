// --- layout: the maps fill the space beside the side panel ---------------------
// The maps shown (K of them per record, N records) go on a grid: the records in
// columns (a column of maps each), or in rows (a row each), or (one map each,
// or one record) wrapped; the arrangement that gives the largest maps wins
// ("auto"), or the one chosen. Axes in metres run along the outer edges (and
// longitude/latitude along the top and right for an area with a geographic
// reference); every map has a scale bar. Nothing scrolls: the maps shrink.
const LAY = { name: 16, gap: 8, left: 52, bottom: 17, top: DATA.geo ? 17 : 0, right: DATA.geo ? 56 : 0 };
const RATIO = G.height / G.width;
/** The smallest map width (CSS px) the default set of maps is chosen to keep. */
const MIN_MAP = 280;
let current = null;

function shownMaps() { return MAPKEYS.filter(k => state.layers[k]); }

/** The arrangements to weigh for N records of K maps each. */
function arrangements(N, K, kind) {
  const out = [];
  if (kind !== "rows") out.push({ kind: "columns", C: N, R: K, at: (r, j) => [j, r] });
  if (kind !== "columns") out.push({ kind: "rows", C: K, R: N, at: (r, j) => [r, j] });
  if (kind === "auto" && K === 1 && N > 2) {
    for (let C = 2; C < N; C++) out.push({ kind: "wrapped", C, R: Math.ceil(N / C), at: r => [Math.floor(r / C), r % C] });
  }
  if (kind === "auto" && N === 1 && K > 2) {
    for (let C = 2; C < K; C++) out.push({ kind: "wrapped", C, R: Math.ceil(K / C), at: (r, j) => [Math.floor(j / C), j % C] });
  }
  return out;
}

/** The map width of an arrangement in W x H CSS pixels. */
function mapWidth(a, W, H) {
  const w = (W - LAY.left - LAY.right - (a.C - 1) * LAY.gap) / a.C;
  const h = (H - LAY.top - LAY.bottom - a.R * LAY.name - (a.R - 1) * LAY.gap) / a.R / RATIO;
  return Math.floor(Math.max(40, Math.min(w, h)));
}

function bestArrangement(N, K, W, H, kind) {
  let best = null;
  for (const a of arrangements(N, K, kind)) {
    const s = mapWidth(a, W, H);
    if (!best || s > best.s) best = { ...a, s };
  }
  return best;
}

/** How many maps (p, then chi, then psi) to show first: as many as keep them MIN_MAP wide. */
function defaultMapCount(W, H) {
  const N = DATA.runs.length;
  let k = 1;
  for (let K = 2; K <= MAPKEYS.length; K++) if (bestArrangement(N, K, W, H, "auto").s >= MIN_MAP) k = K;
  return k;
}

function makePanel(run, r, m, holder) {
  const box = document.createElement("div");
  box.className = "panel";
  box.dataset.map = m.key; box.dataset.run = r;
  const name = document.createElement("div");
  name.className = "name t";
  const sw = document.createElement("span");
  sw.className = "swatch"; sw.style.background = runColour(r);
  name.append(sw, document.createTextNode(`${run.label} \u00b7 ${m.title.split(" (")[0]}`));
  const canvas = document.createElement("canvas");
  canvas.className = "map";
  const bar = document.createElement("canvas");
  bar.className = "bar";
  canvas.id = `map-${r}-${m.key}`;
  canvas.dataset.run = r; canvas.dataset.map = m.key;
  const axes = {};
  for (const side of ["left", "bottom", "top", "right"]) {
    const a = document.createElement("canvas");
    a.className = `axis axis-${side}`;
    axes[side] = a;
  }
  box.append(name, canvas, bar, ...Object.values(axes));
  holder.append(box);
  const [h, w] = mapShape(m);
  const off = document.createElement("canvas");
  off.width = w; off.height = h;
  const p = { run, r, m, box, name, canvas, bar, axes, ctx: canvas.getContext("2d"), off, offCtx: off.getContext("2d"),
              img: new ImageData(w, h), h, w, pw: 0, ph: 0, edges: {} };
  canvas.addEventListener("mousemove", e => hover(p, e));
  canvas.addEventListener("mouseleave", () => { state.hover = null; if (!state.playing) drawAll(); });
  panels.push(p);
}

function sizeCanvas(c, w, h) {
  const dpr = window.devicePixelRatio || 1;
  c.width = Math.round(w * dpr); c.height = Math.round(h * dpr);
  c.style.width = w + "px"; c.style.height = h + "px";
  const ctx = c.getContext("2d");
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  return ctx;
}

function place(el, x, y) { el.style.left = x + "px"; el.style.top = y + "px"; }

/** Lay the maps out in #runs (at load, on resize, when maps are shown or hidden). */
function layout() {
  const holder = $("runs"), keys = shownMaps(), N = DATA.runs.length, K = keys.length;
  for (const p of panels) p.box.classList.toggle("hidden", !keys.includes(p.m.key));
  if (!K) { current = null; return; }
  const W = holder.clientWidth, H = holder.clientHeight;
  const a = bestArrangement(N, K, W, H, state.layout), s = a.s, sh = Math.round(s * RATIO);
  const usedW = LAY.left + LAY.right + a.C * s + (a.C - 1) * LAY.gap;
  const x0 = Math.max(0, Math.floor((W - usedW) / 2)) + LAY.left;
  const taken = new Set();
  const cells = panels.filter(p => keys.includes(p.m.key)).map(p => {
    const [row, col] = a.at(p.r, keys.indexOf(p.m.key));
    taken.add(`${row},${col}`);
    return [p, row, col];
  });
  for (const [p, row, col] of cells) {
    // Row 0 has the longitude axis (an area with a geographic reference) between its names and its maps.
    const x = x0 + col * (s + LAY.gap), y = row * (LAY.name + sh + LAY.gap) + (row ? LAY.top : 0);
    place(p.box, x, y);
    p.box.style.width = s + "px";
    p.name.style.width = s + "px";
    p.pw = s; p.ph = sh;
    p.ctx = sizeCanvas(p.canvas, s, sh);
    p.mapTop = LAY.name + (row ? 0 : LAY.top);
    p.canvas.style.top = p.mapTop + "px";
    scaleBar(sizeCanvas(p.bar, s, sh), s, sh);
    p.bar.style.top = p.mapTop + "px";
    p.edges = { left: col === 0, bottom: !taken.has(`${row + 1},${col}`), top: !!DATA.geo && row === 0,
                right: !!DATA.geo && !taken.has(`${row},${col + 1}`) };
    for (const [side, c] of Object.entries(p.axes)) {
      c.style.display = p.edges[side] ? "block" : "none";
      if (p.edges[side]) drawAxis(p, side, c);
    }
  }
  current = { ...a, s, sh, N, K };
  holder.dataset.arrangement = a.kind;
}

// --- axes ----------------------------------------------------------------------
/** Longitude and latitude of (x, y) metres, bilinear in the lattice html.py computed with pyproj. */
function lonLat(x, y) {
  const g = DATA.geo, [nx, ny] = g.n;
  const fx = Math.max(0, Math.min(nx, x / G.width * nx)), fy = Math.max(0, Math.min(ny, y / G.height * ny));
  const i = Math.min(nx - 1, Math.floor(fx)), j = Math.min(ny - 1, Math.floor(fy)), u = fx - i, v = fy - j;
  const at = (arr, a, b) => arr[b * (nx + 1) + a];
  const mix = arr => (1 - u) * (1 - v) * at(arr, i, j) + u * (1 - v) * at(arr, i + 1, j)
    + (1 - u) * v * at(arr, i, j + 1) + u * v * at(arr, i + 1, j + 1);
  return [mix(g.lon), mix(g.lat)];
}

const degText = (v, pos, neg, digits) => `${Math.abs(v).toFixed(digits)}\u00b0${v >= 0 ? pos : neg}`;
const lonText = (v, d = 5) => degText(v, "E", "W", d);
const latText = (v, d = 5) => degText(v, "N", "S", d);

/** The x (or y) metres where a monotone function of it takes the value v (bisection). */
function solve(f, v, lo, hi) {
  const up = f(hi) > f(lo);
  for (let n = 0; n < 50; n++) { const mid = (lo + hi) / 2; if ((f(mid) < v) === up) lo = mid; else hi = mid; }
  return (lo + hi) / 2;
}

/** Ticks along one side: [position in px along the side, label] pairs. */
function axisTicks(side, len) {
  const along = side === "left" || side === "right" ? G.height : G.width, n = Math.max(2, Math.round(len / 70));
  if (side === "left" || side === "bottom") {
    const ticks = niceTicks(0, along, n);
    return ticks.map((v, i) => [v / along * len, tickText(v) + (i === ticks.length - 1 ? " m" : "")]);
  }
  const f = side === "top" ? (x => lonLat(x, G.height)[0]) : (y => lonLat(G.width, y)[1]);
  const a = f(0), b = f(along), ticks = niceTicks(Math.min(a, b), Math.max(a, b), Math.max(2, Math.round(len / 75)));
  const step = ticks.length > 1 ? ticks[1] - ticks[0] : 1;
  let digits = 0; // as many decimals as the step needs (0.025 -> 3)
  while (digits < 8 && Math.abs(step * 10 ** digits - Math.round(step * 10 ** digits)) > 1e-6) digits++;
  return ticks.map(v => [solve(f, v, 0, along) / along * len, side === "top" ? lonText(v, digits) : latText(v, digits)]);
}

function drawAxis(p, side, c, ctx = null) {
  const exporting = !!ctx;
  const vertical = side === "left" || side === "right";
  const w = vertical ? LAY[side] : p.pw, h = vertical ? p.ph : LAY[side];
  if (!ctx) {
    ctx = sizeCanvas(c, w, h);
    if (side === "left") { c.style.left = -w + "px"; c.style.top = p.mapTop + "px"; }
    if (side === "right") { c.style.left = p.pw + "px"; c.style.top = p.mapTop + "px"; }
    if (side === "bottom") { c.style.left = "0px"; c.style.top = p.mapTop + p.ph + 1 + "px"; }
    if (side === "top") { c.style.left = "0px"; c.style.top = p.mapTop - h + "px"; }
  }
  if (!exporting) ctx.clearRect(0, 0, w, h);
  ctx.fillStyle = "#444"; ctx.strokeStyle = "#666"; ctx.lineWidth = 1;
  ctx.font = "11px system-ui, sans-serif";
  const len = vertical ? p.ph : p.pw;
  for (const [pos, text] of axisTicks(side, len)) {
    const tw = ctx.measureText(text).width;
    if (side === "bottom" || side === "top") {
      const x = Math.round(pos) + 0.5, left = Math.max(0, Math.min(w - tw, x - tw / 2));
      ctx.beginPath(); ctx.moveTo(x, side === "bottom" ? 0 : h); ctx.lineTo(x, side === "bottom" ? 4 : h - 4); ctx.stroke();
      ctx.textBaseline = side === "bottom" ? "top" : "bottom";
      ctx.fillText(text, left, side === "bottom" ? 4 : h - 3);
    } else {
      const y = Math.round(h - pos) + 0.5, top = Math.max(6, Math.min(h - 6, y));
      ctx.beginPath(); ctx.moveTo(side === "left" ? w : 0, y); ctx.lineTo(side === "left" ? w - 4 : 4, y); ctx.stroke();
      ctx.textBaseline = "middle";
      ctx.fillText(text, side === "left" ? w - 6 - tw : 6, top);
    }
  }
}
