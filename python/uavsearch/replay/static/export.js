// --- the current view as a PNG ---------------------------------------------------
// Everything on the page is drawn again, at EXPORT_SCALE times its CSS size,
// into one canvas: the maps and their axes, the timeline, the colour bars, the
// legend and every text (.t), where they are on the page; the controls row
// becomes a line with the title and the step. The button and the S key save it.
const EXPORT_SCALE = 2;

function exportName() {
  const slug = DATA.title.toLowerCase().replace(/[^a-z0-9]+/g, "-").replace(/^-+|-+$/g, "").slice(0, 80) || "replay";
  return `${slug}-step${state.step}.png`;
}

/** Draw the text of an element where it is, wrapping its words as the page does. */
function drawText(ctx, el, ox, oy) {
  const text = el.textContent.trim();
  if (!text || el.offsetParent === null) return;
  const r = el.getBoundingClientRect(), cs = getComputedStyle(el);
  ctx.font = `${cs.fontWeight} ${cs.fontSize} ${cs.fontFamily}`;
  ctx.fillStyle = cs.color; ctx.textBaseline = "top";
  const lh = parseFloat(cs.lineHeight) || parseFloat(cs.fontSize) * 1.3;
  const pad = parseFloat(cs.paddingLeft) || 0, width = r.width - pad - (parseFloat(cs.paddingRight) || 0);
  const indent = el.querySelector(".swatch") ? 14 : 0;
  let line = "", y = r.top - oy + (parseFloat(cs.paddingTop) || 0) + (lh - parseFloat(cs.fontSize)) / 2;
  const flush = () => { ctx.fillText(line, r.left - ox + pad + indent, y); y += lh; line = ""; };
  for (const word of text.split(/\s+/)) {
    const next = line ? line + " " + word : word;
    if (line && ctx.measureText(next).width > width - indent + 0.5) { flush(); line = word; } else line = next;
  }
  if (line) flush();
  const sw = el.querySelector(".swatch");
  if (sw) { const s = sw.getBoundingClientRect(); ctx.fillStyle = sw.style.background; ctx.fillRect(s.left - ox, s.top - oy, s.width, s.height); }
}

/** The view as a canvas (EXPORT_SCALE x the page's CSS pixels). */
function renderView() {
  const app = $("app").getBoundingClientRect(), S = EXPORT_SCALE;
  const out = document.createElement("canvas");
  out.width = Math.round(app.width * S); out.height = Math.round(app.height * S);
  const ctx = out.getContext("2d");
  ctx.scale(S, S);
  ctx.fillStyle = getComputedStyle(document.body).backgroundColor || "#fff";
  ctx.fillRect(0, 0, app.width, app.height);
  const ox = app.left, oy = app.top;
  const at = (el, draw) => {
    const r = el.getBoundingClientRect();
    ctx.save(); ctx.translate(r.left - ox, r.top - oy); draw(r); ctx.restore();
  };
  // The controls row: the title and the step.
  const bar = $("controls-row").getBoundingClientRect();
  ctx.font = "600 15px system-ui, sans-serif"; ctx.fillStyle = "#1d1d1f"; ctx.textBaseline = "middle";
  ctx.fillText(`${DATA.title} \u2014 step ${state.step} of ${state.maxStep}`, bar.left - ox + 4, bar.top - oy + bar.height / 2);
  at($("timeline"), r => {
    drawTimeline(ctx, r.width, false);
    for (const m of timeline.marks) {
      const x = timelineX(m.step), y = parseFloat(m.el.style.top) + 6;
      if (m.kind === "lock") cross(ctx, x, y, 3.5);
      else { ctx.beginPath(); ctx.arc(x, y, 5, 0, 2 * Math.PI); ctx.fillStyle = runColour(m.run); ctx.fill();
             ctx.lineWidth = 1.5; ctx.strokeStyle = "#fff"; ctx.stroke(); }
    }
    ctx.fillStyle = "#d0342c"; ctx.fillRect(timelineX(state.step) - 1, 0, 2, TL.h);
  });
  for (const p of panels) {
    if (p.box.classList.contains("hidden") || !p.pw) continue;
    const i = frameOf(p.run, state.step);
    at(p.canvas, () => {
      ctx.beginPath(); ctx.rect(0, 0, p.pw, p.ph); ctx.clip();
      drawPanel(p, ctx, p.pw, p.ph, i, scaleAt(p.m.key, state.step), true);
    });
    for (const [side, c] of Object.entries(p.axes)) if (p.edges[side]) at(c, () => drawAxis(p, side, c, ctx));
    drawText(ctx, p.name, ox, oy);
  }
  for (const key of MAPKEYS) {
    const c = $(`bar-${key}`);
    if (c && c.offsetParent !== null) at(c, r => drawBar(ctx, scaleAt(key, state.step), r.width, r.height, false));
  }
  for (const c of document.querySelectorAll("#legend canvas")) {
    if (c.offsetParent !== null) at(c, r => ctx.drawImage(c, 0, 0, r.width, r.height));
  }
  for (const el of document.querySelectorAll("#side .t")) drawText(ctx, el, ox, oy);
  return out;
}

/** Save the view as a PNG (a download named after the title and the step); resolves to its name. */
function savePng() {
  const name = exportName();
  return new Promise((resolve, reject) => renderView().toBlob(blob => {
    if (!blob) { reject(new Error("the browser could not encode the PNG")); return; }
    const a = document.createElement("a");
    a.href = URL.createObjectURL(blob); a.download = name;
    document.body.append(a); a.click(); a.remove();
    setTimeout(() => URL.revokeObjectURL(a.href), 10000);
    resolve(name);
  }, "image/png"));
}
