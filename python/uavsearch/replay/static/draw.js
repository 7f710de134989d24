// --- drawing a map panel -------------------------------------------------------
// Every function draws into a 2D context of a map pw x ph CSS pixels (the
// panel's canvas, or the PNG export's), x east, y north, row 0 at the bottom.

/** Paint frame i of panel p's map into its small offscreen image (one pixel a cell). */
function paintMap(p, i, lut) {
  const { img, h, w, m } = p, d = img.data, codes = p.run.codes[m.key];
  const base = i * h * w;
  for (let row = 0; row < h; row++) {
    const o0 = (h - 1 - row) * w * 4, c0 = base + row * w; // row 0 is y = 0, drawn at the bottom
    for (let col = 0; col < w; col++) {
      const c = lut[codes[c0 + col]] * 3, o = o0 + col * 4;
      d[o] = CMAP[c]; d[o + 1] = CMAP[c + 1]; d[o + 2] = CMAP[c + 2]; d[o + 3] = 255;
    }
  }
  p.offCtx.putImageData(img, 0, 0);
}

/** Draw frame i of panel p on scale s; the scale bar too when `bar` (the PNG export:
 *  on the page it is a canvas of its own over the map, drawn once per layout). */
function drawPanel(p, ctx, pw, ph, i, s, bar = false) {
  paintMap(p, i, lutOf(s));
  ctx.imageSmoothingEnabled = false;
  ctx.drawImage(p.off, 0, 0, pw, ph);
  const X = x => x / G.width * pw, Y = y => ph - y / G.height * ph;
  drawMask(ctx, X, Y);
  overlays(p, ctx, X, Y, pw, i);
  if (bar) scaleBar(ctx, pw, ph);
}

/** Masked mission cells (outside area.boundary or inside a no-fly zone), grey. */
function drawMask(ctx, X, Y) {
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

/** Where the UAV whose maps are shown last heard of another: its triangle faded, a dashed outline, and
 *  the age of the news beside it ("5 ago": its message of 5 steps before; "not heard": its start cell). */
function heardMarker(ctx, x, y, s, fill, text) {
  ctx.save();
  ctx.globalAlpha = 0.45;
  triangle(ctx, x, y, s, fill);
  ctx.restore();
  ctx.beginPath();
  ctx.moveTo(x, y - s); ctx.lineTo(x + s * 0.9, y + s * 0.7); ctx.lineTo(x - s * 0.9, y + s * 0.7); ctx.closePath();
  ctx.setLineDash([2, 2]); ctx.lineWidth = 1.2; ctx.strokeStyle = fill; ctx.stroke(); ctx.setLineDash([]);
  ctx.font = `600 ${Math.round(s * 1.4)}px system-ui, sans-serif`; ctx.textBaseline = "middle";
  ctx.lineWidth = 3; ctx.strokeStyle = "rgba(0,0,0,0.7)"; ctx.strokeText(text, x + s + 2, y);
  ctx.fillStyle = "#fff"; ctx.fillText(text, x + s + 2, y);
}

/** A link between two UAVs ([comms]): white, solid when messages went both ways, dotted when one way. */
function linkLine(ctx, x0, y0, x1, y1, both, k = 1) {
  ctx.beginPath(); ctx.moveTo(x0, y0); ctx.lineTo(x1, y1);
  if (!both) ctx.setLineDash([2 * k, 3 * k]);
  ctx.lineWidth = 1.3 * k; ctx.strokeStyle = "rgba(255,255,255,0.85)"; ctx.stroke();
  ctx.setLineDash([]);
}

function overlays(p, ctx, X, Y, pw, i) {
  const { run } = p, L = state.layers, nU = run.n_uavs, cellPx = G.l_u / G.width * pw;
  const k = Math.max(0.75, Math.min(1.6, pw / 300)); // markers grow a little with the map
  const uav = (j, u) => cellXY(run.uav_cells[j * nU + u]);
  // With one UAV's own maps, the others as it last heard of them: their paths up to that news, no plans.
  const marks = uavMarkers(run, i);
  for (let u = 0; u < nU; u++) {
    const colour = uavColour(u), end = marks[u].frame;
    if (L.paths && end > 0) {
      ctx.beginPath();
      for (let j = 0; j <= end; j++) { const [x, y] = uav(j, u); ctx.lineTo(X(x), Y(y)); }
      ctx.lineWidth = 2 * k; ctx.strokeStyle = colour; ctx.stroke();
    }
    if (L.planned && i > 0 && marks[u].age === 0) {
      const [x0, y0] = uav(i - 1, u);
      ctx.beginPath(); ctx.moveTo(X(x0), Y(y0));
      let any = false;
      for (let q = 0; q < run.n_k; q++) {
        const c = run.planned[(i * nU + u) * run.n_k + q];
        if (c < 0) break;
        const [x, y] = cellXY(c); ctx.lineTo(X(x), Y(y)); any = true;
      }
      if (any) { ctx.setLineDash([5 * k, 4 * k]); ctx.lineWidth = 1.5 * k; ctx.strokeStyle = colour; ctx.stroke(); ctx.setLineDash([]); }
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
        if (c >= 0) { const [x, y] = cellXY(c); cross(ctx, X(x), Y(y), 5 * k); }
      }
    }
  }
  if (L.targets) {
    const step = run.step[i];
    for (let t = 0; t < run.n_targets; t++) {
      const x = run.targets[(i * run.n_targets + t) * 2], y = run.targets[(i * run.n_targets + t) * 2 + 1];
      const f = run.found_step[t];
      if (f >= 0 && f <= step) star(ctx, X(x), Y(y), 9 * k, "#ffd700", "#000");
      else star(ctx, X(x), Y(y), 9 * k, null, "#fff");
    }
  }
  if (L.links && run.links.length) {
    const at = (a, b) => run.links[(i * nU + a) * nU + b] > 0;
    for (let a = 0; a < nU; a++) {
      for (let b = a + 1; b < nU; b++) {
        if (!at(a, b) && !at(b, a)) continue;
        const [xa, ya] = uav(i, a), [xb, yb] = uav(i, b);
        linkLine(ctx, X(xa), Y(ya), X(xb), Y(yb), at(a, b) && at(b, a), k);
      }
    }
  }
  for (const m of marks) {
    const [x, y] = cellXY(m.cell);
    if (m.age === 0) { triangle(ctx, X(x), Y(y), 7 * k, uavColour(m.uav)); continue; }
    heardMarker(ctx, X(x), Y(y), 7 * k, uavColour(m.uav), m.age < 0 ? "not heard" : `${m.age} ago`);
  }
  if (state.hover) {
    const { mrow, mcol } = state.hover;
    ctx.lineWidth = 1.5; ctx.strokeStyle = "#00e5ff";
    ctx.strokeRect(X(mcol * G.l_u), Y((mrow + 1) * G.l_u), cellPx, cellPx);
  }
}

/** A round length (1, 2 or 5 times a power of ten metres) about a quarter of the width. */
function scaleLength() {
  const raw = G.width / 4, p = Math.pow(10, Math.floor(Math.log10(raw)));
  return [5, 2, 1].map(k => k * p).find(v => v <= raw) || p;
}
const lengthText = m => m >= 1000 ? `${+(m / 1000).toPrecision(3)} km` : `${+m.toPrecision(3)} m`;

/** The scale bar, bottom left: a white bar on a dark edge, its length above it. */
function scaleBar(ctx, pw, ph) {
  const len = scaleLength(), px = len / G.width * pw, x0 = 8, y0 = ph - 9;
  ctx.fillStyle = "rgba(0,0,0,0.55)"; ctx.fillRect(x0 - 2, y0 - 2, px + 4, 7);
  ctx.fillStyle = "#fff"; ctx.fillRect(x0, y0, px, 3);
  ctx.font = "600 11px system-ui, sans-serif"; ctx.textBaseline = "bottom";
  ctx.lineWidth = 3; ctx.strokeStyle = "rgba(0,0,0,0.7)"; ctx.strokeText(lengthText(len), x0, y0 - 3);
  ctx.fillStyle = "#fff"; ctx.fillText(lengthText(len), x0, y0 - 3);
}
