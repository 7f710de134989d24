//! Areas of any shape leave the paper's square untouched: a boundary equal to
//! the area's rectangle and a no-fly zone that holds no cell centre (a
//! sliver on the edge) mask no cell, so the grid has no mask and the missions
//! are bitwise those without them, for every method, with lambda_G = 0 (the
//! paper's J) and with the guidance term on. (Bitwise identity with main's
//! missions is checked against digests computed on main: tests/test_golden.py.)

use uavsearch_core::mission::{run_mission, MissionOptions, MissionResult};
use uavsearch_core::planner::{build, METHODS};
use uavsearch_core::scenario::NoFlyZone;
use uavsearch_core::Scenario;

fn mission(s: &Scenario, method: &str, seed: u64) -> MissionResult {
    let p = build(method, s).unwrap();
    run_mission(s, p, seed, &MissionOptions { steps: Some(6), record: true }).unwrap()
}

fn same(a: &MissionResult, b: &MissionResult, what: &str) {
    assert_eq!(a.found_per_step, b.found_per_step, "{what}: found_per_step");
    assert_eq!(a.trajectories, b.trajectories, "{what}: UAV trajectories");
    assert_eq!(a.target_trajectories, b.target_trajectories, "{what}: target trajectories");
    assert_eq!(a.convergence, b.convergence, "{what}: convergence");
    let (ra, rb) = (a.records.last().unwrap(), b.records.last().unwrap());
    assert_eq!(ra.prob, rb.prob, "{what}: the last probability map");
}

fn small_paper(lambda_g: f64) -> Scenario {
    let mut s = Scenario::paper();
    s.planner.horizon = Some(6);
    s.planner.lambda_g = lambda_g;
    s.igafa.n_p = 12;
    s.igafa.n_it = 6;
    s
}

#[test]
fn a_rectangle_boundary_changes_nothing_for_any_method() {
    for lambda_g in [0.0, 1.0] {
        let plain = small_paper(lambda_g);
        let mut boxed = plain.clone();
        let (w, h) = (plain.area.width, plain.area.height);
        boxed.area.boundary = vec![[0.0, 0.0], [w, 0.0], [w, h], [0.0, h]];
        // A zone on the south edge, below every cell centre: it masks nothing.
        boxed.no_fly = vec![NoFlyZone { polygon: vec![[0.0, 0.0], [w, 0.0], [w, 10.0], [0.0, 10.0]] }];
        boxed.validate().unwrap();
        assert!(uavsearch_core::Grid::of(&boxed).mask.is_none(), "a mask that masks no cell is the square's grid");
        for &m in METHODS {
            for seed in [0, 1] {
                same(&mission(&plain, m, seed), &mission(&boxed, m, seed), &format!("{m}, seed {seed}, lambda_g {lambda_g}"));
            }
        }
    }
}

#[test]
fn the_guidance_term_changes_plans_only_when_on() {
    // lambda_G = 0 is the paper's J: the guidance is not even built. A far
    // prior makes the term matter: with it on, some plan must differ.
    let mut off = small_paper(0.0);
    off.targets = vec![uavsearch_core::Prior::Normal { mean: [3500.0, 3500.0], cov: [[40000.0, 0.0], [0.0, 40000.0]] }];
    let mut on = off.clone();
    on.planner.lambda_g = 1.0;
    let (a, b) = (mission(&off, "csmtpe", 3), mission(&on, "csmtpe", 3));
    assert_ne!(a.trajectories, b.trajectories, "the guidance term must steer the plan towards the far prior");
}
