//! The horizon of a scenario that does not set `planner.horizon` (issue 20):
//! N_K = `planner.horizon_flat` (5) when the initial map is flat (no prior),
//! the paper's 20 otherwise, both measured on the benchmark suite (docs/benchmark.md),
//! while `Scenario::paper()` and the paper's presets keep the paper's N_K = 20
//! (Section 6.2) and a scenario that sets `planner.horizon` plans over it.
//! `Scenario::horizon` decides; the CSMTPE planner plans over it.

use uavsearch_core::planner::{build, PlanRequest};
use uavsearch_core::scenario::{MapPrior, Prior, DEFAULT_HORIZON, DEFAULT_HORIZON_FLAT, PAPER_HORIZON};
use uavsearch_core::{Scenario, World};

/// The default scenario without prior information: every target uniform.
fn no_prior() -> Scenario {
    let mut s = Scenario::default();
    s.targets = vec![Prior::Uniform; s.targets.len()];
    s
}

#[test]
fn a_user_scenario_gets_the_measured_default_and_the_paper_keeps_its_own() {
    assert_eq!((DEFAULT_HORIZON, DEFAULT_HORIZON_FLAT, PAPER_HORIZON), (20, 5, 20));
    assert_eq!(Scenario::default().planner.horizon, None);
    assert_eq!(Scenario::default().horizon(), 20);
    assert_eq!(Scenario::paper().planner.horizon, Some(20));
    assert_eq!(Scenario::paper().horizon(), 20);
    // Apart from the three planner values, the paper's scenario is the default one.
    let (mut d, p) = (Scenario::default(), Scenario::paper());
    d.name = p.name.clone();
    d.planner.horizon = p.planner.horizon;
    d.planner.lambda_g = p.planner.lambda_g;
    d.planner.warm_start = p.planner.warm_start;
    assert_eq!(d, p);
    // Left out of a scenario's JSON: unset, and left out of its JSON again; written: kept.
    let unset = Scenario::from_json("{}").unwrap();
    assert_eq!((unset.planner.horizon, unset.horizon()), (None, 20));
    assert!(!unset.to_json().contains("\"horizon\":"), "{}", unset.to_json());
    assert_eq!(Scenario::from_json(&unset.to_json()).unwrap(), unset);
    let set = Scenario::from_json(r#"{"planner": {"horizon": 20}}"#).unwrap();
    assert_eq!((set.planner.horizon, set.horizon()), (Some(20), 20));
    assert_eq!(Scenario::from_json(&set.to_json()).unwrap(), set);
    for field in ["horizon", "horizon_flat"] {
        for bad in [0, 201] {
            let e = Scenario::from_json(&format!(r#"{{"planner": {{"{field}": {bad}}}}}"#)).unwrap_err().to_string();
            assert!(e.contains(&format!("planner.{field}")) && e.contains("[1, 200]"), "{e}");
        }
    }
}

#[test]
fn a_flat_map_plans_at_horizon_flat_unless_the_horizon_is_set() {
    // No prior: every target uniform, or a uniform belief whatever the targets (Table 8).
    let flat = no_prior();
    assert!(flat.map_is_flat());
    assert_eq!(flat.horizon(), DEFAULT_HORIZON_FLAT);
    let mut belief = Scenario::default();
    belief.maps.prior = MapPrior::Uniform;
    assert!(belief.map_is_flat() && belief.horizon() == 5);
    // One target with a prior makes the map uneven: the default, the paper's 20.
    let mut mixed = no_prior();
    mixed.targets[0] = Scenario::default().targets[0].clone();
    assert!(!mixed.map_is_flat() && mixed.horizon() == 20);
    // horizon_flat is what a flat map plans at, and only then.
    let mut own = flat.clone();
    own.planner.horizon_flat = 7;
    assert_eq!(own.horizon(), 7);
    let mut prior = Scenario::default();
    prior.planner.horizon_flat = 7;
    assert_eq!(prior.horizon(), 20);
    // An explicit horizon wins, on a flat map as on another, whatever horizon_flat says.
    for mut s in [flat.clone(), Scenario::default(), own] {
        s.planner.horizon = Some(12);
        assert_eq!(s.horizon(), 12);
    }
    // The paper's no-prior presets set the paper's 20 (python/uavsearch/scenarios/*-noprior.toml).
    let mut paper_noprior = Scenario::paper();
    paper_noprior.maps.prior = MapPrior::Uniform;
    assert!(paper_noprior.map_is_flat() && paper_noprior.horizon() == PAPER_HORIZON);
    // From JSON, as a user's file gives it.
    let s = Scenario::from_json(r#"{"targets": [{"kind": "uniform"}, {"kind": "uniform"}]}"#).unwrap();
    assert_eq!(s.horizon(), 5);
    let s = Scenario::from_json(r#"{"targets": [{"kind": "uniform"}], "planner": {"horizon": 10}}"#).unwrap();
    assert_eq!(s.horizon(), 10);
}

#[test]
fn csmtpe_plans_over_the_scenarios_horizon() {
    let mut explicit = no_prior();
    explicit.planner.horizon = Some(8);
    for (s, nk) in [(Scenario::default(), 20usize), (Scenario::paper(), 20), (no_prior(), 5), (explicit, 8)] {
        let w = World::new(s.clone(), 3).unwrap();
        let mut p = build("csmtpe", &s).unwrap();
        let searching = [0usize, 1, 2];
        let o = p.plan(&PlanRequest { world: &w, searching: &searching, step: 0, seed: 3, view: None });
        assert_eq!(o.horizon, nk);
        assert_eq!(o.plan.len(), searching.len() * nk);
    }
}
