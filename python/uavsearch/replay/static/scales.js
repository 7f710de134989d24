// --- colour scales -----------------------------------------------------------
// Each map has one scale, shared by every record shown, in one of three modes:
// "all" (0 to the largest value over every step: brightness means the same at
// every step; the probability map on a square root), "step" (the range of this
// step's maps) or "log" (log10, LOG_DECADES decades below the top of all steps).
const LOG_DECADES = DATA.log_decades || 4;
const SCALE_NAMES = { all: "all steps", step: "per step", log: "log" };
const CURVES = { 1: "linear", 0.5: "square root" };
/** Colour index (0-255) of t in [0, 1] after the power curve, per map (4096 steps of t). */
const CURVE = {};
for (const m of DATA.maps) {
  CURVE[m.key] = new Uint8Array(4096);
  for (let i = 0; i < 4096; i++) CURVE[m.key][i] = Math.round(Math.pow(i / 4095, m.gamma) * 255);
}

/** The scale of map `key` at `step`: {lo, hi, gamma, mode, log, constant, floor}. */
function scaleAt(key, step) {
  const m = MAPS[key], mode = state.scale[key];
  let lo = m.lo, hi = m.hi;
  if (mode === "step") {
    lo = 0; hi = 0;
    for (const run of DATA.runs) {
      const i = frameOf(run, step);
      lo = Math.min(lo, run.fmin[key][i]); hi = Math.max(hi, run.fmax[key][i]);
    }
  }
  const constant = !(hi > lo), log = mode === "log" && hi > 0 && !constant;
  return { key, lo, hi, gamma: m.gamma, mode, log, constant, floor: hi * Math.pow(10, -LOG_DECADES) };
}

/** Where a value sits on a scale, 0 (bottom colour) to 1 (top), after its curve. */
function position(s, v) {
  if (s.constant) return 0;
  if (s.log) return v > s.floor ? Math.min(1, Math.log10(v / s.floor) / LOG_DECADES) : 0;
  const t = (v - s.lo) / (s.hi - s.lo);
  return t > 0 ? (t < 1 ? Math.pow(t, s.gamma) : 1) : 0;
}

/** The colour index (0-255) of every stored float16 code on a scale; the last one of each map is kept. */
const LUTS = {};
function lutOf(s) {
  const id = `${s.mode}:${s.lo}:${s.hi}`, kept = LUTS[s.key];
  if (kept && kept.id === id) return kept.lut;
  const m = MAPS[s.key], lut = new Uint8Array(65536);
  if (s.log) {
    const shift = Math.log10(m.hi / s.floor), k = 255 / LOG_DECADES;
    for (let h = 0; h < 65536; h++) { const t = (L16[h] + shift) * k; lut[h] = t > 0 ? (t < 255 ? Math.round(t) : 255) : 0; }
  } else if (!s.constant) {
    const curve = CURVE[s.key], a = m.hi / (s.hi - s.lo) * 4095, b = -s.lo / (s.hi - s.lo) * 4095;
    for (let h = 0; h < 65536; h++) { const t = F16[h] * a + b; lut[h] = t > 0 ? curve[t < 4095 ? Math.round(t) : 4095] : 0; }
  }
  LUTS[s.key] = { id, lut };
  return lut;
}

/** What a scale is, as written on its colour bar. */
function scaleKind(s) {
  const m = MAPS[s.key];
  if (s.constant) return `${m.short} = ${fmt(s.lo)} at ${s.mode === "step" ? "this step" : "every step"}`;
  if (s.log) return `log10, ${LOG_DECADES} decades: ${fmt(s.floor)} to ${fmt(s.hi)} (top of all steps)`;
  const curve = CURVES[s.gamma] || `power ${s.gamma}`;
  return `${curve}, ${fmt(s.lo)} to ${fmt(s.hi)} ` + (s.mode === "step" ? "at this step" : "over all steps");
}

/** Tick values of a scale: decades on a log scale; on a power curve, none crowding the bottom. */
function scaleTicks(s) {
  if (s.constant) return [s.lo];
  if (s.log) {
    const out = [];
    for (let e = Math.ceil(Math.log10(s.floor) - 1e-9); e <= Math.floor(Math.log10(s.hi) + 1e-9); e++) out.push(Math.pow(10, e));
    return out;
  }
  return niceTicks(s.lo, s.hi, 4).filter(v => v === s.lo || position(s, v) > (s.gamma === 1 ? 0 : 0.3));
}

/** Draw a horizontal colour bar with its ticks (w x h CSS pixels) into ctx. */
function drawBar(ctx, s, w, h, clear = true) {
  const barH = 12;
  if (clear) ctx.clearRect(0, 0, w, h);
  for (let x = 0; x < w; x++) {
    const c = (s.constant ? 0 : Math.round(x / (w - 1) * 255)) * 3;
    ctx.fillStyle = `rgb(${CMAP[c]},${CMAP[c + 1]},${CMAP[c + 2]})`;
    ctx.fillRect(x, 0, 1, barH);
  }
  ctx.strokeStyle = "#888"; ctx.lineWidth = 1; ctx.strokeRect(0.5, 0.5, w - 1, barH - 1);
  ctx.fillStyle = "#333"; ctx.font = "11px system-ui, sans-serif"; ctx.textBaseline = "top";
  const ticks = scaleTicks(s);
  let lastRight = -Infinity;
  ticks.forEach((v, i) => {
    const x = Math.round(position(s, v) * (w - 1)) + 0.5;
    ctx.fillRect(x - 0.5, barH, 1, 3);
    const text = s.log ? `1e${Math.round(Math.log10(v))}` : tickText(v);
    const tw = ctx.measureText(text).width;
    let left = Math.max(0, Math.min(w - tw, x - tw / 2));
    if (left < lastRight + 4) return; // no overlapping labels
    ctx.fillText(text, left, barH + 4);
    lastRight = left + tw;
  });
}
