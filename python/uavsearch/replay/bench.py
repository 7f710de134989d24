"""The viewer's size and frame rate on the paper mission, in headless Chromium.

    python -m uavsearch.replay.bench [--methods greedy] [--window 1280x720] [--out DIR] [--seconds 4] [--json]

Runs the paper mission to 100 steps (greedy, seed 0, which does not find both
targets and so runs all 100; or ``--methods``, several side by side, e.g.
csmtpe,greedy,parallel), writes its viewer, opens it in a ``--window`` viewport, and reports:
the HTML size; the frames drawn per second while playing at "as fast as
drawn" from step 0 to the last (one step per animation frame, so bounded by
the browser's animation frame rate); and the frames
per second of drawing alone (every map and overlay of a step, back to back),
which says how far the drawing is from that bound. Medians of ``--repeats``
measurements in one run; the machine is shared, so read ratios, not digits.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from statistics import median


def measure(html: Path, seconds: float = 4.0, repeats: int = 3, draw_frames: int = 300, window=(1280, 720)) -> dict:
    from .browser import headless_chrome, open_viewer

    d = headless_chrome(*window)
    try:
        t0 = time.perf_counter()
        open_viewer(d, html)
        load_s = time.perf_counter() - t0
        d.execute_script("document.getElementById('speed').value = 'max';"
                         "document.getElementById('speed').dispatchEvent(new Event('change'));")
        play, draw = [], []
        for _ in range(repeats):
            d.execute_script("window.uavViewer.setStep(0); window.uavViewer.play()")
            end = time.monotonic() + seconds
            while time.monotonic() < end and d.execute_script("return window.uavViewer.state.playing"):
                time.sleep(0.05)
            # Frames drawn while playing, over the time it played (it stops at the last step).
            s = d.execute_script("window.uavViewer.pause(); const s = window.uavViewer.stats;"
                                 "return [s.playFrames, s.playMs];")
            play.append(s[0] / (s[1] / 1000.0))
            draw.append(d.execute_script("return window.uavViewer.drawBench(arguments[0])", draw_frames))
        bound = d.execute_async_script("window.uavViewer.frameBound(2000).then(arguments[arguments.length - 1])")
        max_step = d.execute_script("return window.uavViewer.state.maxStep")
        # (a viewer before issue 22 has no layout(): its figures are still measured, for a side-by-side comparison)
        layout = d.execute_script("const v = window.uavViewer, l = v.layout ? v.layout() : null;"
                                  "return l ? {shown: l.N * l.K, width: l.s, kind: l.kind} : {shown: null, width: null, kind: null};")
        errors = [e for e in d.get_log("browser") if e.get("level") == "SEVERE"]
    finally:
        d.quit()
    return {"html_bytes": html.stat().st_size, "steps": int(max_step), "load_s": load_s,
            "play_fps": median(play), "draw_fps": median(draw), "frame_bound_fps": bound, "repeats": repeats,
            "console_errors": len(errors), "window": list(window), "maps_shown": layout["shown"], "map_px": layout["width"],
            "arrangement": layout["kind"]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=Path("build/bench-viewer"))
    ap.add_argument("--methods", "--method", default="greedy", help="one method, or several side by side: a,b,c")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--window", default="1280x720", help="the viewport, WIDTHxHEIGHT CSS pixels")
    ap.add_argument("--seconds", type=float, default=4.0)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    from ..mission import run_mission
    from ..scenario import Scenario
    from .html import write_html

    window = tuple(int(v) for v in a.window.lower().split("x"))
    methods = a.methods.split(",")
    a.out.mkdir(parents=True, exist_ok=True)
    recs, steps = [], []
    for m in methods:
        rec = a.out / f"paper-{m}-{a.seed}.npz"
        steps.append(run_mission(Scenario.paper(), m, a.seed, record_to=rec).steps_run)
        recs.append(rec)
    html = write_html(recs, a.out / f"paper-{'-'.join(methods)}-{a.seed}.html")
    m = measure(html, a.seconds, a.repeats, window=window)
    m.update(methods=methods, seed=a.seed, steps_run=steps, record_bytes=sum(r.stat().st_size for r in recs))
    if a.json:
        print(json.dumps(m))
    else:
        print(f"{', '.join(methods)} on paper, seed {a.seed}: {', '.join(map(str, steps))} steps; records "
              f"{m['record_bytes'] / 1e6:.2f} MB, viewer {m['html_bytes'] / 1e6:.2f} MB, ready in {m['load_s']:.2f} s")
        print(f"{m['window'][0]} x {m['window'][1]}: {m['maps_shown']} maps of {m['map_px']} px ({m['arrangement']})")
        print(f"playing: {m['play_fps']:.0f} frames/s (median of {m['repeats']}; the browser's animation frames: "
              f"{m['frame_bound_fps']:.0f}/s); drawing alone: {m['draw_fps']:.0f} frames/s; "
              f"console errors: {m['console_errors']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
