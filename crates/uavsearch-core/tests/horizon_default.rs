//! The horizon of a scenario that does not set `planner.horizon` (issue 20):
//! N_K = 10, measured on the benchmark suite (docs/benchmark.md), while
//! `Scenario::paper()` keeps the paper's N_K = 20 (Section 6.2); the CSMTPE
//! planner plans over the scenario's horizon, whichever it is.

use uavsearch_core::planner::{build, PlanRequest};
use uavsearch_core::scenario::{DEFAULT_HORIZON, PAPER_HORIZON};
use uavsearch_core::{Scenario, World};

#[test]
fn a_user_scenario_gets_the_measured_default_and_the_paper_keeps_its_own() {
    assert_eq!((DEFAULT_HORIZON, PAPER_HORIZON), (10, 20));
    assert_eq!(Scenario::default().planner.horizon, 10);
    assert_eq!(Scenario::paper().planner.horizon, 20);
    // Apart from the two planner values, the paper's scenario is the default one.
    let (mut d, p) = (Scenario::default(), Scenario::paper());
    d.name = p.name.clone();
    d.planner.horizon = p.planner.horizon;
    d.planner.lambda_g = p.planner.lambda_g;
    assert_eq!(d, p);
    // Left out of a scenario's JSON: the default; written: kept.
    assert_eq!(Scenario::from_json("{}").unwrap().planner.horizon, 10);
    assert_eq!(Scenario::from_json(r#"{"planner": {"horizon": 20}}"#).unwrap().planner.horizon, 20);
    for bad in [0, 201] {
        let e = Scenario::from_json(&format!(r#"{{"planner": {{"horizon": {bad}}}}}"#)).unwrap_err().to_string();
        assert!(e.contains("planner.horizon") && e.contains("[1, 200]"), "{e}");
    }
}

#[test]
fn csmtpe_plans_over_the_scenarios_horizon() {
    for (s, nk) in [(Scenario::default(), 10usize), (Scenario::paper(), 20)] {
        let w = World::new(s.clone(), 3).unwrap();
        let mut p = build("csmtpe", &s).unwrap();
        let searching = [0usize, 1, 2];
        let o = p.plan(&PlanRequest { world: &w, searching: &searching, step: 0, seed: 3, view: None });
        assert_eq!(o.horizon, nk);
        assert_eq!(o.plan.len(), searching.len() * nk);
    }
}
