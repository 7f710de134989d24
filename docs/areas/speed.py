"""The shared planning step of CSMTPE with lambda_g = 0 and 1, interleaved in one run; medians."""
from statistics import median
import uavsearch as us
from uavsearch import _core
for preset in ("3v2", "6v2", "far-prior", "coast"):
    base = us.load_scenario(preset).replace(**{"planner.mode": "shared", "planner.horizon": 20})
    t = {0.0: [], 1.0: []}
    for rnd in range(5):
        for lg in (0.0, 1.0):
            r = _core.bench_plan(base.replace(**{"planner.lambda_g": lg}).to_json(), "csmtpe", 2)
            t[lg] += r["seconds"]
    m0, m1 = median(t[0.0]), median(t[1.0])
    print(f"{preset}: lambda_g=0 {m0*1e3:.1f} ms, lambda_g=1 {m1*1e3:.1f} ms, ratio {m1/m0:.3f} (n={len(t[0.0])} each)", flush=True)
