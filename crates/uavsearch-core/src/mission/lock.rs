//! Table 2, lines 8-13: locking on a cell whose existence probability reaches
//! the threshold, and clearing found targets from the maps.

use super::MissionResult;
use crate::scenario::FalseLock;
use crate::world::World;

/// After a step: clear the cells of targets already found (their trackers see
/// them) and of the false locks UAVs detached on (they hold them as found),
/// then let each searching UAV lock on the most likely cell of its window if
/// P(T_rc) >= p_thold. A lock on a true target finds it; a lock on an empty
/// cell is a false lock, and the belief there is cleared. After a false lock
/// the UAV detaches and holds the cell (`mission.false_lock = "detach"`,
/// convention iv: it cannot tell the lock was false) or searches on ("resume").
///
/// With `[comms]` each UAV locks on its own maps ([`World::belief`]) and its
/// clear reaches the others as its readings do (maps/beliefs.rs); the shared
/// maps are cleared as without it (docs/assumptions.md, "Communication").
///
/// Returns, per UAV, the cell of the false lock it made this step (for records).
pub(super) fn after_step(
    world: &mut World,
    searching: &[usize],
    tracking: &mut [Option<usize>],
    detached: &mut [Option<usize>],
    res: &mut MissionResult,
    step: usize,
) -> Vec<Option<usize>> {
    let mut false_locks = vec![None; world.n_uavs()];
    let thold = world.scenario.sensing.p_thold;
    let detach = world.scenario.mission.false_lock == FalseLock::Detach;
    let target_cells = world.target_cells();
    for (j, f) in res.found_step.iter().enumerate() {
        if f.is_some() {
            world.maps.clear_cell(target_cells[j]);
        }
    }
    for &cell in detached.iter().flatten() {
        world.maps.clear_cell(cell);
    }
    for &uav in searching {
        let centre = world.uav_cells[uav];
        // The locking UAV's own window (`uavs` tables) on its own maps (`[comms]`).
        let maps = world.belief(uav);
        let best = world.windows[uav]
            .cells_around(&world.grid, centre)
            .map(|(_, c, _)| (c, maps.existence_at(c)))
            .filter(|&(_, p)| p >= thold)
            .fold(None::<(usize, f64)>, |a, b| match a {
                Some(x) if x.1 >= b.1 => Some(x),
                _ => Some(b),
            });
        let Some((cell, _)) = best else { continue };
        match target_cells.iter().position(|&t| t == cell) {
            Some(j) if res.found_step[j].is_none() => {
                res.found_step[j] = Some(step);
                tracking[uav] = Some(j);
            }
            Some(_) => {}
            None => {
                res.false_locks += 1;
                false_locks[uav] = Some(cell);
                if detach {
                    detached[uav] = Some(cell);
                }
            }
        }
        // Table 2, line 11: block the cell's influence on the search.
        world.lock_cell(uav, cell);
    }
    false_locks
}
