//! Mission records (for replays): the start snapshot, the alarms and false
//! locks of each step agree with the mission's own bookkeeping.

use uavsearch_core::mission::{Mission, MissionOptions};
use uavsearch_core::planner::build;
use uavsearch_core::Scenario;

#[test]
fn records_carry_alarms_and_false_locks_that_match_the_result() {
    let mut s = Scenario::paper();
    // Frequent false alarms and a low lock threshold: a single false alarm
    // locks, so false locks happen within a few steps.
    s.sensing.p_false = 0.9;
    s.sensing.p_thold = 0.005;
    let p = build("greedy", &s).unwrap();
    let mut m = Mission::new(&s, p, 1, &MissionOptions { steps: Some(15), record: true }).unwrap();
    let start = m.snapshot();
    assert_eq!(start.step, 0);
    assert!(start.alarms.iter().all(Vec::is_empty) && start.false_locks.iter().all(Option::is_none));
    assert_eq!(start.prob, m.world.maps.prob);
    let mut records = Vec::new();
    while m.step() {
        records.append(&mut m.result.records);
    }
    assert_eq!(records.len(), m.result.steps_run);
    let false_locks: usize = records.iter().map(|r| r.false_locks.iter().flatten().count()).sum();
    assert_eq!(false_locks, m.result.false_locks);
    assert!(false_locks > 0, "p_false = 0.9 and p_thold = 0.005 should give false locks in 15 steps");
    let g = &m.world.grid;
    let half = m.world.windows[0].half as i64;
    let mut any_alarm = false;
    for r in &records {
        for (uav, cells) in r.alarms.iter().enumerate() {
            let (ur, uc) = g.row_col(r.uav_cells[uav]);
            for &c in cells {
                let (cr, cc) = g.row_col(c);
                assert!((cr as i64 - ur as i64).abs() <= half && (cc as i64 - uc as i64).abs() <= half);
                any_alarm = true;
            }
        }
        let target_cells: Vec<usize> = r.targets.iter().map(|&t| {
            let (row, col) = g.cell_of(t);
            g.index(row, col)
        }).collect();
        for c in r.false_locks.iter().flatten() {
            assert!(!target_cells.contains(c), "a false lock is on a cell without a target");
        }
    }
    assert!(any_alarm);
}
