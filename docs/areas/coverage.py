"""The parallel sweep on masked areas: the share of free mission cells its windows cover, by step."""
import numpy as np
import uavsearch as us
for preset, extra in (("coast", {}), ("coast", {"uavs": [[600.0, 600.0], [600.0, 3400.0]]}),
                      ("coast", {"uavs": [[600.0, 600.0], [600.0, 1400.0], [600.0, 2600.0], [600.0, 3400.0], [1000.0, 1000.0]]})):
    s = us.load_scenario(preset).replace(**{"sensing.p_max": 0.02, "sensing.p_min": 0.01, "steps": 600, **extra})
    r = us.run_mission(s, "parallel", 0)
    free = us._core.free_mask(s.to_json())
    ny, nx = free.shape
    h = s.sensing.gamma_d // 2
    seen = np.zeros_like(free)
    share = []
    for cells in r.trajectories:
        for c in cells:
            row, col = divmod(int(c), nx)
            seen[max(0, row - h):row + h + 1, max(0, col - h):col + h + 1] = True
        share.append((seen & free).sum() / free.sum())
    share = np.array(share)
    full = int(np.argmax(share >= share[-1]))
    print(f"{preset} N_U={s.n_uavs}: free cells {free.sum()}, covered by step 100: {share[min(100, len(share)-1)]:.3f}, "
          f"final {share[-1]:.4f} reached at step {full} (ran {r.steps_run} steps, found {r.found_per_step[-1]})", flush=True)
