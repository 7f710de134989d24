// --- the page: controls, side panel, text; this file starts the viewer ------------
const api = { ready: false, state, stats, data: DATA, setStep, value, play, pause, drawBench, frameBound,
              savePng, renderView, layout: () => current, scaleAt, lonLat: DATA.geo ? lonLat : null,
              marks: () => timeline.marks.map(({ el, ...m }) => m),
              uavMarkers: (r, step) => uavMarkers(DATA.runs[r], frameOf(DATA.runs[r], step)) };
api.showMapsOf = u => { $("maps-of").value = String(u); showMapsOf(u); drawAll(); };
window.uavViewer = api;

function drawAll() {
  const t0 = performance.now();
  const scales = Object.fromEntries(MAPKEYS.map(k => [k, scaleAt(k, state.step)]));
  for (const p of panels) {
    if (!state.layers[p.m.key] || !p.pw) continue;
    drawPanel(p, p.ctx, p.pw, p.ph, frameOf(p.run, state.step), scales[p.m.key]);
  }
  for (const key of MAPKEYS) drawScale(key, scales[key]);
  updateText();
  moveCursor();
  stats.frames += 1;
  stats.drawMs += performance.now() - t0;
  if (state.playing) stats.playFrames += 1;
}

/** A colour bar and its text, redrawn only when its scale changed. */
const drawnScales = {};
function drawScale(key, s) {
  if (!state.layers[key]) return;
  const id = `${s.mode}:${s.lo}:${s.hi}`;
  if (drawnScales[key] === id) return;
  drawnScales[key] = id;
  const c = $(`bar-${key}`);
  drawBar(c.getContext("2d"), s, parseFloat(c.style.width), parseFloat(c.style.height));
  $(`bar-${key}-text`).textContent = scaleKind(s);
}

/** Draw n frames back to back (for a benchmark); returns frames per second.
 *  Reading a pixel of each canvas makes the browser finish its drawing. */
function drawBench(n) {
  const t0 = performance.now(), keep = state.step;
  let sink = 0;
  for (let k = 0; k < n; k++) {
    state.step = k % (state.maxStep + 1); drawAll();
    for (const p of panels) if (p.pw) sink += p.ctx.getImageData(0, 0, 1, 1).data[0];
  }
  state.step = keep; drawAll();
  return sink >= 0 ? n / ((performance.now() - t0) / 1000) : 0;
}

/** Animation frames per second of this browser with nothing drawn (the bound of playing). */
function frameBound(ms) {
  return new Promise(resolve => {
    let n = 0, t0 = 0;
    const f = t => { if (!t0) t0 = t; if (t - t0 < ms) { n++; requestAnimationFrame(f); } else resolve(n / ((t - t0) / 1000)); };
    requestAnimationFrame(f);
  });
}

// --- text ------------------------------------------------------------------
function updateText() {
  const k = state.step;
  $("step").value = k;
  $("step-label").textContent = `step ${k} / ${state.maxStep}`;
  DATA.runs.forEach((run, r) => {
    const i = frameOf(run, k), locks = countLocks(run, i);
    const ended = k > run.step[run.frames - 1] ? `; ended at step ${run.step[run.frames - 1]}` : "";
    const text = `step ${run.step[i]}: ${run.found[i]} of ${run.n_targets} targets found, ${locks} false lock${locks === 1 ? "" : "s"}` +
      (run.planning_ms[i] ? `, planning ${run.planning_ms[i].toFixed(0)} ms` : "") + ended +
      (run.sets.length > 1 ? `; ${mapsOfText(run)}` : "");
    const el = $(`status-${r}`);
    if (el.textContent !== text) el.textContent = text;
  });
  readout();
}

/** "= value", or "< bound" for float16's smallest step (a nonzero value too small to store). */
function shown(v, key) {
  const step = MAPS[key].hi * Math.pow(2, -24);
  return v !== 0 && Math.abs(v) === step ? `< ${fmt(1.5 * step)}` : `= ${fmt(v)}`;
}

function hover(p, e) {
  const rect = p.canvas.getBoundingClientRect();
  const x = (e.clientX - rect.left) / rect.width * G.width, y = (1 - (e.clientY - rect.top) / rect.height) * G.height;
  const clamp = (v, n) => Math.max(0, Math.min(n - 1, Math.floor(v)));
  state.hover = { run: p.r, x, y, frow: clamp(y / G.l_t, G.my), fcol: clamp(x / G.l_t, G.mx),
                  mrow: clamp(y / G.l_u, G.ny), mcol: clamp(x / G.l_u, G.nx) };
  if (!state.playing) drawAll();
}

function readout() {
  const el = $("readout"), h = state.hover;
  if (!h) {
    if (el.dataset.idle !== "1") { el.innerHTML = '<div class="t muted">hover over a map to read a cell</div>'; el.dataset.idle = "1"; }
    return;
  }
  el.dataset.idle = "0";
  el.textContent = "";
  const where = document.createElement("div");
  where.className = "t where";
  const ll = DATA.geo ? lonLat(h.x, h.y) : null;
  where.textContent = `x ${h.x.toFixed(0)} m, y ${h.y.toFixed(0)} m` + (ll ? ` (${lonText(ll[0])}, ${latText(ll[1])})` : "") +
    `; probability cell row ${h.frow}, col ${h.fcol}; mission cell row ${h.mrow}, col ${h.mcol}`;
  if (ll) Object.assign(where.dataset, { lon: ll[0], lat: ll[1] });
  el.append(where);
  DATA.runs.forEach((run, r) => {
    const i = frameOf(run, state.step);
    const p = value(r, "prob", i, h.frow, h.fcol), chi = value(r, "certainty", i, h.mrow, h.mcol),
          psi = value(r, "response", i, h.mrow, h.mcol);
    const line = document.createElement("div");
    line.className = "line t";
    Object.assign(line.dataset, { run: r, step: run.step[i], maps: state.mapsOf, p, chi, psi, frow: h.frow, fcol: h.fcol,
                                  mrow: h.mrow, mcol: h.mcol });
    line.textContent = `${run.label}, step ${run.step[i]}: p ${shown(p, "prob")} | \u03c7 ${shown(chi, "certainty")} | ` +
      `\u03c8 ${shown(psi, "response")}`;
    if (r === h.run) line.style.fontWeight = "600";
    el.append(line);
  });
}

// --- controls ----------------------------------------------------------------
function setStep(k) {
  state.step = Math.max(0, Math.min(state.maxStep, Math.round(k)));
  drawAll();
}

function play() {
  if (state.step >= state.maxStep) setStep(0);
  state.playing = true; state.last = 0;
  stats.playFrames = 0; stats.playStart = performance.now();
  $("play").textContent = "pause";
  requestAnimationFrame(tick);
}

function pause() {
  if (state.playing) stats.playMs = performance.now() - stats.playStart;
  state.playing = false;
  $("play").textContent = "play";
}

function tick(t) {
  if (!state.playing) return;
  const interval = state.speed === "max" ? 0 : 1000 / state.speed;
  if (!state.last || t - state.last >= interval) {
    state.last = t;
    if (state.step >= state.maxStep) { pause(); return; }
    setStep(state.step + 1);
  }
  requestAnimationFrame(tick);
}

function relayout() {
  layout();
  layoutTimeline();
  for (const key of MAPKEYS) { $(`scale-box-${key}`).hidden = !state.layers[key]; delete drawnScales[key]; }
  drawAll();
}

function wire() {
  $("step").max = state.maxStep;
  $("step").addEventListener("input", e => setStep(+e.target.value));
  $("play").addEventListener("click", () => (state.playing ? pause() : play()));
  $("first").addEventListener("click", () => setStep(0));
  $("last").addEventListener("click", () => setStep(state.maxStep));
  $("prev").addEventListener("click", () => setStep(state.step - 1));
  $("next").addEventListener("click", () => setStep(state.step + 1));
  $("png").addEventListener("click", () => savePng());
  $("speed").addEventListener("change", e => { state.speed = e.target.value === "max" ? "max" : +e.target.value; });
  const whose = $("maps-of"), nOwn = Math.max(0, ...DATA.runs.map(r => r.sets.length - 1));
  for (let u = 0; u < nOwn; u++) whose.add(new Option(`UAV ${u}'s own maps`, String(u)));
  whose.hidden = nOwn === 0;
  whose.addEventListener("change", e => { showMapsOf(+e.target.value); for (const k of MAPKEYS) delete drawnScales[k]; drawAll(); });
  $("arrangement").addEventListener("change", e => { state.layout = e.target.value; relayout(); });
  for (const key of Object.keys(state.layers)) {
    const box = $(`layer-${key}`);
    if (!box) continue; // a layer without a toggle: nothing of it in these records (links without [comms])
    box.checked = state.layers[key];
    box.addEventListener("change", e => {
      state.layers[key] = e.target.checked;
      if (MAPKEYS.includes(key)) relayout(); else drawAll();
    });
  }
  for (const key of MAPKEYS) {
    $(`scale-${key}`).value = state.scale[key];
    $(`scale-${key}`).addEventListener("change", e => { state.scale[key] = e.target.value; drawAll(); });
  }
  let pending = 0;
  window.addEventListener("resize", () => { cancelAnimationFrame(pending); pending = requestAnimationFrame(relayout); });
  document.addEventListener("keydown", e => {
    if (e.target.tagName === "SELECT" || (e.target.tagName === "INPUT" && e.target.type !== "checkbox" && e.target.type !== "range")) return;
    if (e.ctrlKey || e.metaKey || e.altKey) return;
    const keys = { " ": () => (state.playing ? pause() : play()), ArrowLeft: () => setStep(state.step - 1),
                   ArrowRight: () => setStep(state.step + 1), Home: () => setStep(0), End: () => setStep(state.maxStep),
                   s: () => savePng(), S: () => savePng() };
    if (keys[e.key] && (e.target.type !== "range" || e.key.toLowerCase() === "s")) { e.preventDefault(); keys[e.key](); }
  });
}

// --- page ------------------------------------------------------------------
function build() {
  const runs = $("runs");
  DATA.runs.forEach((run, r) => { for (const m of DATA.maps) makePanel(run, r, m, runs); });
  $("title").textContent = DATA.title;
  const first = DATA.runs[0].meta, n = DATA.runs.length;
  $("subtitle").textContent =
    `scenario ${[...new Set(DATA.runs.map(r => r.meta.scenario_name))].join(", ")}, ` +
    `seed ${[...new Set(DATA.runs.map(r => r.meta.seed))].join(", ")}; uavsearch ${first.package_version}` +
    (n > 1 ? `; each colour scale is shared by the ${n} records` : "");
  const list = $("records");
  DATA.runs.forEach((run, r) => {
    const row = document.createElement("div");
    row.className = "record";
    const name = document.createElement("div");
    name.className = "t rname";
    const sw = document.createElement("span");
    sw.className = "swatch"; sw.style.background = runColour(r);
    name.append(sw, document.createTextNode(run.label));
    const status = document.createElement("div");
    status.className = "t status"; status.id = `status-${r}`;
    row.append(name, status);
    list.append(row);
  });
  buildScales();
  legend();
  about();
  buildTimeline();
}

function buildScales() {
  const el = $("scales");
  for (const m of DATA.maps) {
    const box = document.createElement("div");
    box.className = "scale"; box.id = `scale-box-${m.key}`;
    const head = document.createElement("div");
    head.className = "scale-head";
    const name = document.createElement("span");
    name.className = "t"; name.textContent = m.title;
    const sel = document.createElement("select");
    sel.id = `scale-${m.key}`; sel.setAttribute("aria-label", `colour scale of ${m.title}`);
    for (const [v, text] of Object.entries(SCALE_NAMES)) sel.add(new Option(text, v));
    head.append(name, sel);
    const bar = document.createElement("canvas");
    bar.id = `bar-${m.key}`;
    const text = document.createElement("div");
    text.className = "t kind"; text.id = `bar-${m.key}-text`;
    box.append(head, bar, text);
    el.append(box);
    sizeCanvas(bar, 236, 28);
  }
}

function legend() {
  const el = $("legend");
  const item = (layer, draw, text) => {
    const d = document.createElement(layer ? "label" : "div"); d.className = "item";
    if (layer) {
      const box = document.createElement("input");
      box.type = "checkbox"; box.id = `layer-${layer}`;
      d.append(box);
    }
    const c = document.createElement("canvas");
    const ctx = sizeCanvas(c, 30, 18);
    draw(ctx, 30, 18);
    const t = document.createElement("span"); t.className = "t"; t.textContent = text;
    d.append(c, t); el.append(d);
  };
  const dark = (ctx, w, h) => { ctx.fillStyle = "#440154"; ctx.fillRect(0, 0, w, h); };
  const nU = Math.max(...DATA.runs.map(r => r.n_uavs));
  item("paths", (ctx, w, h) => {
    for (let u = 0; u < Math.min(nU, 3); u++) triangle(ctx, 6 + u * 9, h / 2 + 1, 5, uavColour(u));
  }, `UAVs ${Array.from({ length: nU }, (_, u) => u).join(", ")} and their paths`);
  item("planned", (ctx, w, h) => { dark(ctx, w, h); ctx.setLineDash([5, 4]); ctx.strokeStyle = "#fff"; ctx.lineWidth = 1.5;
    ctx.beginPath(); ctx.moveTo(0, h / 2); ctx.lineTo(w, h / 2); ctx.stroke(); }, "planned paths");
  item("targets", (ctx, w, h) => { dark(ctx, w, h); star(ctx, w / 4 + 1, h / 2 + 1, 7, null, "#fff");
    star(ctx, 3 * w / 4, h / 2 + 1, 7, "#ffd700", "#000"); }, "targets: not found, found");
  item("alarms", (ctx, w, h) => { dark(ctx, w, h); ctx.strokeStyle = "#fff"; ctx.lineWidth = 1.5; ctx.strokeRect(3, 4, 10, 10);
    cross(ctx, 22, h / 2, 4); }, "alarms (this step), false locks");
  if (DATA.runs.some(r => r.links.length)) {
    item("links", (ctx, w, h) => { dark(ctx, w, h); linkLine(ctx, 2, h / 2 - 3, w / 2 - 1, h / 2 - 3, true);
      linkLine(ctx, w / 2 + 1, h / 2 + 4, w - 2, h / 2 + 4, false); }, "links this step: both ways, one way");
  }
  if (DATA.runs.some(r => r.heard_cell.length)) {
    item("heard", (ctx, w, h) => { dark(ctx, w, h); heardMarker(ctx, 8, h / 2 + 1, 5, uavColour(1), ""); },
      "with one UAV's own maps: the others where it last heard of them (faded; \"5 ago\": its news is 5 steps old)");
  }
}

function about() {
  const el = $("meta");
  for (const run of DATA.runs) {
    const m = run.meta;
    const t = document.createElement("table");
    const rows = [["record", run.label], ["method", m.method], ["seed", m.seed], ["scenario", m.scenario_name],
      ["steps run", `${m.steps_run} (limit ${m.step_limit})`],
      ["targets found at", m.found_step.map(f => (f === null ? "never" : `step ${f}`)).join(", ")],
      ["false locks", m.false_locks], ["options", JSON.stringify(m.options)],
      ["uavsearch", m.package_version], ["recorded", m.created]];
    for (const [k, v] of rows) {
      const tr = t.insertRow(); tr.insertCell().textContent = k; tr.insertCell().textContent = String(v);
    }
    const pre = document.createElement("pre");
    pre.textContent = m.scenario_toml;
    el.append(t, pre);
  }
  const note = document.createElement("p");
  note.textContent = DATA.precision;
  el.append(note);
}

/** The maps shown first: all that fit at MIN_MAP px or more (one at least), unless the page says. */
function chooseMaps() {
  const holder = $("runs"), want = DATA.maps_shown;
  const keys = want && want.length ? want : MAPKEYS.slice(0, defaultMapCount(holder.clientWidth, holder.clientHeight));
  for (const k of MAPKEYS) state.layers[k] = keys.includes(k);
}

async function main() {
  try {
    await decode();
    build();
    chooseMaps();
    wire();
    relayout();
    setStep(0);
    api.ready = true;
    document.body.dataset.ready = "1";
  } catch (err) {
    $("title").innerHTML = "";
    const e = document.createElement("span");
    e.className = "error";
    e.textContent = "The replay could not be shown: " + err.message;
    $("title").append(e);
    throw err;
  }
}
main();
