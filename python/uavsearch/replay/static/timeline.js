// --- the timeline under the slider ----------------------------------------------
// Targets found per step for each record (a step line in the record's colour),
// a marker at each find (a disc) and each false lock (a red cross); a marker is
// a button: clicking it (or Enter on it) jumps to its step. Clicking anywhere
// else on the timeline jumps to the step under the pointer. Its steps line up
// with the slider's above it.
const TL = { h: 38, top: 5, plot: 19, thumb: 7 }; // the slider's thumb is 14 px wide (viewer.css)
const timeline = { x0: 0, w: 1, marks: [] };

function timelineX(k) {
  return timeline.x0 + TL.thumb + (timeline.w - 2 * TL.thumb) * k / Math.max(1, state.maxStep);
}

function timelineY(count) {
  const T = Math.max(1, ...DATA.runs.map(r => r.n_targets));
  return TL.top + TL.plot * (1 - count / T);
}

/** The finds and false locks of every record: {run, step, kind, count, text}. */
function timelineEvents() {
  const out = [];
  DATA.runs.forEach((run, r) => {
    const byStep = new Map();
    run.found_step.forEach((f, t) => { if (f >= 0) byStep.set(f, [...(byStep.get(f) || []), t]); });
    for (const [step, ts] of byStep) {
      out.push({ run: r, step, kind: "find", count: run.found[frameOf(run, step)],
                 text: `${run.label}: found target${ts.length > 1 ? "s" : ""} ${ts.join(", ")} at step ${step}` });
    }
    for (let i = 0; i < run.frames; i++) {
      for (let u = 0; u < run.n_uavs; u++) {
        if (run.false_locks[i * run.n_uavs + u] >= 0) {
          out.push({ run: r, step: run.step[i], kind: "lock", count: run.found[i],
                     text: `${run.label}: UAV ${u} locked on a false alarm at step ${run.step[i]}` });
        }
      }
    }
  });
  return out;
}

function buildTimeline() {
  const el = $("timeline");
  el.innerHTML = "";
  const canvas = document.createElement("canvas");
  canvas.id = "timeline-canvas";
  const cursor = document.createElement("div");
  cursor.id = "timeline-cursor";
  el.append(canvas, cursor);
  timeline.marks = timelineEvents().map(ev => {
    const b = document.createElement("button");
    b.className = `mark ${ev.kind}`;
    b.type = "button";
    b.title = ev.text; b.setAttribute("aria-label", ev.text);
    Object.assign(b.dataset, { step: ev.step, run: ev.run, kind: ev.kind });
    if (ev.kind === "find") b.style.background = runColour(ev.run); else b.textContent = "\u00d7";
    b.addEventListener("click", e => { e.stopPropagation(); pause(); setStep(ev.step); });
    el.append(b);
    return { ...ev, el: b };
  });
  canvas.addEventListener("click", e => {
    const x = e.clientX - canvas.getBoundingClientRect().left;
    pause();
    setStep((x - timeline.x0 - TL.thumb) / (timeline.w - 2 * TL.thumb) * state.maxStep);
  });
}

/** Line the timeline up with the slider and draw it (at load and on resize). */
function layoutTimeline() {
  const el = $("timeline"), canvas = $("timeline-canvas"), slider = $("step");
  const box = el.getBoundingClientRect(), track = slider.getBoundingClientRect();
  timeline.x0 = track.left - box.left; timeline.w = track.width;
  const ctx = sizeCanvas(canvas, box.width, TL.h);
  drawTimeline(ctx, box.width);
  const spread = DATA.runs.length > 1 ? 3 / (DATA.runs.length - 1) : 0;
  for (const m of timeline.marks) {
    const dy = (m.run - (DATA.runs.length - 1) / 2) * spread;
    place(m.el, Math.round(timelineX(m.step)) - 6, Math.round(timelineY(m.count) + dy) - 6);
  }
  moveCursor();
}

function drawTimeline(ctx, width, clear = true) {
  const T = Math.max(1, ...DATA.runs.map(r => r.n_targets));
  if (clear) ctx.clearRect(0, 0, width, TL.h);
  ctx.font = "10px system-ui, sans-serif"; ctx.fillStyle = "#666"; ctx.textBaseline = "middle";
  for (let c = 0; c <= T; c++) {
    const y = Math.round(timelineY(c)) + 0.5;
    ctx.strokeStyle = "#e2e2e6"; ctx.lineWidth = 1;
    ctx.beginPath(); ctx.moveTo(timelineX(0), y); ctx.lineTo(timelineX(state.maxStep), y); ctx.stroke();
    ctx.textAlign = "right"; ctx.fillText(String(c), timeline.x0 - 2, y);
  }
  ctx.textAlign = "right";
  ctx.fillText("targets found", timeline.x0 - 14, timelineY(T / 2));
  ctx.textAlign = "center"; ctx.textBaseline = "top";
  for (const k of niceTicks(0, state.maxStep, Math.max(2, Math.round(timeline.w / 80))).filter(Number.isInteger)) {
    const x = Math.round(timelineX(k)) + 0.5;
    ctx.fillStyle = "#666"; ctx.fillRect(x - 0.5, TL.top + TL.plot + 1, 1, 3);
    ctx.fillText(String(k), x, TL.top + TL.plot + 4);
  }
  ctx.textAlign = "left";
  const spread = DATA.runs.length > 1 ? 3 / (DATA.runs.length - 1) : 0;
  DATA.runs.forEach((run, r) => {
    const dy = (r - (DATA.runs.length - 1) / 2) * spread;
    ctx.beginPath();
    for (let i = 0; i < run.frames; i++) {
      const x = timelineX(run.step[i]), y = timelineY(run.found[i]) + dy;
      if (i === 0) ctx.moveTo(x, y); else { ctx.lineTo(x, timelineY(run.found[i - 1]) + dy); ctx.lineTo(x, y); }
    }
    ctx.lineWidth = 2; ctx.strokeStyle = runColour(r); ctx.stroke();
    const end = timelineX(run.step[run.frames - 1]), y = timelineY(run.found[run.frames - 1]) + dy;
    ctx.fillStyle = runColour(r); ctx.fillRect(end - 1, y - 4, 2, 8); // where the record ends
  });
}

function moveCursor() {
  const c = $("timeline-cursor");
  if (c) c.style.left = Math.round(timelineX(state.step)) - 1 + "px";
}
