// uavsearch replay viewer: plain canvas, no library, nothing fetched.
// The data block holds one or two mission records; maps are float16 of
// value / (the map's largest value), deflated and base64-encoded.
"use strict";
(function () {
  const DATA = JSON.parse(document.getElementById("replay-data").textContent);
  const G = DATA.grid;
  const PANEL = DATA.panel || 300; // CSS pixels across a map panel
  const PW = PANEL, PH = Math.round(PANEL * G.height / G.width);
  const CMAP = Uint8Array.from(DATA.cmap);
  const MAPKEYS = DATA.maps.map(m => m.key);
  const state = { step: 0, maxStep: 0, playing: false, speed: 5, last: 0, hover: null,
                  layers: { prob: true, certainty: true, response: true, paths: true, planned: true,
                            targets: true, alarms: true } };
  const stats = { frames: 0, drawMs: 0, playFrames: 0, playStart: 0, playMs: 0 };
  const panels = [];
  const api = { ready: false, state, stats, data: DATA, setStep, value, play, pause, drawBench, frameBound };
  window.uavViewer = api;

  // --- decoding ------------------------------------------------------------
  const F16 = new Float64Array(65536);
  for (let h = 0; h < 65536; h++) {
    const s = h & 0x8000 ? -1 : 1, e = (h >> 10) & 0x1f, f = h & 0x3ff;
    F16[h] = e === 0 ? s * Math.pow(2, -24) * f : e === 31 ? (f ? NaN : s * Infinity)
      : s * Math.pow(2, e - 15) * (1 + f / 1024);
  }

  async function inflate(b64) {
    const bin = atob(b64);
    const bytes = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
    const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("deflate"));
    return new Uint8Array(await new Response(stream).arrayBuffer());
  }

  function mapShape(m) { return m.grid === "fine" ? [G.my, G.mx] : [G.ny, G.nx]; }

  async function decode() {
    for (const m of DATA.maps) {
      // Colour index of every float16 code: the one colour scale of this map.
      m.lut = new Uint8Array(65536);
      const span = m.hi - m.lo;
      for (let h = 0; h < 65536; h++) {
        let t = span > 0 ? (F16[h] * m.hi - m.lo) / span : 0;
        t = t > 0 ? (t < 1 ? Math.pow(t, m.gamma) : 1) : 0;
        m.lut[h] = Number.isFinite(t) ? Math.round(t * 255) : 0;
      }
    }
    for (const run of DATA.runs) {
      run.frames = run.step.length;
      run.codes = {};
      for (const m of DATA.maps) {
        const bytes = await inflate(run.maps[m.key]);
        const [h, w] = mapShape(m);
        if (bytes.length !== 2 * run.frames * h * w) throw new Error(`map ${m.key}: ${bytes.length} bytes, expected ${2 * run.frames * h * w}`);
        run.codes[m.key] = new Uint16Array(bytes.buffer, bytes.byteOffset, bytes.length / 2);
      }
      state.maxStep = Math.max(state.maxStep, run.step[run.frames - 1]);
    }
  }

  /** The value of a map at a frame and cell (row, col), as the viewer holds it. */
  function value(r, key, frame, row, col) {
    const m = DATA.maps.find(x => x.key === key), run = DATA.runs[r];
    const [h, w] = mapShape(m);
    return F16[run.codes[key][frame * h * w + row * w + col]] * m.hi;
  }

  // --- geometry ------------------------------------------------------------
  const X = x => x / G.width * PW, Y = y => PH - y / G.height * PH;
  function cellXY(c) { return [(c % G.nx + 0.5) * G.l_u, (Math.floor(c / G.nx) + 0.5) * G.l_u]; }
  function frameOf(run, step) { return Math.min(step, run.frames - 1); }

  // --- drawing -------------------------------------------------------------
  function makePanel(run, r, m, holder) {
    const box = document.createElement("div");
    box.className = "panel";
    box.dataset.map = m.key;
    const name = document.createElement("div");
    name.className = "name";
    name.textContent = m.title;
    const canvas = document.createElement("canvas");
    const dpr = window.devicePixelRatio || 1;
    canvas.width = Math.round(PW * dpr); canvas.height = Math.round(PH * dpr);
    canvas.style.width = PW + "px"; canvas.style.height = PH + "px";
    canvas.id = `map-${r}-${m.key}`;
    canvas.dataset.run = r; canvas.dataset.map = m.key;
    box.append(name, canvas);
    holder.append(box);
    const [h, w] = mapShape(m);
    const off = document.createElement("canvas");
    off.width = w; off.height = h;
    const ctx = canvas.getContext("2d");
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    const p = { run, r, m, box, canvas, ctx, off, offCtx: off.getContext("2d"), img: new ImageData(w, h), h, w };
    canvas.addEventListener("mousemove", e => hover(p, e));
    canvas.addEventListener("mouseleave", () => { state.hover = null; drawAll(); });
    panels.push(p);
  }

  function drawMap(p, i) {
    const { ctx, img, h, w, m } = p, d = img.data, lut = m.lut, codes = p.run.codes[m.key];
    const base = i * h * w;
    for (let row = 0; row < h; row++) {
      const o0 = (h - 1 - row) * w * 4, c0 = base + row * w; // row 0 is y = 0, drawn at the bottom
      for (let col = 0; col < w; col++) {
        const c = lut[codes[c0 + col]] * 3, o = o0 + col * 4;
        d[o] = CMAP[c]; d[o + 1] = CMAP[c + 1]; d[o + 2] = CMAP[c + 2]; d[o + 3] = 255;
      }
    }
    p.offCtx.putImageData(img, 0, 0);
    ctx.imageSmoothingEnabled = false;
    ctx.drawImage(p.off, 0, 0, PW, PH);
    drawMask(ctx);
  }

  /** Masked mission cells (outside area.boundary or inside a no-fly zone), grey. */
  function drawMask(ctx) {
    if (!G.masked || !G.masked.length) return;
    ctx.fillStyle = "rgb(150,150,150)";
    for (const c of G.masked) {
      const col = c % G.nx, row = Math.floor(c / G.nx);
      const x0 = X(col * G.l_u), x1 = X((col + 1) * G.l_u), y0 = Y((row + 1) * G.l_u), y1 = Y(row * G.l_u);
      ctx.fillRect(x0, y0, x1 - x0 + 0.5, y1 - y0 + 0.5);
    }
  }

  function star(ctx, x, y, rOut, fill, stroke) {
    ctx.beginPath();
    for (let k = 0; k < 10; k++) {
      const a = -Math.PI / 2 + k * Math.PI / 5, rr = k % 2 ? rOut * 0.45 : rOut;
      ctx.lineTo(x + rr * Math.cos(a), y + rr * Math.sin(a));
    }
    ctx.closePath();
    if (fill) { ctx.fillStyle = fill; ctx.fill(); }
    ctx.lineWidth = 1.4; ctx.strokeStyle = stroke; ctx.stroke();
  }

  function triangle(ctx, x, y, s, fill) {
    ctx.beginPath();
    ctx.moveTo(x, y - s); ctx.lineTo(x + s * 0.9, y + s * 0.7); ctx.lineTo(x - s * 0.9, y + s * 0.7);
    ctx.closePath();
    ctx.fillStyle = fill; ctx.fill();
    ctx.lineWidth = 1.2; ctx.strokeStyle = "#fff"; ctx.stroke();
  }

  function cross(ctx, x, y, s) {
    ctx.lineCap = "round";
    for (const [lw, col] of [[4.5, "#fff"], [2.5, "#e00000"]]) {
      ctx.beginPath();
      ctx.moveTo(x - s, y - s); ctx.lineTo(x + s, y + s); ctx.moveTo(x + s, y - s); ctx.lineTo(x - s, y + s);
      ctx.lineWidth = lw; ctx.strokeStyle = col; ctx.stroke();
    }
    ctx.lineCap = "butt";
  }

  function overlays(p, i) {
    const { ctx, run } = p, L = state.layers, nU = run.n_uavs, cellPx = G.l_u / G.width * PW;
    const uav = (j, u) => cellXY(run.uav_cells[j * nU + u]);
    for (let u = 0; u < nU; u++) {
      const colour = DATA.uav_colours[u % DATA.uav_colours.length];
      if (L.paths && i > 0) {
        ctx.beginPath();
        for (let j = 0; j <= i; j++) { const [x, y] = uav(j, u); ctx.lineTo(X(x), Y(y)); }
        ctx.lineWidth = 2; ctx.strokeStyle = colour; ctx.stroke();
      }
      if (L.planned && i > 0) {
        const [x0, y0] = uav(i - 1, u);
        ctx.beginPath(); ctx.moveTo(X(x0), Y(y0));
        let any = false;
        for (let q = 0; q < run.n_k; q++) {
          const c = run.planned[(i * nU + u) * run.n_k + q];
          if (c < 0) break;
          const [x, y] = cellXY(c); ctx.lineTo(X(x), Y(y)); any = true;
        }
        if (any) { ctx.setLineDash([5, 4]); ctx.lineWidth = 1.5; ctx.strokeStyle = colour; ctx.stroke(); ctx.setLineDash([]); }
      }
    }
    if (L.alarms) {
      ctx.lineWidth = 1.5; ctx.strokeStyle = "#fff";
      for (let a = 0; a < nU * run.window; a++) {
        const c = run.alarms[i * nU * run.window + a];
        if (c < 0) continue;
        const [x, y] = cellXY(c);
        ctx.strokeRect(X(x) - cellPx / 2 + 0.75, Y(y) - cellPx / 2 + 0.75, cellPx - 1.5, cellPx - 1.5);
      }
      for (let j = 0; j <= i; j++) {
        for (let u = 0; u < nU; u++) {
          const c = run.false_locks[j * nU + u];
          if (c >= 0) { const [x, y] = cellXY(c); cross(ctx, X(x), Y(y), 5); }
        }
      }
    }
    if (L.targets) {
      const step = run.step[i];
      for (let t = 0; t < run.n_targets; t++) {
        const x = run.targets[(i * run.n_targets + t) * 2], y = run.targets[(i * run.n_targets + t) * 2 + 1];
        const f = run.found_step[t];
        if (f >= 0 && f <= step) star(ctx, X(x), Y(y), 9, "#ffd700", "#000");
        else star(ctx, X(x), Y(y), 9, null, "#fff");
      }
    }
    for (let u = 0; u < nU; u++) {
      const [x, y] = uav(i, u);
      triangle(ctx, X(x), Y(y), 7, DATA.uav_colours[u % DATA.uav_colours.length]);
    }
    if (state.hover) {
      const { mrow, mcol } = state.hover;
      ctx.lineWidth = 1.5; ctx.strokeStyle = "#00e5ff";
      ctx.strokeRect(X(mcol * G.l_u), Y((mrow + 1) * G.l_u), cellPx, cellPx);
    }
  }

  function drawAll() {
    const t0 = performance.now();
    for (const p of panels) {
      if (!state.layers[p.m.key]) continue;
      const i = frameOf(p.run, state.step);
      drawMap(p, i);
      overlays(p, i);
    }
    updateText();
    stats.frames += 1;
    stats.drawMs += performance.now() - t0;
    if (state.playing) stats.playFrames += 1;
  }

  /** Draw n frames back to back (for a benchmark); returns frames per second.
   *  Reading a pixel of each canvas makes the browser finish its drawing. */
  function drawBench(n) {
    const t0 = performance.now(), keep = state.step;
    let sink = 0;
    for (let k = 0; k < n; k++) {
      state.step = k % (state.maxStep + 1); drawAll();
      for (const p of panels) sink += p.ctx.getImageData(0, 0, 1, 1).data[0];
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
  const fmt = v => v === 0 ? "0" : Math.abs(v) < 1e-3 ? v.toExponential(3) : v.toPrecision(4);

  function updateText() {
    const k = state.step;
    document.getElementById("step").value = k;
    document.getElementById("step-label").textContent = `step ${k} / ${state.maxStep}`;
    DATA.runs.forEach((run, r) => {
      const i = frameOf(run, k), locks = countLocks(run, i);
      const ended = k > run.step[run.frames - 1] ? `, ended at step ${run.step[run.frames - 1]}` : "";
      document.getElementById(`status-${r}`).textContent =
        `step ${run.step[i]}: ${run.found[i]} of ${run.n_targets} targets found, ${locks} false lock${locks === 1 ? "" : "s"}` +
        (run.planning_ms[i] ? `, planning ${run.planning_ms[i].toFixed(0)} ms` : "") + ended;
    });
    readout();
  }

  function countLocks(run, i) {
    let n = 0;
    for (let a = 0; a < (i + 1) * run.n_uavs; a++) if (run.false_locks[a] >= 0) n++;
    return n;
  }

  /** "= value", or "< bound" for float16's smallest step (a nonzero value too small to store). */
  function shown(v, key) {
    const m = DATA.maps.find(x => x.key === key), step = m.hi * Math.pow(2, -24);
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
    const el = document.getElementById("readout"), h = state.hover;
    if (!h) { el.textContent = "hover over a map to read a cell"; return; }
    el.textContent = "";
    DATA.runs.forEach((run, r) => {
      const i = frameOf(run, state.step);
      const p = value(r, "prob", i, h.frow, h.fcol), chi = value(r, "certainty", i, h.mrow, h.mcol),
            psi = value(r, "response", i, h.mrow, h.mcol);
      const line = document.createElement("div");
      line.className = "line";
      Object.assign(line.dataset, { run: r, step: run.step[i], p, chi, psi, frow: h.frow, fcol: h.fcol,
                                    mrow: h.mrow, mcol: h.mcol });
      line.textContent = `${run.label}, step ${run.step[i]}: x ${h.x.toFixed(0)} m, y ${h.y.toFixed(0)} m | ` +
        `p ${shown(p, "prob")} (probability cell row ${h.frow}, col ${h.fcol}) | certainty \u03c7 ${shown(chi, "certainty")} | ` +
        `response \u03c8 ${shown(psi, "response")} (mission cell row ${h.mrow}, col ${h.mcol})`;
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
    document.getElementById("play").textContent = "pause";
    requestAnimationFrame(tick);
  }

  function pause() {
    if (state.playing) stats.playMs = performance.now() - stats.playStart;
    state.playing = false;
    document.getElementById("play").textContent = "play";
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

  function wire() {
    const $ = id => document.getElementById(id);
    $("step").max = state.maxStep;
    $("step").addEventListener("input", e => setStep(+e.target.value));
    $("play").addEventListener("click", () => (state.playing ? pause() : play()));
    $("first").addEventListener("click", () => setStep(0));
    $("last").addEventListener("click", () => setStep(state.maxStep));
    $("prev").addEventListener("click", () => setStep(state.step - 1));
    $("next").addEventListener("click", () => setStep(state.step + 1));
    $("speed").addEventListener("change", e => { state.speed = e.target.value === "max" ? "max" : +e.target.value; });
    for (const key of Object.keys(state.layers)) {
      $(`layer-${key}`).addEventListener("change", e => {
        state.layers[key] = e.target.checked;
        for (const p of panels) if (p.m.key === key) p.box.classList.toggle("hidden", !e.target.checked);
        drawAll();
      });
    }
    document.addEventListener("keydown", e => {
      if (e.target.tagName === "SELECT" || (e.target.tagName === "INPUT" && e.target.type !== "checkbox" && e.target.type !== "range")) return;
      const keys = { " ": () => (state.playing ? pause() : play()), ArrowLeft: () => setStep(state.step - 1),
                     ArrowRight: () => setStep(state.step + 1), Home: () => setStep(0), End: () => setStep(state.maxStep) };
      if (keys[e.key] && e.target.type !== "range") { e.preventDefault(); keys[e.key](); }
    });
  }

  // --- page ------------------------------------------------------------------
  function build() {
    const runs = document.getElementById("runs");
    DATA.runs.forEach((run, r) => {
      const box = document.createElement("section");
      box.className = "run";
      box.id = `run-${r}`;
      const h = document.createElement("h2");
      h.textContent = run.label;
      const s = document.createElement("span");
      s.className = "status"; s.id = `status-${r}`;
      h.append(s);
      const holder = document.createElement("div");
      holder.className = "panels";
      box.append(h, holder);
      runs.append(box);
      for (const m of DATA.maps) makePanel(run, r, m, holder);
    });
    const first = DATA.runs[0].meta;
    document.getElementById("title").textContent = DATA.title;
    document.getElementById("subtitle").textContent =
      `scenario ${[...new Set(DATA.runs.map(r => r.meta.scenario_name))].join(", ")}, ` +
      `seed ${[...new Set(DATA.runs.map(r => r.meta.seed))].join(", ")}; uavsearch ${first.package_version}. ` +
      "Colour scales are fixed over all steps" + (DATA.runs.length > 1 ? " and shared by both records." : ".");
    legend();
    about();
  }

  function legend() {
    const el = document.getElementById("legend");
    const item = (draw, text, w = 22, h = 18) => {
      const d = document.createElement("span"); d.className = "item";
      const c = document.createElement("canvas"); c.width = w; c.height = h;
      draw(c.getContext("2d"), w, h);
      d.append(c, document.createTextNode(text)); el.append(d);
    };
    for (const m of DATA.maps) {
      item((ctx, w, h) => {
        for (let x = 0; x < w; x++) {
          const c = Math.round(x / (w - 1) * 255) * 3;
          ctx.fillStyle = `rgb(${CMAP[c]},${CMAP[c + 1]},${CMAP[c + 2]})`; ctx.fillRect(x, 0, 1, h);
        }
      }, `${m.short}: ${fmt(m.lo)} to ${fmt(m.hi)}${m.gamma !== 1 ? ` (${m.gamma === 0.5 ? "square-root" : "power " + m.gamma} scale)` : ""}`, 90, 12);
    }
    const nU = Math.max(...DATA.runs.map(r => r.n_uavs));
    for (let u = 0; u < nU; u++) {
      item((ctx, w, h) => {
        ctx.strokeStyle = DATA.uav_colours[u % DATA.uav_colours.length]; ctx.lineWidth = 2;
        ctx.beginPath(); ctx.moveTo(0, h / 2); ctx.lineTo(w, h / 2); ctx.stroke();
        triangle(ctx, w / 2, h / 2 + 1, 6, DATA.uav_colours[u % DATA.uav_colours.length]);
      }, `UAV ${u}`);
    }
    const dark = (ctx, w, h) => { ctx.fillStyle = "#440154"; ctx.fillRect(0, 0, w, h); };
    item((ctx, w, h) => { dark(ctx, w, h); ctx.setLineDash([5, 4]); ctx.strokeStyle = "#fff"; ctx.lineWidth = 1.5;
      ctx.beginPath(); ctx.moveTo(0, h / 2); ctx.lineTo(w, h / 2); ctx.stroke(); }, "planned path");
    item((ctx, w, h) => { dark(ctx, w, h); star(ctx, w / 2, h / 2 + 1, 8, null, "#fff"); }, "target, not found");
    item((ctx, w, h) => { dark(ctx, w, h); star(ctx, w / 2, h / 2 + 1, 8, "#ffd700", "#000"); }, "target, found");
    item((ctx, w, h) => { dark(ctx, w, h); ctx.strokeStyle = "#fff"; ctx.lineWidth = 1.5; ctx.strokeRect(6, 4, 10, 10); },
      "alarm (this step)");
    item((ctx, w, h) => { dark(ctx, w, h); cross(ctx, w / 2, h / 2, 5); }, "false lock (so far)");
  }

  function about() {
    const el = document.getElementById("meta");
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

  async function main() {
    try {
      await decode();
      build();
      wire();
      setStep(0);
      api.ready = true;
      document.body.dataset.ready = "1";
    } catch (err) {
      document.getElementById("title").innerHTML = "";
      const e = document.createElement("span");
      e.className = "error";
      e.textContent = "The replay could not be shown: " + err.message;
      document.getElementById("title").append(e);
      throw err;
    }
  }
  main();
})();
